"""Compile the simulator's kernels with numba when it is installed.

The kernels are written once, as plain loops over envs and players. With
numba (``pip install "hila-soccer2d[fast]"``) they are compiled to machine code
on first use (and cached next to the source); without it the very same code
runs as ordinary Python, correct but far slower, and a
warning says so once. ``SOCCER2D_NO_JIT=1`` forces the interpreted path.

numba's cache checks only the source file of the function it compiled, so a
kernel that calls a kernel of another module (the one-call step of ``env.py``
runs ``physics.py``'s) would keep running the old callee after an edit. So
that editing any rule takes effect, :func:`drop_stale_cache` fingerprints
every source file of the package at import and deletes the package's compiled
cache when the fingerprint changed.
"""

from __future__ import annotations

import hashlib
import os
import warnings
from pathlib import Path

if os.environ.get("SOCCER2D_NO_JIT", "") not in ("", "0"):
    _numba = None  # run the kernels interpreted (for tests and debugging)
else:
    try:
        import numba as _numba
    except ImportError:  # pragma: no cover - exercised only without numba
        _numba = None

#: Whether the kernels are compiled.
COMPILED = _numba is not None
_PACKAGE = Path(__file__).resolve().parent
_STAMP = _PACKAGE / "__pycache__" / "numba-sources.sha256"


def drop_stale_cache(package: Path = _PACKAGE, stamp: Path = _STAMP) -> bool:
    """Delete ``package``'s numba cache files if any of its ``.py`` files changed since the last call.

    The fingerprint (SHA-256 over every ``.py`` file's path and bytes) is kept in
    ``stamp``. Returns True when the cache was dropped. A package that cannot be
    written to (an installed, read-only copy) is left alone.
    """
    h = hashlib.sha256()
    for f in sorted(package.rglob("*.py")):
        h.update(f.relative_to(package).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    digest = h.hexdigest()
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    try:
        for f in package.rglob("__pycache__/*.nb[ic]"):
            f.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        tmp.write_text(digest)
        os.replace(tmp, stamp)
    except OSError:
        return False
    return True


if COMPILED:
    drop_stale_cache()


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
