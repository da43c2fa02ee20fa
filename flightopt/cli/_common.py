"""Conventions shared by every ``flightopt`` command (the table in docs/develop.md).

- exit 0: ran and every check passed; 1: ran and a check failed; 2: usage error, found before any
  work (bad option value, unreadable input, unwritable output path);
- a user error is one line on stderr (``flightopt <cmd>: error: ...``), never a traceback;
- ``--json FILE`` (``-`` = stdout) writes one JSON object with a ``"schema"`` field;
- progress bars (rich) go to stderr, and only when stderr is a terminal and stdout is not
  taken by ``--json -``.
"""

import contextlib
import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import typer

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

#: Version of the JSON layout written by ``--json``; bumped when a field changes meaning.
SCHEMA = 1


def usage_error(message, command="flightopt"):
    """Print ``message`` as one line on stderr and exit with status 2."""
    text = " ".join(str(message).split())
    print(f"{command}: error: {text}", file=sys.stderr)
    raise typer.Exit(EXIT_USAGE)


def check_output_file(path, option, command):
    """Refuse (exit 2) an output file that cannot be written, before any work is done.

    ``None`` (option not given) and ``"-"`` (stdout) are accepted as they are.
    """
    if path is None or str(path) == "-":
        return
    path = Path(path)
    if path.is_dir():
        usage_error(f"{option} {path}: is a folder, not a file", command)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        usage_error(f"{option} {path}: folder {parent} does not exist", command)
    if (path.exists() and not os.access(path, os.W_OK)) or not os.access(parent, os.W_OK):
        usage_error(f"{option} {path}: not writable", command)


def check_output_dir(path, force, option, command):
    """Refuse (exit 2) an output folder that exists (unless ``force``) or cannot be created."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        usage_error(f"{option} {path}: exists and is not a folder", command)
    if path.exists() and any(path.iterdir()) and not force:
        usage_error(f"{option} {path}: exists and is not empty (use --force to overwrite)", command)
    anchor = next((p for p in [path, *path.parents] if p.exists()), Path("."))
    if not os.access(anchor, os.W_OK):
        usage_error(f"{option} {path}: {anchor} is not writable", command)


def check_choice(value, allowed, option, command):
    """Refuse (exit 2) a value not in ``allowed``."""
    if value not in allowed:
        usage_error(f"{option} {value!r}: expected one of {', '.join(allowed)}", command)


def plain(obj):
    """``obj`` with numpy scalars and arrays turned into Python numbers and lists (NaN/inf as
    None, which JSON has no literal for)."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "value") and hasattr(obj, "name") and not isinstance(obj, (int, str)):
        return str(obj.value)  # enums
    return obj


def write_json(path, command, payload):
    """Write ``{"schema": SCHEMA, "command": command, **payload}`` to ``path`` (``-`` = stdout)."""
    text = json.dumps({"schema": SCHEMA, "command": command, **plain(payload)}, indent=1)
    if str(path) == "-":
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    else:
        Path(path).write_text(text + "\n", encoding="utf-8")


def json_to_stdout(json_out):
    """Whether ``--json -`` takes stdout (then human-readable output goes to stderr)."""
    return json_out is not None and str(json_out) == "-"


def console(json_out=None):
    """The console for human-readable results: stdout, or stderr when ``--json -`` takes stdout.

    Wide enough for the compact tables (at least 80 columns, also in pipes)."""
    from rich.console import Console

    return Console(stderr=json_to_stdout(json_out), highlight=False)


def progress_enabled(json_out=None):
    """Progress bars only on a terminal and not while ``--json -`` writes stdout."""
    return sys.stderr.isatty() and not json_to_stdout(json_out)


@contextlib.contextmanager
def progress(description, json_out=None):
    """A rich progress bar on stderr (a no-op callback when disabled).

    Yields ``update(completed, total, description=None)``.
    """
    if not progress_enabled(json_out):
        yield lambda completed, total, description=None: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(description, total=None)

        def update(completed, total, description=None):
            kw = {"description": description} if description else {}
            bar.update(task, completed=completed, total=total, **kw)

        yield update
