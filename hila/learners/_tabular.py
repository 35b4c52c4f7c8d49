"""Input checks and small array helpers shared by the tabular learners (private).

Every check raises ``TypeError`` or ``ValueError`` with a message that says
what is allowed; nothing is clipped or dropped.
"""

from __future__ import annotations

import math

import numpy as np

_REAL = (int, float, np.integer, np.floating)


def check_rng(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            "rng must be a numpy.random.Generator (e.g. np.random.default_rng(seed)), "
            f"got {type(rng).__name__}"
        )
    return rng


def check_count(name: str, value: object, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer >= {minimum}, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def check_real(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, _REAL):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def check_step_size(name: str, value: object) -> float:
    """A step size (learning rate) in (0, 1]."""
    if isinstance(value, bool) or not isinstance(value, _REAL):
        raise TypeError(f"{name} must be a real number in (0, 1], got {type(value).__name__}")
    if not 0.0 < value <= 1.0:  # also rejects NaN
        raise ValueError(f"{name} must be in (0, 1], got {value}")
    return float(value)


def check_unit(name: str, value: object) -> float:
    """A probability or discount in [0, 1]."""
    if isinstance(value, bool) or not isinstance(value, _REAL):
        raise TypeError(f"{name} must be a real number in [0, 1], got {type(value).__name__}")
    if not 0.0 <= value <= 1.0:  # also rejects NaN
        raise ValueError(f"{name} must be in [0, 1], got {value}")
    return float(value)


def check_table(name: str, table: object, ndim: int) -> np.ndarray:
    if not isinstance(table, np.ndarray):
        raise TypeError(f"{name} must be a numpy.ndarray, got {type(table).__name__}")
    if table.ndim != ndim or table.dtype.kind != "f":
        raise ValueError(
            f"{name} must be a floating-point array with {ndim} dimensions, "
            f"got dtype {table.dtype} and shape {table.shape}"
        )
    if not table.flags.writeable:
        raise ValueError(f"{name} must be writeable (it is updated in place)")
    return table


def is_index(x: object, upper: int) -> bool:
    """True for a plain Python int in [0, upper); raise for a plain int outside it."""
    if type(x) is int:
        if 0 <= x < upper:
            return True
        raise ValueError(f"index {x} out of range: allowed 0 <= index < {upper}")
    return False


def is_plain_done(done: object) -> bool:
    return done is True or done is False or (type(done) is int and (done == 0 or done == 1))


def index_batch(name: str, x: object, upper: int) -> np.ndarray:
    """Integer indices of shape () or (B,) in [0, upper) -> int64 array."""
    arr = np.asarray(x)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name} must hold integers, got dtype {arr.dtype}")
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array (B,), got shape {arr.shape}")
    if arr.size and (arr.min() < 0 or arr.max() >= upper):
        raise ValueError(f"{name} out of range: allowed 0 <= {name} < {upper}")
    return arr.astype(np.int64, copy=False)


def common_shape(**arrays: np.ndarray) -> tuple[int, ...]:
    shapes = {name: arr.shape for name, arr in arrays.items()}
    first = next(iter(shapes.values()))
    if any(shape != first for shape in shapes.values()):
        raise ValueError(f"index arrays must all have the same shape (B,), got {shapes}")
    return first


def reward_batch(name: str, r: object, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(r)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be real numbers (not bool), got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    if arr.shape != shape:
        if arr.ndim != 0:
            raise ValueError(f"{name} must be a scalar or have shape {shape}, got {arr.shape}")
        arr = np.broadcast_to(arr, shape)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return arr


def done_batch(done: object, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(done)
    if arr.dtype.kind == "b":
        pass
    elif arr.dtype.kind in "iu" and ((arr == 0) | (arr == 1)).all():
        arr = arr.astype(bool)
    else:
        raise ValueError("done must be bool (or integers 0/1)")
    if arr.shape != shape:
        if arr.ndim != 0:
            raise ValueError(f"done must be a scalar or have shape {shape}, got {arr.shape}")
        arr = np.broadcast_to(arr, shape)
    return arr


def check_reward(r: object, name: str = "reward") -> float:
    """A plain finite reward (fast path)."""
    t = type(r)
    if (t is float or t is int) and math.isfinite(r):
        return r  # type: ignore[return-value]
    return check_real(name, r)


def row_max(table: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``table[rows].max(axis=1)`` for a 2-D table, shape (B,).

    For few columns a loop of elementwise maxima over the gathered columns is
    several times faster than numpy's reduction along a short last axis; the
    result is identical.
    """
    gathered = table[rows]
    if gathered.shape[1] > 16:
        return gathered.max(axis=1)
    out = gathered[:, 0].copy()
    for j in range(1, gathered.shape[1]):
        np.maximum(out, gathered[:, j], out=out)
    return out


def state_rows(table: np.ndarray, state: object) -> np.ndarray:
    """``table[state]`` for a validated state index: shape (A,) for a scalar, (B, A) for (B,)."""
    n_states = table.shape[0]
    if is_index(state, n_states):
        return table[state]
    return table[index_batch("state", state, n_states)]


def add_at_pairs(table: np.ndarray, s: np.ndarray, a: np.ndarray, values: np.ndarray) -> None:
    """``table[s, a] += values`` with duplicates of ``(s, a)`` accumulated (``np.add.at``).

    On a C-contiguous table the flat index ``s * A + a`` is used, which makes
    ``np.add.at`` several times faster than the index pair.
    """
    values = np.asarray(values).astype(table.dtype, copy=False)
    if table.flags.c_contiguous:
        np.add.at(table.reshape(-1), s * table.shape[1] + a, values)
    else:
        np.add.at(table, (s, a), values)
