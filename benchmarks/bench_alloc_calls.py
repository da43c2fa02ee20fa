"""Benchmark: what a user's call costs, per calling style (issue 15), against ``daqp.solve``.

F-18 case 1 of the thesis (T1 = 0.25 s, rate-limited boxes, hot starts from the previous
reference sample), every style timed in the same process as ``daqp.solve`` called directly
with a pre-formed H, f (the WLS QP of eq. (8.4)): the public functions and ``Solver.solve``
(QCAT style: column slices ``V[:, n]`` of the demand and box arrays and a float working set;
and contiguous arrays), ``Solver.solve_next``, a new B every call (``Solver.update``, the
flight control system's per-sample entry, on an ADMIRE-like 3 x 7 problem), the trajectory
engine and the batch entry point, for WLS, SLS and MLS; then the other public functions of
issue 15, item 1 (CGI, FXP, a new ud every call, ``dynamic_allocate``). The results of the
l2 styles are compared with the readable NumPy engine. The optimality check of the kernels is
always on.

``run(quick)`` returns a Markdown section for ``flightopt bench``; ratios are daqp time /
flightopt time (> 1: flightopt faster). Every call is timed round-robin with ``daqp.solve``
(each pass runs every call of a block over the samples in turn), so that a load burst of the
shared machine falls on both and a ratio is that of one moment.
"""

import gc
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from flightopt.allocation import (
    cgi_alloc,
    compiled,
    dynamic_allocate,
    fxp_alloc,
    mls_alloc,
    simulate_allocation,
    sls_alloc,
    wls_alloc,
)
from flightopt.allocation.problem import default_gamma
from flightopt.data import load_f18

FUNCS = {"wls": wls_alloc, "sls": sls_alloc, "mls": mls_alloc}


def _time(calls, count, passes):
    """``{name: (median, p99, mean)}`` µs of ``call(n)`` for n in range(count), for each call
    of ``calls``, timed round-robin: every pass runs each call over the samples in turn, so
    that a load burst of the shared machine falls on all of them alike and their ratios are
    those of one moment (``mean``: the median over the passes of a pass's mean per call)."""
    for call in calls.values():
        call(0)
    times = {name: [] for name in calls}
    gc.disable()
    try:
        for _ in range(passes):
            for name, call in calls.items():
                t = times[name]
                for n in range(count):
                    t0 = time.perf_counter()
                    call(n)
                    t.append(time.perf_counter() - t0)
    finally:
        gc.enable()
    out = {}
    for name, t in times.items():
        a = np.array(t).reshape(passes, count) * 1e6
        out[name] = (float(np.median(a)), float(np.percentile(a, 99)),
                     float(np.median(a.mean(axis=1))))
    return out


class F18Case:
    """Case 1 of the thesis's F-18: per-sample boxes and hot starts of the reference run."""

    def __init__(self, method):
        d = load_f18()
        self.B, self.V = d.B, d.v
        self.N = d.v.shape[1]
        tr = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T1"], method=method,
                                 engine="numpy")
        self.Lo, self.Hi = np.asarray(tr.umin), np.asarray(tr.umax)  # (m, N): slices are strided
        self.U, self.Wf = np.asarray(tr.u), np.asarray(tr.W, dtype=float)
        self.starts = [(tr.u_init, tr.W_init)] + [
            (np.ascontiguousarray(self.U[:, n - 1]), np.ascontiguousarray(tr.W[:, n - 1]))
            for n in range(1, self.N)]
        # QCAT style: column views of the (m, N) arrays (strided), made before the timing as
        # daqp's inputs are, so that the rows time the call and not numpy's slicing (~0.2 µs
        # per view)
        self.qcat = [(self.V[:, n], self.Lo[:, n], self.Hi[:, n],
                      self.U[:, n - 1] if n else self.starts[0][0],
                      self.Wf[:, n - 1] if n else self.starts[0][1].astype(float))
                     for n in range(self.N)]
        self.v = [np.ascontiguousarray(self.V[:, n]) for n in range(self.N)]
        self.lo = [np.ascontiguousarray(self.Lo[:, n]) for n in range(self.N)]
        self.hi = [np.ascontiguousarray(self.Hi[:, n]) for n in range(self.N)]
        self.traj = (d.B, d.v, d.plim, d.rlim, d.T["T1"])


def _check(name, call, c):
    """Raise unless ``call(n)`` gives the reference run's u at every sample (the NumPy
    engine from the same start: the same iterates, so equal to rounding)."""
    for n in range(c.N):
        err = np.max(np.abs(call(n) - c.U[:, n]))
        if not err <= 1e-9 * (1.0 + np.max(np.abs(c.U[:, n]))):
            raise RuntimeError(f"{name}: sample {n} differs from the NumPy engine by {err:.1e}")


