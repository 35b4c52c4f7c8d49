"""Compile the simulator's kernels with numba when it is installed.

The kernels are written once, as plain loops over envs and players. With
numba (``pip install "hila-soccer2d[fast]"``) they are compiled to machine code
on first use (and cached next to the source); without it the very same code
runs as ordinary Python, correct but far slower, and a
warning says so once. ``SOCCER2D_NO_JIT=1`` forces the interpreted path.
"""

from __future__ import annotations

import os
import warnings

if os.environ.get("SOCCER2D_NO_JIT", "") not in ("", "0"):
    _numba = None  # run the kernels interpreted (for tests and debugging)
else:
    try:
        import numba as _numba
    except ImportError:  # pragma: no cover - exercised only without numba
        _numba = None

#: Whether the kernels are compiled.
COMPILED = _numba is not None


def jit(fn):
    """``numba.njit(cache=True)`` when numba is importable, else ``fn`` itself."""
    if _numba is None:
        return fn
    return _numba.njit(cache=True, nogil=True)(fn)


if not COMPILED:
    # Interpreted uint64 arithmetic in the random streams wraps on purpose.
    warnings.filterwarnings("ignore", message="overflow encountered in scalar",
                            category=RuntimeWarning, module=r"soccer2d\.rng")
if not COMPILED and "SOCCER2D_NO_JIT" not in os.environ:  # pragma: no cover
    warnings.warn("numba is not installed: soccer2d runs its kernels as plain Python, "
                  "far slower; install it with pip install 'hila-soccer2d[fast]'",
                  RuntimeWarning, stacklevel=2)
