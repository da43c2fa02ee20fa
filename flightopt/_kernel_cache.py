"""numba's disk cache for flightopt's kernels, keyed on *every* kernel source, not one file.

numba stamps a cached kernel with its own source file only (modification time and size),
yet links or inlines into it the kernels it calls from other files: after an edit of a
callee's file the caller's cache still held the old code. With the allocation entries, which
call each method's solve through its address (:mod:`flightopt.allocation.compiled._kernels`),
a stale entry could even call a new solve with the old arguments. Here every cached kernel of
the kernel packages (:data:`KERNEL_DIRS`) is stamped with every module of theirs that defines
kernels instead, so an edit of any of them recompiles them all (an edit of a module of plain
Python beside them, none), and an unchanged tree loads them all. The locators
are numba's own (the one for ``NUMBA_CACHE_DIR`` and the one next to the sources), with only
the stamp changed; files outside the kernel packages keep numba's behaviour.
"""

import re
from pathlib import Path

from numba.core import caching

__all__ = ["KERNEL_DIRS", "KERNEL", "kernel_modules", "source_stamp", "install"]  # (importing the module installs them)

_ROOT = Path(__file__).resolve().parent
KERNEL_DIRS = ("allocation/compiled", "aircraft", "fcs")
"""The packages (relative to ``flightopt/``) whose modules define numba kernels."""
KERNEL = re.compile(r"^\s*@(njit|jit)\b|\bnjit\(", re.M)
"""What marks a module that defines kernels (a decorator, or ``njit(...)`` called)."""
_STAMP = []


def kernel_modules():
    """The modules of :data:`KERNEL_DIRS` that define kernels, as paths."""
    return [f for d in KERNEL_DIRS for f in sorted((_ROOT / d).glob("*.py"))
            if KERNEL.search(f.read_text(encoding="utf-8"))]


def source_stamp():
    """``((file, mtime_ns, size), ...)`` of every module of :func:`kernel_modules`, read once
    per process."""
    if not _STAMP:
        _STAMP.append(tuple((f.relative_to(_ROOT).as_posix(), st.st_mtime_ns, st.st_size)
                            for f in kernel_modules() for st in (f.stat(),)))
    return _STAMP[0]


def _ours(py_file):
    try:
        return Path(py_file).resolve().parent.relative_to(_ROOT).as_posix() in KERNEL_DIRS
    except ValueError:
        return False


class _PackageStamp:
    """The stamp of :func:`source_stamp` for the kernel packages' functions; other files are
    left to numba's own locators."""

    def get_source_stamp(self):
        return source_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _ours(py_file):
            return None
        return super().from_function(py_func, py_file)


def _numba_class(name):
    # (numba's public names since 0.61; with a leading underscore before)
    return getattr(caching, name, None) or getattr(caching, "_" + name)


class _UserDirLocator(_PackageStamp, _numba_class("UserProvidedCacheLocator")):
    pass


class _InTreeLocator(_PackageStamp, _numba_class("InTreeCacheLocator")):
    pass


def install():
    """Put the two locators first in numba's list (once): call before any kernel of the
    kernel packages is decorated (numba picks a function's locator then)."""
    classes = _numba_class("CacheImpl")._locator_classes
    if _UserDirLocator not in classes:
        classes[:0] = [_UserDirLocator, _InTreeLocator]


install()
