"""Numbers read off a learning curve and an evaluation, as the coordination paper reports them.

A *curve* is what a run records: ``curve_t`` (timesteps, increasing) and ``curve_reward``
(the mean scoring return of the training episodes that ended in the window
``(curve_t[i-1], curve_t[i]]``; ``None`` where no episode ended there). The paper's
curves are Stable Baselines' running episode means; ours are window means, and the
metrics below smooth them once more:

``smooth(values, k)``
    Trailing mean over the last ``k`` curve points that are not ``None`` (fewer at the
    start). With ``curve_points`` windows over ``T`` timesteps this averages the episodes
    of the last ``k * T / curve_points`` timesteps.
``time_to(t, values, threshold, k)``
    First ``t`` where the smoothed curve is ``>= threshold`` ("we do not reach a winning
    (0.5) result until about 800k timesteps"); ``None`` if never.
``peak(t, values, k)``
    Highest smoothed value and its ``t``.
``last_window(t, values, fraction)``
    Final level (mean) and stability (population std) of the raw curve over the last
    ``fraction`` of training (at least one point).
``stabilization_time(t, values, k, tol, fraction)``
    First ``t`` from which the smoothed curve stays within ``tol`` of the final level to the
    end ("took a long time to stabilize or did not stabilize").
``curve_metrics(t, values, ..., start)``
    All of these, over the points with ``t >= start`` only. A window that ends before the
    first full-length episode could end (``start = time_limit * n_envs``) holds only the
    episodes that ended early (goals, ball out), a biased sample; the experiment skips
    those points (the paper read its curves "when excluding an initial spike").
``eval_table(returns)``
    Mean, population std, max, min of evaluation returns (the paper's Tables 2-5; ddof=0
    reproduces their std from their means).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "as_curve",
    "curve_metrics",
    "eval_table",
    "last_window",
    "mean_curve",
    "peak",
    "smooth",
    "stabilization_time",
    "time_to",
]


def as_curve(t: Sequence[int], values: Sequence[float | None]) -> tuple[np.ndarray, np.ndarray]:
    """Check a curve; return ``t`` (int64) and ``values`` (float64, ``None`` -> NaN).

    Raises
    ------
    ValueError
        When the lengths differ, the curve is empty or ``t`` does not increase strictly.
    """
    t_arr = np.asarray(t, dtype=np.int64)
    v = np.array([np.nan if x is None else float(x) for x in values], dtype=np.float64)
    if t_arr.ndim != 1 or t_arr.shape != v.shape:
        raise ValueError(f"curve_t and curve_reward must be 1-D of the same length, got "
                         f"{t_arr.shape} and {v.shape}")
    if t_arr.size == 0:
        raise ValueError("a curve needs at least one point")
    if np.any(np.diff(t_arr) <= 0):
        raise ValueError("curve_t must increase strictly")
    return t_arr, v


def _check_k(k: int) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"smoothing window k must be an integer >= 1 (curve points), got {k!r}")
    return int(k)


def smooth(values: Sequence[float | None], k: int) -> np.ndarray:
    """Trailing mean over the last ``k`` points that are not None/NaN (NaN until the first one)."""
    k = _check_k(k)
    v = np.array([np.nan if x is None else float(x) for x in values], dtype=np.float64)
    out = np.full(v.shape, np.nan)
    for i in range(v.size):
        window = v[max(0, i - k + 1): i + 1]
        window = window[np.isfinite(window)]
        if window.size:
            out[i] = window.mean()
    return out


def time_to(t: Sequence[int], values: Sequence[float | None], threshold: float = 0.5,
            k: int = 3) -> int | None:
    """First timestep where the ``k``-point trailing mean reaches ``threshold``, else None."""
    t_arr, v = as_curve(t, values)
    s = smooth(v, k)
    hit = np.flatnonzero(np.isfinite(s) & (s >= threshold))
    return int(t_arr[hit[0]]) if hit.size else None


def peak(t: Sequence[int], values: Sequence[float | None], k: int = 3) -> tuple[float | None, int | None]:
    """(highest smoothed value, its timestep); (None, None) for a curve without data."""
    t_arr, v = as_curve(t, values)
    s = smooth(v, k)
    if not np.isfinite(s).any():
        return None, None
    i = int(np.nanargmax(s))
    return float(s[i]), int(t_arr[i])


def _tail(v: np.ndarray, fraction: float) -> np.ndarray:
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"fraction must be in (0, 1], got {fraction!r}")
    n = max(1, round(fraction * v.size))
    return v[-n:]


def last_window(t: Sequence[int], values: Sequence[float | None],
                fraction: float = 0.2) -> tuple[float | None, float | None]:
    """(final level = mean, stability = population std) of the raw curve's last ``fraction``."""
    _, v = as_curve(t, values)
    tail = _tail(v, fraction)
    tail = tail[np.isfinite(tail)]
    if not tail.size:
        return None, None
    return float(tail.mean()), float(tail.std())


