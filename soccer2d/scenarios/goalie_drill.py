"""The HILA paper's goaltending drill (section 4.1, steps (1)-(4)).

``n_forwards`` forwards (team 0, bots by default) are placed at random in front
of the right-hand goal, 14 to 35 m from the goal line and within 20 m of the
centre line, one of them (chosen at random) with the ball; the goalkeeper
(team 1, the agent) starts at his home position, 1 m off his line. The
forwards dribble and shoot; the episode ends when the keeper catches the
ball, on a goal, when the ball goes out (a miss), or at the time limit
(20 s). Reward for the keeper: +1 for a catch, -1 for a goal, 0 otherwise.
"""

from __future__ import annotations

import numpy as np

from ..config import PitchConfig
from ..state import FORWARD, GOALKEEPER, WorldState
from .base import PlayerSpec, Scenario


def goalie_drill(n_forwards: int = 1) -> Scenario:
    if not isinstance(n_forwards, (int, np.integer)) or isinstance(n_forwards, bool) \
            or not 1 <= n_forwards <= 5:
        raise ValueError(f"n_forwards must be an integer in 1..5, got {n_forwards!r}")
    k = int(n_forwards)
    forwards = tuple(PlayerSpec(0, FORWARD, 30.0, 10.0 * (i - (k - 1) / 2), f"F{i + 1}")
                     for i in range(k))
    keeper = PlayerSpec(1, GOALKEEPER, 51.5, 0.0, "GK")

    def randomize(state: WorldState, mask: np.ndarray, u: np.ndarray, pitch: PitchConfig) -> None:
        L = pitch.half_length
        x = L - 14.0 - 21.0 * u[:, :k]
        y = -20.0 + 40.0 * u[:, k:2 * k]
        state.pos[mask, :k, 0] = x[mask]
        state.pos[mask, :k, 1] = y[mask]
        holder = np.minimum((u[:, 2 * k] * k).astype(np.int64), k - 1)
        b = np.nonzero(mask)[0]
        state.ball_owner[b] = holder[b]
        state.last_touch[b] = holder[b]
        state.ball_pos[b] = state.pos[b, holder[b]] + state.facing[b, holder[b]] * 0.5

    return Scenario("goalie_drill", forwards + (keeper,), controlled=(k,), ball_owner=0,
                    time_limit=200, end_on_catch=True, reward="goalie",
                    randomize=randomize, n_random=2 * k + 1)
