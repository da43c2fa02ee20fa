"""``flightopt clearance``: clear the flight control system over a study on Dask.

Runs the sweep, the worst-case search and the re-simulation of the worst cases
(:func:`flightopt.clearance.run_study`), writes Parquet results and ``report.md`` into ``--out``
and optionally a JSON summary. Usage errors (no or two studies, an unreadable or invalid study
file, ``--workers`` with ``--address``, an ``--out`` that already holds a study without
``--resume`` or another study with it, an unwritable output, the missing extra, an unreachable
scheduler) exit 2 before any work. A failing criterion is a result: exit 0 unless
``--fail-on-criteria``, then 1.
"""

import json
import os
import sys
from pathlib import Path

import typer

from . import app
from ._common import check_output_file


def _usage(message):
    typer.echo(f"flightopt clearance: {message}", err=True)
    raise typer.Exit(2)


def _progress():
    """A rich progress bar on stderr (TTY only) and its update callback."""
    if not sys.stderr.isatty():
        return None, None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("clearance"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("{task.fields[rate]}"), TimeRemainingColumn(),
                   console=Console(stderr=True), transient=True)
    task = bar.add_task("cases", total=None, rate="")

    def update(done, total):
        elapsed = bar.tasks[0].elapsed or 0.0
        rate = f"{done / elapsed:.1f} cases/s" if elapsed > 0 else ""
        bar.update(task, completed=done, total=total, rate=rate)

    return bar, update


@app.command("clearance")
def clearance_cmd(
    study_file: Path = typer.Argument(None, metavar="[STUDY.toml]", help="Study definition "
                                      "(docs/clearance.md)."),
    quick: bool = typer.Option(False, "--quick", help="Run the built-in small study."),
    out: Path = typer.Option(None, "--out", help="Study folder (default ./clearance-<name>)."),
    workers: int = typer.Option(None, "--workers", help="Worker processes of a local cluster "
                                "(default: one per core)."),
    address: str = typer.Option(None, "--address", help="tcp://host:port of a running Dask "
                                "scheduler (exclusive with --workers)."),
    resume: bool = typer.Option(False, "--resume", help="Continue the study in --out."),
    fail_on_criteria: bool = typer.Option(False, "--fail-on-criteria",
                                          help="Exit 1 if a case fails a criterion."),
    json_out: str = typer.Option(None, "--json", help="Write a JSON summary here (- = stdout)."),
):
    """Clear the flight control system over the envelope, uncertainties and failures."""
    from ..exceptions import FlightoptError
    from ..exceptions import MissingDependencyError as Missing

    try:
        from .. import clearance as cl

        cl.require_extra()
    except Missing as exc:
        _usage(str(exc))
    if (study_file is None) == (not quick):
        _usage("give either STUDY.toml or --quick (exactly one)")
    if workers is not None and address is not None:
        _usage("--workers and --address are mutually exclusive")
    if workers is not None and workers < 1:
        _usage(f"--workers must be >= 1, got {workers}")
    try:
        study = cl.quick_study() if quick else cl.load_study(study_file)
    except OSError as exc:
        _usage(f"{study_file}: cannot read: {exc.strerror}")
    except FlightoptError as exc:
        _usage(f"{study_file}: {exc}")
    out = out or Path(f"clearance-{Path(study.name).stem}")
    from ..clearance.store import StudyStore

    check_output_file(json_out, "--json", "flightopt clearance")
    try:
        store = StudyStore(out, study, resume)
    except FlightoptError as exc:
        _usage(str(exc))
    existing = next(p for p in (out.resolve(), *out.resolve().parents) if p.exists())
    if not os.access(existing, os.W_OK):
        _usage(f"--out {out}: cannot write in {existing}")
    try:
        client = cl.make_client(workers=workers, address=address)
    except (OSError, TimeoutError) as exc:
        _usage(f"--address {address}: cannot connect: {exc}")
    try:
        store.create()  # after connecting: an unreachable scheduler leaves no study behind
    except OSError as exc:
        cl.close_client(client)
        _usage(f"--out {out}: cannot write: {exc.strerror}")
    bar, update = _progress()
    try:
        if bar is not None:
            bar.start()
        result = cl.run_study(study, out, client, resume=resume, on_progress=update, store=store)
    finally:
        if bar is not None:
            bar.stop()
        cl.close_client(client)
    report = cl.write_report(result, out)
    summary = cl.summary(result)
    summary["report"] = str(report)
    text = json.dumps(summary, indent=1)
    if json_out == "-":
        typer.echo(text)
    elif json_out:
        Path(json_out).write_text(text, encoding="utf-8")
    if json_out != "-":
        typer.echo(f"{summary['cases']} cases and {summary['resimulated']} re-simulations "
                   f"({result.evaluated} evaluated now, {result.seconds:.0f} s), "
                   f"{len(result.failing)} failing; report {report}")
        for name, c in summary["criteria"].items():
            w = c["worst"]
            if w:
                typer.echo(f"  worst {name}: {w[name]} ({w['case_id']}: M {w['mach']:g}, "
                           f"{w['altitude']:g} m, {w['failure']}, {w['manoeuvre']}); "
                           f"{c['failed']}/{c['evaluated']} fail")
    raise typer.Exit(1 if fail_on_criteria and not result.passed else 0)
