"""The report's plots, recomputed from the library and saved as PNG files. Needs matplotlib.

Each figure function returns ``(matplotlib Figure, caption)``; :func:`save_figures` writes them to
``DIR/assets/``. Figures are bare ``Figure`` objects (no pyplot), so no global backend is touched.
"""

from pathlib import Path

import numpy as np

from ..exceptions import InvalidValueError

__all__ = ["FIGURES", "save_figures"]


def allocation_trajectory():
    """F-18 rate-limited trajectory (QCAT data, T2 = 0.04 s) allocated by SLS."""
    from ..allocation import simulate_allocation
    from ..allocation.dynamic_plot import plot_control_trajectories
    from ..data import load_f18

    d = load_f18()
    T = d.T["T2"]
    tr = simulate_allocation(d.B, d.v, d.plim, d.rlim, T, method="sls")
    t = T * np.arange(d.v.shape[1])
    fig = plot_control_trajectories(t, tr.u, d.v)
    return fig, (f"F-18 (thesis ch. 8, QCAT data): demand v and SLS allocation u with position and "
                 f"rate limits, sample time {T} s; max ‖Bu − v‖ = {tr.err.max():.3g}.")


def attainable_set():
    """ADMIRE's attainable moment set (QCAT data, thesis §10.4)."""
    from ..allocation.attainable_plot import plot_attainable_set
    from ..data import load_admire

    d = load_admire()
    fig = plot_attainable_set(d.B, d.plim[:, 0], d.plim[:, 1], labels=["Cl", "Cm", "Cn"])
    return fig, "ADMIRE (QCAT data): the attainable set of virtual controls B u, umin ≤ u ≤ umax."


def dynamic_allocation_shares():
    """Frequency shares of the dynamic allocation filter of §9.3 (Fig. 9.3)."""
    from ..allocation import dynamic_allocation_filter
    from ..allocation.dynamic_plot import plot_virtual_control_shares
    from ..thesis.ch9 import ACTUATORS, admire_dynamic_example

    ex = admire_dynamic_example()
    filt = dynamic_allocation_filter(ex.B, ex.W1, ex.W2, ex.T, ex.S)
    fig = plot_virtual_control_shares(filt, actuator_names=list(ACTUATORS),
                                      virtual_names=["roll", "pitch", "yaw"])
    return fig, "Dynamic control allocation (§9.3, cf. Fig. 9.3): each actuator's share of each " \
                "virtual control against frequency [rad/s]."


def lq_designs():
    """The three LQ designs of §10.4 flying the manoeuvre without limits (Figs. 10.3-10.5)."""
    from ..lq.plot import plot_closed_loop_responses
    from ..thesis.ch10 import admire_lq_example, maneuver_reference, simulate_maneuver
    from ..thesis.ch10 import lq_designs as designs_of

    ex = admire_lq_example()
    runs = {name: simulate_maneuver(d, ex, limits=False) for name, d in designs_of(ex).items()}
    first = next(iter(runs.values()))
    fig = plot_closed_loop_responses(runs, maneuver_reference(first.t), ex.delta0,
                                     output_names=["α", "β", "p"],
                                     actuator_names=["canard", "right elevon", "left elevon",
                                                     "rudder"])
    return fig, "LQ designs 1-3 of §10.4 (ADMIRE): outputs and actuator positions in the " \
                "manoeuvre without actuator limits."


def flight_scenario(data):
    """A stored ``flightopt simulate --json`` run: states and surface positions against time."""
    from matplotlib.figure import Figure

    runs = data.get("runs", {})
    fig = Figure(figsize=(10, 6), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    for label, run in runs.items():
        t = run.get("t", [])
        for ax, key, unit in ((axes[0, 0], "alpha", "deg"), (axes[0, 1], "beta", "deg"),
                              (axes[1, 0], "p_w", "deg/s")):
            if key in run:
                ax.plot(t, run[key], label=label)
                ax.set_ylabel(f"{key} [{unit}]")
        for name, series in (run.get("surface_position") or {}).items():
            axes[1, 1].plot(t, series, label=f"{label}: {name}" if len(runs) > 1 else name)
    axes[1, 1].set_ylabel("surface position [deg]")
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=7)
    axes[1, 1].legend(fontsize=6, ncol=2)
    status = ", ".join(f"{k}: {v.get('status')}" for k, v in runs.items())
    return fig, (f"Flight-control scenario {data.get('scenario', '')} (ch. 11 FCS on ADMIRE, "
                 f"from the stored simulate results): {status}.")


#: Stored result -> figure drawn from it (when the results hold that source).
RESULT_FIGURES = {"simulate": ("flight-scenario", flight_scenario)}

#: Figure name -> function, in the report's order.
FIGURES = {"allocation-trajectory": allocation_trajectory, "attainable-set": attainable_set,
           "dynamic-allocation": dynamic_allocation_shares, "lq-designs": lq_designs}


def save_figures(assets, names=None, results=None):
    """Draw the figures ``names`` (default all) into ``assets/NAME.png``, and those of
    :data:`RESULT_FIGURES` whose source is in ``results`` (command -> data).

    Returns
    -------
    list of (str, str or None, str)
        (name, file name relative to the report folder or None when it failed, caption or the
        failure's message).
    """
    names = list(FIGURES) if names is None else list(names)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise InvalidValueError(f"figures: unknown {unknown}; known: {', '.join(FIGURES)}")
    assets = Path(assets)
    assets.mkdir(parents=True, exist_ok=True)
    todo = [(name, FIGURES[name], ()) for name in names]
    todo += [(name, draw, (results[cmd],)) for cmd, (name, draw) in RESULT_FIGURES.items()
             if cmd in (results or {})]
    out = []
    for name, draw, args in todo:
        try:
            fig, caption = draw(*args)
        except ImportError as exc:  # matplotlib (or another optional package) missing
            out.append((name, None, f"not drawn: {exc}"))
            continue
        fig.savefig(assets / f"{name}.png", dpi=90)
        out.append((name, f"assets/{name}.png", caption))
    return out
