"""What a reachable :class:`~soccer2d.state.WorldState` looks like, checked value by value.

The physics keeps every state inside bounds that follow from the pitch and the
physics constants (:func:`world_limits`); the observation spaces of the
Gymnasium env are built from the same bounds. :func:`check_world_state` refuses
a state outside them, so a state read from a file can neither crash a kernel
(an index out of range), nor poison every later observation (NaN), nor leave
the observation space. Checks per field (``P`` players, ``L``/``W`` half the
pitch's length / width, ``m`` its margin):

===================  ==============================================================
field                allowed values
===================  ==============================================================
``pos``              finite, ``|x| <= L + m``, ``|y| <= W + m``
``vel``              finite, speed ``<=`` the largest top speed
``facing``           finite unit vectors
``ball_pos``         finite, ``|x| <= L + m + dribble_offset`` (same for ``y``)
``ball_vel``         finite, speed ``<=`` max(max_kick_speed, top speeds)
``ball_owner``       ``-1`` (free) or a player index in ``[0, P)``
``last_touch``       ``-1`` (nobody yet) or a player index in ``[0, P)``
``ball_air``         finite, in ``[0, loft_steps_per_mps * max_kick_speed]``
``score``            ``>= 0``
``step``             in ``[0, time_limit]``
``cooldown``         in ``[0, kick_cooldown_steps + 1]``
``stun``             in ``[0, sliding_stun_steps]``
``pressure``         finite, in ``[0, 2)`` (noise off: below 1 plus one step's probability)
``sticky_dir``       finite, each component in ``[-1, 1]``
``shot_hold``        in ``[0, SHOT_GAUGE_STEPS]`` (:mod:`soccer2d.actions.grf`)
``shot_touch``       in ``[0, SHOT_TOUCH_STEPS]``
``one_touch``        ``0`` or a kick action in ``[LONG_PASS, SHOT]``
``one_touch_steps``  in ``[0, ONE_TOUCH_STEPS]``
``owned_team``       ``-1`` (nobody yet), ``0`` or ``1``
===================  ==============================================================

``sprint``, ``dribble`` (bool) and the random streams ``keys``, ``counters``
(any uint64) take every value of their dtype. A field not in the table (a new
one) must at least be finite if it is a float array. Bounds have a relative
slack of :data:`SLACK` for float rounding.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .actions.grf import LONG_PASS, ONE_TOUCH_STEPS, SHOT, SHOT_GAUGE_STEPS, SHOT_TOUCH_STEPS
from .config import PhysicsConfig, PitchConfig

__all__ = ["SLACK", "WorldLimits", "world_limits", "check_world_state"]

#: Relative slack of the float bounds (the speed cap rescales by ``cap / speed``).
SLACK = 1e-6


@dataclass(frozen=True)
class WorldLimits:
    """Bounds of a reachable state, in metres and m/s (see the module docstring)."""

    player_x: float
    player_y: float
    ball_x: float
    ball_y: float
    player_speed: float
    ball_speed: float


def world_limits(pitch: PitchConfig, physics: PhysicsConfig) -> WorldLimits:
    """The bounds the physics keeps players and ball within.

    Players are held inside the lines plus ``margin``; a dribbled ball sits
    ``dribble_offset`` in front of its owner; a free ball stops where it crosses
    a line. Speeds are capped by the top speeds and the kick speed.
    """
    px, py = pitch.half_length + pitch.margin, pitch.half_width + pitch.margin
    vp = max(physics.top_speed, physics.sprint_top_speed, physics.dribble_top_speed)
    return WorldLimits(player_x=px, player_y=py, ball_x=px + physics.dribble_offset,
                       ball_y=py + physics.dribble_offset, player_speed=vp,
                       ball_speed=max(physics.max_kick_speed, vp))


def _fail(source: str, name: str, allowed: str, bad: np.ndarray) -> None:
    shown = np.asarray(bad).reshape(-1)[:3].tolist()
    raise ValueError(f"{source}: state.{name} must be {allowed}, got values such as {shown}")


def _finite(source: str, name: str, a: np.ndarray) -> None:
    if not np.isfinite(a).all():
        _fail(source, name, "finite (no NaN or infinity)", a[~np.isfinite(a)])


def _within(source: str, name: str, a: np.ndarray, lo: float, hi: float, what: str = "") -> None:
    bad = (a < lo) | (a > hi)
    if bad.any():
        _fail(source, name, f"in [{lo:g}, {hi:g}]{what}", a[bad])


def _index(source: str, name: str, a: np.ndarray, n_players: int, free: str) -> None:
    bad = (a < -1) | (a >= n_players)
    if bad.any():
        _fail(source, name, f"-1 ({free}) or a player index in [0, {n_players})", a[bad])


def _norm(a: np.ndarray) -> np.ndarray:
    return np.hypot(a[..., 0], a[..., 1])


def check_world_state(arrays: Mapping[str, np.ndarray], n_players: int, pitch: PitchConfig,
                      physics: PhysicsConfig, time_limit: int, source: str = "state") -> None:
    """Raise ValueError unless every field of ``arrays`` holds values a real state can have.

    Parameters
    ----------
    arrays : mapping field name -> numpy.ndarray
        The :class:`~soccer2d.state.WorldState` fields (shapes and dtypes already checked).
    n_players : int
        ``P``, the roster size.
    pitch, physics : PitchConfig, PhysicsConfig
        The configuration of the env the state is for.
    time_limit : int
        The env's episode length (steps).
    source : str
        Names the state in the message (e.g. the file).

    Raises
    ------
    ValueError
        Naming the field and the allowed values (table in the module docstring).
    """
    lim = world_limits(pitch, physics)
    up = 1.0 + SLACK

    def within(lo: float, hi: float, what: str = "", of=lambda a: a):
        return lambda name, a: _within(source, name, of(a), lo, hi, what)

    def xy(hx: float, hy: float):
        return lambda name, a: (
            _within(source, name, np.abs(a[..., 0]), 0, hx * up, " (|x|)"),
            _within(source, name, np.abs(a[..., 1]), 0, hy * up, " (|y|)"))

    def index(free: str):
        return lambda name, a: _index(source, name, a, n_players, free)

    checks = {
        "pos": xy(lim.player_x, lim.player_y),
        "vel": within(0, lim.player_speed * up, " (speed)", _norm),
        "facing": within(1 - SLACK, up, " (a unit vector)", _norm),
        "ball_pos": xy(lim.ball_x, lim.ball_y),
        "ball_vel": within(0, lim.ball_speed * up, " (speed)", _norm),
        "ball_owner": index("free ball"),
        "last_touch": index("nobody yet"),
        "ball_air": within(0, physics.loft_steps_per_mps * physics.max_kick_speed * up),
        "score": within(0, np.inf),
        "step": within(0, time_limit, " (the time limit)"),
        "cooldown": within(0, physics.kick_cooldown_steps + 1),
        "stun": within(0, physics.sliding_stun_steps),
        "pressure": within(0, 2.0 - 1e-12),
        "sticky_dir": within(0, 1.0, " (each component)", np.abs),
        "shot_hold": within(0, SHOT_GAUGE_STEPS, " (steps a shot is held)"),
        "shot_touch": within(0, SHOT_TOUCH_STEPS, " (steps to a shot's touch)"),
        "one_touch": lambda name, a: _within(source, name, np.where(a == 0, LONG_PASS, a),
                                             LONG_PASS, SHOT, " (0 or a kick action)"),
        "owned_team": within(-1, 1, " (-1, 0 or 1)"),
        "one_touch_steps": within(0, ONE_TOUCH_STEPS, " (steps a one-touch kick stays buffered)"),
    }
    for name, a in arrays.items():
        if a.dtype.kind == "f":
            _finite(source, name, a)
        if name in checks:
            checks[name](name, a)
