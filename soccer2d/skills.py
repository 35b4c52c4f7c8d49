"""Skills for layered learning, built on the basic physics intents.

HILA (section 4, Fig. 2) decomposes a player's task into layers: individual
skills (positioning, dribbling, kicking), then collaborative ones (passing,
interception), then adversarial ones (shooting, goaltending). This module is
the individual layer: each skill maps the world state to the low-level
:class:`~soccer2d.controls.Controls` of a list of players, for the whole batch
at once (no Python loop over envs or players).

Every skill has the signature ``skill(state, geo, players, ...params)`` where
``players`` is an int array (N,) of player indices and each parameter has
shape (B, N, ...) (anything broadcastable to it is accepted); it returns a
``Controls`` of shape (B, N) to be written with ``Controls.overwrite``.

Movement model used by the skills (it is the physics' own, see
:mod:`soccer2d.physics`): ``v' = d v + a u dt`` with ``d = player_decay``,
``|u| <= 1``, then ``x' = x + v' dt``. With no command a player glides
``|v| dt d / (1 - d)`` before stopping.

* ``go_to`` (arrive): the desired velocity points at the target with speed
  ``min(top, dist (1 - d) / dt)``; a player moving at that speed and then
  gliding covers exactly ``dist``, so inside the braking distance the player
  slows down and converges geometrically (``dist' = d * dist``) without
  overshooting. The command is ``u = (v_des - d v) / (a dt)`` clipped to
  norm 1 (full braking when it cannot be reached in one step).
* ``intercept``: the ball's rolling path is predicted with the decay model
  ``x(n) = x0 + v dt (1 - d^n) / (1 - d)`` (``d = ball_decay``; an airborne
  ball decays by ``ball_air_decay`` until it lands, loses ``landing_factor``,
  then rolls; a ball slower than ``ball_stop_speed`` stops) for
  ``n = 0 .. INTERCEPT_HORIZON``; the player's reach after ``n`` steps is his
  glide ``x + v dt d (1 - d^n) / (1 - d)`` plus the distance ``R(n)`` a
  sprint from rest covers in ``n`` steps, plus ``control_radius``. The
  target is the earliest reachable point (the ball's final point if none).
  An owned ball is predicted to keep its (the owner's) velocity.
* ``pass_to``: the receiver is led: aim at ``receiver + receiver_vel * T``
  where ``T`` is the travel time of the kick to that point (two fixed-point
  iterations). Ground kick: ``v0 = D (1 - d) / dt + v_arr`` and ``T = n dt``
  with ``d^n = v_arr / v0``; lofted kick: ``v0 = sqrt(D / (k dt))``,
  ``T = k v0 dt`` (:mod:`soccer2d.kicking`).
* ``pass_to`` and ``shoot_at``: the kick is aimed from the ball's position.
  The ball owner kicks (and brakes); a player who does not own the ball
  sprints to it with ``kick`` set, so he kicks it first-time as soon as a
  free ball is within ``kickable_radius`` (a ball owned by someone else is
  simply chased).

Discrete skill actions (:func:`skill_controls`, the action space of the
tabular learners); directions are in the player's *attacking frame*
(0 deg = towards the opponent goal, 90 deg = to the left of that direction; for
team 1 the frame is rotated by 180 deg, the pitch's own symmetry):

====  ==================  ====================================================
int   name                skill
====  ==================  ====================================================
0     hold                brake to a standstill
1     go_home             go to the roster home position
2     intercept           run to the earliest reachable point of the ball path
3-10  dribble_<deg>       dribble towards 0, 45, ..., 315 deg (attacking frame)
11    shoot_centre        full-power shot at the centre of the opponent goal
12    shoot_near_post     shot ``POST_INSET`` inside the post on the ball's side
13    shoot_far_post      shot ``POST_INSET`` inside the other post
14+k  pass_<k>            ground pass to teammate k (the player's teammates
                          in roster order, himself excluded)
====  ==================  ====================================================

The number of actions depends on the team size: ``n_skill_actions(roster,
player) = 14 + (team size - 1)``; an action outside that range raises.
"""

