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
KERNEL = re.compile(r"^\s*@(njit|jit)\b|\bnjit\(", re.M)


def test_every_module_defining_kernels_is_in_the_stamp():
    dirs = {p.parent.relative_to(ROOT).as_posix() for p in ROOT.rglob("*.py")
            if KERNEL.search(p.read_text())}
    assert dirs and dirs <= set(_kernel_cache.KERNEL_DIRS)
    stamped = {name for name, _, _ in _kernel_cache.source_stamp()}
    assert stamped == {p.relative_to(ROOT).as_posix() for d in _kernel_cache.KERNEL_DIRS
                       for p in (ROOT / d).glob("*.py")}


def test_kernels_of_every_package_carry_the_package_stamp():
    kernels = (_entry.solve, _kernels.trajectory, *_kernels.SOLVE.values(), _wls.structured_wls,
               fcs_kernels.prepare_kernel, buildup.buildup_kernel)
    for kernel in kernels:
        locator = kernel._cache._impl._locator
        assert locator.get_source_stamp() == _kernel_cache.source_stamp(), kernel
