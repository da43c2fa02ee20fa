"""Plots of FCS runs in the thesis's layout: states on the left, surfaces on the right."""

from ..exceptions import ArgumentTypeError, MissingDependencyError
from ..units import rad2deg

__all__ = ["plot_flight"]

_STYLES = ("-", "--", ":", "-.")


def plot_flight(runs, labels, title=""):
    """One figure with every run of ``runs`` overlaid (solid, dashed, dotted, ...).

    Left column: α (and its command), β, p_w (and its command), q (or γ with its command in
    flight-path mode), n_z at the pilot; right column: canards, elevons, rudder and the
    throttle [deg, deg/s, g].

    Parameters
    ----------
    runs : sequence of FlightResult
    labels : sequence of str
    title : str

    Returns
    -------
    matplotlib.figure.Figure
        Agg canvas; nothing is shown.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover
        raise MissingDependencyError("plotting needs matplotlib: pip install flightopt[plot]") \
            from None
    from .fly import FlightResult  # noqa: PLC0415 - avoids a cycle at import

    for r in runs:
        if not isinstance(r, FlightResult):
            raise ArgumentTypeError(f"runs must hold FlightResult, got {type(r).__name__}")
    fig = Figure(figsize=(11, 9), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax = fig.subplots(5, 2, sharex=True)
    path = any(r.mode == "path" for r in runs)
    left = [("alpha", "α [deg]"), ("beta", "β [deg]"), ("p_w", "p_w [deg/s]"),
            ("gamma", "γ [deg]") if path else ("q", "q [deg/s]"), ("nz_pilot", "n_z,pilot [g]")]
    right = [("canards", ("drc", "dlc")), ("elevons", ("droe", "drie", "dlie", "dloe")),
             ("rudder", ("dr",))]
    for run, lab, ls in zip(runs, labels, _STYLES * 8):
        t = run.t
        for a, (name, ylab) in zip(ax[:, 0], left):
            scale = 1.0 if name == "nz_pilot" else rad2deg(1.0)
            a.plot(t, scale * run[name], ls, color="C0", label=lab or None)
            if name in run.commands:
                a.plot(t, scale * run.commands[name], ls, color="k", lw=0.8)
            a.set_ylabel(ylab)
        for a, (group, names) in zip(ax[:3, 1], right):
            for c, s in enumerate(names):
                a.plot(t, rad2deg(run[s]), ls, color=f"C{c}", label=s if ls == "-" else None)
            a.set_ylabel(f"{group} [deg]")
        ax[3, 1].plot(t, run["throttle"], ls, color="C0")
        ax[3, 1].set_ylabel("throttle [-]")
        ax[4, 1].plot(t, run["V"], ls, color="C0")
        ax[4, 1].set_ylabel("V [m/s]")
    for a in ax.ravel():
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(loc="upper right", fontsize="small", ncol=4)
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    statuses = sorted({r.status for r in runs})
    fig.text(0.01, 0.005, "status: " + ", ".join(statuses), fontsize="small")
    return fig
