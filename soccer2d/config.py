"""Configuration of the continuous world: the pitch and the physics constants.

Units are metres, seconds and metres per second. The origin is the centre
spot; ``x`` runs along the length of the pitch towards the right-hand goal,
``y`` across it towards the upper touchline. Team 0 ("left") defends the goal
at ``x = -length / 2`` and attacks the one at ``x = +length / 2``.

Every field is validated on construction (sizes, speeds, radii and ``dt`` lie in
[:data:`MIN_MAGNITUDE`, :data:`MAX_MAGNITUDE`]; step counts at most :data:`MAX_STEPS`);
an unknown key passed through :func:`make_config` raises :class:`KeyError`
naming the allowed keys.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, fields
from typing import Any, Mapping

import numpy as np


#: Upper bound of every length (m), speed (m/s), acceleration, radius and ``dt``:
#: far beyond any pitch, and small enough that squared distances stay finite.
MAX_MAGNITUDE = 1e6
#: Lower bound of the same (strictly positive) quantities: far below any use, and far
#: enough above the subnormal floats that their ratios stay finite.
MIN_MAGNITUDE = 1e-9
#: Upper bound of the step counts (``sliding_stun_steps``, ``kick_cooldown_steps``),
#: so that they fit the int64 counters of the state.
MAX_STEPS = 10**9


def _positive(name: str, value: float) -> None:
    if not isinstance(value, numbers.Real) or isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    if not math.isfinite(value) or not MIN_MAGNITUDE <= value <= MAX_MAGNITUDE:
        raise ValueError(f"{name} must be a finite number in [{MIN_MAGNITUDE:g}, "
                         f"{MAX_MAGNITUDE:g}], got {value!r}")


def _probability(name: str, value: float) -> None:
    if not isinstance(value, numbers.Real) or isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    if not (0.0 <= value <= 1.0):
        raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")


@dataclass(frozen=True)
class PitchConfig:
    """Geometry of the pitch (FIFA defaults).

    Attributes
    ----------
    length, width : float
        Pitch size between the lines (105 x 68 m).
    goal_width : float
        Distance between the posts (7.32 m).
    penalty_depth, penalty_width : float
        Penalty area: 16.5 m deep from the goal line, 40.32 m wide.
    margin : float
        How far beyond the lines players may run (the ball is out of play as
        soon as it crosses a line; players are held inside ``lines + margin``).
    """

    length: float = 105.0
    width: float = 68.0
    goal_width: float = 7.32
    penalty_depth: float = 16.5
    penalty_width: float = 40.32
    margin: float = 3.0

    def __post_init__(self) -> None:
        for f in fields(self):
            _positive(f.name, getattr(self, f.name))
        if self.goal_width >= self.width:
            raise ValueError(f"goal_width ({self.goal_width}) must be < width ({self.width})")
        if self.penalty_width >= self.width or self.penalty_depth >= self.length / 2:
            raise ValueError("the penalty area must fit inside one half of the pitch")

    @property
    def half_length(self) -> float:
        return self.length / 2.0

    @property
    def half_width(self) -> float:
        return self.width / 2.0


@dataclass(frozen=True)
class PhysicsConfig:
    """Physics constants. See :mod:`soccer2d.physics` for how each one is used.

    Attributes
    ----------
    dt : float
        Length of one step (0.1 s).
    accel, sprint_accel : float
        Player acceleration (m/s^2) at full dash power, normal and sprinting.
        With ``player_decay`` they follow GRF's sprint from rest
        (``HumanoidBase::CalculatePhysicsVector``: about 9.3 m/s^2 from rest,
        fading to 0 at top speed; 2.8 m/s after 0.3 s, 4.4 after 0.5 s, 6.9
        after 1.1 s): ``v_n = a dt (1 - d^n) / (1 - d)`` with ``a = 11.9``,
        ``d = 0.847`` gives 3.1, 4.4 and 6.5 m/s. GRF accelerates the same way
        whatever speed is asked for, so both are equal.
    top_speed, sprint_top_speed, dribble_top_speed : float
        Speed caps (m/s): normal, sprinting, and while the ``dribble`` mode is on.
        GRF (``gamedefines.hpp``): a direction alone asks for ``walkVelocity``
        5.0 m/s, with sprint ``sprintVelocity`` 8.0 (reached: about 7.6,
        ``GetMaxVelocity = 8 (0.9 + 0.1 physical_velocity)``), with dribble
        ``dribbleVelocity`` 3.5.
    player_decay : float
        Per-step factor on a player's velocity before the new acceleration is
        added; with no command, speed only decays.
    ball_decay, ball_air_decay : float
        Per-step factor on the speed of a rolling / airborne ball.
    ball_stop_speed : float
        A rolling ball slower than this stops.
    max_kick_speed : float
        Ball speed (m/s) of a kick at full power.
    kick_noise_deg : float
        Standard deviation (degrees) of the angular noise of a full-power kick;
        scaled linearly with power. Off when ``noise`` is False.
    kickable_radius : float
        A player can kick a free ball within this distance.
    control_radius : float
        A free, grounded ball within this distance can be collected.
    trap_speed : float
        A free ball slower than this is collected for sure; a faster one is
        intercepted with probability ``intercept_prob`` per step in reach.
    intercept_prob, tackle_prob, sliding_prob, catch_prob : float
        Per-step probabilities of an interception, a standing tackle, a
        sliding tackle and a goalkeeper's catch (see ``noise``).
    tackle_radius, sliding_radius, catch_radius : float
        Reach (m) of a standing tackle, a sliding tackle and a keeper's catch.
        The catch reach is GRF's keeper dive: the touch reach ``0.3 * 1.4 = 0.42`` m
        times the deflect animations' 1.8, plus their 0.4 m cheat offset
        (``Humanoid::GetBestCheatableAnim``): 1.16 m, rounded to 1.2.
    dribble_tackle_factor, sprint_tackle_factor : float
        Multiply ``tackle_prob`` against a carrier in dribble mode / sprinting.
        GRF has no tackle probability: a dribbler is exposed between touches,
        and its planned re-touch delay grows with speed (``0.25 + 0.6 (v/8)^2`` s
        plus the animation, ``GetBallControlVector``): about 0.36 s at the
        dribble speed, 0.48 s at the normal run and 0.71 s sprinting. The
        factors are those gaps relative to the normal run's (0.75 and 1.5).
    tackle_duel_min : float
        A standing tackle needs GRF's ``CouldWinABallDuelLikeliness``
        ``1 - (0.5 + 0.5 cos θ)`` of at least this (GRF's AI interferes at
        >= 0.2), θ the angle between tackler -> carrier and carrier -> ball: a
        carrier shields a ball held on his far side.
    carry_speed_factor : float
        The ball carrier's speed cap is multiplied by this (GRF:
        ``maxVelocity *= 0.92`` in ball-touch animations).
    back_pass_catch : bool
        Whether a keeper may catch a ball a teammate kicked last (GRF: no,
        ``_KeeperDeflectCommand`` uses hands only when "no teammate intentionally
        kicked it to him").
    touch_to_collect : bool
        Whether collecting a free ball needs a touch: the player and the ball
        closing on each other (``(v_ball - v_player) . (x_player - x_ball) > 0``
        at the start of the step). GRF reports a ball as owned only by its last
        toucher (``Match::GetState``: ``HasPossession()`` and the last-touch
        player), and a touch is a step of a movement animation into the ball:
        a player who stands, or moves away, next to a free ball does not own
        it. Off: any player within ``control_radius`` of the ball's path
        collects it.
    grf_controls : bool
        GRF's player controller for the ``grf`` actions: the magnet (a controlled
        player who is his team's man for a loose ball is steered onto it) and
        passes to teammates behind too (``AI_GetPass`` always picks one).
    parry_speed, parry_factor : float
        A keeper's save of a ball faster than ``parry_speed`` (m/s) is a parry:
        the ball goes back out at ``parry_factor`` of its speed, loose (GRF's
        possession needs the ball within 6 m/s of the player's speed; a shot
        at 25-40 m/s is parried, not held).
    sliding_stun_steps : int
        Steps a player cannot move after a sliding tackle.
    kick_cooldown_steps : int
        Steps after a kick during which the kicker cannot touch the ball again.
    dribble_offset : float
        Distance of the ball in front of the dribbler's feet.
    loft_steps_per_mps : float
        A lofted kick stays airborne (cannot be collected or intercepted,
        only caught by a keeper) for ``loft_steps_per_mps * speed`` steps.
    landing_factor : float
        A lofted ball keeps this fraction of its speed when it lands.
    noise : bool
        With ``noise`` on, kicks get angular noise and each contest (tackle,
        interception, catch) succeeds with its probability in each step. With
        ``noise`` off the physics is deterministic: a player's pressure
        accumulates ``p`` per step in reach and the contest succeeds when it
        reaches 1 (the same expected ``1/p`` steps, without randomness).
    """

    dt: float = 0.1
    accel: float = 6.0
    sprint_accel: float = 9.0
    top_speed: float = 6.0
    sprint_top_speed: float = 8.5
    dribble_top_speed: float = 4.5
    player_decay: float = 0.9
    ball_decay: float = 0.95
    ball_air_decay: float = 0.99
    ball_stop_speed: float = 0.2
    max_kick_speed: float = 30.0
    kick_noise_deg: float = 4.0
    kickable_radius: float = 1.0
    control_radius: float = 1.0
    trap_speed: float = 14.0
    intercept_prob: float = 0.35
    tackle_radius: float = 1.2
    tackle_prob: float = 0.2
    dribble_tackle_factor: float = 0.5
    sprint_tackle_factor: float = 1.0
    tackle_duel_min: float = 0.0
    carry_speed_factor: float = 1.0
    parry_speed: float = MAX_MAGNITUDE
    parry_factor: float = 0.3
    back_pass_catch: bool = True
    grf_controls: bool = False
    touch_to_collect: bool = False
    sliding_radius: float = 2.5
    sliding_prob: float = 0.6
    sliding_stun_steps: int = 8
    catch_radius: float = 2.0
    catch_prob: float = 0.8
    kick_cooldown_steps: int = 3
    dribble_offset: float = 0.5
    loft_steps_per_mps: float = 0.4
    landing_factor: float = 0.3
    noise: bool = True

    def __post_init__(self) -> None:
        probs = {"intercept_prob", "tackle_prob", "sliding_prob", "catch_prob",
                 "dribble_tackle_factor", "landing_factor", "tackle_duel_min",
                 "carry_speed_factor", "parry_factor"}
        decays = {"player_decay", "ball_decay", "ball_air_decay"}
        ints = {"sliding_stun_steps", "kick_cooldown_steps"}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in {"noise", "back_pass_catch", "grf_controls", "touch_to_collect"}:
                if not isinstance(v, bool):
                    raise TypeError(f"{f.name} must be a bool, got {type(v).__name__}")
            elif f.name in probs or f.name in decays:
                _probability(f.name, v)
            elif f.name in ints:
                if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not 0 <= v <= MAX_STEPS:
                    raise ValueError(f"{f.name} must be an integer in [0, {MAX_STEPS}], got {v!r}")
            elif f.name in {"kick_noise_deg", "loft_steps_per_mps", "ball_stop_speed",
                            "sprint_tackle_factor"}:
                if not isinstance(v, numbers.Real) or isinstance(v, (bool, np.bool_)) \
                        or not math.isfinite(v) or not 0 <= v <= MAX_MAGNITUDE:
                    raise ValueError(f"{f.name} must be a finite number in [0, {MAX_MAGNITUDE:g}], "
                                     f"got {v!r}")
            else:
                _positive(f.name, v)
        if self.top_speed > self.sprint_top_speed:
            raise ValueError("top_speed must be <= sprint_top_speed")


#: The physics modelled on Google Research Football (issue 11; every value and its GRF source
#: is in the field docs above and in docs/paper-map.md). ``make_vec(..., **GRF_PHYSICS)``; the
#: academy drills' ``calibrated=True`` layout is meant to be played with it.
GRF_PHYSICS: dict[str, Any] = dict(
    accel=11.9, sprint_accel=11.9, top_speed=5.0, sprint_top_speed=7.6, dribble_top_speed=3.5,
    player_decay=0.847, dribble_tackle_factor=0.75, sprint_tackle_factor=1.5,
    tackle_duel_min=0.2, carry_speed_factor=0.92, catch_radius=1.2, parry_speed=20.0,
    back_pass_catch=False, grf_controls=True, touch_to_collect=True,
)


def _split(cls: type, overrides: Mapping[str, Any]) -> tuple[Any, dict[str, Any]]:
    names = {f.name for f in fields(cls)}
    mine = {k: v for k, v in overrides.items() if k in names}
    rest = {k: v for k, v in overrides.items() if k not in names}
    return cls(**mine), rest


def make_config(**overrides: Any) -> tuple[PitchConfig, PhysicsConfig]:
    """Build a (pitch, physics) pair from flat keyword overrides.

    Raises
    ------
    KeyError
        If a key belongs to neither config; the message lists the allowed keys.
    """
    pitch, rest = _split(PitchConfig, overrides)
    physics, rest = _split(PhysicsConfig, rest)
    if rest:
        allowed = sorted(f.name for f in fields(PitchConfig)) + sorted(
            f.name for f in fields(PhysicsConfig))
        raise KeyError(f"unknown configuration key(s) {sorted(rest)}; allowed: {allowed}")
    return pitch, physics


def config_keys() -> list[str]:
    """All keys accepted by :func:`make_config`."""
    return [f.name for f in fields(PitchConfig)] + [f.name for f in fields(PhysicsConfig)]


def replace(config: Any, **changes: Any) -> Any:
    """A copy of a config with some fields changed (validated again)."""
    return dataclasses.replace(config, **changes)
