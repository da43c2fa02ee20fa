"""Assemble ``DIR/index.html`` from stored JSON results, the thesis's printed values and plots."""

import datetime
import importlib
import importlib.metadata
import json
import platform
from dataclasses import asdict, is_dataclass
from html import escape
from pathlib import Path

from .formula import statement_mathml
from .html import Html, json_html, number, page, section, table

__all__ = ["SOURCES", "load_results", "build_report"]

#: Result sources the report shows, in order: command -> (title, how to produce it).
SOURCES = {
    "verify": ("Machine-checked claims", "flightopt verify --json RESULTS/verify.json"),
    "crossval": ("Cross-validation", "flightopt crossval --json RESULTS/crossval.json"),
    "reproduce": ("Reproduced thesis results", "flightopt reproduce --all --json > "
                  "RESULTS/reproduce.json"),
    "bench": ("Benchmarks", "flightopt bench --json RESULTS/bench.json"),
    "simulate": ("Flight control scenarios", "flightopt simulate --json RESULTS/simulate.json"),
    "fuzz": ("Fuzzing", "flightopt fuzz --json RESULTS/fuzz.json"),
    "clearance": ("Clearance", "flightopt clearance --json RESULTS/clearance.json"),
}


def load_results(folder):
    """The JSON results in ``folder`` by command (the ``"command"`` field, else the file stem).

    Returns
    -------
    results : dict
        command -> (path, data) of the newest file per command.
    problems : list of str
        Files that could not be read, one line each.
    """
    results, problems = {}, []
    if folder is None or not Path(folder).is_dir():
        return results, problems
    for path in sorted(Path(folder).glob("*.json"), key=lambda p: p.stat().st_mtime):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            problems.append(f"{path.name}: not readable as JSON ({type(exc).__name__})")
            continue
        command = data.get("command", path.stem) if isinstance(data, dict) else path.stem
        results[str(command)] = (path, data)
    return results, problems


def _verdict(data):
    if isinstance(data, dict) and isinstance(data.get("passed"), bool):
        return data["passed"]
    return None


def _summary(results, problems):
    rows = []
    for cmd, (title, how) in SOURCES.items():
        if cmd not in results:
            rows.append([title, Html('<span class="none">not run</span>'), None, None,
                         Html(f"<code>{escape(how)}</code>")])
            continue
        path, data = results[cmd]
        ok = _verdict(data)
        status = "ran" if ok is None else ("passed" if ok else "FAILED")
        cls = "none" if ok is None else ("ok" if ok else "bad")
        schema = data.get("schema") if isinstance(data, dict) else None
        secs = data.get("seconds") if isinstance(data, dict) else None
        rows.append([title, Html(f'<span class="{cls}">{status}</span>'), schema, secs,
                     Html(f"<code>{escape(path.name)}</code>")])
    body = table(["source", "status", "schema", "time (s)", "file / how to produce"], rows)
    for p in problems:
        body += Html(f'<p class="bad">{escape(p)}</p>')
    return body


def _certificate(claim):
    """What backs a verdict: the counterexample, or how the proof covered the box."""
    ce = claim.get("counterexample")
    if ce:
        return "counterexample: " + ", ".join(
            f"{k} = {number(v)}" if isinstance(v, (int, float)) else f"{k} = {v}"
            for k, v in ce.items())
    scope = claim.get("scope") or {}
    grade = claim.get("grade", "")
    if grade == "exact":
        return "exact: symbolic identity"
    if grade.startswith("certified"):
        text = (f"interval branch and bound: {scope.get('n_boxes', 0)} boxes, "
                f"{scope.get('n_rechecked', 0)} re-checked in ball arithmetic")
        if scope.get("excluded_radius"):
            text += f"; near the equilibrium: {scope.get('neighbourhood')}"
        return text
    return claim.get("details") or grade


def _scope(claim):
    box = (claim.get("scope") or {}).get("box") or {}
    return ", ".join(f"{k} ∈ [{number(a)}, {number(b)}]" for k, (a, b) in box.items())


