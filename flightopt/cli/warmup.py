"""``flightopt warmup``: compile every allocation and flight-control kernel now (once per
installation), independent groups in parallel processes, with a progress bar, so that later
processes start at full speed."""

import json
import os
import sys
import time
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from . import app
from ._common import SCHEMA, check_output_file, usage_error


@app.command("warmup")
def warmup_cmd(
    json_out: str = typer.Option(None, "--json", help="Write the step times as JSON here "
                                 "('-' = stdout)."),
    jobs: int = typer.Option(None, "--jobs", help="Groups of kernels compiled at the same "
                             "time, each in its own process (default: the number of CPUs, at "
                             "most the number of groups)."),
):
    """Compile (or load from numba's disk cache) every allocation and FCS kernel."""
    if jobs is not None and jobs < 1:
        usage_error(f"--jobs must be at least 1, got {jobs}", "flightopt warmup")
    check_output_file(json_out, "--json", "flightopt warmup")
    from ..allocation.compiled.warmup import warmup, warmup_groups

    n_groups = len(warmup_groups())
    jobs = min(jobs or os.cpu_count() or 1, n_groups)
    err = Console(stderr=True)
    t0 = time.perf_counter()
    if sys.stderr.isatty() and json_out != "-":
        columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/"
                   "{task.total}"), TimeElapsedColumn())
        with Progress(*columns, console=err, transient=True) as bar:
            task = bar.add_task(f"compiling ({jobs} jobs)", total=n_groups)
            times = warmup(lambda group, done, total: bar.update(
                task, completed=done, description=f"{group} done"), jobs=jobs)
    else:
        times = warmup(jobs=jobs)
    total = time.perf_counter() - t0
    err.print(f"allocation and FCS kernels ready in {total:.1f} s ({jobs} jobs)")
    if json_out is not None:
        doc = {"schema": SCHEMA, "command": "warmup", "seconds": total, "jobs": jobs,
               "steps": [{"group": g, "name": n, "seconds": s} for g, n, s in times]}
        text = json.dumps(doc, indent=2)
        if json_out == "-":
            typer.echo(text)
        else:
            Path(json_out).write_text(text + "\n")
