"""The ``flightopt`` command line. Each sub-command lives in its own module of this package
and only formats what the library computes; the conventions they share (exit codes, one-line
errors, ``--json``, progress) are in :mod:`._common`."""

import sys

import typer

app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False,
                  context_settings={"help_option_names": ["-h", "--help"]},
                  help="flightopt: backstepping, control allocation and verification.")


def _print_version(value):
    if value:
        from .. import __version__

        print(f"flightopt {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", is_eager=True, callback=_print_version,
                                       help="Print the version and exit.")):
    """flightopt: backstepping, control allocation and verification."""


# importing the command modules registers the commands
from . import bench, clearance, crossval, fuzz, report, reproduce, simulate, verify, warmup  # noqa: E402,F401


def main(argv=None):
    """Run the command line; user errors end as one line on stderr with exit status 2."""
    try:  # typer >= 0.22 vendors click
        from typer._click import exceptions as cexc
    except ImportError:
        from click import exceptions as cexc

    from ..exceptions import FlightoptError
    from ._common import EXIT_USAGE

    command = typer.main.get_command(app)
    try:
        code = command.main(args=argv, prog_name="flightopt", standalone_mode=False)
    except cexc.NoArgsIsHelpError as exc:
        print(exc.format_message())
        code = EXIT_USAGE
    except cexc.UsageError as exc:
        where = exc.ctx.command_path if exc.ctx is not None else "flightopt"
        print(f"{where}: error: {' '.join(exc.format_message().split())}", file=sys.stderr)
        code = EXIT_USAGE
    except cexc.Abort:
        print("flightopt: interrupted", file=sys.stderr)
        code = 130
    except FlightoptError as exc:
        print(f"flightopt: error: {' '.join(str(exc).split())}", file=sys.stderr)
        code = EXIT_USAGE
    sys.exit(code or 0)
