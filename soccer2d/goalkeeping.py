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

from .controls import Controls
from .physics import Geometry
from .skills import KIND_SEEK, _assemble, _c, _check_players, _cunit, _f, _norm, _param, _unit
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
    ball = np.asarray(ball, dtype=float)
    gx = np.broadcast_to(np.asarray(goal_x, dtype=float), ball.shape[:-1])
    return _f(_bisector_c(_c(ball), gx, half_goal))


def _bisector_c(b: np.ndarray, gx: np.ndarray, w: float) -> np.ndarray:
    """Complex bisector foot ``q`` on the goal line ``x = gx`` (posts at y = -w, +w)."""
    d1 = np.abs(b - (gx - 1j * w))     # to p1 = (g, -w)
    d2 = np.abs(b - (gx + 1j * w))     # to p2 = (g, +w)
    return gx + (1j * w) * ((d1 - d2) / np.maximum(d1 + d2, 1e-12))


def _goal_bearings(ball, goal_x, half_goal):
    b = _c(np.asarray(ball, dtype=float))
    gx = np.broadcast_to(np.asarray(goal_x, dtype=float), b.shape)
    ref, n = _cunit(gx - b)
    ref = np.where(n > 1e-12, ref, 1.0)
    a1 = np.angle((gx - 1j * half_goal - b) * np.conj(ref))
    a2 = np.angle((gx + 1j * half_goal - b) * np.conj(ref))
    return np.minimum(a1, a2), np.maximum(a1, a2), b, ref


def goal_angle(ball: np.ndarray, goal_x: np.ndarray | float, half_goal: float) -> np.ndarray:
    """Angle (rad) the goal mouth subtends at the ball (..., 2), shape ``ball.shape[:-1]``."""
    lo, hi, _, _ = _goal_bearings(ball, goal_x, half_goal)
    return hi - lo


def covered_angle(ball: np.ndarray, keeper: np.ndarray, goal_x: np.ndarray | float,
                  half_goal: float, reach: float) -> np.ndarray:
    """Part of the goal angle (rad) a keeper at ``keeper`` (..., 2) with reach ``reach`` blocks.

    Bearings are measured at the ball from the direction of the goal centre;
    the keeper's disc spans ``phi +- asin(reach / |keeper - ball|)``. A keeper
    within ``reach`` of the ball blocks the whole angle. Returns shape
    ``ball.shape[:-1]``; divide by :func:`goal_angle` for a fraction.
    """
    lo, hi, b, ref = _goal_bearings(ball, goal_x, half_goal)
    kb = _c(np.asarray(keeper, dtype=float)) - b
    dk = np.abs(kb)
    phi = np.angle(kb * np.conj(ref))
    half = np.arcsin(np.clip(reach / np.maximum(dk, 1e-12), 0.0, 1.0))
    cov = np.maximum(np.minimum(hi, phi + half) - np.maximum(lo, phi - half), 0.0)
    return np.where(dk <= reach, hi - lo, cov)


def _check_strategy(strategy: np.ndarray, shape) -> np.ndarray:
    s = np.asarray(strategy)
    if not np.issubdtype(s.dtype, np.integer):
        raise TypeError(f"strategy must be integers in 0..3 {STRATEGY_NAMES}, got {s.dtype}")
    s = _param(s, shape, "strategy", np.int64)
    if (s < 0).any() or (s >= N_STRATEGIES).any():
        raise ValueError(f"strategy must be in 0..3 {STRATEGY_NAMES}, got {np.unique(s).tolist()}")
    return s


