"""``flightopt report``: the HTML report (``DIR/index.html`` and ``DIR/assets/``) from stored
JSON results; ``--run-quick`` first computes the cheap ones (the packaged claim suite,
cross-validation on the QCAT samples and every thesis item but those that fly the flight control
system; minutes) into ``DIR/results/``."""

from pathlib import Path

import typer

from . import _common, app

CMD = "flightopt report"

#: Thesis items ``--run-quick`` leaves out: they fly the ch. 11 FCS (minutes, and its kernels
#: compile for several minutes on first use). ``flightopt reproduce --all --json`` has them.
SLOW_ITEMS = ("table9.1",)


def _run_quick(folder, json_out):
    """The packaged claim suite, cross-validation on the QCAT data and the ``reproduce`` items
    (but :data:`SLOW_ITEMS`), written as their commands' ``--json``."""
    from .. import thesis
    from ..allocation.crossval import run_crossval
    from ..verify.suite import run_suite
    from .crossval import crossval_payload
    from .verify import packaged_suite, verify_payload

    folder.mkdir(parents=True, exist_ok=True)
    suite_path = packaged_suite()
    if suite_path is not None:
        with _common.progress("verifying", json_out) as update:
            suite = run_suite([suite_path], base=suite_path.parent,
                              on_start=lambda module, claim, i, n: update(i, n, claim.name))
        _common.write_json(folder / "verify.json", "verify", verify_payload([suite_path], suite))
    with _common.progress("cross-validating", json_out) as update:
        res = run_crossval(progress=update)
    _common.write_json(folder / "crossval.json", "crossval", crossval_payload(res))
    names = [it.name for it in thesis.items() if it.name not in SLOW_ITEMS]
    with _common.progress("reproducing", json_out) as update:
        items = {}
        for i, name in enumerate(names):
            update(i, len(names), name)
            items[name] = thesis.reproduce(name)
    _common.write_json(folder / "reproduce.json", "reproduce",
                       {"items": items, "not_run": list(SLOW_ITEMS)})


@app.command("report")
def report_cmd(
    out: Path = typer.Option(Path("report"), "--out", help="Report folder (refused if it exists "
                             "and is not empty, unless --force)."),
    results: Path = typer.Option(None, "--from", help="Folder of JSON results (verify.json, "
                                 "crossval.json, bench.json, ...)."),
    run_quick: bool = typer.Option(False, "--run-quick", help="First compute the cheap results "
                                   "(verify, crossval on the QCAT data, reproduce --all but "
                                   "table9.1) into DIR/results."),
    force: bool = typer.Option(False, "--force", help="Write into an existing folder."),
    no_figures: bool = typer.Option(False, "--no-figures", help="Skip the plots."),
    json_out: Path = typer.Option(None, "--json", help="Write a summary of the report as JSON "
                                  "('-' = stdout)."),
):
    """Build one offline HTML page of what was proved, cross-validated and reproduced."""
    _common.check_output_dir(out, force, "--out", CMD)
    _common.check_output_file(json_out, "--json", CMD)
    if results is not None and not results.is_dir():
        _common.usage_error(f"--from {results}: no such folder", CMD)
    from ..report import SOURCES, build_report, load_results

    if run_quick:
        _run_quick(out / "results", json_out)
    merged = out / "results" if run_quick else results
    if run_quick and results is not None:  # stored results complete the quick ones
        for f in results.glob("*.json"):
            target = merged / f.name
            if not target.exists():
                target.write_bytes(f.read_bytes())
    index = build_report(out, merged, figures=() if no_figures else None)
    loaded, problems = load_results(merged)
    console = _common.console(json_out)
    console.print(f"report written to {index}")
    shown = {cmd: ("not run" if cmd not in loaded else str(loaded[cmd][0])) for cmd in SOURCES}
    for cmd, where in shown.items():
        console.print(f"  {cmd:10s} {where}")
    for p in problems:
        console.print(f"  [red]{p}[/red]")
    if json_out is not None:
        _common.write_json(json_out, "report", {"index": str(index), "sources": shown,
                                                "problems": problems})
    raise typer.Exit(_common.EXIT_OK)
