"""``flightopt verify``: run the claim suite and report evidence classes.

With no PATHS the claim suite that comes with flightopt is run (the ``verification/`` folder
beside the package); the output says which suite ran. ``--list`` shows the claims, ``-k`` selects
some by name or module. The exit code is 0 only if every claim met its declared evidence class
and every negative claim was falsified (with ``--no-certify`` only the verdicts count, since
nothing is proved).
"""

import dataclasses
import json
from pathlib import Path

import typer
from rich import box
from rich.markup import escape
from rich.table import Table

from . import _common, app

CMD = "flightopt verify"


def packaged_suite():
    """The claim suite shipped with flightopt (``verification/`` beside the package), or None."""
    root = Path(__file__).resolve().parents[2] / "verification"
    return root if root.is_dir() else None


def _resolve_paths(paths):
    """The claim files and folders to run, checked before any work (exit 2 when unusable)."""
    if not paths:
        suite = packaged_suite()
        if suite is None:
            _common.usage_error("no claim suite found beside the installed package: pass claim "
                                "modules or folders (PATHS), or install flightopt from a checkout "
                                "(pip install -e .)", CMD)
        return [suite]
    for p in paths:
        if not p.exists():
            _common.usage_error(f"{p}: no such file or folder", CMD)
        if p.is_file() and p.suffix != ".py":
            _common.usage_error(f"{p}: a claim module is a .py file (or pass a folder)", CMD)
    return list(paths)


def _selector(patterns):
    """``select(module, claim)`` for ``-k``: a case-insensitive substring of the claim's name or
    of its module's file stem, any of the patterns."""
    if not patterns:
        return None
    pats = [p.lower() for p in patterns]

    def select(module, claim):
        hay = (claim.name.lower(), Path(module).stem.lower())
        return any(p in h for p in pats for h in hay)

    return select


def _list_claims(paths, select):
    """(module, claim) pairs of the suite without running them."""
    from ..verify.suite import discover, load_claims

    out = []
    for f in discover(paths):
        try:
            out += [(str(f), c) for c in load_claims(f)]
        except Exception as exc:  # a broken module is reported, not a traceback
            out.append((str(f), f"cannot load: {type(exc).__name__}: {exc}"))
    return [(m, c) for m, c in out if isinstance(c, str) or select is None or select(m, c)]


