"""The one line on stderr before the allocation kernels compile for the first time.

numba caches compiled kernels on disk (``cache=True``, next to the sources or in
``NUMBA_CACHE_DIR``); only a process that finds no cache compiles, once per installation
(``flightopt warmup`` does it ahead of time, with a progress bar).
"""

import os
import sys

__all__ = ["COMPILE_SECONDS", "announce"]

# The first call of one method from a cold cache, 2-core machine (each method is its own
# compilation unit; measured 2026-12-24 10:17 UTC, idle: WLS 15 s, SLS 50 s, MLS 52 s;
# `flightopt warmup`, every kernel: docs/performance.md).
COMPILE_SECONDS = 50
_SAID = []


def _cached(kernel):
    """Whether numba's disk cache holds an index for ``kernel`` (False when unknown)."""
    try:
        return os.path.exists(kernel._cache._cache_file._index_path)
    except AttributeError:
        return False


def announce(*kernels):
    """Print "compiling allocation kernels (once, ~N s)..." on stderr, once per process, if one
    of ``kernels`` is neither compiled in this process nor in the disk cache, and stderr is a
    terminal."""
    if _SAID or all(k.signatures or _cached(k) for k in kernels):
        return
    if not sys.stderr.isatty():  # shown like the CLI's progress bars: on a terminal only
        return
    _SAID.append(True)
    print(f"flightopt: compiling allocation kernels (once, ~{COMPILE_SECONDS} s; "
          "`flightopt warmup` does it ahead of time)...", file=sys.stderr, flush=True)
