"""``flightopt warmup``: compile every allocation kernel now (once per installation), with a
progress bar, so that later processes start at full speed."""

import json
import sys
import time
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from . import app


def _writable(path):
    if path is not None and str(path) != "-":
        parent = Path(path).resolve().parent
        if not parent.is_dir():
            typer.echo(f"--json: directory {parent} does not exist", err=True)
            raise typer.Exit(2)


@app.command("warmup")
def warmup_cmd(
    json_out: str = typer.Option(None, "--json", help="Write the step times as JSON here "
                                 "('-' = stdout)."),
):
    """Compile (or load from numba's disk cache) every allocation kernel."""
    _writable(json_out)
    from ..allocation.compiled.warmup import warmup, warmup_steps

    err = Console(stderr=True)
    t0 = time.perf_counter()
    if sys.stderr.isatty():
        columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/"
                   "{task.total}"), TimeElapsedColumn())
        with Progress(*columns, console=err, transient=True) as bar:
            task = bar.add_task("compiling", total=len(list(warmup_steps())))
            times = warmup(lambda name, done, total: bar.update(task, completed=done,
                                                                description=name[:48]))
    else:
        times = warmup()
    total = time.perf_counter() - t0
    err.print(f"allocation kernels ready in {total:.1f} s")
    if json_out is not None:
        doc = {"schema": 1, "command": "warmup", "seconds": total,
               "steps": [{"name": n, "seconds": s} for n, s in times]}
        text = json.dumps(doc, indent=2)
        if json_out == "-":
            typer.echo(text)
        else:
            Path(json_out).write_text(text + "\n")
