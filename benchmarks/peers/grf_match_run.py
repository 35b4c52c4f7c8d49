"""Goals per game of GRF's built-in AI against itself on a full 11 v 11 scenario.

Run in the GRF venv (``setup_grf.sh``)::

    benchmarks/peers/grf/venv/bin/python benchmarks/peers/grf_match_run.py \\
        --scenario 11_vs_11_easy_stochastic --games 30 --seed 0 --out match.json

No player is agent-controlled (``number_of_left_players_agent_controls=0``), so GRF's AI
plays both teams; a game is one episode of the scenario's own length (3000 steps for the
11 v 11 scenarios). Each game gets its own engine seed, ``1_000_003 * seed + game``, set
in the env's config before ``reset()`` (as ``grf_calibration_run.py`` does). The output
JSON holds a ``summary`` (games, mean goals per game of each side and in total, wall
time) and one record per game: ``score`` [left, right] and ``steps``. The record is
rewritten every game, so a stopped run keeps what it measured.
"""

from __future__ import annotations

import argparse
import json
import time
from importlib import metadata

import numpy as np

SCENARIOS = ("11_vs_11_easy_stochastic", "11_vs_11_stochastic", "11_vs_11_hard_stochastic")


def parse(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", choices=SCENARIOS, required=True)
    ap.add_argument("--games", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if a.games < 1 or a.seed < 0:
        ap.error("--games must be >= 1 and --seed >= 0")
    return a


def summarize(games: list[dict], scenario: str, wall: float) -> dict:
    left = np.array([g["score"][0] for g in games], dtype=float)
    right = np.array([g["score"][1] for g in games], dtype=float)
    return {"sim": "grf", "gfootball": metadata.version("gfootball"), "scenario": scenario,
            "games": len(games), "goals_left_per_game": float(left.mean()),
            "goals_right_per_game": float(right.mean()),
            "goals_per_game": float((left + right).mean()),
            "steps_per_s": float(sum(g["steps"] for g in games) / max(wall, 1e-9)),
            "wall_s": round(wall, 1), "measured": time.strftime("%Y-%m-%d")}


def main(argv=None) -> int:
    a = parse(argv)
    import gfootball.env as football_env
    env = football_env.create_environment(env_name=a.scenario, representation="simple115v2",
                                          rewards="scoring", render=False,
                                          number_of_left_players_agent_controls=0)
    games: list[dict] = []
    start = time.perf_counter()
    for g in range(a.games):
        env.unwrapped._config["game_engine_random_seed"] = 1_000_003 * a.seed + g
        env.reset()
        done, steps = False, 0
        while not done:
            _, _, done, _ = env.step([])
            steps += 1
        score = env.unwrapped._env.observation()["score"]
        games.append({"score": [int(score[0]), int(score[1])], "steps": steps,
                      "engine_seed": 1_000_003 * a.seed + g})
        with open(a.out, "w") as f:
            json.dump({"summary": summarize(games, a.scenario, time.perf_counter() - start),
                       "games": games}, f, indent=1)
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
