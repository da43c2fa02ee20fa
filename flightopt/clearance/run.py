"""A clearance study from start to end: sweep, worst-case search, re-simulation of the worst.

1. **Sweep**: every case of :func:`.study.sweep_cases`, in batches on the cluster.
2. **Worst-case search**: for the ``search.seeds`` worst cells (envelope point × failure ×
   manoeuvre, ranked by their worst case score), :func:`scipy.optimize.differential_evolution`
   over the unit cube of the uncertainties maximises the score (``updating="deferred"``, fixed
   seed, no polishing), its initial population made of the cell's worst sweep points. Each
   generation's population is evaluated as batches on the cluster (``workers=`` a map over the
   cluster); points already stored (sweep rows, or rows of an interrupted run) are served from
   the store, not re-evaluated.
3. **Re-simulation** of the ``search.resimulate`` worst cases with full time histories.

Every evaluated case is a row of the store (:mod:`.store`); a rerun with ``resume`` evaluates
only what is missing and, the search being deterministic, retraces the same generations.
"""

import hashlib
import json
import math
import time
from dataclasses import dataclass

import numpy as np

from .execution import BatchRunner
from .store import StudyStore
from .study import case_id, make_case, sweep_cases

__all__ = ["ClearanceResult", "run_study", "worst_rows", "simulation_json"]


@dataclass(frozen=True)
class ClearanceResult:
    """Outcome of :func:`run_study`.

    Attributes
    ----------
    study : Study
    rows : tuple of dict
        Every stored row (sweep, search, re-simulation).
    evaluated : int
        Cases evaluated by this run (the rest came from the store).
    batch_size : int
        Cases per batch used.
    histories : dict
        {case_id: path of the JSON time histories} of the re-simulated worst cases.
    seconds : float
        Wall-clock time of the run.
    """

    study: object
    rows: tuple
    evaluated: int
    batch_size: int
    histories: dict
    seconds: float

    @property
    def judged(self):
        """Rows of the sweep and the search (re-simulations repeat one of them)."""
        return [r for r in self.rows if r["phase"] != "resim"]

    @property
    def failing(self):
        """Judged rows that did not pass."""
        return [r for r in self.judged if not r["passed"]]

    @property
    def passed(self):
        """True when every evaluated case passed every criterion."""
        return not self.failing


def _key(cell, failure, manoeuvre, unit):
    """Identity of a point: DE's scaling to its bounds moves the last bits, so 12 decimals."""
    return (int(cell), failure, manoeuvre, tuple(round(float(u), 12) for u in unit))


def _row_key(row):
    return _key(row["cell"], row["failure"], row["manoeuvre"], row["unit"])


def _hash_id(phase, key):
    return case_id(phase, hashlib.sha1(repr(key).encode()).hexdigest()[:16])


def _score(row):
    s = row["score"]
    return -math.inf if s is None or math.isnan(s) else s


def worst_rows(rows, criterion=None, n=5):
    """The ``n`` worst rows by score, or by a criterion's score (NaN last, ties by case id)."""
    if criterion is None:
        key = _score
    else:
        from .criteria import score

        def key(r):
            v = r[criterion.name]
            s = math.nan if v is None else score(criterion, v)
            return -math.inf if math.isnan(s) else s
    return sorted(rows, key=lambda r: (-key(r), r["case_id"]))[:n]


class _Search:
    """The objective and the cluster map of one cell's differential evolution."""

    def __init__(self, study, runner, cache, cell):
        self.study = study
        self.runner = runner
        self.cache = cache
        self.cell = cell

    def key(self, x):
        return _key(*self.cell, np.clip(x, 0.0, 1.0))

    def objective(self, x):
        """−score of the stored row at x (a failing case has score > 1; NaN counts as 0)."""
        s = _score(self.cache[self.key(x)])
        return -min(max(s, 0.0), 1e6)

    def map(self, func, iterable):
        """``workers=`` of differential_evolution: evaluate the missing points on the cluster,
        then apply ``func`` (the objective, a cache look-up) locally."""
        xs = [np.asarray(x, dtype=float) for x in iterable]
        missing = {}
        for x in xs:
            k = self.key(x)
            if k not in self.cache and k not in missing:
                missing[k] = make_case(self.study, _hash_id("w", k), "search", k[0], k[1], k[2],
                                       k[3])
        self.runner.total += len(missing)
        for row in self.runner.run(list(missing.values())):
            self.cache[_row_key(row)] = row
        return list(map(func, xs))


