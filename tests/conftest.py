import pathlib

import pytest

DATA = pathlib.Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def refdata():
    """Reference data copied from the project's shared reference folder into tests/data (same layout:
    ``data/qcat/`` and ``admire/``, with their notices), so a bare clone runs the tests."""
    return DATA