def _daqp_calls(c):
    import daqp

    g = default_gamma(c.B, np.eye(c.B.shape[0]), np.eye(c.B.shape[1]))
    H = np.ascontiguousarray(2 * (np.eye(c.B.shape[1]) + g * c.B.T @ c.B))
    f = [np.ascontiguousarray(-2 * g * c.B.T @ v) for v in c.v]
    A, sense = np.zeros((0, c.B.shape[1])), np.zeros(c.B.shape[1], dtype=np.int32)

    def call(n):
        x, _, flag, _ = daqp.solve(H, f[n], A, c.hi[n], c.lo[n], sense)
        if flag != 1:
            raise RuntimeError(f"daqp exitflag {flag}")
    return call


def _styles(method, c):
    """``{style: call(n)}`` of one method on the case; ``call(n)`` returns the solution u."""
    f = FUNCS[method]
    s = compiled.Solver(method, c.B)
    prev = c.starts

    def qcat(n):  # column slices of (m, N) arrays, float W0: as QCAT and its users store them
        v, lo, hi, u0, W0 = c.qcat[n]
        return f(c.B, v, lo, hi, u0=u0, W0=W0).u

    def contiguous(n):
        return f(c.B, c.v[n], c.lo[n], c.hi[n], u0=prev[n][0], W0=prev[n][1]).u

    def solve(n):
        return s.solve(c.v[n], c.lo[n], c.hi[n], prev[n][0], prev[n][1]).u

    def solve_qcat(n):  # (positional arguments, as qcat: not Python's star-unpacking)
        v, lo, hi, u0, W0 = c.qcat[n]
        return s.solve(v, lo, hi, u0, W0).u

    nxt = compiled.Solver(method, c.B)

    def solve_next(n):
        if n == 0:
            return nxt.solve(c.v[0], c.lo[0], c.hi[0], *prev[0]).u
        return nxt.solve_next(c.v[n], c.lo[n], c.hi[n]).u

    out = (np.empty(c.B.shape[1]), np.empty(c.B.shape[1], np.int8))

    def solve_out(n):
        return s.solve(c.v[n], c.lo[n], c.hi[n], prev[n][0], prev[n][1], out=out).u.copy()

    return {f"public {method}_alloc, QCAT style (column slices, float W0)": qcat,
            f"public {method}_alloc, contiguous arrays": contiguous,
            "Solver.solve (results the caller keeps)": solve,
            "Solver.solve, QCAT style (column slices, float W0)": solve_qcat,
            "Solver.solve(out=...) (caller's buffers)": solve_out,
            "Solver.solve_next": solve_next}


KINDS = {  # other input kinds (issue 15, item 2): (v, umin, umax, u0, W0) from the contiguous
    "lists (all five arguments)": lambda a: [x.tolist() for x in a],
    "tuples (all five arguments)": lambda a: [tuple(x.tolist()) for x in a],
    "float32 v, umin, umax, u0": lambda a: [x.astype(np.float32) for x in a[:4]] + [a[4]],
    "int64 W0": lambda a: list(a[:4]) + [a[4].astype(np.int64)],
}


def _kind_rows(method, c, passes):
    """(entry, kind, median µs, p99, ratio to the same entry's contiguous float64 call) of the
    public function and ``Solver.solve`` given the inputs of :data:`KINDS`; each kind's answers
    are first checked against the contiguous call on the float64 values of its inputs."""
    f, s = FUNCS[method], compiled.Solver(method, c.B)
    base = [(c.v[n], c.lo[n], c.hi[n], *c.starts[n]) for n in range(c.N)]
    entries = {f"public {method}_alloc": lambda a: f(c.B, *a[:3], u0=a[3], W0=a[4]).u,
               "Solver.solve": lambda a: s.solve(*a).u}
    rows = []
    for entry, call in entries.items():
        calls = {"contiguous float64 (the reference)": lambda n, call=call: call(base[n])}
        for kind, make in KINDS.items():
            args = [make(a) for a in base]
            for n in range(c.N):
                want = call([np.asarray(x, dtype=float) for x in args[n][:4]] + [base[n][4]])
                if not np.array_equal(call(args[n]), want):
                    raise RuntimeError(f"{entry}, {kind}: sample {n} differs from the "
                                       "float64 call")
            calls[kind] = lambda n, call=call, args=args: call(args[n])
        timed = _time(calls, c.N, passes)
        ref = timed["contiguous float64 (the reference)"][0]
        rows += [(entry, kind, med, p99, med / ref) for kind, (med, p99, _) in timed.items()]
    return rows


