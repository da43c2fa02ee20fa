"""Execution on Dask: the client, the worker warm-up and batches of cases with retries.

The same code runs on a laptop and on a cluster: :func:`make_client` starts a
``LocalCluster(processes=True, threads_per_worker=1)`` (``workers`` processes, default one per
core) or connects to a running scheduler by ``address``. Each task is a *batch* of cases
(worth ``Study.batch_seconds`` of work, not one future per simulation); a worker that dies
loses only its batch, which the scheduler reruns (``retries``). Every worker runs
:class:`WarmUp` when it joins: BLAS threads 1, numba kernels loaded (compiled into the on-disk
cache on the first run) by a short evaluation, before any batch arrives.
"""

import logging
import os
import socket
import time

from ..exceptions import InvalidValueError, MissingDependencyError

try:  # the plugin base class; without the extra, require_extra() explains what to install
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:  # pragma: no cover - only without the [clearance] extra
    _WorkerPlugin = object

__all__ = ["BLAS_ENV", "require_extra", "make_client", "close_client", "WarmUp", "run_batch",
           "BatchRunner"]

BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "NUMBA_NUM_THREADS": "1"}
"""Environment of every worker process: one BLAS/OpenMP thread (one task per core)."""


def require_extra():
    """Import check for the ``[clearance]`` extra (dask[distributed], pyarrow, matplotlib).

    Raises
    ------
    MissingDependencyError
        Naming the extra: ``pip install 'flightopt[clearance]'``.
    """
    try:
        import distributed  # noqa: F401
        import matplotlib  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as exc:
        raise MissingDependencyError(
            f"flightopt clearance needs the [clearance] extra ({exc.name} is missing): "
            "pip install 'flightopt[clearance]'"
        ) from None


def make_client(workers=None, address=None):
    """A Dask client: a local cluster of ``workers`` processes, or the scheduler at ``address``.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the LocalCluster (default ``os.cpu_count()``), one thread each.
    address : str, optional
        ``tcp://host:port`` of a running scheduler; exclusive with ``workers``.

    Returns
    -------
    distributed.Client
        Close it (it closes its LocalCluster too).
    """
    require_extra()
    from distributed import Client, LocalCluster

    if workers is not None and address is not None:
        raise InvalidValueError("--workers and --address are mutually exclusive")
    if address is not None:
        return Client(address, timeout="20s")
    n = (os.cpu_count() or 1) if workers is None else workers
    if n < 1:
        raise InvalidValueError(f"--workers must be >= 1, got {n}")
    cluster = LocalCluster(n_workers=n, processes=True, threads_per_worker=1,
                           dashboard_address=None, env=BLAS_ENV, silence_logs=logging.ERROR)
    client = Client(cluster)
    client._clearance_cluster = cluster  # closed with the client below
    return client


def close_client(client):
    """Close ``client`` and the LocalCluster :func:`make_client` started, if any."""
    cluster = getattr(client, "_clearance_cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


class WarmUp(_WorkerPlugin):
    """Worker plugin: BLAS threads 1 and the numba kernels loaded before work arrives.

    ``setup`` evaluates ``case`` of ``study`` once (with a short duration) and records the
    time it took in ``worker.clearance_warmup`` [s].
    """

    name = "flightopt-clearance-warmup"

    def __init__(self, study, case):
        self.study = study
        self.case = case

    def setup(self, worker):
        from dataclasses import replace

        os.environ.update(BLAS_ENV)
        from .evaluate import evaluate_case

        start = time.perf_counter()
        evaluate_case(replace(self.study, duration=4 * self.study.sample_time), self.case)
        worker.clearance_warmup = time.perf_counter() - start


def run_batch(study, cases, batch_id, history=False):
    """Evaluate a batch of cases on a worker: rows (and histories) with the batch id, the
    worker and the software versions."""
    from .evaluate import evaluate_case
    from .store import versions

    where = f"{socket.gethostname()}:{os.getpid()}"
    ver = versions()
    rows, sims = [], []
    for case in cases:
        row, sim = evaluate_case(study, case, history=history)
        row.update(batch_id=batch_id, worker=where, **ver)
        rows.append(row)
        sims.append(sim)
    return (rows, sims) if history else rows


class BatchRunner:
    """Submits batches of cases to a client and stores each finished batch at once.

    Parameters
    ----------
    client : distributed.Client
    study : Study
    store : StudyStore
    on_progress : callable, optional
        ``on_progress(cases_done, cases_total)`` after every stored batch.
    retries : int
        Reruns of a batch whose worker died or that raised.
    """

    def __init__(self, client, study, store, on_progress=None, retries=3):
        self.client = client
        self.study = study
        self.store = store
        self.on_progress = on_progress or (lambda done, total: None)
        self.retries = retries
        self.batch_size = study.batch_size
        self.done = 0
        self.total = 0

    def warm_up(self, case):
        """Register :class:`WarmUp` on every worker (present and future); wait for the workers."""
        self.client.wait_for_workers(1, timeout=60)
        self.client.register_plugin(WarmUp(self.study, case))

    def run(self, cases, history=False):
        """Evaluate ``cases`` in batches; returns their rows (and histories with ``history``).

        Rows are written to the store batch by batch as they finish (histories are only
        returned). Without a study ``batch_size`` the first case runs alone and sizes the
        batches to ``Study.batch_seconds`` of work.
        """
        calibration = []
        if self.batch_size == 0 and cases and not history:
            calibration = self._submit(cases[:1], 1, False)
            seconds = max(calibration[0]["seconds"], 1e-3)
            self.batch_size = max(1, int(round(self.study.batch_seconds / seconds)))
            cases = cases[1:]
        res = self._submit(cases, max(self.batch_size, 1), history)
        return res if history else calibration + res

    def _submit(self, cases, size, history):
        from distributed import as_completed

        chunks = [cases[i:i + size] for i in range(0, len(cases), size)]
        first = self.store.next_batch_id()
        futures = {}
        for k, chunk in enumerate(chunks):
            fut = self.client.submit(run_batch, self.study, chunk, first + k, history,
                                     pure=False, retries=self.retries)
            futures[fut] = k
        out = [None] * len(chunks)
        for fut in as_completed(futures):
            res = fut.result()
            rows = res[0] if history else res
            self.store.write_batch(first + futures[fut], rows)
            out[futures[fut]] = res
            self.done += len(rows)
            self.on_progress(self.done, self.total)
        if history:
            return [r for res in out for r in res[0]], [s for res in out for s in res[1]]
        return [r for res in out for r in res]
