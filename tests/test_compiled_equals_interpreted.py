"""The kernels are written once: interpreted (SOCCER2D_NO_JIT=1) they give the numba results."""

import json
import os
import subprocess
import sys

import numpy as np

SCRIPT = r"""
import json, numpy as np, soccer2d
from soccer2d import _jit
env = soccer2d.make_vec("academy_3_vs_1", 3, seed=4, obs="simple")
obs, _ = env.reset()
rng = np.random.default_rng(0)
total = 0.0
for _ in range(60):
    obs, r, te, tr, info = env.step(rng.integers(0, 19, size=(3, 3)))
    total += float(r.sum())
print(json.dumps({"compiled": _jit.COMPILED, "pos": env.state.pos.tolist(),
                  "ball": env.state.ball_pos.tolist(), "obs": obs.tolist(),
                  "owner": env.state.ball_owner.tolist(), "counters": env.state.counters.tolist(),
                  "total": total}))
"""


def run(no_jit: bool) -> dict:
    env = dict(os.environ)
    env.pop("SOCCER2D_NO_JIT", None)
    if no_jit:
        env["SOCCER2D_NO_JIT"] = "1"
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True,
                         timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_interpreted_kernels_match_compiled():
    a, b = run(False), run(True)
    assert a["compiled"] and not b["compiled"]
    assert a["owner"] == b["owner"] and a["counters"] == b["counters"]
    np.testing.assert_allclose(a["pos"], b["pos"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a["ball"], b["ball"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a["obs"], b["obs"], rtol=0, atol=1e-6)
    assert a["total"] == b["total"]


def test_a_changed_source_drops_the_compiled_cache(tmp_path):
    # numba checks only the compiled function's own file; the fingerprint of every source
    # makes an edit of a callee in another module drop the stale machine code.
    from soccer2d._jit import drop_stale_cache
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "physics.py").write_text("X = 1\n")
    stamp = pkg / "__pycache__" / "stamp"

    def cache_files():
        for name in ("env.kernel-1.py311.nbi", "env.kernel-1.py311.1.nbc"):
            (pkg / "__pycache__" / name).write_bytes(b"machine code")
        return sorted(p.name for p in (pkg / "__pycache__").glob("*.nb?"))

    assert len(cache_files()) == 2
    assert drop_stale_cache(pkg, stamp) is True and not list(pkg.glob("__pycache__/*.nb?"))
    assert len(cache_files()) == 2
    assert drop_stale_cache(pkg, stamp) is False and len(list(pkg.glob("__pycache__/*.nb?"))) == 2
    (pkg / "physics.py").write_text("X = 2\n")  # an edited rule
    assert drop_stale_cache(pkg, stamp) is True and not list(pkg.glob("__pycache__/*.nb?"))