def _claims(data):
    claims = data.get("claims", [])
    n_ok = sum(bool(c.get("passed")) for c in claims)
    head = Html(f"<p><b>{n_ok}/{len(claims)}</b> claims met their expected evidence "
                f"({'certify' if data.get('settings', {}).get('certify', True) else 'falsification only'}"
                f", seed {data.get('settings', {}).get('seed', '—')}); suite "
                f"{escape(', '.join(map(str, data.get('suite', data.get('settings', {}).get('paths', [])))))}."
                "</p>")
    rows = []
    for c in claims:
        ok = c.get("passed")
        rows.append(
            f"<tr><td><b>{escape(c.get('name', ''))}</b><br><small>{escape(c.get('reference', ''))}"
            f" — {escape(c.get('module', ''))}</small></td><td>{escape(str(c.get('expect')))}</td>"
            f"<td>{escape(str(c.get('grade')))}</td>"
            f'<td class="{"ok" if ok else "bad"}">{"yes" if ok else "NO"}</td>'
            f'<td class="num">{escape(number(c.get("seconds", 0.0)))}</td>'
            f"<td>{escape(_certificate(c))}</td></tr>"
            f'<tr class="stmt"><td colspan="6"><div class="formula">{statement_mathml(c.get("statement", ""))}'
            f'<br><small>on {escape(_scope(c)) or "—"}</small></div></td></tr>')
    head += Html("<table><thead><tr><th>claim</th><th>expected</th><th>evidence</th><th>met</th>"
                 "<th>time (s)</th><th>certificate or counterexample</th></tr></thead><tbody>"
                 + "".join(rows) + "</tbody></table>")
    errors = "".join(f'<p class="bad">{escape(e.get("module", ""))}: {escape(e.get("message", ""))}</p>'
                     for e in data.get("errors", []))
    return head + Html(errors)


def _crossval(data):
    settings = ", ".join(f"{k} = {v}" for k, v in data.get("settings", {}).items())
    rows = [[r.get("method"), r.get("backend"), r.get("cases"), r.get("max_du"),
             r.get("max_cost_gap"), r.get("max_kkt_ours"), r.get("max_kkt_ref"),
             r.get("tolerance"), r.get("passed"), ", ".join(r.get("failures", [])) or r.get("note")]
            for r in data.get("rows", [])]
    return (Html(f"<p>{escape(settings)}. Cases: {escape(json.dumps(data.get('groups', {})))}.</p>")
            + table(["method", "backend", "cases", "max |u − u_ref| [rad]", "cost gap (rel.)",
                     "KKT ours (rel.)", "KKT ref (rel.)", "tolerance [rad]", "agree", "notes"],
                    rows)
            + Html("".join(f"<p>skipped {escape(s)}</p>" for s in data.get("skipped", []))))


def _lookup(data, path):
    """The value at ``path`` ("a.b.0" or a sequence of keys) inside nested dicts/lists."""
    keys = path.split(".") if isinstance(path, str) else list(path)
    for k in keys:
        if isinstance(data, list) and str(k).lstrip("-").isdigit():
            data = data[int(k)]
        elif isinstance(data, dict) and str(k) in data:
            data = data[str(k)]
        else:
            return None
    return data


def _records(printed):
    """The entries of the printed-values table as dicts (dataclasses, dicts or mappings)."""
    for attr in ("PRINTED", "VALUES", "TABLE", "printed", "values", "table"):
        obj = getattr(printed, attr, None)
        obj = obj() if callable(obj) else obj
        if obj is None:
            continue
        items = obj.values() if isinstance(obj, dict) else obj
        out = []
        for rec in items:
            rec = asdict(rec) if is_dataclass(rec) else rec
            if isinstance(rec, dict):
                out.append(rec)
        if out:
            return out
    return []


