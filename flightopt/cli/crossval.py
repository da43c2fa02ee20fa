"""``flightopt crossval``: cross-validation of the allocators against reference QP solvers."""

import dataclasses
from pathlib import Path

import typer
from rich import box
from rich.table import Table

from . import _common, app

CMD = "flightopt crossval"
ENGINES = ("numpy", "compiled")


def _check_backends(backends):
    from ..allocation.reference import BACKENDS, available_backends

    installed = available_backends()
    for b in backends or ():
        if b not in BACKENDS:
            _common.usage_error(f"--backend {b!r}: unknown; known: {', '.join(BACKENDS)}", CMD)
        if b not in installed:
            _common.usage_error(f"--backend {b!r}: its package is not installed "
                                "(pip install 'flightopt[crossval]')", CMD)


def _table(res):
    """One row per method and backend; compact so that it fits 80 columns without cutting a
    number (the failing case names and notes follow the table)."""
    t = Table(box=box.SIMPLE_HEAD, pad_edge=False, padding=(0, 1, 0, 0), title_justify="left",
              title="cross-validation (|du| in rad; gaps and KKT residuals relative)")
    for name in ("method", "backend", "cases", "max|du|", "cost gap", "KKT ours", "KKT ref",
                 "tol", "ok"):
        t.add_column(name, no_wrap=True, justify="left" if name in ("method", "backend") else "right")
    for r in res.rows:
        t.add_row(r.method, r.backend, str(r.cases), f"{r.max_du:.1e}", f"{r.max_cost_gap:.1e}",
                  f"{r.max_kkt_ours:.1e}", f"{r.max_kkt_ref:.1e}", f"{r.tolerance:.0e}",
                  "yes" if r.passed else "NO")
    return t


def crossval_payload(res):
    """The JSON object of ``crossval --json``."""
    return {"passed": res.passed, "seconds": res.seconds, "settings": res.settings,
            "groups": res.groups, "versions": res.versions, "machine": res.machine,
            "skipped": list(res.skipped),
            "rows": [{**dataclasses.asdict(r), "passed": r.passed} for r in res.rows]}


@app.command("crossval")
def crossval_cmd(
    random: int = typer.Option(0, "--random", help="Number of random problems to add (>= 0)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the random problems (>= 0)."),
    report: Path = typer.Option(None, "--report", help="Write a Markdown report here."),
    json_out: Path = typer.Option(None, "--json", help="Write the results as JSON here "
                                  "('-' = stdout)."),
    backend: list[str] = typer.Option(None, "--backend", help="Reference backend(s); default all "
                                      "installed."),
    no_data: bool = typer.Option(False, "--no-data", help="Skip the QCAT trajectory samples."),
    engine: str = typer.Option("numpy", "--engine", help="Our allocators: numpy (readable) or "
                               "compiled."),
):
    """Compare SLS/WLS/MLS with OSQP, ProxSuite, cvxpy, DAQP, quadprog, HiGHS, Clarabel, BVLS."""
    if random < 0 or seed < 0:
        _common.usage_error(f"--random {random} --seed {seed}: both must be >= 0", CMD)
    _common.check_choice(engine, ENGINES, "--engine", CMD)
    _check_backends(backend)
    _common.check_output_file(report, "--report", CMD)
    _common.check_output_file(json_out, "--json", CMD)
    from ..allocation.crossval import run_crossval

    out = _common.console(json_out)
    with _common.progress("cross-validating", json_out) as update:
        res = run_crossval(random=random, seed=seed, backends=backend or None, data=not no_data,
                           engine=engine, progress=update)
    out.print(_table(res))
    for r in res.rows:
        if r.failures:
            out.print(f"{r.method}/{r.backend} failed on {len(r.failures)} cases: "
                      f"{', '.join(r.failures)}")
        if r.note:
            out.print(f"{r.method}/{r.backend}: {r.note}")
    for s in res.skipped:
        out.print(f"skipped {s}")
    if report is not None:
        report.write_text(res.to_markdown(), encoding="utf-8")
        out.print(f"report written to {report}")
    if json_out is not None:
        _common.write_json(json_out, "crossval", crossval_payload(res))
    out.print(f"{'PASS' if res.passed else 'FAIL'} in {res.seconds:.1f} s")
    raise typer.Exit(_common.EXIT_OK if res.passed else _common.EXIT_FAILED)
