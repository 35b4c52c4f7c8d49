"""A counter-based random stream per env, vectorized over a batch.

Each env of a batch owns a 64-bit key, drawn from the ``numpy.random.Generator``
that ``reset(seed=...)`` creates (Gymnasium's convention), and a draw counter.
Draw ``k`` of call ``c`` of env ``i`` is a pure function of ``(key_i, c, k)``
(the splitmix64 finaliser, Steele, Lea & Flood 2014), so:

* env ``i`` of a batch produces exactly the numbers that a single env with the
  same key produces, whatever the other envs do; and
* drawing for a whole batch needs no Python loop over envs.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_ONE = np.uint64(1)
_INV53 = 1.0 / 9007199254740992.0  # 2**-53


@jit
def splitmix64(x: np.uint64) -> np.uint64:
    """The splitmix64 finaliser of one uint64 (wrapping arithmetic)."""
    z = x + _GOLDEN
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@jit
def stream_base(key: np.uint64, counter: np.uint64) -> np.uint64:
    """The base of one call's draws."""
    return splitmix64(key ^ splitmix64(counter))


@jit
def draw(base: np.uint64, k: int) -> float:
    """Uniform number ``k`` (0, 1, ...) in [0, 1) of the call with ``base``."""
    z = splitmix64(base + np.uint64(k + 1) * _GOLDEN)
    return float(z >> _S11) * _INV53


@jit
def uniform(keys: np.ndarray, counters: np.ndarray, n: int) -> np.ndarray:
    """Draw ``n`` uniforms in [0, 1) per env and advance each counter by one.

    Parameters
    ----------
    keys, counters : uint64 arrays of shape (B,)
        The streams; ``counters`` is incremented in place.
    n : int
        Numbers per env.

    Returns
    -------
    float64 array of shape (B, n)
    """
    B = keys.shape[0]
    out = np.empty((B, n))
    for b in range(B):
        base = stream_base(keys[b], counters[b])
        counters[b] += _ONE
        for k in range(n):
            out[b, k] = draw(base, k)
    return out


@jit
def normal_from_uniform(u1: float, u2: float) -> float:
    """A standard normal deviate from two uniforms (Box-Muller)."""
    return np.sqrt(-2.0 * np.log1p(-u1)) * np.cos(2.0 * np.pi * u2)


def keys_from_seeds(seeds) -> np.ndarray:
    """One uint64 key per seed, drawn from ``numpy.random.default_rng(seed)``."""
    return np.array(
        [np.random.default_rng(int(s)).integers(0, 2**63, dtype=np.uint64) for s in seeds],
        dtype=np.uint64,
    )


def keys_from_generator(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` uint64 keys drawn from a Generator."""
    return rng.integers(0, 2**63, size=n, dtype=np.uint64)