from __future__ import annotations

import functools
import weakref

import numpy as np

from .config import PhysicsConfig
from .controls import Controls
from .physics import Geometry
from .state import Roster, WorldState

INTERCEPT_HORIZON = 40      # steps (4 s) of ball-path prediction
PASS_ARRIVE_SPEED = 3.0     # m/s, speed of a ground pass when it reaches the receiver
POST_INSET = 1.0            # m, how far inside a post the post shots aim
FACE_MIN_DIST = 0.05        # m, closer than this go_to keeps the current facing

KIND_SEEK, KIND_DRIBBLE, KIND_KICK = 0, 1, 2

SKILL_NAMES: tuple[str, ...] = (
    "hold", "go_home", "intercept",
    "dribble_0", "dribble_45", "dribble_90", "dribble_135",
    "dribble_180", "dribble_225", "dribble_270", "dribble_315",
    "shoot_centre", "shoot_near_post", "shoot_far_post",
)
N_FIXED_SKILLS = len(SKILL_NAMES)  # 14; pass actions follow
_ANG = np.deg2rad(np.arange(8) * 45.0)
_DRIBBLE_DIRS = np.stack([np.cos(_ANG), np.sin(_ANG)], axis=1)  # (8, 2) attacking frame
_DRIBBLE_DIRS[np.abs(_DRIBBLE_DIRS) < 1e-12] = 0.0


# ----------------------------------------------------------------------------- helpers
# Internally 2-D vectors are complex numbers ``x + iy`` (a zero-copy view of a
# (..., 2) float64 array): a norm, a rotation or a dot product is then one
# numpy call, which matters at batch size 1 where the per-call overhead
# dominates. Public functions take and return (..., 2) float arrays.

def _c(a: np.ndarray) -> np.ndarray:
    """(..., 2) float -> (...) complex (a view when possible; never write into it)."""
    if a.dtype != np.float64 or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=np.float64)
    return a.view(np.complex128)[..., 0]


def _f(z: np.ndarray) -> np.ndarray:
    """(...) complex -> (..., 2) float."""
    z = np.asarray(z, dtype=np.complex128)
    if not z.flags.c_contiguous:
        z = z.copy()
    return z[..., None].view(np.float64)


def _norm(v: np.ndarray) -> np.ndarray:
    return np.hypot(v[..., 0], v[..., 1])


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (zero vectors stay zero) and norms over the last axis."""
    n = _norm(v)
    return v / np.where(n > 1e-9, n, 1.0)[..., None], n


def _cunit(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Complex unit vectors (0 stays 0) and norms."""
    n = np.abs(z)
    return z / np.maximum(n, 1e-9), n


def _check_players(players: np.ndarray, n_players: int) -> np.ndarray:
    p = np.asarray(players)
    if p.ndim != 1 or not np.issubdtype(p.dtype, np.integer):
        raise TypeError(f"players must be a 1-D integer array of player indices, got "
                        f"dtype {p.dtype} and shape {p.shape}")
    if p.size and (p.min() < 0 or p.max() >= n_players):
        raise ValueError(f"player indices must be in [0, {n_players}), got {p.tolist()}")
    return p.astype(np.int64, copy=False)


def _param(x, shape: tuple[int, ...], name: str, dtype=float) -> np.ndarray:
    try:
        return np.broadcast_to(np.asarray(x, dtype=dtype), shape)
    except ValueError:
        raise ValueError(f"{name} must be broadcastable to shape {shape}, "
                         f"got shape {np.shape(x)}") from None


def _check_finite(x: np.ndarray, name: str) -> None:
    if not np.isfinite(x).all():
        raise ValueError(f"{name} must be finite (no NaN or inf)")