def _whole(method, c, passes, daqp_call, daqp_median):
    """(style, median µs per sample, p99, daqp's median mean per call of the same loop) of
    the trajectory and batch entry points. The trajectory rows are what a user measures: the
    wall time of the whole public call (its checks, the pack, the outputs) divided by the
    samples; the pack of a B is kept between calls (as for wls_alloc), so a new B every call
    is timed too. The styles and a pass of daqp.solve over the trajectory's samples (the
    like-for-like reference) take turns, each timed right after an untimed call of its own
    (its steady state, as in a loop of such calls)."""
    B, V, plim, rlim, T = c.traj
    batch = getattr(compiled, f"{method}_alloc_batch")
    U0 = np.column_stack([s[0] for s in c.starts])
    W0 = np.column_stack([s[1] for s in c.starts])
    calls = {"default": lambda rep: simulate_allocation(B, V, plim, rlim, T, method=method),
             # (the same problem to rounding, not in the pack cache)
             "new B": lambda rep: simulate_allocation(B * (1.0 + 1e-12 * (rep + 1)), V, plim,
                                                      rlim, T, method=method),
             "batch": lambda rep: batch(B, V, c.Lo, c.Hi, u0=U0, W0=W0, workers=1)}
    def daqp_pass(rep):
        for n in range(c.N):
            daqp_call(n)
    calls["daqp"] = daqp_pass
    wall = {name: [] for name in calls}
    kernel = []
    for rep in range(passes):
        for name, call in calls.items():
            call(-1)  # (untimed: each call is timed in its steady state, as daqp's is)
            t0 = time.perf_counter()
            out = call(rep)
            wall[name].append((time.perf_counter() - t0) / c.N * 1e6)
            if name == "default":
                kernel.append(out.time * 1e6)
    daqp = wall.pop("daqp")
    kernel, ref = np.concatenate(kernel), float(np.median(daqp))
    names = {"default": f"simulate_allocation, default arguments [wall/sample of the public "
                        f"call, {c.N} samples]",
             "new B": f"simulate_allocation, a new B every call [wall/sample of the public "
                      f"call, {c.N} samples]",
             "batch": f"{method}_alloc_batch, 1 thread [wall/problem]"}
    rows = [("simulate_allocation, default arguments [kernel time/sample]",
             float(np.median(kernel)), float(np.percentile(kernel, 99)), daqp_median)]
    rows += [(names[name], float(np.median(w)), float(np.max(w)), ref)
             for name, w in wall.items()]
    return rows


def _update_rows(passes, daqp_call, N):
    """A new 3 x 7 B (ADMIRE-like) and ud every call: Solver.update(B, ud).solve_next, for
    each method, round-robin with daqp.solve on the F-18 samples (``daqp_call``, N of them):
    rows (name, median, p99, daqp's median)."""
    rng = np.random.default_rng(1)
    B0 = rng.standard_normal((3, 7))
    Bs = [B0 * (1 + 0.05 * rng.standard_normal((3, 7))) for _ in range(200)]
    uds = [0.05 * rng.standard_normal(7) for _ in range(200)]
    V = [Bs[n] @ rng.uniform(-0.4, 0.4, 7) for n in range(200)]
    lo, hi = -0.5 * np.ones(7), 0.5 * np.ones(7)
    calls = {"daqp": lambda n: daqp_call(n % N)}
    for method in ("wls", "sls", "mls"):
        s = compiled.Solver(method, B0)
        s.solve(V[0], lo, hi)
        calls[method] = lambda n, s=s: s.update(Bs[n], uds[n]).solve_next(V[n], lo, hi)
    timed = _time(calls, 200, passes)
    ref = timed.pop("daqp")[0]
    return [(method, "Solver.update(B, ud).solve_next, 3 x 7, eq. (8.5) for WLS", med, p99, ref)
            for method, (med, p99, _) in timed.items()]


def _other_rows(passes, daqp_call, c):
    """The other public functions of issue 15, item 1, on the F-18 samples (round-robin with
    daqp.solve, ``daqp_call``): CGI and FXP (the drop-ins, B prepared once), WLS with a new ud
    every call and ``dynamic_allocate`` (ud of Lemma 9.1 from the previous sample's u): rows
    (method, name, median, p99, daqp's median)."""
    m = c.B.shape[1]
    W1, W2 = np.eye(m), 0.5 * np.eye(m)
    uds = [0.5 * s[0] for s in c.starts]
    calls = {"daqp": daqp_call,
             "cgi": lambda n: cgi_alloc(c.B, c.v[n], c.lo[n], c.hi[n]).u,
             "fxp": lambda n: fxp_alloc(c.B, c.v[n], c.lo[n], c.hi[n]).u,
             "wls": lambda n: wls_alloc(c.B, c.v[n], c.lo[n], c.hi[n], ud=uds[n]).u,
             "sls": lambda n: dynamic_allocate(c.B, c.v[n], c.lo[n], c.hi[n], W1, W2,
                                               np.zeros(m), c.starts[n][0]).u}
    names = {"cgi": "public cgi_alloc (B prepared once)",
             "fxp": "public fxp_alloc, 100 iterations (B prepared once)",
             "wls": "public wls_alloc, a new ud every call",
             "sls": "public dynamic_allocate, a new u_prev (so ud) every call"}
    timed = _time(calls, c.N, passes)
    ref = timed.pop("daqp")[0]
    return [(method, names[method], med, p99, ref) for method, (med, p99, _) in timed.items()]


