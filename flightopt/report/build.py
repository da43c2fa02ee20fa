"""Assemble ``DIR/index.html`` from stored JSON results, the thesis's printed values and plots."""

import datetime
import importlib.metadata
import json
import platform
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
    "simulate": ("Flight control scenarios", "flightopt simulate fig11.3 --json "
                 "RESULTS/simulate.json"),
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


def recomputed(item, key, output):
    """flightopt's value for the printed number ``item``/``key`` in the item's output, or None.

    ``key`` is a ``.``-separated path (integer components index lists), as in
    :mod:`flightopt.thesis.printed`; ``eig_F_count`` of §9.3 is the number of eigenvalues."""
    if item == "ch9" and key == "eig_F_count":
        eig = output.get("eig_F") if isinstance(output, dict) else None
        return len(eig) if isinstance(eig, list) else None
    node = output
    for part in key.split("."):
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node if isinstance(node, (int, float)) and not isinstance(node, bool) else None


def _thesis(results):
    """Every printed thesis number beside flightopt's (the table flightopt.thesis.printed)."""
    try:
        from ..thesis.printed import printed
    except ImportError:
        return Html('<p class="none">The table of printed thesis values '
                    "(<code>flightopt.thesis.printed</code>) is not available.</p>")
    reproduced = (results.get("reproduce", (None, {}))[1] or {}).get("items", {})
    rows, counts = [], {"match": 0, "differ": 0, "not run": 0}
    for p in printed():
        ours = recomputed(p.item, p.key, reproduced[p.item]) if p.item in reproduced else None
        if ours is None:
            verdict = Html('<span class="none">not run</span>' if p.item not in reproduced
                           else '<span class="none">not in the output</span>')
            counts["not run"] += 1
        elif p.matches(ours):
            verdict = Html('<span class="ok">matches</span>')
            counts["match"] += 1
        else:
            cls = "none" if p.status != "ok" else "bad"
            verdict = Html(f'<span class="{cls}">differs</span>')
            counts["differ"] += 1
        note = p.status if p.status == "ok" else f"{p.status}: {p.reason}"
        rows.append([p.item, p.location, Html(f'<span class="num">{escape(p.text)}</span>'),
                     ours, None if ours is None else ours - p.value, verdict, note])
    head = Html(f"<p>{len(rows)} printed numbers: {counts['match']} match at the printed "
                f"precision, {counts['differ']} differ (slips and irreproducible numbers are "
                f"marked with their reason; see docs/thesis-errata.md), {counts['not run']} "
                "not recomputed in these results.</p>")
    return head + table(["item", "where printed", "printed", "flightopt", "difference",
                         "at printed precision", "status"], rows)


def _bench(data):
    """Each benchmark's tables (ratios to the reference solvers among them), with the machine."""
    m = data.get("machine", {})
    out = [f"<p>{escape(data.get('settings', {}).get('mode', ''))} run on "
           f"{escape(str(m.get('cpu', '?')))} ({escape(str(m.get('cpus', '?')))} logical cores), "
           f"Python {escape(str(m.get('python', '?')))}.</p>"]
    for b in data.get("benchmarks", []):
        status = "" if b.get("passed", True) else ' <span class="bad">FAILED</span>'
        out.append(f"<h3>{escape(str(b.get('name')))}{status} "
                   f"<small>({escape(number(b.get('seconds', 0.0)))} s)</small></h3>")
        tables = b.get("tables") or []
        if not tables:
            out.append(f"<pre>{escape(b.get('markdown', ''))}</pre>")
        for t in tables:
            if t.get("title"):
                out.append(f"<p><b>{escape(t['title'])}</b></p>")
            out.append(table(t.get("header", []), t.get("rows", [])))
    return Html("".join(out))


def _simulate(data):
    """One row per run of the stored scenario (its plot is under Plots)."""
    rows = []
    for label, run in data.get("runs", {}).items():
        t = run.get("t") or [None]
        rows.append([label, run.get("status"), t[-1], json_html(run.get("options", {}))])
    return (Html(f"<p>Scenario <b>{escape(str(data.get('scenario', '?')))}</b>; the plot is "
                 'under <a href="#figures">Plots</a>.</p>')
            + table(["run", "status", "t_end [s]", "options"], rows))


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
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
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
    figs = (save_figures(out / "assets", figures, {c: d for c, (_, d) in loaded.items()})
            if figures != () else [])
    parts = [("summary", "Summary", _summary(loaded, problems))]
    renderers = {"verify": _claims, "crossval": _crossval, "reproduce": _reproduce,
                 "bench": _bench, "simulate": _simulate}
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
