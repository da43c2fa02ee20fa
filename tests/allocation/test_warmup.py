"""``flightopt warmup``: every group runs (in parallel processes), reports its steps, and leaves
the kernels in numba's disk cache; bad --jobs is a usage error."""

import math
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import pytest
from typer.testing import CliRunner

from flightopt.allocation.compiled import _kernels
from flightopt.allocation.compiled._notice import _cached
from flightopt.allocation.compiled.solvers import entry_signatures
from flightopt.allocation.compiled.warmup import warmup, warmup_groups, warmup_steps
from flightopt.cli import app
from flightopt.exceptions import InvalidValueError
from flightopt.fcs import _kernels as fcs_kernels


@pytest.mark.slow
def test_parallel_warmup_reports_every_step_and_fills_the_cache():
    seen = []
    times = warmup(lambda group, done, total: seen.append((group, done, total)), jobs=2)
    groups = [g for g, _, _ in warmup_groups()]
    assert sorted(g for g, _, _ in seen) == sorted(groups)
    assert [d for _, d, _ in seen] == list(range(1, len(groups) + 1))
    assert {t for _, _, t in seen} == {len(groups)}
    assert [n for _, n, _ in times] == [n for n, _ in warmup_steps()]
    assert "FCS kernels" in {n for _, n, _ in times}
    assert all(math.isfinite(s) and s >= 0 for _, _, s in times)
    for kernel in (*entry_signatures(), _kernels.trajectory, _kernels.batch,
                   *_kernels.SOLVE.values(), fcs_kernels.prepare_kernel,
                   fcs_kernels.finish_kernel):
        assert _cached(kernel), kernel.__name__


def test_a_group_runs_after_the_groups_it_needs():
    order = [g for g, _, _ in warmup_groups()]
    for group, needs, steps in warmup_groups():
        assert steps and all(order.index(n) < order.index(group) for n in needs)


@pytest.mark.parametrize("jobs", [0, -1, 1.5, True])
def test_library_rejects_bad_jobs(jobs):
    with pytest.raises(InvalidValueError, match="jobs"):
        warmup(jobs=jobs)


@pytest.mark.parametrize("jobs", ["0", "-2"])
def test_cli_rejects_jobs_below_one_before_any_work(jobs):
    res = CliRunner().invoke(app, ["warmup", "--jobs", jobs])
    assert res.exit_code == 2
    assert "--jobs must be at least 1" in res.output and "Traceback" not in res.output


def test_worker_processes_compile_at_level_2_unless_the_caller_sets_one(monkeypatch):
    """The warmup's spawned workers read NUMBA_OPT = 2 when they import numba (a fifth less
    compile time); a level the caller set is kept; this process's environment is restored."""
    from flightopt.allocation.compiled import warmup as module

    monkeypatch.delenv("NUMBA_OPT", raising=False)
    with module._worker_level():
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(1, mp_context=ctx) as pool:
            assert pool.submit(module.compile_level).result() == int(module.WORKER_OPT) == 2
    assert "NUMBA_OPT" not in os.environ
    monkeypatch.setenv("NUMBA_OPT", "1")
    with module._worker_level():
        assert os.environ["NUMBA_OPT"] == "1"
    assert os.environ["NUMBA_OPT"] == "1"