def cold_compile_seconds():
    """Seconds of ``import flightopt.allocation`` plus the first ``wls_alloc`` call in a new
    process with an empty numba cache (a cold install)."""
    code = ("import time; t = time.perf_counter(); import numpy as np; "
            "from flightopt.allocation import wls_alloc; "
            "wls_alloc(np.array([[1.0, 0.5, 0.2]]), [0.3], -np.ones(3), np.ones(3)); "
            "print(time.perf_counter() - t)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def run(quick: bool = True) -> str:
    """Markdown section with the calling-style table (module docstring)."""
    passes = 20 if quick else 100
    lines = ["## Control allocation: what each calling style costs (ratios to daqp.solve)", "",
             f"F-18 case 1, {passes} passes over the trajectory, hot starts; the kernels' "
             "optimality check on. Ratio = daqp.solve median / flightopt median (> 1: faster "
             "than daqp; issue 15's goals: public function >= 0.67, Solver.solve >= 2.5, "
             "simulate_allocation >= 6 for WLS; SLS/MLS 1.5x the time).", "",
             "| method | calling style | median µs | p99 µs | ratio to daqp |",
             "|---|---|---:|---:|---:|"]
    blocks, kinds, daqp = [], [], []
    for method in ("wls", "sls", "mls"):
        c = F18Case(method)
        if not blocks:
            daqp_call, N = _daqp_calls(c), c.N  # (the WLS QP of the WLS run's boxes, every time)
        styles = _styles(method, c)
        for name, call in styles.items():
            _check(name, call, c)
        timed = _time({"daqp": daqp_call, "empty": lambda n: None, **styles}, c.N, passes)
        ref, p99, ref_mean = timed.pop("daqp")
        daqp.append((ref, ref_mean, timed.pop("empty")[0]))
        rows = [(method, "daqp.solve, pre-formed H, f (the WLS QP; timed with this block)",
                 ref, p99, ref)]
        rows += [(method, name, med, p99, ref) for name, (med, p99, _) in timed.items()]
        rows += [(method, *row) for row in _whole(method, c, passes, daqp_call, ref)]
        blocks.append(rows)
        kinds += [(method, *row) for row in _kind_rows(method, c, passes)]
    blocks.append(_update_rows(passes, daqp_call, N))
    blocks.append(_other_rows(passes, daqp_call, F18Case("wls")))
    for method, name, med, p99, ref in (row for rows in blocks for row in rows):
        lines.append(f"| {method} | {name} | {med:.2f} | {p99:.2f} | {ref / med:.2f} |")
    lines += ["", "Every row is timed round-robin with daqp.solve (each pass runs every call of "
              f"a block over the {N} samples in turn), and its ratio divides the daqp median of "
              "its own block: the medians of daqp per block were "
              + ", ".join(f"{d[0]:.2f}" for d in daqp) + " µs (means per call over the "
              "trajectory " + ", ".join(f"{d[1]:.2f}" for d in daqp) + "). The trajectory and "
              "batch rows (not the kernel's own per-sample median, which divides the block's) "
              "divide daqp's median mean per call of a pass over the same samples, "
              "timed in turn with them, each after an untimed call of its own (like for like: "
              "a mean wall per sample against a mean per call, both in their steady state). "
              "Every per-call median includes the timing itself: an empty call timed the same "
              "way takes "
              + ", ".join(f"{d[2]:.2f}" for d in daqp) + " µs.", ""]
    lines += ["### Other input kinds: time relative to the contiguous float64 call", "",
              "The same F-18 samples and hot starts, each input converted as a user might hold "
              "it (issue 15, item 2: every calling style within 1.5x of the contiguous float64 "
              "time). Ratio = median / the same entry's contiguous median (< 1.5: the goal).", "",
              "| method | entry | input kind | median µs | p99 µs | ratio to contiguous |",
              "|---|---|---|---:|---:|---:|"]
    for method, entry, kind, med, p99, ratio in kinds:
        lines.append(f"| {method} | {entry} | {kind} | {med:.2f} | "
                     f"{'' if p99 is None else f'{p99:.2f}'} | {ratio:.2f} |")
    lines.append("")
    if not quick:
        lines += [f"First call from a cold numba cache (import + compile of the WLS kernels + "
                  f"one solve, new process): {cold_compile_seconds():.0f} s.", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(run(quick="--full" not in sys.argv))
