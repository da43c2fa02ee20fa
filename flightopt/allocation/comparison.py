"""The F-18 comparison of allocation methods of thesis §8.5 (Tables 8.2-8.4)."""

from dataclasses import asdict, dataclass
from types import MappingProxyType

import numpy as np

from ..data import load_f18
from ._box import bound_set
from .active_set import initial_point
from .kkt import sequential_verdict
from .methods import allocate, register_method
from .mls_lotstedt import alg82_phases
from .problem import AllocationProblem, normalised
from .reference import reference_sls
from .result import make_result
from .simulate import simulate_allocation

__all__ = ["ComparisonRow", "F18Comparison", "F18_CASES", "F18_METHODS", "compare_f18",
           "comparison_markdown"]

#: case -> (sample time name in the F-18 data, diagonal of Wu), thesis §8.5.
F18_CASES = MappingProxyType({
    "case1": ("T1", (1.0,) * 8),
    "case2": ("T1", (10.0, 10.0) + (1.0,) * 6),
    "case3": ("T2", (1.0,) * 8),
})

#: row label -> (registered method, options), in the order of Tables 8.2-8.4. SLS is
#: Alg. 8.2 as printed (phase 2 only for attained demands), MLS Lötstedt's two-phase method
#: under the same rule (:mod:`flightopt.allocation.mls_lotstedt`), QP the LSQLIN row: the
#: sequential problem (8.1) by a reference solver, for the feasible cases only.
F18_METHODS = MappingProxyType({
    "SLS": ("sls-alg8.2", {}),
    "MLS": ("mls-lotstedt", {"stop_if_infeasible": True}),
    "WLS": ("wls", {}),
    "WLS2": ("wls", {"imax": 2}),
    "CGI": ("cgi", {}),
    "FXP": ("fxp", {"imax": 50}),
    "QP": ("qp", {}),
})

#: Rows a case leaves out: Table 8.4 (the infeasible trajectory) has no LSQLIN row.
F18_SKIP = MappingProxyType({"case3": ("QP",)})

_CASE_TITLES = {
    "case1": "Case 1: feasible trajectory, T1, Wu = I (Table 8.2)",
    "case2": "Case 2: feasible trajectory, T1, Wu = diag(10, 10, 1, ..., 1) (Table 8.3)",
    "case3": "Case 3: rate-limited trajectory, T2, Wu = I (Table 8.4)",
}


def _sls_printed(problem, u0=None, W0=None, imax=100):
    """Registry entry "sls-alg8.2": Alg. 8.2 as printed, phase 2 only when B u_Omega = v.

    :func:`flightopt.allocation.sls_alloc` always runs phase 2 (the exact solution of (8.1),
    also for infeasible demands); the two agree on every attained demand. The status is the
    scale-free check's (:func:`~flightopt.allocation.kkt.sequential_verdict`): of both stages,
    or of stage 1 alone when phase 2 was not run.
    """
    u, W = initial_point(problem.umin, problem.umax, u0, W0)
    A1 = problem.Wv @ problem.B
    run1, run2, converged = alg82_phases(A1, problem.Wv @ problem.v, problem.Wu,
                                         problem.Wu @ problem.ud, problem.umin, problem.umax,
                                         u, W, imax, True)
    run = run2 or run1
    it2 = run2.iterations if run2 else 0
    status, info = sequential_verdict(problem, run.u, converged, stage_two=run2 is not None)
    return make_result(problem, run.u, run.W, run1.iterations + it2, status, run.multipliers,
                       "sls-alg8.2", phase_iterations=(run1.iterations, it2), **info)


register_method("sls-alg8.2", _sls_printed, warm_start=True,
                description="SLS as printed in Alg. 8.2 (stops after phase 1 when infeasible)")


def _qp_reference(problem, backend="daqp", imax=None):
    """Registry entry "qp": the sequential problem (8.1) by an independent QP solver
    (:func:`flightopt.allocation.reference.reference_sls`), the thesis's LSQLIN row.

    Components within the solver's precision (1e-9 relative) of a bound are set to it, so
    that saturation counts compare with the active-set methods. It reports no iteration count
    (``iterations`` is 0). ``imax`` is not used. The status is that of the scale-free check of
    the returned point (:func:`~flightopt.allocation.kkt.sequential_verdict`), not the QP
    solver's.
    """
    q, _, su = normalised(problem)  # (DAQP's tolerances are absolute: B ~ 1e22 failed)
    lo, hi = problem.umin, problem.umax
    u = np.clip(reference_sls(q, backend=backend).u * su, lo, hi)
    u = np.where(u >= hi - 1e-9 * (1.0 + np.abs(hi)), hi,
                 np.where(u <= lo + 1e-9 * (1.0 + np.abs(lo)), lo, u))
    status, info = sequential_verdict(problem, u)
    return make_result(problem, u, bound_set(u, lo, hi), 0, status, method="qp",
                       backend=backend, **info)


register_method("qp", _qp_reference, warm_start=False,
                description="sequential problem (8.1) by a reference QP solver (daqp), the "
                            "LSQLIN row of Tables 8.2-8.3")


