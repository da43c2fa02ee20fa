"""Benchmark: real-time factor of a closed-loop run of the ch. 11 FCS, with a per-sample
breakdown (issue 16, Performance).

``run(quick)`` returns a Markdown section for ``flightopt bench``. The run is the standard
manoeuvre of :mod:`flightopt.fcs.scenarios` at M0.5/1000 m through the public
:func:`flightopt.fcs.fly` (trim, set-up, plant RK4 at 0.01 s, FCS at 50 Hz, the result),
median of 5 runs (3 in quick mode). ``fly`` runs per sample one allocator update and solve
(Python calls into :mod:`flightopt.allocation.compiled`) and one compiled kernel
(:func:`flightopt.fcs._kernels.closed_loop_kernel`: the end of the sample, the plant over it,
the start of the next). The breakdown replays each part alone on the run's states, one
Python call per sample (so each part carries its own call overhead): an FCS sample
(``Controller.advance``: the start of the sample, :func:`~flightopt.fcs._kernels.
sample_start_kernel`, with the laws (11.1)-(11.2), (2.12), B and C_M by central differences
(15 build-ups), S of (9.9) and the box; the allocation, ``Solver.update`` (B, u_d and γ of
(8.5)) and the hot-started solve; the end of the sample), with its parts timed alone; the
plant (:func:`flightopt.aircraft.simulate.sample_kernel`, the run's commands replayed); and
the rest (total minus these two: ``fly``'s trim, set-up and result and the loop, less the
replays' extra Python calls).
"""

import os
import time

import numpy as np

from flightopt.aircraft import trim
from flightopt.aircraft.admire import NOMINAL
from flightopt.aircraft.simulate import PlantRun, sample_kernel
from flightopt.fcs import Controller, fcs_config, fly
from flightopt.fcs import _kernels as K
from flightopt.fcs.controller import N_DIAG
from flightopt.fcs.scenarios import standard_commands
from flightopt.units import deg2rad