def stabilization_time(t: Sequence[int], values: Sequence[float | None], k: int = 3,
                       tol: float = 0.1, fraction: float = 0.2) -> int | None:
    """First timestep from which the smoothed curve stays within ``tol`` of the final level.

    The final level is :func:`last_window`'s mean. ``None`` for a curve without data or
    one whose smoothed value at the end is more than ``tol`` from that level (it did not
    stabilize). A curve that keeps moving stabilizes only at its last points.
    """
    t_arr, v = as_curve(t, values)
    final, _ = last_window(t_arr, v, fraction)
    if final is None:
        return None
    s = smooth(v, k)
    outside = ~(np.isfinite(s) & (np.abs(s - final) <= tol))
    if outside[-1]:
        return None  # still more than tol away from its final level at the end: not stable
    bad = np.flatnonzero(outside)
    return int(t_arr[bad[-1] + 1]) if bad.size else int(t_arr[0])


def eval_table(returns: Sequence[float]) -> dict:
    """``{"episodes", "mean", "std", "max", "min"}`` of evaluation returns (population std)."""
    r = np.asarray(returns, dtype=np.float64)
    if r.ndim != 1 or r.size == 0:
        raise ValueError(f"returns must be a non-empty 1-D sequence, got shape {r.shape}")
    if not np.isfinite(r).all():
        raise ValueError("returns must be finite")
    return {"episodes": int(r.size), "mean": float(r.mean()), "std": float(r.std()),
            "max": float(r.max()), "min": float(r.min())}


def mean_curve(curves: Sequence[Sequence[float | None]]) -> tuple[np.ndarray, np.ndarray]:
    """Mean and population std over seeds at each point (NaN-aware; NaN where no seed has data)."""
    arr = np.array([[np.nan if x is None else float(x) for x in c] for c in curves], dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise ValueError("curves must be a non-empty list of equally long curves")
    mean = np.full(arr.shape[1], np.nan)
    std = np.full(arr.shape[1], np.nan)
    for j in range(arr.shape[1]):
        col = arr[:, j][np.isfinite(arr[:, j])]
        if col.size:
            mean[j], std[j] = col.mean(), col.std()
    return mean, std


def curve_metrics(t: Sequence[int], values: Sequence[float | None], *, k: int = 3,
                  threshold: float = 0.5, fraction: float = 0.2, tol: float = 0.1,
                  start: int = 0) -> dict:
    """All of the above for the points of one curve with ``t >= start``, JSON-able.

    Undefined values are None; so is everything when no point has ``t >= start``.
    """
    t_arr, v = as_curve(t, values)
    keep = t_arr >= start
    if not keep.any():
        return {"time_to_threshold": None, "peak": None, "peak_t": None, "final": None,
                "last_std": None, "stabilization_t": None}
    t, values = t_arr[keep], v[keep]
    p, p_t = peak(t, values, k)
    final, std = last_window(t, values, fraction)
    return {"time_to_threshold": time_to(t, values, threshold, k), "peak": p, "peak_t": p_t,
            "final": final, "last_std": std,
            "stabilization_t": stabilization_time(t, values, k, tol, fraction)}
