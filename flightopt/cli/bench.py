"""``flightopt bench``: run the benchmark suite of a repository checkout.

The benchmarks are not part of the installed package: the command looks for the
``benchmarks/`` folder of the *current directory* (run it from the root of a flightopt
checkout), imports every ``benchmarks/bench_*.py`` and calls its ``run(quick) -> str``, which
returns a Markdown section. The sections are joined under a header stating the versions, the
CPU, the mode and the wall time of each benchmark. ``--json FILE`` (``-`` = stdout) writes the
same as data: per benchmark its wall time, verdict, Markdown and its tables as header and rows
(what ``flightopt report`` shows).
"""

import datetime
import importlib.metadata
import importlib.util
import os
import platform
import time
import traceback
from pathlib import Path

import typer

from . import _common, app

CMD = "flightopt bench"

_PACKAGES = ("flightopt", "numpy", "scipy", "numba", "casadi", "daqp", "qpsolvers", "quadprog",
             "proxsuite", "osqp", "clarabel", "highspy", "cvxpy")


def _cpu():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _header(quick, names):
    versions = [f"{name} {v}" for name, v in _versions().items()]
    return [
        "# flightopt benchmarks", "",
        f"- date: {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC",
        f"- mode: {'quick' if quick else 'full'}; benchmarks: {', '.join(names)}",
        f"- CPU: {_cpu()}, {os.cpu_count()} logical cores; {platform.platform()}",
        f"- Python {platform.python_version()}; " + ", ".join(versions),
        "- repetitions: stated in each section", "",
    ]


def _discover(folder, only):
    files = sorted(folder.glob("bench_*.py"))
    if only:
        wanted = {n if n.startswith("bench_") else f"bench_{n}" for n in only}
        unknown = wanted - {f.stem for f in files}
        if unknown:
            known = ", ".join(f.stem.removeprefix("bench_") for f in files)
            _common.usage_error(f"--only: no benchmark {', '.join(sorted(unknown))} (known: "
                                f"{known})", CMD)
        files = [f for f in files if f.stem in wanted]
    return files


def _load(path):
    spec = importlib.util.spec_from_file_location(f"flightopt_bench_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def markdown_tables(text):
    """The pipe tables of a Markdown section: ``[{"title", "header", "rows"}]``, the title being
    the heading above the table."""
    tables, title, current = [], "", None
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("#"):
            title = stripped.lstrip("#").strip()
        if not stripped.startswith("|"):
            current = None
            continue
        cells = [c.strip() for c in stripped.strip("|").split("|")]
        if current is None:
            current = {"title": title, "header": cells, "rows": []}
            tables.append(current)
        elif not all(set(c) <= set("-: ") for c in cells):
            current["rows"].append(cells)
    return tables


def _run_one(path, quick):
    """``(markdown section, passed, seconds)`` of one benchmark module; a failure is reported as
    its section (the other benchmarks still run)."""
    t0 = time.perf_counter()
    try:
        section, ok = _load(path).run(quick=quick), True
    except Exception:
        section, ok = f"## {path.stem}: FAILED\n\n```\n{traceback.format_exc()}```\n", False
    return section, ok, time.perf_counter() - t0


def _machine():
    return {"cpu": _cpu(), "cpus": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version()}


def _versions():
    out = {}
    for name in _PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return out


@app.command("bench")
def bench_cmd(
    quick: bool = typer.Option(False, "--quick", help="Short runs (the whole suite in minutes)."),
    report: Path = typer.Option(None, "--report", help="Write the Markdown report here."),
    json_out: Path = typer.Option(None, "--json", help="Write the results as JSON here "
                                  "('-' = stdout)."),
    only: list[str] = typer.Option(None, "--only", help="Run only this benchmark (e.g. "
                                   "'allocation' for benchmarks/bench_allocation.py); repeatable."),
):
    """Run ./benchmarks/bench_*.py (from a repository checkout) and print a Markdown report."""
    _common.check_output_file(report, "--report", CMD)
    _common.check_output_file(json_out, "--json", CMD)
    folder = Path("benchmarks")
    if not folder.is_dir():
        _common.usage_error("no benchmarks/ folder here: run `flightopt bench` from the root of a "
                            "flightopt repository checkout", CMD)
    files = _discover(folder, only)
    console = _common.console(json_out)
    sections, failed, timings, records = [], [], [], []
    t_all = time.perf_counter()
    with _common.progress("bench", json_out) as update:
        for i, path in enumerate(files):
            update(i, len(files), path.stem)
            console.print(f"running {path} ...")
            section, ok, seconds = _run_one(path, quick)
            if not ok:
                failed.append(path.stem)
            sections.append(section)
            timings.append(f"{path.stem} {seconds:.0f} s")
            records.append({"name": path.stem.removeprefix("bench_"), "seconds": seconds,
                            "passed": ok, "markdown": section,
                            "tables": markdown_tables(section)})
    text = "\n".join(_header(quick, [f.stem for f in files])
                     + [f"- wall time: {', '.join(timings)}", ""] + sections)
    if report is not None:
        report.write_text(text, encoding="utf-8")
        console.print(f"report written to {report}")
    elif not _common.json_to_stdout(json_out):
        console.print(text, markup=False, highlight=False)
    if json_out is not None:
        _common.write_json(json_out, "bench", {
            "passed": not failed, "seconds": time.perf_counter() - t_all,
            "settings": {"mode": "quick" if quick else "full"}, "machine": _machine(),
            "versions": _versions(), "benchmarks": records})
    if failed:
        console.print(f"[red]failed: {', '.join(failed)}[/red]")
    raise typer.Exit(_common.EXIT_FAILED if failed else _common.EXIT_OK)