@functools.lru_cache(maxsize=32)
def _reach_tables(physics: PhysicsConfig, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """``R[n]``: distance a sprint from rest covers in ``n`` steps; ``G[n]``: glide factor.

    ``G[n] = dt * sum_{j=1..n} d^j`` so a player with velocity ``v`` and no
    command is at ``x + v G[n]`` after ``n`` steps. Both have shape (horizon + 1,).
    """
    d, dt = physics.player_decay, physics.dt
    R = np.zeros(horizon + 1)
    v = x = 0.0
    for n in range(1, horizon + 1):
        v = min(d * v + physics.sprint_accel * dt, physics.sprint_top_speed)
        x += v * dt
        R[n] = x
    n = np.arange(horizon + 1)
    G = dt * d * (1.0 - d ** n) / (1.0 - d) if d < 1.0 else dt * n.astype(float)
    R.setflags(write=False)
    G.setflags(write=False)
    return R, G


_MATES: "weakref.WeakKeyDictionary[Geometry, np.ndarray]" = weakref.WeakKeyDictionary()


def teammates_table(geo: Geometry) -> np.ndarray:
    """``mates[p, k]``: the k-th teammate of player p (roster order, p excluded), -1 pad.

    Returns
    -------
    int array (P, max team size - 1)
    """
    t = _MATES.get(geo)
    if t is None:
        team = geo.team
        P = team.shape[0]
        width = max(int(max((team == 0).sum(), (team == 1).sum())) - 1, 0)
        t = np.full((P, width), -1, dtype=np.int64)
        for p in range(P):  # once per roster, not per step
            m = [q for q in range(P) if team[q] == team[p] and q != p]
            t[p, :len(m)] = m
        t.setflags(write=False)
        _MATES[geo] = t
    return t


# ----------------------------------------------------------------------------- primitives

def _seek(pos: np.ndarray, vel: np.ndarray, target: np.ndarray, sprint,
          ph: PhysicsConfig, min_speed=0.0) -> tuple[np.ndarray, np.ndarray]:
    """Arrive steering on complex (B, N) arrays: the move command and the facing."""
    dz = target - pos
    dist = np.abs(dz)
    u = dz / np.maximum(dist, 1e-9)
    if isinstance(sprint, (bool, np.bool_)):
        top = ph.sprint_top_speed if sprint else ph.top_speed
        inv_acc = 1.0 / ((ph.sprint_accel if sprint else ph.accel) * ph.dt)
    else:
        top = np.where(sprint, ph.sprint_top_speed, ph.top_speed)
        inv_acc = np.where(sprint, 1.0 / (ph.sprint_accel * ph.dt), 1.0 / (ph.accel * ph.dt))
    # arrive profile dist (1 - d) / dt, at least min_speed, at most top and dist / dt
    speed = np.minimum(np.maximum(dist * ((1.0 - ph.player_decay) / ph.dt), min_speed),
                       np.minimum(dist * (1.0 / ph.dt), top))
    move = (u * speed - ph.player_decay * vel) * inv_acc
    move /= np.maximum(np.abs(move), 1.0)
    face = np.where(dist > FACE_MIN_DIST, u, 0.0)
    return move, face


def _assemble(state: WorldState, geo: Geometry, players: np.ndarray, kind: np.ndarray,
              target: np.ndarray, vec: np.ndarray, sprint,
              min_speed=0.0, loft=False, owner: np.ndarray | None = None,
              tackle: np.ndarray | None = None, catch: np.ndarray | None = None) -> Controls:
    """Controls (B, N) from per-player primitive intents (complex ``target``, ``vec``).

    ``kind`` (B, N): ``KIND_SEEK`` (arrive at ``target``), ``KIND_DRIBBLE``
    (dribble along ``vec``) or ``KIND_KICK`` (kick with velocity ``vec``: the
    owner kicks and brakes, anyone else sprints to the ball with kick set).
    """
    ph = geo.physics
    pos = _c(state.pos)[:, players]
    vel = _c(state.vel)[:, players]
    shape = kind.shape
    if owner is None:
        owner = state.ball_owner[:, None] == players[None, :]
    kick = kind == KIND_KICK
    any_kick = kick.any()
    drib = kind == KIND_DRIBBLE
    any_drib = drib.any()
    if any_kick:
        chase = kick & ~owner
        own_kick = kick & owner
        tgt = np.where(chase, _c(state.ball_pos)[:, None], np.where(own_kick, pos, target))
        sprint = sprint | chase
        min_speed = np.where(chase, ph.sprint_top_speed, min_speed)
    else:
        tgt = target
    if any_drib:
        sprint = sprint & ~drib
    move, face = _seek(pos, vel, tgt, sprint, ph, min_speed)
    if any_drib or any_kick:
        vu = vec / np.maximum(np.abs(vec), 1e-9)
        if any_drib:
            move = np.where(drib, vu, move)
        face = np.where(drib | own_kick if any_kick else drib, vu, face)
        kick_vel = np.where(kick, vec, 0.0) if any_kick else np.zeros(shape, complex)
    else:
        kick_vel = np.zeros(shape, complex)
    if isinstance(sprint, np.ndarray) and sprint.shape == shape:
        sp = sprint
    else:
        sp = np.full(shape, bool(sprint)) if np.ndim(sprint) == 0 else \
            np.array(np.broadcast_to(sprint, shape))
    zb = np.zeros(shape, dtype=bool)
    return Controls(move=move[..., None].view(np.float64), sprint=sp, dribble=drib,
                    face=face[..., None].view(np.float64), kick=kick,
                    kick_vel=kick_vel[..., None].view(np.float64),
                    kick_loft=(kick & loft) if any_kick else zb.copy(),
                    tackle=zb if tackle is None else tackle,
                    catch=zb.copy() if catch is None else catch)


@functools.lru_cache(maxsize=32)
def _decay_powers(physics: PhysicsConfig, horizon: int) -> np.ndarray:
    k = np.arange(horizon, dtype=float)
    out = physics.ball_decay ** k
    out.setflags(write=False)
    return out


def _path(physics: PhysicsConfig, horizon: int, ball_pos: np.ndarray, ball_vel: np.ndarray,
          ball_air: np.ndarray, owned: np.ndarray) -> np.ndarray:
    """Complex (M, horizon + 1) predicted ball positions of M balls (see predict_ball_path)."""
    H = int(horizon)
    speed = np.abs(ball_vel)[:, None]
    if (ball_air <= 0).all():
        factor = _decay_powers(physics, H)[None, :]
        factor = np.where(speed * factor < physics.ball_stop_speed, 0.0, factor)
        factor[:, 0] = 1.0
    else:
        k = np.arange(H, dtype=float)[None, :]  # the velocity used by step k + 1
        A = np.ceil(ball_air)[:, None]
        land = np.where(A > 0, physics.landing_factor, 1.0)
        factor = np.where(k < A, physics.ball_air_decay ** k,
                          physics.ball_air_decay ** A * land * physics.ball_decay ** (k - A))
        factor = np.where((k >= A) & (speed * factor < physics.ball_stop_speed) & (k > 0),
                          0.0, factor)
    if owned.any():
        factor = np.where(owned[:, None], 1.0, factor)
    disp = np.zeros((factor.shape[0], H + 1))
    np.cumsum(factor * physics.dt, axis=1, out=disp[:, 1:])
    return ball_pos[:, None] + ball_vel[:, None] * disp


def _ball_path(state: WorldState, physics: PhysicsConfig, horizon: int) -> np.ndarray:
    return _path(physics, horizon, _c(state.ball_pos), _c(state.ball_vel), state.ball_air,
                 state.ball_owner >= 0)


def predict_ball_path(state: WorldState, physics: PhysicsConfig,
                      horizon: int = INTERCEPT_HORIZON) -> np.ndarray:
    """Predicted ball positions after ``n = 0 .. horizon`` steps, shape (B, horizon + 1, 2).

    A free grounded ball follows ``x(n) = x0 + v dt (1 - d^n) / (1 - d)``
    (``d = ball_decay``) and stops once slower than ``ball_stop_speed``; an
    airborne ball with ``A = ceil(ball_air)`` steps left decays by
    ``ball_air_decay`` for ``A`` steps, then its speed is multiplied by
    ``landing_factor`` and it rolls. An owned ball keeps its velocity (the
    owner's). Lines and players are ignored.
    """
    return _f(_ball_path(state, physics, horizon))


def _intercept_c(state: WorldState, geo: Geometry, players: np.ndarray,
                 horizon: int = INTERCEPT_HORIZON):
    ph = geo.physics
    path = _ball_path(state, ph, horizon)                               # (B, H+1)
    R, G = _reach_tables(ph, int(horizon))
    pos = _c(state.pos)[:, players]
    me = pos[:, :, None] + _c(state.vel)[:, players][:, :, None] * G    # (B, N, H+1)
    ok = np.abs(path[:, None, :] - me) <= R + ph.control_radius
    ok[..., -1] = True
    steps = ok.argmax(axis=2)
    point = path[np.arange(path.shape[0])[:, None], steps]
    need = np.minimum(np.abs(point - pos) / (np.maximum(steps, 1) * ph.dt), ph.sprint_top_speed)
    return point, steps, need


def _intercept_pairs(state: WorldState, geo: Geometry, rows: np.ndarray, who: np.ndarray,
                     horizon: int = INTERCEPT_HORIZON):
    """Like ``_intercept_c`` for K (env, player) pairs only: point, steps, need of shape (K,)."""
    ph = geo.physics
    path = _path(ph, horizon, _c(state.ball_pos)[rows], _c(state.ball_vel)[rows],
                 state.ball_air[rows], state.ball_owner[rows] >= 0)     # (K, H+1)
    R, G = _reach_tables(ph, int(horizon))
    pos = _c(state.pos)[rows, who]
    me = pos[:, None] + _c(state.vel)[rows, who][:, None] * G
    ok = np.abs(path - me) <= R + ph.control_radius
    ok[:, -1] = True
    steps = ok.argmax(axis=1)
    point = path[np.arange(path.shape[0]), steps]
    need = np.minimum(np.abs(point - pos) / (np.maximum(steps, 1) * ph.dt), ph.sprint_top_speed)
    return point, steps, need


def intercept_point(state: WorldState, geo: Geometry, players: np.ndarray,
                    horizon: int = INTERCEPT_HORIZON) -> tuple[np.ndarray, np.ndarray]:
    """Earliest point of the predicted ball path each player can reach.

    Returns
    -------
    point : float (B, N, 2)
        The ball's predicted position at the earliest reachable step (its
        final predicted position if no step within the horizon is reachable).
    steps : int (B, N)
        That step ``n`` (``horizon`` if unreachable).
    """
    p = _check_players(players, state.n_players)
    point, steps, _ = _intercept_c(state, geo, p, horizon)
    return _f(point), steps


def _pass_c(state: WorldState, geo: Geometry, src: np.ndarray, receivers: np.ndarray,
            lofted=False, arrive_speed: float = PASS_ARRIVE_SPEED) -> np.ndarray:
    """Complex kick velocity from ``src`` (complex, broadcastable) to ``receivers``."""
    ph = geo.physics
    rows = np.arange(state.n_envs).reshape((-1,) + (1,) * (receivers.ndim - 1))
    rp = _c(state.pos)[rows, receivers]
    rv = _c(state.vel)[rows, receivers]
    d, dt, k = ph.ball_decay, ph.dt, max(ph.loft_steps_per_mps, 1e-9)
    c1 = (1.0 - d) / dt
    aim = rp
    for _ in range(2):
        D = np.abs(aim - src)
        if np.any(lofted):
            v_l = np.minimum(np.sqrt(D / (k * dt)), ph.max_kick_speed)
        if np.all(lofted):
            T = k * dt * v_l
        else:
            v_g = np.minimum(D * c1 + arrive_speed, ph.max_kick_speed)
            ratio = np.maximum(1.0 - D * c1 / v_g, d ** INTERCEPT_HORIZON)
            T = np.log(ratio) * (dt / np.log(d))
            if np.any(lofted):
                T = np.where(lofted, k * dt * v_l, T)
        aim = rp + rv * T
    u, D = _cunit(aim - src)
    v_g = np.minimum(D * c1 + arrive_speed, ph.max_kick_speed)
    if np.any(lofted):
        v_g = np.where(lofted, np.minimum(np.sqrt(D / (k * dt)), ph.max_kick_speed), v_g)
    return u * v_g


def pass_velocity(state: WorldState, geo: Geometry, players: np.ndarray,
                  receivers: np.ndarray, lofted: np.ndarray | bool = False,
                  arrive_speed: float = PASS_ARRIVE_SPEED) -> np.ndarray:
    """Kick velocity (B, N, 2) of a pass from the ball to each receiver (B, N), leading him.

    The aim point is ``r + r_vel * T`` (receiver position and velocity), ``T``
    the travel time of the kick to the aim point (see the module docstring),
    refined by two fixed-point iterations. Speeds are capped at
    ``max_kick_speed``; an out-of-range ground pass falls short.
    """
    r = np.asarray(receivers, dtype=np.int64)
    src = _c(state.ball_pos)[:, None]
    return _f(_pass_c(state, geo, src, r, lofted, arrive_speed))


def _shot_c(state, ph, target, power):
    u, _ = _cunit(target - _c(state.ball_pos)[:, None])
    return u * (power * ph.max_kick_speed)


# ----------------------------------------------------------------------------- skills

def _setup(state: WorldState, players) -> tuple[np.ndarray, int, int]:
    p = _check_players(players, state.n_players)
    return p, state.n_envs, p.shape[0]


def go_to(state: WorldState, geo: Geometry, players: np.ndarray, target: np.ndarray,
          sprint: np.ndarray | bool = False) -> Controls:
    """Arrive at ``target`` (B, N, 2), braking inside the braking distance.

    Parameters
    ----------
    state, geo : the world and its geometry.
    players : int (N,)
    target : float (B, N, 2)
    sprint : bool (B, N) or bool

    Returns
    -------
    Controls (B, N): move and face towards the target, nothing else.
    """
    p, B, N = _setup(state, players)
    target = _param(target, (B, N, 2), "target")
    _check_finite(target, "target")
    sprint = np.array(_param(sprint, (B, N), "sprint", bool))
    kind = np.full((B, N), KIND_SEEK)
    return _assemble(state, geo, p, kind, _c(target), np.zeros((B, N), complex), sprint)


def go_home(state: WorldState, geo: Geometry, players: np.ndarray,
            sprint: np.ndarray | bool = False) -> Controls:
    """Go to each player's roster home position. Returns Controls (B, N)."""
    p, B, N = _setup(state, players)
    return go_to(state, geo, p, np.broadcast_to(geo.roster.home[p], (B, N, 2)), sprint)


def hold(state: WorldState, geo: Geometry, players: np.ndarray) -> Controls:
    """Stand still: brake to a standstill (no kick, no dribble). Returns Controls (B, N)."""
    p, B, N = _setup(state, players)
    kind = np.full((B, N), KIND_SEEK)
    return _assemble(state, geo, p, kind, _c(state.pos)[:, p], np.zeros((B, N), complex),
                     np.zeros((B, N), dtype=bool))


def dribble(state: WorldState, geo: Geometry, players: np.ndarray,
            direction: np.ndarray) -> Controls:
    """Dribble mode on, full power along ``direction`` (B, N, 2), facing it.

    A zero direction keeps the facing and gives no move command. Without the
    ball the player just runs in dribble mode. Returns Controls (B, N).
    """
    p, B, N = _setup(state, players)
    direction = _param(direction, (B, N, 2), "direction")
    _check_finite(direction, "direction")
    kind = np.full((B, N), KIND_DRIBBLE)
    return _assemble(state, geo, p, kind, _c(state.pos)[:, p], _c(direction),
                     np.zeros((B, N), dtype=bool))


def pass_to(state: WorldState, geo: Geometry, players: np.ndarray, receivers: np.ndarray,
            lofted: np.ndarray | bool = False) -> Controls:
    """Pass to ``receivers`` (B, N) int, leading them (see :func:`pass_velocity`).

    The ball owner kicks; a player without the ball sprints to it with kick
    set (a first-time pass once a free ball is in reach). Returns Controls (B, N).

    Raises
    ------
    ValueError
        If a receiver is out of range or is the passer himself.
    """
    p, B, N = _setup(state, players)
    r = np.asarray(receivers)
    if not np.issubdtype(r.dtype, np.integer):
        raise TypeError(f"receivers must be integer player indices, got dtype {r.dtype}")
    r = _param(r, (B, N), "receivers", np.int64)
    if r.size and (r.min() < 0 or r.max() >= state.n_players):
        raise ValueError(f"receivers must be in [0, {state.n_players})")
    if (r == p[None, :]).any():
        raise ValueError("a player cannot pass to himself (receiver == passer)")
    lofted = np.array(_param(lofted, (B, N), "lofted", bool))
    vel = _pass_c(state, geo, _c(state.ball_pos)[:, None], r, lofted)
    kind = np.full((B, N), KIND_KICK)
    return _assemble(state, geo, p, kind, _c(state.pos)[:, p], vel,
                     np.zeros((B, N), dtype=bool), loft=lofted)


def shoot_at(state: WorldState, geo: Geometry, players: np.ndarray, target: np.ndarray,
             power: np.ndarray | float = 1.0) -> Controls:
    """Shoot at ``target`` (B, N, 2) with speed ``power * max_kick_speed``, power in [0, 1].

    The owner kicks from the ball's position; a player without the ball
    sprints to it with kick set. Returns Controls (B, N).
    """
    p, B, N = _setup(state, players)
    target = _param(target, (B, N, 2), "target")
    _check_finite(target, "target")
    power = _param(power, (B, N), "power")
    if not ((power >= 0.0) & (power <= 1.0)).all():
        raise ValueError("power must be in [0, 1]")
    vel = _shot_c(state, geo.physics, _c(target), power)
    kind = np.full((B, N), KIND_KICK)
    return _assemble(state, geo, p, kind, _c(state.pos)[:, p], vel,
                     np.zeros((B, N), dtype=bool))


def intercept(state: WorldState, geo: Geometry, players: np.ndarray) -> Controls:
    """Sprint to the earliest reachable point of the ball's predicted path.

    The ball owner himself holds (brakes). See :func:`intercept_point`.
    Returns Controls (B, N).
    """
    p, B, N = _setup(state, players)
    point, _, need = _intercept_c(state, geo, p)
    owner = state.ball_owner[:, None] == p[None, :]
    point = np.where(owner, _c(state.pos)[:, p], point)
    kind = np.full((B, N), KIND_SEEK)
    return _assemble(state, geo, p, kind, point, np.zeros((B, N), complex),
                     np.ones((B, N), dtype=bool), min_speed=np.where(owner, 0.0, need))


# ----------------------------------------------------------------------------- discrete skills

def n_skill_actions(roster: Roster, player: int) -> int:
    """Number of discrete skill actions of ``player``: 14 + (his team size - 1)."""
    if not 0 <= int(player) < roster.n_players:
        raise ValueError(f"player must be in [0, {roster.n_players}), got {player}")
    size = int((roster.team == roster.team[int(player)]).sum())
    return N_FIXED_SKILLS + size - 1


def skill_action_names(roster: Roster, player: int) -> tuple[str, ...]:
    """Names of ``player``'s discrete skill actions (passes named after the receiver)."""
    n_skill_actions(roster, player)  # validates
    mates = [q for q in range(roster.n_players)
             if roster.team[q] == roster.team[int(player)] and q != int(player)]
    return SKILL_NAMES + tuple(f"pass_{k}_{roster.names[q]}" for k, q in enumerate(mates))


def _goal_points_c(state: WorldState, geo: Geometry, sign: np.ndarray,
                   inset: float = POST_INSET) -> np.ndarray:
    """Complex (B, N, 3): centre, near post, far post of the goal attacked along ``sign`` (N,)."""
    py = geo.pitch.goal_width / 2.0 - inset
    side = np.where(state.ball_pos[:, 1] >= 0.0, py, -py)[:, None, None]   # (B, 1, 1)
    return (sign * geo.pitch.half_length)[None, :, None] + 1j * side * np.array([0.0, 1.0, -1.0])


def goal_targets(state: WorldState, geo: Geometry, players: np.ndarray,
                 inset: float = POST_INSET) -> np.ndarray:
    """Centre, near-post and far-post points of each player's target goal, (B, N, 3, 2).

    The near post is the one on the ball's side (``y >= 0`` counts as the
    +y side); the post points lie ``inset`` inside the posts.
    """
    p = _check_players(players, state.n_players)
    z = _goal_points_c(state, geo, geo.sign[p], inset)
    return _f(np.broadcast_to(z, (state.n_envs, p.shape[0], 3)))


_DRIBBLE_C = _DRIBBLE_DIRS[:, 0] + 1j * _DRIBBLE_DIRS[:, 1]


def skill_controls(state: WorldState, geo: Geometry, players: np.ndarray,
                   actions: np.ndarray) -> Controls:
    """Controls (B, N) of the discrete skill ``actions`` (B, N) int (table in the module doc).

    Raises
    ------
    ValueError
        If an action is outside ``[0, n_skill_actions(roster, player))``.
    """
    p, B, N = _setup(state, players)
    a = np.asarray(actions)
    if not np.issubdtype(a.dtype, np.integer):
        raise TypeError(f"actions must be integers, got dtype {a.dtype}")
    a = _param(a, (B, N), "actions", np.int64)
    mates = teammates_table(geo)
    n_act = N_FIXED_SKILLS + (mates[p] >= 0).sum(axis=1)                # (N,)
    if (a < 0).any() or (a >= n_act[None, :]).any():
        raise ValueError(f"skill actions must be in [0, n) with n = {n_act.tolist()} for "
                         f"players {p.tolist()} (names: SKILL_NAMES + pass_k), "
                         f"got {np.unique(a).tolist()}")
    ph = geo.physics
    pos = _c(state.pos)[:, p]
    owner = state.ball_owner[:, None] == p[None, :]
    kind = np.full((B, N), KIND_SEEK)
    target = pos                                                # 0 hold
    vec = np.zeros((B, N), complex)
    sprint = np.zeros((B, N), dtype=bool)
    min_speed = 0.0
    home = a == 1
    if home.any():
        target = np.where(home, _c(geo.roster.home[p].astype(float)), target)
    icp = (a == 2) & ~owner
    if icp.any():
        rr, kk = np.nonzero(icp)
        point, _, need = _intercept_pairs(state, geo, rr, p[kk])
        target = np.array(target)
        target[rr, kk] = point
        sprint = icp
        min_speed = np.zeros((B, N))
        min_speed[rr, kk] = need
    drib = (a >= 3) & (a <= 10)
    if drib.any():
        vec = np.where(drib, _DRIBBLE_C[np.clip(a - 3, 0, 7)] * geo.sign[p], vec)
        kind = np.where(drib, KIND_DRIBBLE, kind)
    shoot = (a >= 11) & (a <= 13)
    if shoot.any():
        goals = _goal_points_c(state, geo, geo.sign[p])                # (B|1, N, 3)
        goals = np.broadcast_to(goals, (B, N, 3))
        tgt = np.take_along_axis(goals, np.clip(a - 11, 0, 2)[..., None], axis=2)[..., 0]
        vec = np.where(shoot, _shot_c(state, ph, tgt, 1.0), vec)
        kind = np.where(shoot, KIND_KICK, kind)
    pas = a >= N_FIXED_SKILLS
    if pas.any():
        k = np.clip(a - N_FIXED_SKILLS, 0, max(mates.shape[1] - 1, 0))
        recv = np.where(pas, mates[p[None, :], k], 0)
        vec = np.where(pas, _pass_c(state, geo, _c(state.ball_pos)[:, None], recv), vec)
        kind = np.where(pas, KIND_KICK, kind)
    return _assemble(state, geo, p, kind, target, vec, sprint, min_speed, owner=owner)
