"""Benchmark: real-time factor of a closed-loop run of the ch. 11 FCS, with a per-sample
breakdown (issue 16, Performance).

``run(quick)`` returns a Markdown section for ``flightopt bench``. The run is the standard
manoeuvre of :mod:`flightopt.fcs.scenarios` at M0.5/1000 m (plant RK4 at 0.01 s, FCS at
50 Hz), median of 5 runs (3 in quick mode). The breakdown: the FCS step alone
(``Controller.advance`` replayed on the run's states), with its parts each timed alone from
Python (the laws ((11.1)-(11.2), (2.12)); B and C_M by central differences, one kernel, 15
build-up evaluations; S of (9.9); the allocation of :mod:`flightopt.fcs.allocate`:
``Solver.update`` with γ of (8.5), then the hot-started solve), the plant (the same run with
the commands replayed), and the rest (Python glue: ``fly``'s callback and bookkeeping).
"""

import os
import time

import numpy as np

from flightopt.aircraft import simulate, trim
from flightopt.aircraft.admire import NOMINAL
from flightopt.fcs import Controller, fcs_config, fly
from flightopt.fcs import _kernels as K
from flightopt.fcs.allocate import Allocator
from flightopt.fcs.controller import N_DIAG
from flightopt.fcs.scenarios import standard_commands
from flightopt.units import deg2rad


def _median_time(func, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _per_call(func, args_list):
    func(*args_list[0])  # the first direct call loads the compiled kernel: not timed
    t0 = time.perf_counter()
    for args in args_list:
        func(*args)
    return (time.perf_counter() - t0) / len(args_list)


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

    wall = _median_time(closed_loop, repeats)
    n = res.t.size
    # states of the run, for timing the parts alone
    X = np.column_stack([res["V"], res["alpha"], res["beta"], res["p"], res["q"], res["r"],
                         np.zeros(n), res["theta"], res["phi"], np.zeros(n), np.zeros(n),
                         -res["h"]])
    D = np.column_stack([res.surface_position[s] for s in res.surface_position])
    geo, prm = NOMINAL.geometry(), NOMINAL.vector()
    B = np.empty((3, 7))
    cm = np.empty(3)
    v = np.empty(3)
    cai, dle = tp.outputs["cai"], tp.u[7]
    t_B = _per_call(lambda x, d: K.effectiveness_kernel(x, d, dle, cai, geo, prm, deg2rad(1.0),
                                                        True, B, cm),
                    [(X[k], D[k].copy()) for k in range(n)])
    gains = np.array([2.5, 5.7, 1.3, 3.9, 2.0])
    rbar = np.array([0.0, tp.alpha, 0.0])
    t_law = _per_call(lambda x: K.manoeuvre_law(x, rbar, gains, 0.5, 15000.0, geo, prm, True, v),
                      [(X[k],) for k in range(n)])
    ctl = Controller(fcs_config(tp))
    cfg = ctl.config
    Bz = np.empty((3, cfg.n))
    us = np.empty(cfg.n)
    fixed = np.array([True] + [False] * (cfg.n - 1))
    wz = np.sqrt(cfg.ganging.sum(axis=0))
    args = []
    for k in range(n):
        K.effectiveness_kernel(X[k], D[k].copy(), dle, cai, geo, prm, deg2rad(1.0), True, B, cm)
        Bz = B @ cfg.ganging
        args.append((Bz.copy(),))
    vt = np.array([0.0, 0.001, 0.0])

    def s_only(Bz):
        K.steady_state_kernel(Bz, wz, fixed, np.zeros(cfg.n), vt, us)

    t_S = _per_call(s_only, args)
    lo, hi = -0.5 * np.ones(cfg.n), 0.5 * np.ones(cfg.n)
    alloc = Allocator("wls", cfg.wv, 10.2 * np.ones(cfg.n), 100.0, 100)
    hot = [np.zeros(cfg.n), np.zeros(cfg.n, np.int8)]
    ud = np.zeros(cfg.n)

    def allocation(Bz):
        hot[0], hot[1] = alloc(Bz, vt, lo, hi, ud, hot[0], hot[1])[:2]

    t_alloc = _per_call(allocation, args)
    U = np.column_stack([res.surface_command[s] for s in res.surface_command])
    replay = np.zeros((n, 9))
    replay[:, :7] = U
    replay[:, 8] = res["throttle"]
    state = {"k": 0}

    def replayed(t, x, y, d):
        k = min(state["k"], n - 1)
        state["k"] += 1
        return replay[k]

    def plant():
        state["k"] = 0
        simulate(tp, duration, replayed)

    t_plant = _median_time(plant, repeats) / n
    R = np.column_stack([res.commands[s] for s in ("p_w", "alpha", "beta")])

    def fcs_only():  # the controller alone on the run's states (Controller.advance)
        c = Controller(cfg)
        s0 = c.initial_state(tp.x, tp.u[:8], R[0])
        W, u, diag = s0.W, np.empty(7), np.empty(N_DIAG)
        for k in range(n):
            W = c.advance(s0.z, W, k, s0.notified, s0.fixed_pos, X[k], D[k], R[k], u, diag)[0]

    t_fcs = _median_time(fcs_only, repeats) / n
    per = wall / n
    us_ = 1e6
    rows = [("FCS step (`Controller.advance` on the run's states)", t_fcs),
            ("  laws (11.1), (11.2), (2.12), alone", t_law),
            ("  B and C_M (central, 15 build-ups), alone", t_B),
            ("  S (9.9), alone", t_S),
            ("  allocation: Solver.update (B, u_d, γ (8.5)) + WLS, alone", t_alloc),
            ("plant (2 RK4 steps, actuators; commands replayed)", t_plant),
            ("Python glue (rest: fly's callback and bookkeeping)", per - t_fcs - t_plant)]
    lines = ["## Flight control system (closed loop, issue 16)", "",
             f"Standard manoeuvre at M0.5/1000 m, {duration:g} s simulated, median of {repeats}: "
             f"**{duration / wall:.1f}x real time** ({per * us_:.0f} µs per 20 ms sample; "
             "target >= 100x); load average "
             f"{os.getloadavg()[0]:.1f} (shared machine). The parts marked 'alone' are timed by "
             "themselves from Python (each with its own call overhead), inside the FCS step.", "",
             "| part | µs per sample |", "|---|---|"]
    lines += [f"| {name} | {t * us_:.1f} |" for name, t in rows]
    lines += [f"| total (closed loop) | {per * us_:.1f} |"]
    return "\n".join(lines)
