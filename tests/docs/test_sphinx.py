"""The API reference (docs/conf.py, docs/api.rst) builds with Sphinx + numpydoc without a
single warning."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("sphinx", reason="pip install 'flightopt[docs]'")
pytest.importorskip("numpydoc", reason="pip install 'flightopt[docs]'")

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_api_reference_builds_without_warnings(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                          "-d", str(tmp_path / "doctrees"), str(ROOT / "docs"), str(tmp_path / "html")],
                         capture_output=True, text=True, env=env, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "WARNING" not in run.stderr and "ERROR" not in run.stderr, run.stderr
    api = (tmp_path / "html" / "api.html").read_text(encoding="utf-8")
    for name in ("flightopt.qcat.wls_alloc", "flightopt.allocation.sls_alloc",
                 "flightopt.lq.statespace.lq_design_statespace"):
        assert f'id="{name}"' in api, name
