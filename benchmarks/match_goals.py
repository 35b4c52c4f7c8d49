"""Goals per game: soccer2d's bots against themselves in ``full_match`` beside GRF's AI against itself.

The HILA paper's Table 1 reports goals per game (B 12.9 : A 3.4 on average); to read our
Table 1 against it one needs to know how many goals a game of our match produces at all,
and how that compares with the engine the paper used. This measures both::

    python benchmarks/match_goals.py                  # soccer2d now, GRF from its records
    python benchmarks/match_goals.py --games 100 --length 3000

* **soccer2d:** ``--games`` matches of ``full_match`` (``--length`` steps, 3000 = 5 minutes
  of play at 0.1 s a step), the bots on all 22 players (``controlled=()``), env ``e`` seeded
  ``--seed + e``; once with the classic bots (the default world) and once with the GRF-modelled
  bots and physics (``bot_ai="grf"``, ``soccer2d.config.GRF_PHYSICS``).
* **GRF:** the records in ``benchmarks/match_grf/`` written by
  ``peers/grf_match_run.py`` in the GRF venv (``11_vs_11_easy_stochastic`` and
  ``11_vs_11_hard_stochastic``, 3000 steps, GRF's AI on both sides, one engine seed per game).
  GRF's 11 v 11 scenarios give the two sides different AI difficulties (the easy one: the
  left team's 0.95 against the right's 0.05; the hard one: 0.95 against 0.95), so its left
  and right goals are reported apart.

Prints one JSON object: per source, games, mean goals per game (left, right, total) with a
95% bootstrap interval over games (10,000 resamples, ``default_rng(0)``), and steps/s.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from typing import Any

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
GRF_RECORDS = os.path.join(HERE, "match_grf")
GRF_SCENARIOS = ("11_vs_11_easy_stochastic", "11_vs_11_hard_stochastic")


def mean_ci(values: np.ndarray, resamples: int = 10_000, seed: int = 0) -> list[float]:
    """The mean of ``values`` and its 95% percentile bootstrap interval: [mean, lo, hi]."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size < 1:
        raise ValueError(f"values must be a non-empty 1-D array, got shape {v.shape}")
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return [round(float(v.mean()), 3), round(float(lo), 3), round(float(hi), 3)]


def goals_summary(left: np.ndarray, right: np.ndarray) -> dict[str, Any]:
    left, right = np.asarray(left, dtype=float), np.asarray(right, dtype=float)
    return {"games": int(left.size), "left": mean_ci(left), "right": mean_ci(right),
            "total": mean_ci(left + right)}


def run_soccer2d(games: int, length: int, seed: int, grf: bool) -> dict[str, Any]:
    """Bots against bots in ``games`` matches of one batch; the final scores."""
    import soccer2d
    from soccer2d.config import GRF_PHYSICS
    from soccer2d.scenarios import full_match

    scen = full_match(length)
    kwargs: dict[str, Any] = {}
    if grf:
        scen = dataclasses.replace(scen, bot_ai="grf")
        kwargs = dict(GRF_PHYSICS)
    env = soccer2d.make_vec(scen, games, seed=seed, controlled=(), obs="raw", **kwargs)
    env.reset()
    none = np.zeros((games, 0), dtype=np.int64)
    start = time.perf_counter()
    final = None
    for _ in range(length):
        _, _, _, _, info = env.step(none)
        if info["done"].all():
            final = info["final_score"]
            break
    if final is None:
        raise RuntimeError(f"the matches did not end after {length} steps")
    wall = time.perf_counter() - start
    out = goals_summary(final[:, 0], final[:, 1])
    out.update(steps_per_s=round(games * length / wall, 1), length_steps=length,
               bots="grf" if grf else "classic")
    return out


def load_grf(scenario: str) -> dict[str, Any] | None:
    path = os.path.join(GRF_RECORDS, f"{scenario}.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rec = json.load(f)
    if rec["summary"]["scenario"] != scenario:
        raise ValueError(f"{path} holds {rec['summary']['scenario']}, not {scenario}")
    scores = np.array([g["score"] for g in rec["games"]], dtype=float)
    out = goals_summary(scores[:, 0], scores[:, 1])
    s = rec["summary"]
    out.update(steps_per_s=round(s["steps_per_s"], 1), gfootball=s["gfootball"],
               measured=s["measured"], length_steps=int(rec["games"][0]["steps"]) - 1)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=100)
    ap.add_argument("--length", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    if a.games < 1 or a.length < 1 or a.seed < 0:
        ap.error("--games and --length must be >= 1, --seed >= 0")
    out: dict[str, Any] = {
        "soccer2d_classic": run_soccer2d(a.games, a.length, a.seed, grf=False),
        "soccer2d_grf_bots": run_soccer2d(a.games, a.length, a.seed, grf=True),
    }
    for scen in GRF_SCENARIOS:
        out[f"grf_{scen}"] = load_grf(scen)
    json.dump(out, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