def _targets_c(state: WorldState, geo: Geometry, sgn: np.ndarray, strategy,
               predicted_y: np.ndarray | None) -> np.ndarray:
    """Complex (B, N) strategy targets; ``sgn`` (N,) attacking directions, strategy int
    (B, N) or a single int."""
    pitch = geo.pitch
    w = pitch.goal_width / 2.0
    gx = -sgn * pitch.half_length                                    # (N,)
    b = _c(state.ball_pos)[:, None]                                  # (B, 1)
    single = isinstance(strategy, (int, np.integer))
    present = (np.arange(N_STRATEGIES) == int(strategy)) if single else \
        (np.bincount(strategy.ravel(), minlength=N_STRATEGIES) > 0)
    want = present.__getitem__
    out = None if single else np.zeros(strategy.shape, complex)
    if want(LINE):
        line = (gx + sgn * LINE_DEPTH) + 1j * np.clip(b.imag, -w, w)
        out = line if single else np.where(strategy == LINE, line, 0j)
    if want(BISECTOR) or want(NARROW):
        q = _bisector_c(b, gx, w)
        v = b - q
        dist = np.abs(v)
        inv = 1.0 / np.maximum(dist, 1e-9)
        if want(BISECTOR):
            bis = q + v * (np.minimum(dist, BISECTOR_DEPTH) * inv)
            out = bis if single else np.where(strategy == BISECTOR, bis, out)
        if want(NARROW):
            frac = np.clip((NARROW_FAR - dist) * (1.0 / (NARROW_FAR - NARROW_NEAR)), 0.0, 1.0)
            r = BISECTOR_DEPTH + (NARROW_MAX - BISECTOR_DEPTH) * frac
            r = np.maximum(np.minimum(r, dist - NARROW_BALL_GAP), 0.0)
            z = q + v * (r * inv)
            lo = np.minimum(gx, gx + sgn * pitch.penalty_depth)
            hi = np.maximum(gx, gx + sgn * pitch.penalty_depth)
            nar = np.clip(z.real, lo, hi) + 1j * np.clip(z.imag, -geo.box_half_w, geo.box_half_w)
            out = nar if single else np.where(strategy == NARROW, nar, out)
    if want(PREDICT):
        if predicted_y is None:
            raise ValueError("strategy PREDICT (3) needs predicted_y (B, N)")
        py = _param(predicted_y, (state.n_envs, sgn.shape[0]), "predicted_y")
        if not (np.isfinite(py).all() and (np.abs(py) <= w).all()):
            raise ValueError(f"predicted_y must be a finite y inside the goal mouth, |y| <= {w}")
        cpt = gx + 1j * py
        uc, dc = _cunit(b - cpt)
        pred = cpt + uc * np.minimum(BISECTOR_DEPTH, dc)
        out = pred if single else np.where(strategy == PREDICT, pred, out)
    return out if out.shape == (state.n_envs, sgn.shape[0]) else \
        np.broadcast_to(out, (state.n_envs, sgn.shape[0]))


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
    return _f(_targets_c(state, geo, geo.sign[k], s, predicted_y))


def _block_c(state: WorldState, geo: Geometry, keepers: np.ndarray, sgn: np.ndarray,
             margin: float = 1.0):
    w = geo.pitch.goal_width / 2.0
    gx = -sgn * geo.pitch.half_length
    b = _c(state.ball_pos)[:, None]
    v = _c(state.ball_vel)[:, None]
    toward = (v.real * -sgn) > 1e-6
    t = np.where(toward, (gx - b.real) / np.where(toward, v.real, 1.0), 0.0)   # time to line
    on = toward & (np.abs(b.imag + v.imag * t) <= w + margin) & (state.ball_owner < 0)[:, None]
    kp = _c(state.pos)[:, keepers]
    vv = np.maximum(np.abs(v) ** 2, 1e-12)
    s = np.clip(((kp - b) * np.conj(v)).real / vv, 0.0, t)
    return b + v * s, on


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
    point, on = _block_c(state, geo, k, geo.sign[k], margin)
    return _f(point), on


def strategy_controls(state: WorldState, geo: Geometry, keepers: np.ndarray,
                      strategy: np.ndarray, predicted_y: np.ndarray | None = None,
                      react: bool = False) -> Controls:
    """Controls (B, N): go to the strategy's target (sprinting), catch always on.

    With ``react`` a keeper facing a shot on target (:func:`shot_block_point`)
    sprints to the block point instead; the positioning is the strategy, the
    reaction is the same for all four.
    """
    k = _check_players(keepers, state.n_players)
    B, N = state.n_envs, k.shape[0]
    s = _check_strategy(strategy, (B, N))
    target = _targets_c(state, geo, geo.sign[k], s, predicted_y)
    if react:
        point, on = _block_c(state, geo, k, geo.sign[k])
        target = np.where(on, point, target)
    c = _assemble(state, geo, k, np.full((B, N), KIND_SEEK), target, np.zeros((B, N), complex),
                  np.ones((B, N), dtype=bool))
    c.catch[:] = True
    return c
