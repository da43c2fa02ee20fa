"""Discover and run claim modules (``verification/**/*.py``) and report on them.

The module format is documented in ``verification/README.md``: a module defines ``CLAIMS`` (a
list of :class:`~.claims.Claim`) or a function ``claims()`` returning one. Modules below a folder
named ``negative`` may only contain claims expected to be falsified.
"""

import importlib.util
import json
import os
import platform
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import InvalidValueError
from .claims import Claim
from .results import ClaimResult


@dataclass(frozen=True)
class SuiteEntry:
    """One claim's result and the module it came from."""

    module: str
    result: ClaimResult

    def passed(self, certify=True):
        """Whether the claim met its expectation (without certification: only its verdict)."""
        if certify:
            return self.result.meets_expectation
        if self.result.expect == "falsified":
            return self.result.evidence == "falsified"
        return self.result.holds


@dataclass(frozen=True)
class SuiteResult:
    """Results of a suite run.

    Attributes
    ----------
    entries : tuple of SuiteEntry
    errors : tuple of (str, str)
        (module path, message) for modules that failed to load or broke the format.
    settings : dict
    environment : dict
        Versions and machine.
    seconds : float
    """

    entries: tuple
    errors: tuple
    settings: dict = field(default_factory=dict)
    environment: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def passed(self):
        """True if no module failed and every claim met its expectation."""
        certify = self.settings.get("certify", True)
        return not self.errors and bool(self.entries) and all(e.passed(certify)
                                                              for e in self.entries)

    def to_markdown(self):
        """The report: summary table, every result, settings, versions and machine."""
        certify = self.settings.get("certify", True)
        n_ok = sum(e.passed(certify) for e in self.entries)
        lines = ["# flightopt verify report", "",
                 f"**{'PASSED' if self.passed else 'FAILED'}**: {n_ok}/{len(self.entries)} claims "
                 f"met their expected evidence, {len(self.errors)} module errors, "
                 f"{self.seconds:.2f} s in all.", "",
                 "| claim | module | expected | evidence | grade | ok | scope | time (s) |",
                 "|---|---|---|---|---|---|---|---|"]
        for e in self.entries:
            r = e.result
            lines.append(f"| {r.name} | {e.module} | {r.expect} | {r.evidence} | {r.grade} | "
                         f"{'yes' if e.passed(certify) else '**no**'} | {r.scope.describe()} | "
                         f"{r.seconds:.3f} |")
        if self.errors:
            lines += ["", "## Module errors", ""]
            lines += [f"- `{p}`: {m}" for p, m in self.errors]
        lines += ["", "## Results", ""]
        for e in self.entries:
            lines += [e.result.report(), ""]
        lines += ["## Settings", ""] + [f"- {k}: {v}" for k, v in self.settings.items()]
        lines += ["", "## Environment", ""] + [f"- {k}: {v}" for k, v in self.environment.items()]
        return "\n".join(lines) + "\n"

    def to_json(self):
        """JSON text of the whole run."""
        return json.dumps({
            "passed": self.passed, "seconds": self.seconds, "settings": self.settings,
            "environment": self.environment,
            "errors": [{"module": p, "message": m} for p, m in self.errors],
            "claims": [{"module": e.module, "passed": e.passed(self.settings.get("certify", True)),
                        **e.result.to_dict()} for e in self.entries],
        }, indent=1, default=float)


def environment():
    """Versions of the numerical stack and a description of the machine."""
    import casadi
    import numpy

    env = {"python": sys.version.split()[0], "platform": platform.platform(),
           "machine": platform.machine(), "processor": platform.processor() or "unknown",
           "cpus": os.cpu_count(), "casadi": casadi.__version__, "numpy": numpy.__version__}
    for mod in ("flint", "sympy", "z3", "scipy"):
        try:
            m = __import__(mod)
            env[mod] = getattr(m, "__version__", None) or m.get_version_string()
        except (ImportError, AttributeError):
            env[mod] = "not installed"
    from .. import __version__

    env["flightopt"] = __version__
    return env


def discover(paths):
    """Claim-module files under ``paths`` (files or folders), sorted; ``_*.py`` skipped."""
    files = []
    for p in paths:
        p = Path(p)
        if p.is_dir():
            files += [f for f in p.rglob("*.py") if not f.name.startswith("_")]
        elif p.is_file() and p.suffix == ".py":
            files.append(p)
        else:
            raise InvalidValueError(f"paths: {str(p)!r} is neither a folder nor a .py file")
    return sorted(set(files))


def load_claims(path):
    """Import a claim module from its file and return its claims (list of Claim)."""
    path = Path(path).resolve()
    name = "flightopt_claims_" + "_".join(path.with_suffix("").parts[-3:]).replace("-", "_")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    # helper modules (``_*.py``) of the module's folder and its parent are importable
    extra = [str(path.parent), str(path.parent.parent)]
    sys.path[:0] = extra
    try:
        spec.loader.exec_module(module)
    finally:
        for e in extra:
            sys.path.remove(e)
    if hasattr(module, "claims") and callable(module.claims):
        claims = module.claims()
    elif hasattr(module, "CLAIMS"):
        claims = module.CLAIMS
    else:
        raise InvalidValueError("the module defines neither CLAIMS nor claims()")
    claims = list(claims)
    for c in claims:
        if not isinstance(c, Claim):
            raise InvalidValueError(f"CLAIMS holds {type(c).__name__}, not a flightopt.verify Claim")
    if "negative" in path.parts:
        wrong = [c.name for c in claims if c.expect != "falsified"]
        if wrong:
            raise InvalidValueError(f"claims in negative/ must expect 'falsified': {wrong}")
    return claims


def run_suite(paths, certify=True, seed=0, on_start=None, on_result=None, base=None, select=None):
    """Run every claim of the modules under ``paths``.

    Parameters
    ----------
    paths : sequence of str or Path
    certify : bool
        False: falsification only (every surviving claim gets evidence "sampled").
    seed : int
        Seed of the falsification sampling.
    on_start, on_result : callable, optional
        ``on_start(module, claim, index, total)`` and ``on_result(module, result)`` for progress.
    base : Path, optional
        Module names in the report are relative to it (default: current directory).
    select : callable, optional
        ``select(module, claim) -> bool``: run only the claims it accepts (``flightopt verify -k``).
    """
    t0 = time.perf_counter()
    base = Path(base or Path.cwd()).resolve()
    errors, todo = [], []
    for f in discover(paths):
        try:
            rel = str(f.resolve().relative_to(base))
        except ValueError:
            rel = str(f)
        try:
            todo += [(rel, c) for c in load_claims(f)]
        except Exception as exc:  # a broken module must not stop the suite
            errors.append((rel, f"{type(exc).__name__}: {exc}"))
    if select is not None:
        todo = [(rel, c) for rel, c in todo if select(rel, c)]
    seen = {}
    for rel, c in todo:
        if c.name in seen:
            errors.append((rel, f"claim name {c.name!r} is also used in {seen[c.name]}"))
        seen.setdefault(c.name, rel)
    entries = []
    for i, (rel, c) in enumerate(todo):
        if on_start:
            on_start(rel, c, i, len(todo))
        try:
            res = c.run(certify=certify, seed=seed)
        except Exception as exc:
            errors.append((rel, f"{c.name}: {type(exc).__name__}: {exc}"))
            continue
        entries.append(SuiteEntry(rel, res))
        if on_result:
            on_result(rel, res)
    return SuiteResult(tuple(entries), tuple(errors), {"certify": certify, "seed": seed,
                                                       "paths": [str(p) for p in paths]},
                       environment(), time.perf_counter() - t0)
