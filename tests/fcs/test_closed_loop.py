"""The compiled closed loop of ``fly`` (``Controller.fly``: one kernel per sample for the end of
the FCS sample, the plant and the next sample's start) against the same FCS stepped from Python
(``Controller.step``) as an ordinary ``simulate`` controller."""

import numpy as np
import pytest

from flightopt.aircraft import Failure, simulate, trim
from flightopt.fcs import Controller, fcs_config, fly
from flightopt.units import deg2rad

T = 0.02


@pytest.mark.parametrize("mode, commands, options", [
    ("manoeuvre", lambda a0: {"alpha": lambda t: a0 + (deg2rad(4.0) if t >= 0.3 else 0.0),
                              "p_w": lambda t: deg2rad(30.0) if 0.5 <= t < 1.0 else 0.0},
     {"failures": (Failure("dloe", "stuck", 0.2),), "notify_at": 0.6, "ganging": "none"}),
    ("path", lambda a0: {"gamma": lambda t: deg2rad(3.0) if t >= 0.2 else 0.0}, {}),
])
def test_compiled_closed_loop_equals_the_python_loop(mode, commands, options):
    tp = trim(0.5, 1000.0)
    cmd = commands(tp.alpha)
    duration = 1.2
    res = fly(0.5, 1000.0, cmd, duration, **options)
    assert res.completed and res.t.size == round(duration / T)

    ctl = Controller(fcs_config(tp, mode, **options))
    default = {"p_w": 0.0, "alpha": tp.alpha, "beta": 0.0}

    def command(k):
        if mode == "path":
            return np.array([cmd["gamma"](k * T), 0.0, 0.0])
        return np.array([cmd[s](k * T) if s in cmd else default[s]
                         for s in ("p_w", "alpha", "beta")])

    state = ctl.initial_state(tp.x, tp.u[:8], command(0))
    surfaces = []

    def controller(t, x, y, delta):
        nonlocal state
        state, u, tss, _ = ctl.step(state, x, delta, command(state.k))
        surfaces.append(u)
        return np.concatenate([u, [tp.u[7], tss]])

    sim = simulate(tp, duration, controller, failures=options.get("failures", ()))
    idx = np.arange(res.t.size) * 2
    for name in ("alpha", "beta", "p_w", "q", "V", "gamma", "throttle"):
        ref = sim["tss" if name == "throttle" else name][idx]
        np.testing.assert_allclose(res[name], ref, rtol=0, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(np.column_stack(list(res.surface_command.values())),
                               np.array(surfaces), rtol=0, atol=1e-12)
    if options:  # the notified surface is held where it stuck
        u = res.surface_command["dloe"]
        assert np.ptp(u[res.t >= 0.6]) == 0.0
