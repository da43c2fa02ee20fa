"""Benchmark: clearance throughput on Dask (1 vs 2 workers), scheduling overhead, simulations per
second and the projected time of 10⁵ cases per core.

``run(quick)`` returns a Markdown section. A sweep of ≥ 20 batches of the FCS evaluation (the
ch. 11 closed loop and its linearisation) is run on a LocalCluster of 1 and of 2 worker
processes, best of 3 each, after the workers' warm-up; the rows go to Parquet as in a study.
Scheduling overhead = 1 − (Σ case seconds on the workers) / (wall time × workers).
The machine may be shared with other work: the numbers say what this run measured.
"""

import tempfile
import time

from flightopt.clearance import close_client, make_client, parse_study, sweep_cases
from flightopt.clearance.execution import BatchRunner
from flightopt.clearance.store import StudyStore


def _study(batches, batch_size, evaluation):
    samples = batches * batch_size // 2
    return parse_study({
        "name": "bench", "evaluation": evaluation, "duration": 3.0, "batch_size": batch_size,
        "envelope": {"points": [[0.5, 1000.0], [0.8, 4000.0]]},
        "uncertainty": {"samples": samples, "dCm_alpha": [-0.02, 0.02], "dxcg": [-0.1, 0.1]},
        "manoeuvres": [{"name": "pitch step", "pitch_deg": 2.0 if evaluation == "fcs" else -1.0}],
    })


def _sweep(client, study, cases):
    with tempfile.TemporaryDirectory() as out:
        store = StudyStore(out + "/s", study)
        store.create()
        runner = BatchRunner(client, study, store)
        t0 = time.perf_counter()
        rows = runner.run(cases)
        wall = time.perf_counter() - t0
    return wall, sum(r["seconds"] for r in rows), len(rows)


def measure(batches=20, batch_size=4, repeats=3, evaluation="fcs"):
    """{workers: (best wall [s], Σ case seconds [s], cases)} for 1 and 2 workers."""
    study = _study(batches, batch_size, evaluation)
    cases = sweep_cases(study)
    out = {}
    for n in (1, 2):
        client = make_client(workers=n)
        try:
            runner = BatchRunner(client, study, None)
            runner.warm_up(cases[0])
            out[n] = min((_sweep(client, study, cases) for _ in range(repeats)), key=lambda r: r[0])
        finally:
            close_client(client)
    return out


def run(quick: bool = True) -> str:
    """Markdown section with the measured throughput."""
    batches, size, repeats = (20, 2, 3) if quick else (40, 4, 3)
    res = measure(batches, size, repeats)
    (w1, s1, n1), (w2, s2, n2) = res[1], res[2]
    per_case = s2 / n2
    return "\n".join([
        "## Clearance on Dask",
        "",
        f"FCS evaluation (3 s closed-loop flight + loop linearisation), {n1} cases in "
        f"{batches} batches of {size}, best of {repeats}; LocalCluster(processes=True, "
        "threads_per_worker=1). Shared machine: other work may have run at the same time.",
        "",
        "| workers | wall [s] | cases/s | scheduling overhead |",
        "|---|---|---|---|",
        f"| 1 | {w1:.2f} | {n1 / w1:.2f} | {1 - s1 / w1:.1%} |",
        f"| 2 | {w2:.2f} | {n2 / w2:.2f} | {1 - s2 / (2 * w2):.1%} |",
        "",
        f"Throughput ratio 2 / 1 workers: **{w1 / w2:.2f}×**. Simulations per second per core: "
        f"{1 / per_case:.2f}; projected time for 10⁵ cases per core: {1e5 * per_case / 3600:.1f} h.",
    ])


if __name__ == "__main__":
    print(run(quick=True))
