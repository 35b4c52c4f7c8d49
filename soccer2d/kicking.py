"""Ballistics: the kick velocity that sends the ball to a point.

A rolling ball's speed decays by ``delta = ball_decay`` per step of ``dt``, so
after travelling a distance ``D`` from initial speed ``v`` it arrives with
speed ``v_arr`` where ``D = dt * (v - v_arr) / (1 - delta)`` (a geometric
series). Hence the ground kick for distance ``D`` arriving at ``v_arr`` is

    v = D * (1 - delta) / dt + v_arr.

A lofted ball stays airborne ``k * v`` steps (``k = loft_steps_per_mps``) at
almost constant speed, covering about ``k * v**2 * dt``; the lofted kick that
lands at distance ``D`` is ``v = sqrt(D / (k * dt))``. Speeds are capped at
``max_kick_speed``: a target out of range falls short.
"""

from __future__ import annotations

import numpy as np

from .config import PhysicsConfig


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = np.sqrt(v[..., 0] ** 2 + v[..., 1] ** 2)
    safe = np.where(n > 1e-9, n, 1.0)
    return v / safe[..., None], n


def ground_kick(src: np.ndarray, dst: np.ndarray, physics: PhysicsConfig,
                arrive_speed: float | np.ndarray = 3.0) -> np.ndarray:
    """Velocity (..., 2) of a ground kick from ``src`` to arrive at ``dst`` (..., 2)."""
    u, dist = _unit(dst - src)
    v = dist * (1.0 - physics.ball_decay) / physics.dt + arrive_speed
    return u * np.minimum(v, physics.max_kick_speed)[..., None]


def lofted_kick(src: np.ndarray, dst: np.ndarray, physics: PhysicsConfig) -> np.ndarray:
    """Velocity (..., 2) of a lofted kick from ``src`` landing near ``dst`` (..., 2)."""
    u, dist = _unit(dst - src)
    k = max(physics.loft_steps_per_mps, 1e-9)
    v = np.sqrt(dist / (k * physics.dt))
    return u * np.minimum(v, physics.max_kick_speed)[..., None]


def shot(src: np.ndarray, dst: np.ndarray, physics: PhysicsConfig,
         power: float | np.ndarray = 1.0) -> np.ndarray:
    """Velocity (..., 2) of a shot at ``dst``: ``power * max_kick_speed``."""
    u, _ = _unit(dst - src)
    return u * (np.asarray(power) * physics.max_kick_speed)[..., None]


def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` over the last axis (zero vectors stay zero)."""
    return _unit(v)[0]
