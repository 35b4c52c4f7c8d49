"""The coordination drills' two baselines in a world: soccer2d's bots and a random team.

    python benchmarks/drill_baselines.py --world grf --episodes 1000

The floor of issue 11 compares a learned team with these. Both play the evaluation
episodes of ``python -m paper_repro coordination`` (episode ``e`` is the first episode
of the env seeded ``--seed + e``; default 1,000,000, the profiles' ``eval_seed``): the
bots on every player (``coordination_trial.evaluate_bots``), and a fresh tabular team
acting greedily, i.e. uniformly random actions (``hila.coordination.evaluate``). World
``classic`` is soccer2d's default drills, ``grf`` the GRF-modelled ones
(``coordination_trial.WORLDS``). Prints one JSON object: per drill, each baseline's mean
scoring return and its shares of episodes with a goal for and against.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hila.coordination import build, evaluate  # noqa: E402
from paper_repro.coordination_trial import WORLDS, evaluate_bots  # noqa: E402

DRILLS = ("academy_1_vs_1", "academy_2_vs_1", "academy_3_vs_1")


def _summary(returns: np.ndarray) -> dict:
    return {"mean": round(float(returns.mean()), 3), "goal_for": round(float((returns > 0).mean()), 3),
            "goal_against": round(float((returns < 0).mean()), 3)}


def baselines(world: str, episodes: int, seed: int, drills=DRILLS) -> dict:
    """``{drill: {"bots": summary, "random": summary}}`` on the same episodes."""
    if world not in WORLDS:
        raise ValueError(f"world must be one of {sorted(WORLDS)}, got {world!r}")
    kw = WORLDS[world]
    out = {}
    for d in drills:
        bots = evaluate_bots(d, episodes, seed, **kw)
        rand = evaluate(build("concurrent", d, seed=0), episodes=episodes, seed=seed, **kw)["returns"]
        out[d] = {"bots": _summary(bots), "random": _summary(rand)}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", choices=sorted(WORLDS), default="grf")
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1_000_000)
    ap.add_argument("--drills", nargs="+", choices=DRILLS, default=list(DRILLS))
    a = ap.parse_args(argv)
    if a.episodes < 1 or a.seed < 0:
        ap.error("--episodes must be >= 1 and --seed >= 0")
    print(json.dumps({"world": a.world, "episodes": a.episodes, "seed": a.seed,
                      "drills": baselines(a.world, a.episodes, a.seed, a.drills)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
