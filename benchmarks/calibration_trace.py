"""Where everyone is, step by step, in one soccer2d episode of a calibration cell.

The soccer2d side of GRF's ``peers/grf_calibration_run.py --trace``: the same drill, rules
and attacker policy as ``calibration.py``, the first episode of env ``--env`` of the batch
(so the episode is the one that cell counted), printed every ``--every`` steps::

    python benchmarks/calibration_trace.py --drill 1_vs_1 --rules paper --policy scripted

Prints one JSON object: the roster (team and role of each player) and a list of steps,
each ``{"t", "ball": [x, y], "owner": player or -1, "pos": [[x, y], ...]}`` in metres
(team 0 attacks +x), and the episode's ``outcome`` (+1 goal for, -1 against, 0 neither)
and ``length``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import calibration  # noqa: E402
import calibration_policies as pol  # noqa: E402


def trace(drill: str, rules: str, policy: str, env_index: int = 0, episodes: int = 300,
          seed: int = 0, every: int = 1) -> dict:
    """The first episode of env ``env_index`` in the batch of ``calibration.run_soccer2d``."""
    if not 0 <= env_index < episodes:
        raise ValueError(f"env_index must be in [0, {episodes}), got {env_index}")
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    steps, roster = [], {}
    t = [0]

    def on_step(env, finished):
        if finished[env_index]:
            return
        if not roster:
            roster.update(team=env.geo.team.tolist(), role=env.geo.roster.role.tolist())
        s = env.state
        if t[0] % every == 0:
            steps.append({"t": t[0], "ball": np.round(s.ball_pos[env_index], 2).tolist(),
                          "owner": int(s.ball_owner[env_index]),
                          "pos": np.round(s.pos[env_index], 2).tolist()})
        t[0] += 1

    calibration.run_soccer2d(drill, rules, policy, episodes, seed, on_step=on_step)
    return {"drill": drill, "rules": rules, "policy": policy, "env": env_index, "seed": seed,
            "roster": roster, "length": t[0], "steps": steps}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drill", choices=calibration.DRILLS, default="1_vs_1")
    ap.add_argument("--rules", choices=calibration.RULES, default="paper")
    ap.add_argument("--policy", choices=pol.POLICIES, default="scripted")
    ap.add_argument("--env", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--every", type=int, default=1)
    a = ap.parse_args(argv)
    try:
        out = trace(a.drill, a.rules, a.policy, a.env, a.episodes, a.seed, a.every)
    except ValueError as e:
        ap.error(str(e))
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