def _thesis(results):
    """Every printed thesis number beside our recomputed one (flightopt.thesis.printed)."""
    try:
        printed = importlib.import_module("flightopt.thesis.printed")
    except ImportError:
        return Html('<p class="none">The table of printed thesis values '
                    "(<code>flightopt.thesis.printed</code>) is not available.</p>")
    records = _records(printed)
    if not records:
        return Html('<p class="none">flightopt.thesis.printed holds no readable table.</p>')
    reproduced = (results.get("reproduce", (None, {}))[1] or {}).get("items", {})
    rows = []
    for rec in records:
        item = rec.get("item")
        where = rec.get("path", rec.get("key"))
        value = rec.get("printed", rec.get("value"))
        ours = _lookup(reproduced.get(item, {}), where) if item and where is not None else None
        diff = (ours - value if isinstance(ours, (int, float)) and isinstance(value, (int, float))
                and not isinstance(ours, bool) else None)
        extra = {k: v for k, v in rec.items() if k not in ("item", "path", "key", "printed", "value")}
        rows.append([item, str(where), value, ours if ours is not None else "not run", diff,
                     json_html(extra) if extra else None])
    return table(["item", "quantity", "printed", "flightopt", "difference", "notes"], rows)


def _reproduce(data):
    items = data.get("items", {})
    return Html("".join(f"<details><summary>{escape(name)}</summary>{json_html(v)}</details>"
                        for name, v in items.items()))


def _figures(figs):
    if not figs:
        return Html('<p class="none">no figures drawn</p>')
    out = []
    for name, src, caption in figs:
        if src is None:
            out.append(f'<p class="none">{escape(name)}: {escape(caption)}</p>')
        else:
            out.append(f'<figure><img src="{escape(src)}" alt="{escape(name)}">'
                       f"<figcaption>{escape(caption)}</figcaption></figure>")
    return Html("".join(out))


def _environment():
    rows = [["python", platform.python_version()], ["platform", platform.platform()]]
    for pkg in ("flightopt", "numpy", "scipy", "casadi", "numba", "matplotlib", "daqp", "osqp",
                "control"):
        try:
            rows.append([pkg, importlib.metadata.version(pkg)])
        except importlib.metadata.PackageNotFoundError:
            rows.append([pkg, "not installed"])
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return Html(f"<p>Report built {now}.</p>") + table(["package", "version"], rows)


def build_report(out, results=None, figures=None):
    """Write ``out/index.html`` (and ``out/assets/*.png``) from the JSON results in ``results``.

    Parameters
    ----------
    out : str or Path
        Report folder (created).
    results : str or Path, optional
        Folder of ``--json`` outputs (``verify.json``, ``crossval.json``, ...); a missing source is
        shown as "not run".
    figures : sequence of str, optional
        Names from :data:`flightopt.report.figures.FIGURES` (default all; ``()`` for none).

    Returns
    -------
    Path
        The written ``index.html``.
    """
    from .figures import save_figures

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    loaded, problems = load_results(results)
    figs = save_figures(out / "assets", figures) if figures != () else []
    parts = [("summary", "Summary", _summary(loaded, problems))]
    renderers = {"verify": _claims, "crossval": _crossval, "reproduce": _reproduce}
    for cmd, (title, how) in SOURCES.items():
        if cmd in loaded:
            data = loaded[cmd][1]
            body = renderers[cmd](data) if cmd in renderers else json_html(data)
        else:
            body = Html(f'<p class="none">not run — <code>{escape(how)}</code></p>')
        parts.append((cmd, title, body))
        if cmd == "reproduce":
            parts.append(("printed", "Thesis numbers: printed and recomputed", _thesis(loaded)))
    parts += [("figures", "Plots", _figures(figs)), ("environment", "Versions and date",
                                                      _environment())]
    html = page("flightopt report", [(a, t) for a, t, _ in parts],
                "".join(section(a, t, b) for a, t, b in parts))
    index = out / "index.html"
    index.write_text(html, encoding="utf-8")
    return index
