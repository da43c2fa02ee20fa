"""The clearance engine on real Dask clusters: a LocalCluster of 2 workers, a separately started
``dask scheduler`` + ``dask worker`` (address mode), and a run killed midway then resumed.

All three runs of the same study must store identical rows (after sorting by case id; the
timing and worker columns aside). The study is the airframe one of ``data/small.toml``: its
hardover case ("never notified") departs and must be reported as failing.
"""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from flightopt.clearance import close_client, load_study, make_client, run_study
from flightopt.clearance.store import row_schema
from flightopt.cli import app

pytestmark = pytest.mark.slow

STUDY = Path(__file__).parent / "data" / "small.toml"
VOLATILE = ("seconds", "worker", "batch_id")
ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")


def comparable(rows):
    """Rows sorted by case id without the volatile columns, NaN as None (NaN != NaN)."""
    def clean(v):
        return None if isinstance(v, float) and math.isnan(v) else v
    return sorted(({k: clean(v) for k, v in r.items() if k not in VOLATILE} for r in rows),
                  key=lambda r: r["case_id"])


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of two worker processes for the module (started once: the uninterrupted
    run, then the run whose worker is killed)."""
    client = make_client(workers=2)
    yield client
    close_client(client)


@pytest.fixture(scope="module")
def local(tmp_path_factory, cluster):
    out = tmp_path_factory.mktemp("local") / "study"
    return out, run_study(load_study(STUDY), out, cluster)


def test_local_cluster_of_two_workers(local):
    out, result = local
    study = result.study
    rows = result.rows
    ids = [r["case_id"] for r in rows]
    assert len(ids) == len(set(ids))
    assert {f"s{i:06d}" for i in range(study.n_sweep)} <= set(ids)
    assert {r["phase"] for r in rows} == {"sweep", "search", "resim"}
    files = sorted((out / "results").glob("batch-*.parquet"))
    assert len(files) >= study.n_sweep // study.batch_size
    assert pq.read_schema(files[0]).names == row_schema(study).names
    hard = [r for r in result.judged if r["failure"] == "droe hardover never notified"]
    assert hard and all(not r["passed"] for r in hard)
    assert any(r["passed"] for r in result.judged if r["failure"] == "none")
    history = json.loads(next(iter(result.histories.values())).read_text())
    assert history["schema"] == 1 and len(history["t"]) == len(history["series"]["alpha"])


def _wait_for(path, seconds=60):
    end = time.monotonic() + seconds
    while not path.exists():
        if time.monotonic() > end:
            raise TimeoutError(f"{path} did not appear")
        time.sleep(0.1)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """A ``dask scheduler`` and one ``dask worker`` started on localhost; yields the address."""
    sched_file = tmp_path_factory.mktemp("dask") / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                               "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                               str(sched_file)], env=ENV, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        _wait_for(sched_file)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker",
                                       address, "--nthreads", "1", "--nworkers", "1",
                                       "--no-dashboard"], env=ENV, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
            p.wait(10)


def test_address_mode_gives_identical_rows(local, scheduler, tmp_path):
    client = make_client(address=scheduler)
    try:
        result = run_study(load_study(STUDY), tmp_path / "study", client)
    finally:
        close_client(client)
    assert comparable(result.rows) == comparable(local[1].rows)


def _cli(*args):
    return [sys.executable, "-m", "flightopt", "clearance", *map(str, args)]


def test_resume_after_a_kill_midway(local, scheduler, tmp_path):
    """The CLI is killed after three batches; rerun without --resume it is refused, with it the
    study completes with the rows of the uninterrupted run, and --fail-on-criteria exits 1."""
    out = tmp_path / "study"
    study = tmp_path / "one_per_batch.toml"
    study.write_text(STUDY.read_text().replace("batch_size = 2", "batch_size = 1"))
    proc = subprocess.Popen(_cli(study, "--out", out, "--address", scheduler), env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.monotonic() + 120
    while len(list((out / "results").glob("batch-*.parquet"))) < 3 and time.monotonic() < end:
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = len(list((out / "results").glob("batch-*.parquet")))
    n_sweep = load_study(study).n_sweep
    assert 3 <= done < n_sweep, "the kill came too late to test a resume"
    runner = CliRunner()
    refused = runner.invoke(app, ["clearance", str(study), "--out", str(out), "--address", scheduler])
    assert refused.exit_code == 2 and "--resume" in refused.output
    resumed = runner.invoke(app, ["clearance", str(study), "--out", str(out), "--address", scheduler,
                                  "--resume", "--fail-on-criteria", "--json", "-"])
    assert resumed.exit_code == 1, resumed.output  # the hardover cases fail
    summary = json.loads(resumed.stdout)
    assert summary["schema"] == 1 and summary["evaluated_now"] < summary["cases"] + summary["resimulated"]
    rows = [r for f in sorted((out / "results").glob("batch-*.parquet")) for r in pq.read_table(f).to_pylist()]
    assert comparable(rows) == comparable(local[1].rows)
    assert (out / "report.md").exists()


def test_a_worker_killed_midway_loses_only_its_batch(local, cluster, tmp_path):
    """A worker process of the LocalCluster SIGKILLed while the study runs (the module's last
    use of the cluster): its batch is rerun elsewhere and the study ends with the rows of the
    uninterrupted run."""
    import threading

    out = tmp_path / "study"
    pids = sorted(cluster.run(os.getpid).values())
    assert len(pids) == 2
    result = {}
    runner = threading.Thread(
        target=lambda: result.update(r=run_study(load_study(STUDY), out, cluster)))
    runner.start()
    end = time.monotonic() + 120
    while not list((out / "results").glob("batch-*.parquet")) and time.monotonic() < end:
        time.sleep(0.01)
    os.kill(pids[0], signal.SIGKILL)
    done_at_kill = len(list((out / "results").glob("batch-*.parquet")))
    runner.join(300)
    assert not runner.is_alive(), "the study did not finish after a worker was killed"
    assert 1 <= done_at_kill < len(list((out / "results").glob("batch-*.parquet")))
    assert comparable(result["r"].rows) == comparable(local[1].rows)
