"""The ``flightopt`` command line. Each sub-command lives in its own module of this package
and only formats what the library computes."""

import typer

app = typer.Typer(no_args_is_help=True, add_completion=False,
                  help="flightopt: backstepping, control allocation and verification.")



@app.callback()
def _root():
    """flightopt: backstepping, control allocation and verification."""


from . import bench, crossval, reproduce, verify, warmup  # noqa: E402,F401  (register the commands)


def main():
    app()
