"""``python -m flightopt``: the ``flightopt`` command line."""

from .cli import main

main()
