"""The goalie's four geometric defending strategies (HILA, section 4.1, "Goaltending").

HILA says only that "there're four kinds of geometric defending strategies"
among which the goalie learns to choose, and that the goalie should "make
statistics of the shooting habit of the opponent forwards, predict their
shooting tendency and adjust his own interception point". The four below are
our reading of that sentence (the paper does not name them).

Geometry, for a keeper of team ``t`` whose own goal line is ``x = g``
(``g = -sign * length / 2``, ``sign`` = his attacking direction), with posts
``p1 = (g, -w)`` and ``p2 = (g, +w)`` (``w = goal_width / 2``) and the ball
at ``b``:

* **LINE (0)** -- stay on the goal line: ``(g + sign * LINE_DEPTH, clip(b_y, -w, w))``
  (``LINE_DEPTH`` = 0.25 m keeps him inside his penalty area, where he may
  catch).
* **BISECTOR (1)** -- the bisector of the angle ``p1 b p2`` meets the goal
  line at ``q = (|b p2| p1 + |b p1| p2) / (|b p1| + |b p2|)`` (angle-bisector
  theorem: ``|p1 q| / |q p2| = |b p1| / |b p2|``). The keeper stands on the
  bisector, ``BISECTOR_DEPTH`` = 1.5 m from ``q`` towards the ball
  (``q + 1.5 * unit(b - q)``; the distance is measured along the bisector,
  so for a ball out wide he stays near his post), never beyond the ball.
* **NARROW (2)** -- come out along the same bisector to narrow the angle:
  the distance from ``q`` grows linearly from ``BISECTOR_DEPTH`` (ball at
  ``NARROW_FAR`` = 35 m or more from ``q``) to ``NARROW_MAX`` = 6 m (ball at
  ``NARROW_NEAR`` = 10 m or less), stays at least 1 m short of the ball and
  inside the penalty area.
* **PREDICT (3)** -- cover the side predicted from the shooter's habits: with
  a predicted target ``c = (g, predicted_y)`` in the goal mouth, stand on the
  segment ``c -> b``, ``BISECTOR_DEPTH`` from ``c`` (never beyond the ball).

Helpers: :func:`bisector_point` (``q``), :func:`goal_angle` (the angle the
goal subtends at the ball) and :func:`covered_angle` (the part of that angle
a keeper of reach ``r`` standing at ``k`` blocks: his disc subtends
``[phi - asin(r / |k - b|), phi + asin(r / |k - b|)]`` around his bearing
``phi``, intersected with the goal's interval of bearings).
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .controls import Controls
from .physics import Geometry
from .skills import (_BOXW, _GW2, _HL, _PDEPTH, KIND_SEEK, _arrays, _check_players, _intent,
                     _param, _players_cols, _store, _unit)
from .state import WorldState

LINE, BISECTOR, NARROW, PREDICT = 0, 1, 2, 3
STRATEGY_NAMES = ("line", "bisector", "narrow", "predict")
N_STRATEGIES = 4
LINE_DEPTH = 0.25
BISECTOR_DEPTH = 1.5
NARROW_MAX = 6.0
NARROW_NEAR = 10.0
NARROW_FAR = 35.0
NARROW_BALL_GAP = 1.0


# ----------------------------------------------------------------------------- scalar rules
# Written once as jitted scalar helpers (see :mod:`soccer2d.skills`); the bots call them too.

@jit
def _bisector_point(bx, by, gx, w):
    """Bisector foot ``q`` on the goal line ``x = gx`` (posts at y = -w, +w) for a ball at b."""
    d1 = np.sqrt((bx - gx) ** 2 + (by + w) ** 2)     # to p1 = (g, -w)
    d2 = np.sqrt((bx - gx) ** 2 + (by - w) ** 2)     # to p2 = (g, +w)
    return gx, w * ((d1 - d2) / max(d1 + d2, 1e-12))


@jit
def _bearing(x, y, rx, ry):
    """Angle of (x, y) measured from the unit direction (rx, ry), in (-pi, pi]."""
    return np.arctan2(y * rx - x * ry, x * rx + y * ry)


@jit
def _goal_bearings(bx, by, gx, w):
    """Bearings (lo, hi) of the posts seen from the ball, from the direction of the goal centre."""
    rx, ry, n = _unit(gx - bx, -by)
    if not n > 1e-12:
        rx, ry = 1.0, 0.0
    a1 = _bearing(gx - bx, -w - by, rx, ry)
    a2 = _bearing(gx - bx, w - by, rx, ry)
    return min(a1, a2), max(a1, a2), rx, ry


@jit
def _covered_angle(bx, by, kx, ky, gx, w, reach):
    lo, hi, rx, ry = _goal_bearings(bx, by, gx, w)
    kbx, kby = kx - bx, ky - by
    dk = np.sqrt(kbx * kbx + kby * kby)
    if dk <= reach:
        return hi - lo
    phi = _bearing(kbx, kby, rx, ry)
    half = np.arcsin(min(max(reach / max(dk, 1e-12), 0.0), 1.0))
    return max(min(hi, phi + half) - max(lo, phi - half), 0.0)


@jit
def _strategy_target(bx, by, sgn, strategy, predicted_y, prm):
    """Target of a keeper attacking along ``sgn`` under ``strategy`` (module docstring)."""
    w = prm[_GW2]
    gx = -sgn * prm[_HL]
    if strategy == LINE:
        return gx + sgn * LINE_DEPTH, min(max(by, -w), w)
    if strategy == PREDICT:
        ux, uy, dc = _unit(bx - gx, by - predicted_y)
        r = min(BISECTOR_DEPTH, dc)
        return gx + ux * r, predicted_y + uy * r
    qx, qy = _bisector_point(bx, by, gx, w)
    vx, vy = bx - qx, by - qy
    dist = np.sqrt(vx * vx + vy * vy)
    inv = 1.0 / max(dist, 1e-9)
    if strategy == BISECTOR:
        r = min(dist, BISECTOR_DEPTH)
        return qx + vx * (r * inv), qy + vy * (r * inv)
    # NARROW
    frac = min(max((NARROW_FAR - dist) * (1.0 / (NARROW_FAR - NARROW_NEAR)), 0.0), 1.0)
    r = BISECTOR_DEPTH + (NARROW_MAX - BISECTOR_DEPTH) * frac
    r = max(min(r, dist - NARROW_BALL_GAP), 0.0)
    zx, zy = qx + vx * (r * inv), qy + vy * (r * inv)
    lo = min(gx, gx + sgn * prm[_PDEPTH])
    hi = max(gx, gx + sgn * prm[_PDEPTH])
    return min(max(zx, lo), hi), min(max(zy, -prm[_BOXW]), prm[_BOXW])


@jit
def _shot_block(bx, by, bvx, bvy, free, kx, ky, sgn, margin, prm):
    """Block point of a keeper at (kx, ky) and whether the ball is on target (shot_block_point)."""
    gx = -sgn * prm[_HL]
    toward = bvx * -sgn > 1e-6
    t = (gx - bx) / bvx if toward else 0.0                    # time to the goal line
    on = toward and abs(by + bvy * t) <= prm[_GW2] + margin and free
    vv = max(bvx * bvx + bvy * bvy, 1e-12)
    s = min(max(((kx - bx) * bvx + (ky - by) * bvy) / vv, 0.0), t)
    return bx + bvx * s, by + bvy * s, on


# ----------------------------------------------------------------------------- kernels

@jit
def _bisector_kernel(ball, goal_x, w, out):
    for i in range(ball.shape[0]):
        out[i, 0], out[i, 1] = _bisector_point(ball[i, 0], ball[i, 1], goal_x[i], w)


@jit
def _angle_kernel(ball, keeper, goal_x, w, reach, covered, out):
    for i in range(ball.shape[0]):
        if covered:
            out[i] = _covered_angle(ball[i, 0], ball[i, 1], keeper[i, 0], keeper[i, 1], goal_x[i],
                                    w, reach)
        else:
            lo, hi, _, _ = _goal_bearings(ball[i, 0], ball[i, 1], goal_x[i], w)
            out[i] = hi - lo


@jit
def _targets_kernel(keepers, strategy, predicted_y, sign, ball_pos, prm, out):
    B, N = strategy.shape
    for b in range(B):
        for m in range(N):
            out[b, m, 0], out[b, m, 1] = _strategy_target(
                ball_pos[b, 0], ball_pos[b, 1], sign[keepers[m]], strategy[b, m],
                predicted_y[b, m], prm)


@jit
def _block_kernel(keepers, margin, sign, pos, ball_pos, ball_vel, ball_owner, prm, point, on):
    B, N = on.shape
    for b in range(B):
        for m in range(N):
            k = keepers[m]
            point[b, m, 0], point[b, m, 1], on[b, m] = _shot_block(
                ball_pos[b, 0], ball_pos[b, 1], ball_vel[b, 0], ball_vel[b, 1], ball_owner[b] < 0,
                pos[b, k, 0], pos[b, k, 1], sign[k], margin, prm)


@jit
def _strategy_controls_kernel(keepers, cols, strategy, predicted_y, react, sign, pos, vel,
                              ball_pos, ball_vel, ball_owner, prm, move, c_sprint, c_dribble, face,
                              kick, kick_vel, kick_loft, c_tackle, c_catch):
    B, N = strategy.shape
    for b in range(B):
        bx, by = ball_pos[b, 0], ball_pos[b, 1]
        for m in range(N):
            k = keepers[m]
            px, py = pos[b, k, 0], pos[b, k, 1]
            tx, ty = _strategy_target(bx, by, sign[k], strategy[b, m], predicted_y[b, m], prm)
            if react:
                qx, qy, on = _shot_block(bx, by, ball_vel[b, 0], ball_vel[b, 1], ball_owner[b] < 0,
                                         px, py, sign[k], 1.0, prm)
                if on:
                    tx, ty = qx, qy
            it = _intent(KIND_SEEK, px, py, vel[b, k, 0], vel[b, k, 1], tx, ty, 0.0, 0.0, True,
                         0.0, False, ball_owner[b] == k, bx, by, prm)
            _store(b, cols[m], it, False, True, move, c_sprint, c_dribble, face, kick, kick_vel,
                   kick_loft, c_tackle, c_catch)


# ----------------------------------------------------------------------------- public

def _points(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim < 1 or a.shape[-1] != 2:
        raise ValueError(f"{name} must be points of shape (..., 2), got shape {a.shape}")
    return a


def bisector_point(ball: np.ndarray, goal_x: np.ndarray | float,
                   half_goal: float) -> np.ndarray:
    """Where the bisector of the angle post-ball-post meets the goal line.

    Parameters
    ----------
    ball : float (..., 2)
    goal_x : float, broadcastable to ``ball[..., 0]``
    half_goal : float, half the distance between the posts.

    Returns
    -------
    float (..., 2): ``q = (|b p2| p1 + |b p1| p2) / (|b p1| + |b p2|)``
    (a ball on a post gives that post).
    """
    ball = _points(ball, "ball")
    gx = _param(goal_x, ball.shape[:-1], "goal_x")
    b2 = np.ascontiguousarray(ball).reshape(-1, 2)
    out = np.empty_like(b2)
    _bisector_kernel(b2, gx.reshape(-1), float(half_goal), out)
    return out.reshape(ball.shape)


def _angles(ball, keeper, goal_x, half_goal: float, reach: float, covered: bool):
    ball = _points(ball, "ball")
    keeper = ball if keeper is None else _points(keeper, "keeper")
    shape = np.broadcast_shapes(ball.shape, keeper.shape)
    b2 = _param(ball, shape, "ball").reshape(-1, 2)
    k2 = _param(keeper, shape, "keeper").reshape(-1, 2)
    gx = _param(goal_x, shape[:-1], "goal_x").reshape(-1)
    out = np.empty(b2.shape[0])
    _angle_kernel(b2, k2, gx, float(half_goal), float(reach), covered, out)
    return out.reshape(shape[:-1])[()]


def goal_angle(ball: np.ndarray, goal_x: np.ndarray | float, half_goal: float) -> np.ndarray:
    """Angle (rad) the goal mouth subtends at the ball (..., 2), shape ``ball.shape[:-1]``."""
    return _angles(ball, None, goal_x, half_goal, 0.0, False)


def covered_angle(ball: np.ndarray, keeper: np.ndarray, goal_x: np.ndarray | float,
                  half_goal: float, reach: float) -> np.ndarray:
    """Part of the goal angle (rad) a keeper at ``keeper`` (..., 2) with reach ``reach`` blocks.

    Bearings are measured at the ball from the direction of the goal centre;
    the keeper's disc spans ``phi +- asin(reach / |keeper - ball|)``. A keeper
    within ``reach`` of the ball blocks the whole angle. Returns shape
    ``ball.shape[:-1]``; divide by :func:`goal_angle` for a fraction.
    """
    return _angles(ball, keeper, goal_x, half_goal, reach, True)


def _check_strategy(strategy: np.ndarray, shape) -> np.ndarray:
    s = np.asarray(strategy)
    if not np.issubdtype(s.dtype, np.integer):
        raise TypeError(f"strategy must be integers in 0..3 {STRATEGY_NAMES}, got {s.dtype}")
    s = _param(s, shape, "strategy", np.int64)
    if (s < 0).any() or (s >= N_STRATEGIES).any():
        raise ValueError(f"strategy must be in 0..3 {STRATEGY_NAMES}, got {np.unique(s).tolist()}")
    return s


def _check_predicted_y(predicted_y, strategy: np.ndarray, geo: Geometry) -> np.ndarray:
    """predicted_y (B, N) where some strategy is PREDICT (zeros, unused, elsewhere)."""
    if not (strategy == PREDICT).any():
        return np.zeros(strategy.shape)
    if predicted_y is None:
        raise ValueError("strategy PREDICT (3) needs predicted_y (B, N)")
    w = geo.pitch.goal_width / 2.0
    py = _param(predicted_y, strategy.shape, "predicted_y")
    if not (np.isfinite(py).all() and (np.abs(py) <= w).all()):
        raise ValueError(f"predicted_y must be a finite y inside the goal mouth, |y| <= {w}")
    return py


def strategy_targets(state: WorldState, geo: Geometry, keepers: np.ndarray,
                     strategy: np.ndarray, predicted_y: np.ndarray | None = None) -> np.ndarray:
    """Target positions (B, N, 2) of each keeper under his strategy (module docstring).

    Parameters
    ----------
    keepers : int (N,)
        Player indices (usually goalkeepers; any player's own goal is used).
    strategy : int (B, N)
        ``LINE``, ``BISECTOR``, ``NARROW`` or ``PREDICT``.
    predicted_y : float (B, N), optional
        The predicted shot target's y in the goal mouth (``|y| <= goal_width / 2``);
        required where the strategy is ``PREDICT``.
    """
    k = _check_players(keepers, state.n_players)
    s = _check_strategy(strategy, (state.n_envs, k.shape[0]))
    py = _check_predicted_y(predicted_y, s, geo)
    A = _arrays(geo)
    out = np.empty((state.n_envs, k.shape[0], 2))
    _targets_kernel(k, s, py, A.sign, state.ball_pos, A.prm, out)
    return out


def shot_block_point(state: WorldState, geo: Geometry, keepers: np.ndarray,
                     margin: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Reaction to a shot: where to meet a free ball heading into each keeper's goal.

    The ball is "on target" when it is free and its straight line crosses the
    keeper's goal line ahead of it within ``goal_width / 2 + margin`` of the
    centre. The block point is the foot of the perpendicular from the keeper
    onto that line, kept between the ball and the goal line.

    Returns
    -------
    point : float (B, N, 2)
    on_target : bool (B, N)
    """
    k = _check_players(keepers, state.n_players)
    A = _arrays(geo)
    B, N = state.n_envs, k.shape[0]
    point, on = np.empty((B, N, 2)), np.empty((B, N), dtype=bool)
    _block_kernel(k, float(margin), A.sign, state.pos, state.ball_pos, state.ball_vel,
                  state.ball_owner, A.prm, point, on)
    return point, on


def strategy_controls(state: WorldState, geo: Geometry, keepers: np.ndarray,
                      strategy: np.ndarray, predicted_y: np.ndarray | None = None,
                      react: bool = False) -> Controls:
    """Controls (B, N): go to the strategy's target (sprinting), catch always on.

    With ``react`` a keeper facing a shot on target (:func:`shot_block_point`)
    sprints to the block point instead; the positioning is the strategy, the
    reaction is the same for all four.
    """
    A = _arrays(geo)
    k, cols = _players_cols(A, keepers, state.n_players)
    B, N = state.n_envs, k.shape[0]
    s = _check_strategy(strategy, (B, N))
    py = _check_predicted_y(predicted_y, s, geo)
    c = Controls.idle(B, N)
    _strategy_controls_kernel(k, cols, s, py, bool(react), A.sign, state.pos, state.vel,
                              state.ball_pos, state.ball_vel, state.ball_owner, A.prm, c.move,
                              c.sprint, c.dribble, c.face, c.kick, c.kick_vel, c.kick_loft,
                              c.tackle, c.catch)
    return c