def _median_time(func, repeats):
    """Medians of the wall and the CPU time of ``func()`` over ``repeats`` calls [s]."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        func()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return np.array([np.median(wall), np.median(cpu)])


def _per_call(func, args_list, repeats=1):
    """:func:`_median_time` of a pass of ``func(*args)`` over ``args_list``, per call."""
    func(*args_list[0])  # the first direct call loads the compiled kernel: not timed
    return _median_time(lambda: [func(*args) for args in args_list], repeats) / len(args_list)


def run(quick: bool = True) -> str:
    """Markdown section: real-time factor and the per-sample cost of each part [µs]."""
    repeats = 3 if quick else 5
    duration = 10.0
    tp = trim(0.5, 1000.0)
    cmd = standard_commands(tp.alpha)
    fly(0.5, 1000.0, cmd, 0.1)  # load the compiled kernels outside the timing
    res = None

    def closed_loop():
        nonlocal res
        res = fly(0.5, 1000.0, cmd, duration)

    load0 = os.getloadavg()[0]
    total = _median_time(closed_loop, repeats)
    wall, cpu = total
    n = res.t.size
    # states and commands of the run, for replaying the parts alone
    X = np.column_stack([res["V"], res["alpha"], res["beta"], res["p"], res["q"], res["r"],
                         np.zeros(n), res["theta"], res["phi"], np.zeros(n), np.zeros(n),
                         -res["h"]])
    D = np.column_stack([res.surface_position[s] for s in res.surface_position] + [
        np.full(n, tp.u[7])])
    R = np.column_stack([res.commands[s] for s in ("p_w", "alpha", "beta")])
    ctl = Controller(fcs_config(tp))
    state = ctl.initial_state(tp.x, tp.u[:8], R[0])
    work = (ctl._Bz, ctl._vt, ctl._lo, ctl._hi, ctl._wz, ctl._udz, ctl._u0z)
    u, diag = np.empty(7), np.empty(N_DIAG)
    problems = []
    W = state.W
    for k in range(n):  # the allocation problems of the replayed samples
        W = ctl.advance(state.z, W, k, state.notified, state.fixed_pos, X[k], D[k], R[k], u,
                        diag)[0]
        problems.append(tuple(a.copy() for a in work))

    def fcs_sample():  # Controller.advance on the run's states (its internal model follows)
        s0 = ctl.initial_state(tp.x, tp.u[:8], R[0])
        W = s0.W
        for k in range(n):
            W = ctl.advance(s0.z, W, k, s0.notified, s0.fixed_pos, X[k], D[k], R[k], u,
                            diag)[0]

    t_fcs = _median_time(fcs_sample, repeats) / n
    geo, prm = NOMINAL.geometry(), NOMINAL.vector()
    B, cm, v = np.empty((3, 7)), np.empty(3), np.empty(3)
    cai, dle = tp.outputs["cai"], tp.u[7]
    t_B = _per_call(lambda x, d: K.effectiveness_kernel(x, d, dle, cai, geo, prm, deg2rad(1.0),
                                                        True, B, cm),
                    [(X[k], D[k, :7].copy()) for k in range(n)], repeats)
    gains = np.array([2.5, 5.7, 1.3, 3.9, 2.0])
    rbar = np.array([0.0, tp.alpha, 0.0])
    t_law = _per_call(lambda x: K.manoeuvre_law(x, rbar, gains, 0.5, 15000.0, geo, prm, True, v),
                      [(X[k],) for k in range(n)], repeats)
    cfg = ctl.config
    wz = np.sqrt(cfg.ganging.sum(axis=0))
    fixed = np.array([True] + [False] * (cfg.n - 1))
    us, zero = np.empty(cfg.n), np.zeros(cfg.n)
    t_S = _per_call(lambda Bz, vt: K.steady_state_kernel(Bz, wz, fixed, zero, vt, us),
                    [p[:2] for p in problems], repeats)
    solver = ctl._alloc.solver(problems[0][0])
    hot = [state.W]

    def allocation(Bz, vt, lo, hi, udz, u0z):
        solver.update(Bz, udz)
        hot[0] = solver.solve(vt, lo, hi, u0z, hot[0]).W

    t_alloc = _per_call(allocation, [(p[0], p[1], p[2], p[3], p[5], p[6]) for p in problems],
                        repeats)
    U = np.column_stack([res.surface_command[s] for s in res.surface_command]
                        + [D[:, 7], res["throttle"]])  # (u, δ_le, throttle) per sample

    def plant():
        run_ = PlantRun(tp, duration)
        done = 0
        for k in range(n):
            done += sample_kernel(*run_.args, U[k], done)[0]

    t_plant = _median_time(plant, repeats) / n
    per = total / n
    us_ = 1e6
    rows = [("FCS sample (`Controller.advance` replayed on the run's states)", t_fcs),
            ("  laws (11.1), (11.2), (2.12), alone", t_law),
            ("  B and C_M (central, 15 build-ups), alone", t_B),
            ("  S (9.9), alone", t_S),
            ("  allocation: Solver.update (B, u_d, γ (8.5)) + WLS solve, alone", t_alloc),
            ("plant (2 RK4 steps, actuators; `sample_kernel`, commands replayed)", t_plant),
            ("rest (fly's trim, set-up and result, the loop; minus the replays' extra calls)",
             per - t_fcs - t_plant)]
    lines = ["## Flight control system (closed loop, issue 16)", "",
             f"Standard manoeuvre at M0.5/1000 m through `flightopt.fcs.fly`, {duration:g} s "
             f"simulated, median of {repeats}: **{duration / wall:.1f}x real time** "
             f"({per[0] * us_:.0f} µs per 20 ms sample; target >= 100x); in CPU time "
             f"{per[1] * us_:.0f} µs per sample ({duration / cpu:.1f}x); load average "
             f"{load0:.1f} -> {os.getloadavg()[0]:.1f} (a shared machine: wall time includes "
             "waiting for the CPU). Each part is replayed alone, one Python call per sample "
             "(its own call overhead included), median of as many passes; 'alone' parts lie "
             "inside the line above them.", "",
             "| part | µs per sample (wall) | µs per sample (CPU) |", "|---|---|---|"]
    lines += [f"| {name} | {t[0] * us_:.1f} | {t[1] * us_:.1f} |" for name, t in rows]
    lines += [f"| total (closed loop) | {per[0] * us_:.1f} | {per[1] * us_:.1f} |"]
    return "\n".join(lines)
