"""The disk cache of every flightopt kernel is stamped with all kernel sources
(flightopt._kernel_cache): an edit of a callee's file must not leave a caller's stale code."""

import re
from pathlib import Path

import flightopt
from flightopt import _kernel_cache
from flightopt.aircraft import buildup
from flightopt.allocation.compiled import _entry, _kernels, _wls
from flightopt.fcs import _kernels as fcs_kernels

ROOT = Path(flightopt.__file__).parent
KERNEL = re.compile(r"\b(njit|jit)\b")  # (looser than _kernel_cache.KERNEL: a superset)


def test_every_module_defining_kernels_is_in_the_stamp():
    """Every module of flightopt that names numba's decorators is stamped unless it defines no
    kernel (checked by hand: the list below), and the stamp holds the stamped modules' sizes."""
    named = {p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*.py")
             if KERNEL.search(p.read_text(encoding="utf-8"))}
    stamp = {name: size for name, _, size in _kernel_cache.source_stamp()}
    without_kernels = {"_kernel_cache.py", "cli/warmup.py", "allocation/compiled/_notice.py",
                       "allocation/compiled/__init__.py", "allocation/compiled/warmup.py",
                       "allocation/compiled/solvers.py", "allocation/compiled/trajectory.py"}
    assert named - without_kernels == set(stamp)
    assert {"allocation/compiled/_kernels.py", "aircraft/buildup.py", "fcs/_kernels.py"} <= set(stamp)
    for name, size in stamp.items():
        assert (ROOT / name).stat().st_size == size


def test_kernels_of_every_package_carry_the_package_stamp():
    kernels = (_entry.solve, _kernels.trajectory, *_kernels.SOLVE.values(), _wls.structured_wls,
               fcs_kernels.prepare_kernel, buildup.buildup_kernel)
    for kernel in kernels:
        locator = kernel._cache._impl._locator
        assert locator.get_source_stamp() == _kernel_cache.source_stamp(), kernel
