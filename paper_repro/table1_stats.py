"""Statistics and layout of Table 1: the paper's 10-game row, bootstrap intervals."""

from __future__ import annotations

import numpy as np

#: Table 1 of the HILA paper, "Results of 10 simulated games between A and B" (A, B).
PAPER_ROW = ((3, 11), (4, 12), (5, 13), (4, 12), (3, 14), (3, 12), (2, 14), (3, 13), (4, 13), (3, 15))


def bootstrap_ci(values: np.ndarray, rng: np.random.Generator, n_resamples: int = 10000,
                 level: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean (Efron & Tibshirani 1993, ch. 13).

    Resample the n values with replacement ``n_resamples`` times, take each
    resample's mean; the interval is the ``(1 - level) / 2`` and
    ``(1 + level) / 2`` quantiles of those means.

    Parameters
    ----------
    values : (n,) finite numbers, n >= 1
    rng : numpy.random.Generator
    n_resamples : int >= 1
    level : float in (0, 1)

    Returns
    -------
    (low, high) : floats
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator")
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError(f"values must be a non-empty 1-d array of finite numbers, got shape {x.shape}")
    if isinstance(n_resamples, bool) or not isinstance(n_resamples, (int, np.integer)) or n_resamples < 1:
        raise ValueError(f"n_resamples must be an integer >= 1, got {n_resamples!r}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level!r}")
    idx = rng.integers(0, x.size, size=(int(n_resamples), x.size))
    means = x[idx].mean(axis=1)
    lo, hi = np.quantile(means, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)


def nested_bootstrap_ci(groups, rng: np.random.Generator, n_resamples: int = 10000,
                        level: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap interval of a mean over training seeds, games nested in seeds.

    ``groups[k]`` holds the values (e.g. the margins of its evaluation games) of training
    seed k. One resample draws as many seeds as there are, with replacement, then within
    each drawn seed as many of its values as it has, with replacement; its statistic is
    the mean over the drawn seeds of their means (every seed weighs the same). The
    interval is the ``(1 - level) / 2`` and ``(1 + level) / 2`` quantiles of those
    statistics. It covers both sources of variation: which training runs were drawn and
    which games each played (Davison & Hinkley 1997, section 3.8, two-stage resampling).

    Parameters
    ----------
    groups : sequence of (n_k,) finite numbers, at least one group, each n_k >= 1
    rng : numpy.random.Generator
    n_resamples : int >= 1
    level : float in (0, 1)
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator")
    gs = [np.asarray(g, dtype=np.float64) for g in groups]
    if not gs or any(g.ndim != 1 or g.size == 0 or not np.all(np.isfinite(g)) for g in gs):
        raise ValueError("groups must be a non-empty sequence of non-empty 1-d arrays of "
                         "finite numbers")
    if isinstance(n_resamples, bool) or not isinstance(n_resamples, (int, np.integer)) or n_resamples < 1:
        raise ValueError(f"n_resamples must be an integer >= 1, got {n_resamples!r}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level!r}")
    R, S = int(n_resamples), len(gs)
    seeds = rng.integers(0, S, size=(R, S))          # stage 1: the drawn seeds
    slot_means = np.empty((R, S))
    for j in range(S):                                # stage 2: each drawn seed's games
        for k, g in enumerate(gs):
            rows = np.flatnonzero(seeds[:, j] == k)
            if rows.size:
                slot_means[rows, j] = g[rng.integers(0, g.size, size=(rows.size, g.size))].mean(axis=1)
    stats = slot_means.mean(axis=1)
    lo, hi = np.quantile(stats, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)


def seed_verdict(ci: tuple[float, float]) -> str:
    """What a difference's CI over seeds says: ``"hurts"`` (entirely below 0),
    ``"helps"`` (entirely above 0) or ``"cannot be told apart"`` (it covers 0)."""
    lo, hi = float(ci[0]), float(ci[1])
    if hi < 0.0:
        return "hurts"
    if lo > 0.0:
        return "helps"
    return "cannot be told apart"


def format_scores(scores) -> list[str]:
    """``["3:11", ...]`` from pairs (A, B)."""
    return [f"{int(a)}:{int(b)}" for a, b in scores]


def ten_game_table(ours, paper=PAPER_ROW) -> str:
    """Markdown table in Table 1's layout: games 1-10 across, the paper's row and ours.

    Parameters
    ----------
    ours : sequence of 10 (A, B) pairs
    paper : sequence of 10 (A, B) pairs

    Returns
    -------
    str, four lines (header, rule, ``paper A:B``, ``ours A:B``)
    """
    ours, paper = list(ours), list(paper)
    if len(ours) != 10 or len(paper) != 10:
        raise ValueError(f"need 10 games on each row, got {len(ours)} and {len(paper)}")
    head = "| times score | " + " | ".join(str(i) for i in range(1, 11)) + " |"
    rule = "|---" * 11 + "|"
    row_p = "| paper A:B | " + " | ".join(format_scores(paper)) + " |"
    row_o = "| ours A:B | " + " | ".join(format_scores(ours)) + " |"
    return "\n".join([head, rule, row_p, row_o])


def describe_games(score_A: np.ndarray, score_B: np.ndarray, rng: np.random.Generator,
                   n_resamples: int = 10000) -> dict:
    """Mean scores, mean margin B - A with its bootstrap 95% CI, wins / draws / losses of B."""
    a, b = np.asarray(score_A, dtype=float), np.asarray(score_B, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise ValueError(f"score_A and score_B must be equal non-empty 1-d arrays, "
                         f"got {a.shape} and {b.shape}")
    m = b - a
    lo, hi = bootstrap_ci(m, rng, n_resamples)
    return {"n_games": int(a.size), "mean_A": float(a.mean()), "mean_B": float(b.mean()),
            "mean_margin": float(m.mean()), "ci_low": lo, "ci_high": hi,
            "wins_B": int((m > 0).sum()), "draws": int((m == 0).sum()), "losses_B": int((m < 0).sum())}


def paper_stats() -> dict:
    """The same statistics for the paper's 10 games (CI with a fixed generator, seed 0)."""
    a = np.array([p[0] for p in PAPER_ROW])
    b = np.array([p[1] for p in PAPER_ROW])
    return describe_games(a, b, np.random.default_rng(0))
