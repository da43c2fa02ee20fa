"""Figures of the clearance report: envelope heat maps and worst-case time histories
(matplotlib, imported lazily)."""

import math

import numpy as np

from ..exceptions import MissingDependencyError

__all__ = ["heat_map", "history_figure"]


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise MissingDependencyError("the clearance report's figures need matplotlib: "
                                     "pip install 'flightopt[plot]'") from None
    return plt


def heat_map(grid, machs, altitudes, criterion, path):
    """Save a Mach × altitude heat map of a criterion's worst values.

    Parameters
    ----------
    grid : ndarray, shape (len(altitudes), len(machs))
        Worst value per envelope point (NaN: not evaluated).
    machs, altitudes : sequence of float
        Axes (altitude in m).
    criterion : Criterion
    path : path
        PNG file to write.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    masked = np.ma.masked_invalid(np.asarray(grid, dtype=float))
    cmap = "RdYlGn_r" if criterion.sense == "upper" else "RdYlGn"
    im = ax.imshow(masked, origin="lower", aspect="auto", cmap=cmap)
    ax.set_xticks(range(len(machs)), [f"{m:g}" for m in machs])
    ax.set_yticks(range(len(altitudes)), [f"{h:g}" for h in altitudes])
    ax.set_xlabel("Mach")
    ax.set_ylabel("altitude [m]")
    for (i, j), v in np.ndenumerate(np.asarray(grid, dtype=float)):
        if not math.isnan(v):
            ok = v <= criterion.limit if criterion.sense == "upper" else v >= criterion.limit
            ax.text(j, i, f"{v:.3g}" + ("" if ok else " ✗"), ha="center", va="center", fontsize=8)
    ax.set_title(f"{criterion.name}: worst value [{criterion.unit}], limit {criterion.limit:g}",
                 fontsize=9)
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def history_figure(history, path):
    """Save the α, n_z, p and surface histories of a re-simulated case (:func:`.run.simulation_json`)."""
    plt = _pyplot()
    t = np.asarray(history["t"])
    s = history["series"]
    fig, axes = plt.subplots(2, 2, figsize=(8, 5), sharex=True)
    axes[0, 0].plot(t, np.degrees(s["alpha"]))
    axes[0, 0].set_ylabel("α [deg]")
    axes[0, 1].plot(t, s["nz"])
    axes[0, 1].set_ylabel("n_z [g]")
    axes[1, 0].plot(t, np.degrees(s["p"]), label="p")
    axes[1, 0].plot(t, np.degrees(s["q"]), label="q")
    axes[1, 0].plot(t, np.degrees(s["r"]), label="r")
    axes[1, 0].set_ylabel("rates [deg/s]")
    axes[1, 0].legend(fontsize=7)
    for name in ("drc", "dlc", "droe", "drie", "dlie", "dloe", "dr"):
        axes[1, 1].plot(t, np.degrees(s[name]), label=name, lw=0.8)
    axes[1, 1].set_ylabel("surfaces [deg]")
    axes[1, 1].legend(fontsize=6, ncol=2)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    case = history["case"]
    fig.suptitle(f"{case['case_id']}: M {case['mach']:g}, {case['altitude']:g} m, "
                 f"{case['failure']}, {case['manoeuvre']} ({history['status']})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