@dataclass(frozen=True)
class ComparisonRow:
    """One row of Tables 8.2-8.4.

    Attributes
    ----------
    mean_time_us, max_time_us : float
        Solve time per sample [microseconds] (per-sample minimum over the repeats).
    mean_err, max_err : float
        ||B u - v||_2 over the trajectory.
    mean_sat : float
        Mean number of saturated actuators: the solver's final working set (W != 0), which is
        the set at a position or rate limit for every method that converges (for WLS2 the two
        differ where the iteration cap stops the solver).
    mean_iter : float or None
        Mean number of iterations (None for the reference QP, whose solver does not report it).
    """

    mean_time_us: float
    max_time_us: float
    mean_err: float
    max_err: float
    mean_sat: float
    mean_iter: float | None


@dataclass(frozen=True)
class F18Comparison:
    """Result of :func:`compare_f18`.

    Attributes
    ----------
    rows : mapping case -> mapping method label -> ComparisonRow
    traces : mapping case -> mapping method label -> AllocationTrace
        The trajectories behind the rows (for Figs. 8.4-8.6).
    v : ndarray, shape (3, N)
        The commanded virtual control.
    t : ndarray, shape (N,)
        Normalised time of the data set.
    """

    rows: MappingProxyType
    traces: MappingProxyType
    v: np.ndarray
    t: np.ndarray

    def as_dict(self):
        """``{case: {method: {mean_time_us, max_time_us, mean_err, max_err, mean_sat,
        mean_iter}}}`` (the ``table8`` item's JSON)."""
        return {case: {name: asdict(row) for name, row in rows.items()}
                for case, rows in self.rows.items()}


def compare_f18(cases=tuple(F18_CASES), methods=tuple(F18_METHODS), repeats=5):
    """Run the thesis's F-18 comparison (§8.5, Tables 8.2-8.4).

    Every case allocates the 85 samples of the F-18 trajectory with position and rate limits
    (eq. (7.7)), Wv = I, ud = 0, hot start for the methods that use one (SLS, MLS, WLS, FXP),
    and the WLS weight of eq. (8.5) with gamma0 = 100 (WLS, FXP). Rows of :data:`F18_SKIP`
    are left out (case 3 has no QP row). Each run starts from the first sample solved against
    the position limits by the row's method without its iteration cap (WLS2's two-iteration
    budget is per sample of the trajectory, not for the start-up solve), and counts the
    saturated actuators in the solver's working set; with these two readings WLS2's case-1 and
    case-2 rows match the printed ones.

    Parameters
    ----------
    cases : sequence of str
        Keys of :data:`F18_CASES`.
    methods : sequence of str
        Keys of :data:`F18_METHODS`.
    repeats : int
        Number of runs; the solve time of each sample is the minimum over them.

    Returns
    -------
    F18Comparison
    """
    data = load_f18()
    rows, traces = {}, {}
    for case in cases:
        tname, wu = F18_CASES[case]
        rows[case], traces[case] = {}, {}
        for label in methods:
            if label in F18_SKIP.get(case, ()):
                continue
            name, options = F18_METHODS[label]
            weights = {"Wv": np.eye(3), "Wu": np.diag(wu), "ud": np.zeros(8)}
            start = allocate(AllocationProblem(data.B, data.v[:, 0], data.plim[:, 0],
                                               data.plim[:, 1], **weights), name,
                             **{k: o for k, o in options.items() if k != "imax"})
            runs = [simulate_allocation(data.B, data.v, data.plim, data.rlim, data.T[tname],
                                        method=name, u_init=start.u, W_init=start.W,
                                        **weights, **options) for _ in range(repeats)]
            tr = runs[0]
            times = np.min([r.time for r in runs], axis=0) * 1e6
            sat = np.count_nonzero(tr.W, axis=0)
            rows[case][label] = ComparisonRow(
                float(times.mean()), float(times.max()), float(tr.err.mean()),
                float(tr.err.max()), float(sat.mean()),
                None if name == "qp" else float(tr.iterations.mean()))
            traces[case][label] = tr
        rows[case] = MappingProxyType(rows[case])
        traces[case] = MappingProxyType(traces[case])
    return F18Comparison(MappingProxyType(rows), MappingProxyType(traces), data.v, data.t)


def comparison_markdown(table):
    """The three Markdown tables of :func:`compare_f18` (or of its ``as_dict()`` JSON)."""
    data = table.as_dict() if isinstance(table, F18Comparison) else table
    out = []
    for case, rows in data.items():
        out += [f"### {_CASE_TITLES.get(case, case)}", "",
                "| method | mean t/µs | max t/µs | mean err | max err | mean sat "
                "| mean iter |",
                "|---|---:|---:|---:|---:|---:|---:|"]
        for label, r in rows.items():
            it = "–" if r["mean_iter"] is None else f"{r['mean_iter']:.2f}"
            out.append(f"| {label} | {r['mean_time_us']:.0f} | {r['max_time_us']:.0f} | "
                       f"{r['mean_err']:.2e} | {r['max_err']:.2e} | {r['mean_sat']:.2f} | {it} |")
        out.append("")
    out += ["t: solve time per sample; err: ||Bu - v||_2;",
            "sat: saturated actuators (the solver's working set: at a position or rate limit);",
            "iter: iterations (– when the solver does not report them)."]
    return "\n".join(out)
