"""The clearance report: Markdown beside the results (``DIR/report.md``, figures in
``DIR/figures/``) and a JSON summary (the CLI's ``--json``, also input for ``flightopt report``).

Contents: the study (configuration hash, parameter ranges, envelope, failures, manoeuvres,
criteria and limits), the pass/fail counts per criterion, a worst-case table per criterion,
envelope heat maps (Mach × altitude) of each criterion's worst value, the time histories of the
re-simulated worst cases, and the software versions.
"""

import json
import math
from pathlib import Path

import numpy as np

from ..units import rad2deg
from .run import worst_rows

__all__ = ["envelope_grid", "summary", "write_report"]


def envelope_grid(study, rows, criterion):
    """Worst value of ``criterion`` per envelope point, on the Mach × altitude grid.

    Returns
    -------
    grid : ndarray, shape (n_alt, n_mach)
        NaN where the study has no point or nothing was evaluated.
    machs, altitudes : list of float
    """
    machs = sorted({m for m, _ in study.envelope})
    alts = sorted({h for _, h in study.envelope})
    grid = np.full((len(alts), len(machs)), np.nan)
    worst = max if criterion.sense == "upper" else min
    for r in rows:
        v = r[criterion.name]
        if v is None or math.isnan(v):
            continue
        i, j = alts.index(r["altitude"]), machs.index(r["mach"])
        grid[i, j] = v if math.isnan(grid[i, j]) else worst(grid[i, j], v)
    return grid, machs, alts


def _fmt(v):
    if v is None:
        return "–"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if math.isinf(v) else f"{v:.4g}")
    return str(v)


def _jsonable(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


def summary(result):
    """JSON-able summary: counts, worst case per criterion, schema 1."""
    study = result.study
    rows = result.judged
    crit = {}
    for name, c in study.criteria.items():
        evaluated = [r for r in rows if r[f"{name}_pass"] is not None]
        worst = worst_rows(evaluated, c, n=1)
        crit[name] = dict(limit=c.limit, unit=c.unit, sense=c.sense, evaluated=len(evaluated),
                          failed=sum(1 for r in evaluated if r[f"{name}_pass"] is False),
                          worst=({k: _jsonable(worst[0][k]) for k in
                                  ("case_id", "mach", "altitude", "failure", "manoeuvre", name)}
                                 if worst else None))
    statuses = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    return dict(schema=1, command="clearance", study=study.name, config_hash=study.config_hash(),
                cases=len(rows), resimulated=len(result.rows) - len(rows),
                evaluated_now=result.evaluated, failing=len(result.failing),
                passed=result.passed, statuses=statuses, batch_size=result.batch_size,
                seconds=result.seconds, criteria=crit,
                worst_cases=[{k: _jsonable(r[k]) for k in ("case_id", "phase", "mach", "altitude",
                                                           "failure", "manoeuvre", "score", "status")}
                             for r in worst_rows(list(rows), n=5)],
                histories={k: str(v) for k, v in result.histories.items()})


def _params_table(study):
    lines = ["| parameter | low | high |", "|---|---|---|"]
    lines += [f"| {n} | {lo:g} | {hi:g} |" for n, lo, hi in study.uncertainty]
    return lines


def write_report(result, out):
    """Write ``out/report.md`` with its figures; returns the report path."""
    from .report_plot import heat_map, history_figure

    study = result.study
    out = Path(out)
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    rows = result.judged
    s = summary(result)
    L = [f"# Clearance report: {study.name}", "",
         f"Evaluation `{study.evaluation}`, configuration hash `{study.config_hash()[:16]}`, "
         f"{len(rows)} cases ({study.n_sweep} in the sweep), {len(result.failing)} failing; "
         f"statuses: " + ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items())) + ".", "",
         "## Study", "",
         "Envelope points (Mach, altitude [m]): "
         + ", ".join(f"({m:g}, {h:g})" for m, h in study.envelope) + ".", "",
         f"Uncertainty box, {study.samples} scrambled-Halton samples per cell (seed {study.seed}):", ""]
    L += _params_table(study) + [""]
    L += ["Failures: " + "; ".join(
        f.name + ("" if f.kind == "none" else
                  f" ({f.kind} {f.surface} at {f.time:g} s"
                  + (f", {rad2deg(f.position):g} deg" if f.position is not None else "")
                  + (f", notified after {f.notify_delay:g} s" if f.notified else ", never notified")
                  + ")") for f in study.failures) + ".", "",
          "Manoeuvres: " + "; ".join(
              f"{m.name} ({m.kind}, pitch {rad2deg(m.pitch):g}, roll {rad2deg(m.roll):g}, from "
              f"{m.start:g} s)" for m in study.manoeuvres) + f"; {study.duration:g} s each.", "",
          "## Criteria", "", "| criterion | limit | evaluated | failed | worst case | worst value |",
          "|---|---|---|---|---|---|"]
    for name, c in s["criteria"].items():
        w = c["worst"]
        sense = "≤" if c["sense"] == "upper" else "≥"
        L.append(f"| {name} | {sense} {c['limit']:g} {c['unit']} | {c['evaluated']} | {c['failed']} | "
                 f"{w['case_id'] if w else '–'} | {_fmt(w[name]) if w else '–'} |")
    L += ["", "## Worst cases per criterion", ""]
    for name, c in study.criteria.items():
        evaluated = [r for r in rows if r[f"{name}_pass"] is not None]
        if not evaluated:
            continue
        L += [f"### {name}", "", "| case | phase | Mach | altitude | failure | manoeuvre | value | pass | "
              "status | " + " | ".join(n for n, _, _ in study.uncertainty) + " |",
              "|" + "---|" * (9 + len(study.uncertainty))]
        for r in worst_rows(evaluated, c, n=5):
            L.append(f"| {r['case_id']} | {r['phase']} | {r['mach']:g} | {r['altitude']:g} | {r['failure']} | "
                     f"{r['manoeuvre']} | {_fmt(r[name])} | {'yes' if r[f'{name}_pass'] else 'NO'} | "
                     f"{r['status']} | " + " | ".join(_fmt(r[n]) for n, _, _ in study.uncertainty) + " |")
        grid, machs, alts = envelope_grid(study, rows, c)
        png = figs / f"heat_{name}.png"
        heat_map(grid, machs, alts, c, png)
        L += ["", f"![{name} over the envelope](figures/{png.name})", ""]
    if result.histories:
        L += ["## Time histories of the worst cases", ""]
        for cid, path in result.histories.items():
            hist = json.loads(Path(path).read_text(encoding="utf-8"))
            png = figs / f"history_{cid}.png"
            history_figure(hist, png)
            L += [f"![{cid}](figures/{png.name})", "", f"Data: `{Path(path).relative_to(out)}`.", ""]
    v = rows[0] if rows else {}
    L += ["## Software", "", ", ".join(f"{k.replace('_version', '')} {v[k]}" for k in v
                                       if k.endswith("_version")) + ".", ""]
    path = out / "report.md"
    path.write_text("\n".join(L), encoding="utf-8")
    return path

