"""Ballistics: the kick speed that sends the ball a distance ``D``.

A rolling ball's speed decays by ``d = ball_decay`` per step of ``dt``, so
after travelling ``D`` from initial speed ``v`` it arrives with speed
``v_arr`` where ``D = dt * (v - v_arr) / (1 - d)`` (a geometric series).
Hence the ground kick for distance ``D`` arriving at ``v_arr`` is

    v = D * (1 - d) / dt + v_arr.

A lofted ball stays airborne ``k * v`` steps (``k = loft_steps_per_mps``) at
almost constant speed, covering about ``k * v**2 * dt``; the lofted kick that
lands at distance ``D`` is ``v = sqrt(D / (k * dt))``. Speeds are capped at
``max_kick_speed``: a target out of range falls short.

These scalar functions are compiled (:mod:`soccer2d._jit`) and shared by the
GRF passes (:mod:`soccer2d.actions.grf`) and the pass skill
(:mod:`soccer2d.skills`).
"""

from __future__ import annotations

import numpy as np

from ._jit import jit


@jit
def ground_kick_speed(dist: float, arrive_speed: float, ball_decay: float, dt: float,
                      max_speed: float) -> float:
    """Speed of a ground kick covering ``dist`` and arriving at ``arrive_speed`` (capped)."""
    return min(dist * (1.0 - ball_decay) / dt + arrive_speed, max_speed)


@jit
def lofted_kick_speed(dist: float, loft_steps_per_mps: float, dt: float, max_speed: float) -> float:
    """Speed of a lofted kick landing about ``dist`` away (capped)."""
    k = max(loft_steps_per_mps, 1e-9)
    return min(np.sqrt(dist / (k * dt)), max_speed)


# --- the same rules on arrays of points ------------------------------------------
def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` over the last axis (zero vectors stay zero)."""
    v = np.asarray(v, dtype=np.float64)
    n = np.sqrt(v[..., 0] ** 2 + v[..., 1] ** 2)
    return v / np.where(n > 1e-9, n, 1.0)[..., None]


@jit
def _ground_speeds(dist, arrive, ball_decay, dt, max_speed, out):
    for i in range(dist.shape[0]):
        out[i] = ground_kick_speed(dist[i], arrive[i], ball_decay, dt, max_speed)


def ground_kick(src: np.ndarray, dst: np.ndarray, physics, arrive_speed=3.0) -> np.ndarray:
    """Velocity (..., 2) of a ground kick from ``src`` to arrive at ``dst`` (..., 2),
    by :func:`ground_kick_speed`."""
    d = np.asarray(dst, dtype=np.float64) - np.asarray(src, dtype=np.float64)
    dist = np.sqrt(d[..., 0] ** 2 + d[..., 1] ** 2)
    arrive = np.broadcast_to(np.asarray(arrive_speed, dtype=np.float64), dist.shape)
    speed = np.empty(dist.size)
    _ground_speeds(np.ascontiguousarray(dist).ravel(), np.ascontiguousarray(arrive).ravel(),
                   physics.ball_decay, physics.dt, physics.max_kick_speed, speed)
    return unit(d) * speed.reshape(dist.shape)[..., None]


def shot(src: np.ndarray, dst: np.ndarray, physics, power=1.0) -> np.ndarray:
    """Velocity (..., 2) of a shot from ``src`` at ``dst``: ``power * max_kick_speed``."""
    d = np.asarray(dst, dtype=np.float64) - np.asarray(src, dtype=np.float64)
    return unit(d) * (np.asarray(power) * physics.max_kick_speed)[..., None]