def _search(study, runner, cache, sweep):
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    d = len(study.uncertainty)
    so = study.search
    if d == 0 or so.seeds == 0:
        return
    cells = {}
    for r in sweep:
        c = (r["cell"], r["failure"], r["manoeuvre"])
        cells.setdefault(c, []).append(r)
    ranked = sorted(cells, key=lambda c: (-max(_score(r) for r in cells[c]), c))
    for k, cell in enumerate(ranked[:so.seeds]):
        members = [r["unit"] for r in worst_rows(cells[cell], n=so.population)]
        if len(members) < so.population:
            fill = qmc.Halton(d, scramble=True, seed=study.seed + 1 + k).random(so.population)
            members += fill[:so.population - len(members)].tolist()
        search = _Search(study, runner, cache, cell)
        differential_evolution(search.objective, [(0.0, 1.0)] * d, init=np.array(members),
                               maxiter=so.maxiter, seed=study.seed + k, updating="deferred",
                               workers=search.map, polish=False, tol=0.0, atol=0.0)


def simulation_json(sim, row):
    """JSON-able time histories of a re-simulated case.

    ``{"schema": 1, "case": row, "status", "t": [...], "series": {name: [...]}, "units"}`` with
    α, β, p, q, r, V, θ, φ, n_z (at the pilot station for the FCS), Mach and the seven surface
    positions, SI units; an FCS run adds ``"simulate"``: the ``flightopt simulate --json``
    object of :meth:`flightopt.fcs.FlightResult.to_dict` (units "si").
    """
    from ..aircraft.admire import SURFACE_NAMES

    fcs = hasattr(sim, "to_dict")
    names = dict(alpha="alpha", beta="beta", p="p", q="q", r="r", V="V", theta="theta",
                 phi="phi", nz="nz_pilot" if fcs else "nz", mach="mach")
    names.update({s: s for s in SURFACE_NAMES[:7]})
    case = {k: v for k, v in row.items() if not (isinstance(v, float) and math.isnan(v))}
    out = dict(schema=1, case=case, status=sim.status, t=np.asarray(sim.t).tolist(),
               series={k: np.asarray(sim[v]).tolist() for k, v in names.items()},
               units=dict(angles="rad", rates="rad/s", V="m/s", nz="g"))
    if fcs:
        out["simulate"] = sim.to_dict(units="si")
    return out


def _resimulate(study, runner, store, cache):
    out = {}
    rows = [r for r in cache.values() if r["phase"] != "resim"]
    worst = worst_rows(rows, n=study.search.resimulate)
    folder = store.out / "histories"
    todo = []
    for r in worst:
        cid = case_id("r", r["case_id"])
        path = folder / f"{cid}.json"
        out[cid] = path
        if not path.exists():
            todo.append(dict({k: r[k] for k in ("cell", "mach", "altitude", "failure", "manoeuvre",
                                                "unit")}, case_id=cid, phase="resim",
                             **{n: r[n] for n, _, _ in study.uncertainty}))
    if todo:
        folder.mkdir(exist_ok=True)
        runner.total += len(todo)
        rows, sims = runner.run(todo, history=True)
        for row, sim in zip(rows, sims):
            cache[(_row_key(row), "resim")] = row
            if sim is not None:
                out[row["case_id"]].write_text(json.dumps(simulation_json(sim, row)), encoding="utf-8")
            else:
                del out[row["case_id"]]
    return {k: v for k, v in out.items() if v.exists()}


def run_study(study, out, client, *, resume=False, on_progress=None, store=None):
    """Run (or resume) ``study`` on ``client``, storing rows in ``out``.

    Parameters
    ----------
    study : Study
    out : path
        Study folder (:class:`.store.StudyStore`).
    client : distributed.Client
    resume : bool
        Continue the study in ``out``.
    on_progress : callable, optional
        ``on_progress(cases_done, cases_total)``.
    store : StudyStore, optional
        Already opened (and checked) store of ``out``.

    Returns
    -------
    ClearanceResult
    """
    start = time.perf_counter()
    store = store or StudyStore(out, study, resume)
    store.create()
    stored = store.rows()
    cache = {}
    for r in stored:
        cache[(_row_key(r), "resim") if r["phase"] == "resim" else _row_key(r)] = r
    runner = BatchRunner(client, study, store, on_progress)
    cases = sweep_cases(study)
    done_ids = {r["case_id"] for r in stored}
    pending = [c for c in cases if c["case_id"] not in done_ids]
    runner.total = study.n_sweep
    runner.done = study.n_sweep - len(pending)
    runner.warm_up(cases[0])
    for row in runner.run(pending):
        cache[_row_key(row)] = row
    sweep = [cache[_key(c["cell"], c["failure"], c["manoeuvre"], c["unit"])] for c in cases]
    _search(study, runner, cache, sweep)
    histories = _resimulate(study, runner, store, cache)
    rows = store.rows()
    return ClearanceResult(study=study, rows=tuple(rows), evaluated=len(rows) - len(stored),
                           batch_size=runner.batch_size, histories=histories,
                           seconds=time.perf_counter() - start)
