"""GRF's first touch at kick-off: does a pass or shot pressed without the ball ever make it owned?

Run in the GRF venv (``setup_grf.sh``), after ``grf_drills.py`` wrote the scenario files::

    benchmarks/peers/grf/venv/bin/python benchmarks/peers/grf_first_touch_probe.py \\
        > benchmarks/calibration_grf/first_touch_probe.json

On ``calib_1_vs_1_academy`` (the CM at the centre, the ball free 1.05 m ahead of him) the
agent plays each action sequence of :data:`SEQUENCES` for 12 steps, ``--episodes`` times;
every step records ``ball_owned_team``, ``ball_owned_player`` and the ball's position (m).
soccer2d's one-touch rule (``soccer2d/actions/grf.py``) follows what this shows: a kick
pressed without the ball is played at the player's first touch and the ball is never owned;
a direction alone gives possession.
"""

from __future__ import annotations

import argparse
import json
from importlib import metadata

#: GRF action indices: 0 idle, 5 right, 7 bottom, 11 short_pass, 12 shot.
SEQUENCES = {"pass_then_idle": [11] + [0] * 11, "pass_then_right": [11] + [5] * 11,
             "shot_then_idle": [12] + [0] * 11, "shot_then_down": [12] + [7] * 11,
             "right": [5] * 12, "right_then_pass": [5, 5, 11] + [5] * 9}
HALF_LENGTH_M = 52.5


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    a = ap.parse_args(argv)
    if a.episodes < 1:
        ap.error("--episodes must be >= 1")
    import gfootball.env as football_env
    env = football_env.create_environment(env_name="calib_1_vs_1_academy", representation="simple115v2",
                                          rewards="scoring", render=False,
                                          number_of_left_players_agent_controls=1)
    out = {"gfootball": metadata.version("gfootball"), "scenario": "calib_1_vs_1_academy", "runs": {}}
    for name, seq in SEQUENCES.items():
        runs = []
        for _ in range(a.episodes):
            env.reset()
            steps = []
            for t, action in enumerate(seq):
                env.step([action])
                raw = env.unwrapped._env.observation()
                steps.append({"t": t, "owned_team": int(raw["ball_owned_team"]),
                              "owned_player": int(raw["ball_owned_player"]),
                              "ball_m": [round(float(v) * HALF_LENGTH_M, 2) for v in raw["ball"][:2]]})
            runs.append(steps)
        out["runs"][name] = runs
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
