"""Simplified restarts of the full match, vectorized over the envs that need one.

* **Throw-in** (ball over a touchline): the ball is placed 0.5 m inside the
  touchline where it crossed; the nearest player of the team that did not
  touch it last is moved onto it and owns it.
* **Goal kick** (over the goal line, last touched by the attackers): the
  defending keeper gets the ball 5.5 m in front of the centre of his goal.
* **Corner** (over the goal line, last touched by the defenders): the
  attackers' nearest player gets the ball 0.5 m inside the nearer corner.
* **Kick-off** (after a goal): everyone back to his home position; the
  conceding team's player nearest to the centre spot gets the ball there.

Players other than the taker are not moved (except at kick-off), and there
is no wait before play resumes.
"""

from __future__ import annotations

import numpy as np

from .physics import NO_OUT, OUT_GOAL_LINE, OUT_TOUCHLINE, Events, Geometry
from .state import WorldState


def _give(s: WorldState, envs: np.ndarray, taker: np.ndarray, spot: np.ndarray) -> None:
    s.shot_hold[envs] = 0        # play stopped: a buffered GRF shot is cancelled
    s.shot_touch[envs] = 0
    s.one_touch[envs] = 0      # and so is a buffered one-touch kick
    s.one_touch_steps[envs] = 0
    s.ball_pos[envs] = spot
    s.ball_vel[envs] = 0.0
    s.ball_air[envs] = 0.0
    s.pos[envs, taker] = spot
    s.vel[envs, taker] = 0.0
    s.ball_owner[envs] = taker
    s.last_touch[envs] = taker
    s.cooldown[envs, taker] = 0


def _nearest_of_team(s: WorldState, geo: Geometry, envs: np.ndarray, team: np.ndarray,
                     spot: np.ndarray, exclude_gk: bool = True) -> np.ndarray:
    d = np.linalg.norm(s.pos[envs] - spot[:, None, :], axis=-1)
    ok = geo.team[None, :] == team[:, None]
    if exclude_gk:
        ok &= ~geo.is_gk[None, :]
    return np.where(ok, d, np.inf).argmin(axis=1)


def apply(s: WorldState, ev: Events, geo: Geometry) -> None:
    """Restart play in every env where a goal was scored or the ball went out."""
    L, W = geo.pitch.half_length, geo.pitch.half_width
    touch = np.nonzero(ev.out == OUT_TOUCHLINE)[0]
    if touch.size:
        spot = s.ball_pos[touch].copy()
        spot[:, 1] = np.sign(spot[:, 1]) * (W - 0.5)
        team = np.where(ev.out_team[touch] == 0, 1, 0)
        _give(s, touch, _nearest_of_team(s, geo, touch, team, spot), spot)
    line = np.nonzero(ev.out == OUT_GOAL_LINE)[0]
    if line.size:
        bx = s.ball_pos[line, 0]
        defending = np.where(bx > 0, 1, 0)          # right goal line is team 1's
        corner = ev.out_team[line] == defending
        spot = np.empty((line.size, 2))
        spot[:, 0] = np.where(corner, np.sign(bx) * (L - 0.5), np.sign(bx) * (L - 5.5))
        spot[:, 1] = np.where(corner, np.sign(s.ball_pos[line, 1]) * (W - 0.5), 0.0)
        attackers = 1 - defending
        taker = _nearest_of_team(s, geo, line, attackers, spot)
        gk_of = np.where(geo.is_gk[None, :] & (geo.team[None, :] == defending[:, None]), 1, 0)
        has_gk = gk_of.any(axis=1)
        taker = np.where(~corner & has_gk, gk_of.argmax(axis=1),
                         np.where(~corner, _nearest_of_team(s, geo, line, defending, spot), taker))
        _give(s, line, taker, spot)
    goal = np.nonzero(ev.goal >= 0)[0]
    if goal.size:
        s.pos[goal] = geo.roster.home
        s.vel[goal] = 0.0
        s.sticky_dir[goal] = 0.0
        s.stun[goal] = 0
        conceding = 1 - ev.goal[goal]
        spot = np.zeros((goal.size, 2))
        _give(s, goal, _nearest_of_team(s, geo, goal, conceding, spot), spot)


__all__ = ["apply", "NO_OUT"]
