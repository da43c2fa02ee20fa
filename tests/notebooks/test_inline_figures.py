"""Notebooks 01 and 09 show their figures inline (as images), not as ``<Figure ...>`` text.

These tests are the notebooks' execution in the README's test command: ``notebooks/conftest.py``
keeps nbmake from running them a second time."""

import importlib.util
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
CASES = [("01_l2_allocation.ipynb", 3), ("09_admire.ipynb", 3)]


def test_nbmake_leaves_exactly_these_notebooks_to_this_module():
    spec = importlib.util.spec_from_file_location("notebooks_conftest", NOTEBOOKS / "conftest.py")
    conftest = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conftest)
    assert sorted(conftest.collect_ignore) == sorted(name for name, _ in CASES)
    assert all((NOTEBOOKS / name).is_file() for name, _ in CASES)


@pytest.mark.slow
@pytest.mark.parametrize("name, figures", CASES)
def test_figures_render_inline(name, figures):
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")  # committed bare
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    texts = [o["data"].get("text/plain", "") for o in outputs if "data" in o]
    assert len(images) >= figures, f"{len(images)} inline images"
    assert not any(t.startswith("<Figure") and "image/png" not in o.get("data", {})
                   for t, o in zip(texts, [o for o in outputs if "data" in o], strict=True))
