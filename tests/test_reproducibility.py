"""The compiled kernels give the same bytes whatever CPU numba compiles them for.

numba compiles soccer2d's kernels for the CPU it runs on (``znver3``, ``skylake-avx512``,
...). The results must not depend on it: no kernel may be compiled with ``fastmath``
(which lets LLVM reorder sums and use approximate instructions), and LLVM must not
contract ``a * b + c`` into a fused multiply-add on CPUs that have one (one rounding
instead of two). Then the same seed and actions give the same states with the host's
CPU target and with ``NUMBA_CPU_NAME=generic`` (plain x86-64 / aarch64, no FMA, no AVX).

What these tests do not cover (issue 12, item 5; see the reproducibility notes): the
kernels' calls to the C maths library (``np.cos``, ``np.sin``, ``np.log1p``,
``np.arctan2``) go to the system's libm, whose result may differ by one ulp between
glibc versions and between its FMA and non-FMA variants.
"""

from __future__ import annotations

import importlib
import json
import os
import pkgutil
import subprocess
import sys

import pytest

import soccer2d
from soccer2d import _jit

numba = pytest.importorskip("numba")
pytestmark = pytest.mark.skipif(not _jit.COMPILED, reason="the kernels run interpreted")


def _kernels() -> dict[str, object]:
    """Every numba kernel of the package, by ``module.name``."""
    from numba.core.registry import CPUDispatcher
    found = {}
    for m in pkgutil.walk_packages(soccer2d.__path__, "soccer2d."):
        if m.name.endswith("__main__"):
            continue
        try:
            mod = importlib.import_module(m.name)
        except ImportError:  # an optional extra (gymnasium, pettingzoo, sb3) is not installed
            continue
        for name, v in vars(mod).items():
            if isinstance(v, CPUDispatcher) and v.py_func.__module__ == m.name:
                found[f"{m.name}.{name}"] = v
    return found


def test_no_kernel_is_compiled_with_fastmath():
    kernels = _kernels()
    assert len(kernels) > 30, "expected soccer2d's kernels (physics, bots, actions, ...)"
    fast = [name for name, k in kernels.items() if k.targetoptions.get("fastmath")]
    assert not fast, f"compiled with fastmath (results would depend on the CPU): {fast}"


def test_a_multiply_add_is_rounded_twice():
    # a * b = 1 - 2**-60 exactly, which rounds to 1.0 (the doubles next to 1 are
    # 1 - 2**-53 and 1 + 2**-52), so (a * b) + c = 1.0 - 1.0 = 0.0. A fused
    # multiply-add rounds once: -2**-60. Arguments, not constants, so nothing is folded.
    opts = {k: v for k, v in _kernels()["soccer2d.physics._step_kernel"].targetoptions.items()
            if k not in ("cache", "nopython")}

    def mul_add(a, b, c):
        return a * b + c

    a, b = 1.0 + 2.0**-30, 1.0 - 2.0**-30
    assert mul_add(a, b, -1.0) == 0.0
    assert numba.njit(**opts)(mul_add)(a, b, -1.0) == 0.0


_SCRIPT = r"""
import hashlib, json, sys
import numpy as np
import soccer2d
env = soccer2d.make_vec("full_match", 2, seed=3)
env.reset()
rng = np.random.default_rng(1)
h = hashlib.sha256()
for _ in range(int(sys.argv[1])):
    obs, r, te, tr, info = env.step(rng.integers(0, 19, size=(2, len(env.controlled))))
    for k, v in sorted(env.state.arrays().items()):
        h.update(k.encode() + np.ascontiguousarray(v).tobytes())
    h.update(np.ascontiguousarray(obs).tobytes() + np.ascontiguousarray(r).tobytes())
print(json.dumps({"digest": h.hexdigest(), "goals": int(env.state.score.sum()),
                  "draws": int(env.state.counters.sum())}))
"""


def _run(steps: int, **env_vars: str) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES", "NUMBA_CACHE_DIR",
                        "NUMBA_DISABLE_JIT", "SOCCER2D_NO_JIT")}
    env.update(env_vars)
    out = subprocess.run([sys.executable, "-c", _SCRIPT, str(steps)], env=env, text=True,
                         capture_output=True, timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_host_and_generic_cpu_targets_give_the_same_bytes(tmp_path):
    # The generic build compiles into its own cache folder: numba keeps one machine-code
    # entry per CPU name, and a fresh folder makes sure the generic code is compiled here.
    host = _run(400)
    generic = _run(400, NUMBA_CPU_NAME="generic", NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    assert list((tmp_path / "cache").rglob("*.nbc")), "the generic build did not compile"
    assert host["draws"] > 0, "the random streams never advanced"
    assert host == generic
