"""Training curves and the 200-episode evaluation of a PPO team (see :mod:`hila.coordination.ppo`)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["curve_times", "window_means", "evaluate_ppo_team"]


def curve_times(total: int, points: int) -> np.ndarray:
    """``points`` window ends ``round(total * k / points)``, k = 1..points, int64 (points,)."""
    return np.rint(total * np.arange(1, points + 1) / points).astype(np.int64)


def window_means(frames: np.ndarray, values: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Mean of ``values`` over the episodes whose end ``frames`` lies in each window ``(ends[k-1], ends[k]]``.

    The first window starts at 0. A window in which no episode ended is NaN
    (nothing was measured there). float64 (len(ends),).
    """
    frames, values = np.asarray(frames), np.asarray(values, dtype=np.float64)
    k = np.searchsorted(ends, frames, side="left")         # window of each episode
    inside = k < ends.size
    sums = np.bincount(k[inside], weights=values[inside], minlength=ends.size)
    counts = np.bincount(k[inside], minlength=ends.size)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def evaluate_ppo_team(team: Any, episodes: int, seed: int, batch_size: int = 100) -> np.ndarray:
    """Scoring returns of ``episodes`` episodes of the whole team, greedy policies.

    Episode ``e`` is the first episode of the soccer env seeded ``seed + e``
    (batches of ``batch_size`` envs, each run until all its envs have ended once),
    so every team evaluated with one seed plays the same starts. Nothing learns.

    Returns
    -------
    numpy.ndarray, float64 (episodes,)
        Goal difference in {-1, 0, 1} of each episode.
    """
    out = np.zeros(episodes)
    for start in range(0, episodes, batch_size):
        B = min(batch_size, episodes - start)
        env = team.eval_env(B, seed + start)
        obs = env.reset()
        while True:
            log = env.episode_log()
            if np.unique(log["env"]).size == B:
                break
            obs, _r, _d, _i = env.step(team.act(obs))
        first = {}
        for b, score in zip(log["env"].tolist(), log["scoring"].tolist()):
            first.setdefault(b, score)
        out[start:start + B] = [first[b] for b in range(B)]
    return out
