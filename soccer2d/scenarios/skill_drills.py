"""Layer-1 skill drills of the HILA paper: kicking, dribbling, positioning.

Section 4 of "A Hybrid Intelligent Learning Algorithm in MAS" decomposes the
agent's task in layers; layer (1) "is individual learning, the agent learns
individual skills from the world model ... individual behaviors mainly include
positioning, dribbling, kicking". Each drill below trains one such skill: one
agent (team 0, attacking the right-hand goal at ``x = +L``, ``L = 52.5`` m),
no teammates, and at most one opponent bot.

kicking_drill
    *Pitch:* a forward (the agent); a goalkeeper bot (team 1, 1 m off his
    line) only with ``keeper=True``. *Start:* the forward has the ball at a
    random spot 12 to 30 m from the centre of the goal, within 40 degrees of
    the goal's axis (uniform in distance and angle). *Reward:* +1 for a goal,
    0 otherwise. *End:* a goal, the ball out of play, the keeper's catch, or
    60 steps (6 s).
dribbling_drill
    *Pitch:* a midfielder (the agent) on the ball at the centre spot, facing
    the goal (``start="random"``: anywhere with ``x`` in [0, 34] m, ``y`` in
    [-15, 15] m, for training); with ``n_defenders=1`` a centre-back bot at
    (27.5, 0) as in the academy drills. *Reward:* +1 when the agent owns the ball inside the
    opponents' penalty area (``x >= L - 16.5``, ``|y| <= 20.16``), else 0.
    *End:* that success, the ball out of play, an opponent winning the ball,
    or 150 steps (15 s).
positioning_drill
    *Pitch:* a midfielder (the agent) at a random spot (``x`` in [-10, 30],
    ``y`` in [-15, 15]) facing the goal; no one else. *Start:* the ball is free
    6 to 20 m away in a random direction, rolling at 0 to 8 m/s in a random
    direction. *Reward:* +1 when the agent collects the ball, else 0.
    *End:* the collection, the ball out of play, or 80 steps (8 s).

Each drill's reward and end rule (the success events above) is a pure
function, :func:`kicking_outcome`, :func:`dribbling_outcome`,
:func:`positioning_outcome` (:data:`DRILL_OUTCOMES`), handed to its scenario
as ``outcome``, so :func:`soccer2d.make_vec` applies it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..config import PitchConfig
from ..physics import NO_OUT, Events, Geometry
from ..state import DEFENDER, FORWARD, GOALKEEPER, MIDFIELDER, WorldState
from .base import PlayerSpec, Scenario

KICK_MIN_DIST, KICK_MAX_DIST, KICK_MAX_ANGLE_DEG = 12.0, 30.0, 40.0
KICK_TIME_LIMIT, DRIBBLE_TIME_LIMIT, POSITION_TIME_LIMIT = 60, 150, 80
BALL_MIN_DIST, BALL_MAX_DIST, BALL_MAX_SPEED = 6.0, 20.0, 8.0
DRIBBLE_STARTS = ("centre", "random")

#: ``outcome(state, events, geo, agent) -> (reward (B,) float, terminated (B,) bool)``,
#: evaluated after each physics step on the post-step state.
Outcome = Callable[[WorldState, Events, Geometry, int], tuple[np.ndarray, np.ndarray]]


def _check_bool(name: str, value: object) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a bool, got {type(value).__name__}")
    return bool(value)


def kicking_drill(keeper: bool = False) -> Scenario:
    """The kicking drill (see the module docstring); ``keeper`` adds a goalkeeper bot."""
    keeper = _check_bool("keeper", keeper)
    players = (PlayerSpec(0, FORWARD, 30.0, 0.0, "F"),)
    if keeper:
        players += (PlayerSpec(1, GOALKEEPER, 51.5, 0.0, "GK"),)

    def randomize(state: WorldState, mask: np.ndarray, u: np.ndarray, pitch: PitchConfig) -> None:
        d = KICK_MIN_DIST + (KICK_MAX_DIST - KICK_MIN_DIST) * u[:, 0]
        ang = np.deg2rad(KICK_MAX_ANGLE_DEG) * (2.0 * u[:, 1] - 1.0)
        b = np.flatnonzero(mask)
        state.pos[b, 0, 0] = pitch.half_length - d[b] * np.cos(ang[b])
        state.pos[b, 0, 1] = d[b] * np.sin(ang[b])
        state.ball_pos[b] = state.pos[b, 0] + state.facing[b, 0] * 0.5

    return Scenario("kicking_drill", players, controlled=(0,), ball_owner=0,
                    time_limit=KICK_TIME_LIMIT, end_on_catch=keeper,
                    randomize=randomize, n_random=2, outcome=kicking_outcome)


def dribbling_drill(n_defenders: int = 0, start: str = "centre") -> Scenario:
    """The dribbling drill (see the module docstring).

    ``n_defenders`` in {0, 1}; ``start="centre"`` puts the dribbler on the
    centre spot, ``start="random"`` anywhere with ``x`` in [0, 34] m and ``y``
    in [-15, 15] m (short of the penalty area, which starts at ``x = 36``).
    """
    if isinstance(n_defenders, bool) or not isinstance(n_defenders, (int, np.integer)) \
            or n_defenders not in (0, 1):
        raise ValueError(f"n_defenders must be 0 or 1, got {n_defenders!r}")
    if start not in DRIBBLE_STARTS:
        raise ValueError(f"start must be one of {DRIBBLE_STARTS}, got {start!r}")
    players = (PlayerSpec(0, MIDFIELDER, 0.0, 0.0, "CM"),)
    if n_defenders:
        players += (PlayerSpec(1, DEFENDER, 27.5, 0.0, "CB"),)
    randomize, n_random = None, 0
    if start == "random":
        def randomize(state: WorldState, mask: np.ndarray, u: np.ndarray,
                      pitch: PitchConfig) -> None:
            b = np.flatnonzero(mask)
            sx, sy = pitch.length / 105.0, pitch.width / 68.0
            state.pos[b, 0, 0] = 34.0 * sx * u[b, 0]
            state.pos[b, 0, 1] = (-15.0 + 30.0 * u[b, 1]) * sy
            state.ball_pos[b] = state.pos[b, 0] + state.facing[b, 0] * 0.5
        n_random = 2
    return Scenario("dribbling_drill", players, controlled=(0,), ball_owner=0,
                    time_limit=DRIBBLE_TIME_LIMIT, end_on_possession_change=True,
                    randomize=randomize, n_random=n_random, outcome=dribbling_outcome)


def positioning_drill() -> Scenario:
    """The positioning drill (see the module docstring)."""
    players = (PlayerSpec(0, MIDFIELDER, 0.0, 0.0, "CM"),)

    def randomize(state: WorldState, mask: np.ndarray, u: np.ndarray, pitch: PitchConfig) -> None:
        b = np.flatnonzero(mask)
        sx, sy = pitch.length / 105.0, pitch.width / 68.0
        px = (-10.0 + 40.0 * u[b, 0]) * sx
        py = (-15.0 + 30.0 * u[b, 1]) * sy
        d = BALL_MIN_DIST + (BALL_MAX_DIST - BALL_MIN_DIST) * u[b, 2]
        where, heading = 2.0 * np.pi * u[b, 3], 2.0 * np.pi * u[b, 4]
        speed = BALL_MAX_SPEED * u[b, 5]
        state.pos[b, 0, 0], state.pos[b, 0, 1] = px, py
        state.ball_pos[b, 0] = px + d * np.cos(where)
        state.ball_pos[b, 1] = py + d * np.sin(where)
        state.ball_vel[b, 0] = speed * np.cos(heading)
        state.ball_vel[b, 1] = speed * np.sin(heading)

    return Scenario("positioning_drill", players, controlled=(0,), ball_owner=-1,
                    time_limit=POSITION_TIME_LIMIT, randomize=randomize, n_random=6,
                    outcome=positioning_outcome)


def in_opponent_box(xy: np.ndarray, geo: Geometry, agent: int) -> np.ndarray:
    """Whether points ``xy`` (B, 2) are inside the penalty area ``agent`` attacks; (B,) bool."""
    p = geo.pitch
    x = np.asarray(xy)[:, 0] * geo.sign[agent]
    return (x >= p.half_length - p.penalty_depth) & (x <= p.half_length) & \
        (np.abs(np.asarray(xy)[:, 1]) <= p.penalty_width / 2.0)


def kicking_outcome(state: WorldState, events: Events, geo: Geometry,
                    agent: int) -> tuple[np.ndarray, np.ndarray]:
    """Kicking: reward 1 where ``agent``'s team scored; ends on a goal, out or catch.

    Returns
    -------
    (reward, terminated) : float (B,), bool (B,)
    """
    scored = events.goal == geo.team[agent]
    ended = (events.goal >= 0) | (events.out != NO_OUT) | events.caught
    return scored.astype(np.float64), ended


def dribbling_outcome(state: WorldState, events: Events, geo: Geometry,
                      agent: int) -> tuple[np.ndarray, np.ndarray]:
    """Dribbling: reward 1 where ``agent`` owns the ball inside the opponents' box.

    Ends on that success, a goal, the ball out, or an opponent winning the ball.

    Returns
    -------
    (reward, terminated) : float (B,), bool (B,)
    """
    success = (state.ball_owner == agent) & in_opponent_box(state.ball_pos, geo, agent)
    lost = (events.winner >= 0) & (geo.team[np.maximum(events.winner, 0)] != geo.team[agent])
    ended = success | lost | (events.goal >= 0) | (events.out != NO_OUT)
    return success.astype(np.float64), ended


def positioning_outcome(state: WorldState, events: Events, geo: Geometry,
                        agent: int) -> tuple[np.ndarray, np.ndarray]:
    """Positioning: reward 1 where ``agent`` has collected the ball; ends then, or out.

    Returns
    -------
    (reward, terminated) : float (B,), bool (B,)
    """
    collected = state.ball_owner == agent
    ended = collected | (events.goal >= 0) | (events.out != NO_OUT)
    return collected.astype(np.float64), ended


DRILL_OUTCOMES: dict[str, Outcome] = {
    "kicking_drill": kicking_outcome,
    "dribbling_drill": dribbling_outcome,
    "positioning_drill": positioning_outcome,
}
"""The success rule of each drill, by scenario name."""
