"""``flightopt simulate NAME``: fly a closed-loop scenario of the ch. 11 FCS."""

import json

import typer

from . import app
from ._common import check_output_file, progress, usage_error

_CMD = "flightopt simulate"


@app.command("simulate")
def simulate_cmd(
    name: str = typer.Argument(None, help="Scenario, e.g. fig11.3 (see --list)."),
    json_out: str = typer.Option(None, "--json", help="Write the runs as JSON (- = stdout)."),
    plot: str = typer.Option(None, "--plot", help="Write the figure to FILE.png."),
    list_names: bool = typer.Option(False, "--list", help="List the scenarios."),
):
    """Fly a thesis scenario (Figs 4.11, 4.12, 9.4-9.8, 11.2-11.7) with flightopt's FCS.

    Exit 0 when every run completed, 1 when a run ended early (left the envelope, ...), 2 on a
    usage error."""
    from ..fcs import scenarios

    if list_names or name is None:
        for n in scenarios.scenario_names():
            print(f"{n:8s} {scenarios.describe(n)}")
        for n, why in scenarios.NOT_REPRODUCIBLE.items():
            print(f"{n:8s} not reproducible: {why}")
        return
    if name not in scenarios.scenario_names():
        usage_error(f"unknown scenario {name!r}; known: {', '.join(scenarios.scenario_names())}",
                    _CMD)
    if plot is not None and not plot.lower().endswith(".png"):
        usage_error(f"--plot {plot}: must end in .png", _CMD)
    check_output_file(json_out, "--json", _CMD)
    check_output_file(plot, "--plot", _CMD)
    with progress(f"simulate {name}", json_out) as update:
        res = scenarios.run_scenario(name, progress=update)
    if plot is not None:
        res.plot().savefig(plot, dpi=110)
    if json_out is not None:
        text = json.dumps(res.to_dict())
        if json_out == "-":
            print(text)
        else:
            with open(json_out, "w") as fh:
                fh.write(text)
    if json_out != "-":
        for label, run in res.runs.items():
            sat = [s for s, v in run.saturation().items() if v["position"] or v["rate"]]
            print(f"{label:18s} {run.status:26s} t_end {run.t[-1]:6.2f} s  allocator "
                  f"non-optimal {run.nonoptimal:4d}  saturated: {', '.join(sat) or '-'}")
    raise typer.Exit(0 if all(r.completed for r in res.runs.values()) else 1)
