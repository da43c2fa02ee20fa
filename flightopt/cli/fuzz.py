"""``flightopt fuzz``: the fuzz campaign of the l2 allocators against reference solvers."""

import json
import sys
from pathlib import Path

import typer

from . import app
from ._common import check_output_file


def _fail(msg):
    typer.echo(f"flightopt fuzz: {msg}", err=True)
    raise typer.Exit(2)


@app.command("fuzz")
def fuzz_cmd(
    n: int = typer.Option(1000, "--n", help="Number of random problems."),
    seed: int = typer.Option(0, "--seed", help="Seed of the campaign."),
    family: list[str] = typer.Option(None, "--family", help="Problem family (repeatable); default all."),
    method: list[str] = typer.Option(None, "--method", help="wls, sls, mls (against references) or another method "
                              "(cgi, fxp, ip, l1, ...: exceptions, box, NaN); repeatable; default all."),
    engine: list[str] = typer.Option(None, "--engine", help="numpy or compiled (repeatable); default both."),
    json_out: str = typer.Option(None, "--json", help="Write the table as JSON here ('-' = stdout)."),
    report: Path = typer.Option(None, "--report", help="Write a Markdown report here."),
    jobs: int = typer.Option(1, "--jobs", help="Worker processes (the table does not depend on it)."),
    all_references: bool = typer.Option(False, "--all-references",
                                        help="ProxSuite on every problem, not only as the tie-breaker."),
):
    """Random problems of every family through WLS, SLS and MLS (both engines, the function,
    Solver, batch and trajectory entry points), judged against BVLS and DAQP with ProxSuite as
    the tie-breaker; exit 1 on any wrong optimum, bound violation, NaN, unreported cap or
    exception."""
    from ..allocation import fuzz
    from ..exceptions import MissingDependencyError

    if n < 1:
        _fail(f"--n must be >= 1, got {n}")
    if jobs < 1:
        _fail(f"--jobs must be >= 1, got {jobs}")
    for name, given, known in (("--family", family, fuzz.FAMILIES), ("--method", method, fuzz.ALL_METHODS),
                               ("--engine", engine, fuzz.ENGINES)):
        bad = [g for g in given or () if g not in known]
        if bad:
            _fail(f"{name} {bad[0]!r} unknown; choose from {', '.join(known)}")
    check_output_file(json_out, "--json", "flightopt fuzz")
    check_output_file(report, "--report", "flightopt fuzz")
    try:
        fuzz.require_crossval()
    except MissingDependencyError as exc:
        _fail(str(exc))
    progress = None
    bar = None
    if sys.stderr.isatty():
        from rich.progress import Progress

        bar = Progress(transient=True)
        task = bar.add_task("fuzzing", total=n)
        bar.start()
        progress = lambda done: bar.update(task, completed=done)  # noqa: E731
    try:
        res = fuzz.run_campaign(n, seed, family or None, tuple(method or fuzz.ALL_METHODS),
                                tuple(engine or fuzz.ENGINES), progress=progress, jobs=jobs,
                                all_references=all_references)
    finally:
        if bar is not None:
            bar.stop()
    text = res.markdown()
    if json_out == "-":
        typer.echo(json.dumps(res.to_json(), indent=1, default=str))
    else:
        typer.echo(text)
        if json_out is not None:
            Path(json_out).write_text(json.dumps(res.to_json(), indent=1, default=str))
    if report is not None:
        report.write_text(text)
    raise typer.Exit(0 if res.failures == 0 else 1)