@app.command("verify")
def verify_cmd(
    paths: list[Path] = typer.Argument(None, help="Claim modules or folders "
                                       "(default: the suite that comes with flightopt)."),
    report: Path = typer.Option(None, "--report", help="Write a Markdown report here."),
    json_out: Path = typer.Option(None, "--json", help="Write the results as JSON here "
                                  "('-' = stdout)."),
    no_certify: bool = typer.Option(False, "--no-certify",
                                    help="Falsification only: no interval/ball proofs."),
    seed: int = typer.Option(0, "--seed", help="Seed of the falsification sampling (>= 0)."),
    patterns: list[str] = typer.Option(None, "-k", help="Run only claims whose name or module "
                                       "contains this text (case-insensitive; repeatable, OR'd)."),
    list_only: bool = typer.Option(False, "--list", help="List the claims (name, module, "
                                   "expected evidence) and exit."),
):
    """Falsify and certify the Lyapunov, cost and gain claims of the verification suite."""
    if seed < 0:
        _common.usage_error(f"--seed {seed}: must be >= 0", CMD)
    _common.check_output_file(report, "--report", CMD)
    _common.check_output_file(json_out, "--json", CMD)
    paths = _resolve_paths(paths)
    select = _selector(patterns)
    out = _common.console(json_out)
    base = paths[0].parent if len(paths) == 1 and paths[0].is_dir() else Path.cwd()
    if list_only:
        listed = _list_claims(paths, select)
        if patterns and not any(not isinstance(c, str) for _, c in listed):
            _common.usage_error(f"-k {' -k '.join(patterns)}: no claim matches", CMD)
        for module, c in listed:
            rel = _relative(module, base)
            print(f"{c}  ({rel})" if isinstance(c, str) else f"{c.name} | {rel} | {c.expect}")
        raise typer.Exit(0)
    if patterns and not _list_claims(paths, select):
        _common.usage_error(f"-k {' -k '.join(patterns)}: no claim matches", CMD)
    from ..verify.suite import run_suite

    out.print(f"suite: {', '.join(str(p) for p in paths)}")
    with _common.progress("loading claims", json_out) as update:
        suite = run_suite(paths, certify=not no_certify, seed=seed, base=base, select=select,
                          on_start=lambda module, claim, i, n: update(i, n, claim.name))
    if patterns and not suite.entries and not suite.errors:
        _common.usage_error(f"-k {' -k '.join(patterns)}: no claim matches", CMD)
    _print_table(out, suite, not no_certify)
    if report:
        report.write_text(_readable(suite).to_markdown(), encoding="utf-8")
    if json_out:
        _common.write_json(json_out, "verify", verify_payload(paths, suite))
    failed = [e for e in suite.entries if not e.passed(not no_certify)]
    verdict = "[green]PASSED[/green]" if suite.passed else "[red]FAILED[/red]"
    what = ("had the expected verdict (falsification only, nothing proved)" if no_certify
            else "met their expected evidence")
    out.print(f"{verdict}: {len(suite.entries) - len(failed)}/{len(suite.entries)} claims "
              f"{what} in {suite.seconds:.1f} s")
    raise typer.Exit(_common.EXIT_OK if suite.passed else _common.EXIT_FAILED)


def verify_payload(paths, suite):
    """The JSON object of ``verify --json``."""
    return {"suite": [str(p) for p in paths], **json.loads(suite.to_json())}


def _readable(suite):
    """The suite with every statement (parts included) in the thesis's symbols instead of
    CasADi's printed expressions, for the Markdown report."""
    from ..report.formula import statement_text
    from ..verify.suite import SuiteEntry

    def fix(result):
        return dataclasses.replace(result, statement=statement_text(result.statement),
                                   parts=tuple(fix(p) for p in result.parts))

    return dataclasses.replace(suite, entries=tuple(SuiteEntry(e.module, fix(e.result))
                                                    for e in suite.entries))


def _relative(module, base):
    try:
        return str(Path(module).resolve().relative_to(Path(base).resolve()))
    except ValueError:
        return str(module)


def _print_table(out, suite, certify):
    """One compact row per claim, readable at 80 columns: the evidence column names the
    expected class only where the evidence differs from it; scopes are in ``--report``."""
    table = Table(title="flightopt verify", title_justify="left", box=box.SIMPLE_HEAD,
                  pad_edge=False, padding=(0, 1, 0, 0))
    table.add_column("ok", no_wrap=True)
    table.add_column("evidence", no_wrap=True)
    table.add_column("t [s]", no_wrap=True, justify="right")
    table.add_column("claim", overflow="fold")
    for e in suite.entries:
        r = e.result
        ok = e.passed(certify)
        evidence = r.grade if r.grade == (r.expect or r.grade) else f"{r.grade} (want {r.expect})"
        table.add_row("[green]yes[/green]" if ok else "[red]NO[/red]", evidence,
                      f"{r.seconds:.2f}", escape(r.name))
    out.print(table)
    for e in suite.entries:
        if e.result.counterexample:
            ce = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                           for k, v in e.result.counterexample.items())
            out.print(f"[yellow]counterexample[/yellow] {escape(e.result.name)}: {escape(ce)}")
    for module, msg in suite.errors:
        out.print(f"[red]error[/red] {escape(module)}: {escape(msg)}")
    for e in suite.entries:
        if not e.passed(certify):
            out.print(f"[red]not met:[/red] {escape(e.result.name)}: {escape(e.result.details)}")
