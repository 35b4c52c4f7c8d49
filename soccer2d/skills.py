"""Skills for layered learning, built on the basic physics intents.

HILA (section 4, Fig. 2) decomposes a player's task into layers: individual
skills (positioning, dribbling, kicking), then collaborative ones (passing,
interception), then adversarial ones (shooting, goaltending). This module is
the individual layer: each skill maps the world state to the low-level
:class:`~soccer2d.controls.Controls` of a list of players, for the whole batch
at once (no Python loop over envs or players: the rules are written once as
scalar helpers called from loops over envs and players that numba compiles,
see :mod:`soccer2d._jit`; :mod:`soccer2d.goalkeeping` and
:mod:`soccer2d.bots` call the same helpers).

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

from ._jit import jit
from .kicking import ground_kick_speed, lofted_kick_speed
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

# Skill operations of the kernels (the public skills; the discrete actions map onto them).
OP_HOLD, OP_SEEK, OP_INTERCEPT, OP_DRIBBLE, OP_PASS, OP_SHOOT = range(6)

# Indices into the packed parameter vector of the kernels (physics block, then pitch block).
(_DT, _ACC, _SACC, _TOP, _STOP, _PDEC, _BDEC, _ADEC, _BSTOP, _LAND, _CTRLR, _MAXKICK, _LOFTK,
 _HL, _HW, _GW2, _BOXW, _PDEPTH) = range(18)


# ----------------------------------------------------------------------------- tables
# The rules are written once, as jitted scalar helpers called from loops over
# envs and players (see :mod:`soccer2d._jit`); the Python functions validate,
# allocate and call one kernel. Constants of a roster are computed once per
# Geometry and cached.

def _param_vector(physics: PhysicsConfig, pitch=None) -> np.ndarray:
    """The packed float64 parameters (``_DT`` ...) of the kernels; NaN pitch block without pitch."""
    ph = physics
    v = [ph.dt, ph.accel, ph.sprint_accel, ph.top_speed, ph.sprint_top_speed, ph.player_decay,
         ph.ball_decay, ph.ball_air_decay, ph.ball_stop_speed, ph.landing_factor,
         ph.control_radius, ph.max_kick_speed, max(ph.loft_steps_per_mps, 1e-9)]
    if pitch is None:
        v += [np.nan] * 5
    else:
        v += [pitch.half_length, pitch.half_width, pitch.goal_width / 2.0,
              pitch.penalty_width / 2.0, pitch.penalty_depth]
    out = np.array(v, dtype=np.float64)
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=32)
def _physics_params(physics: PhysicsConfig) -> np.ndarray:
    return _param_vector(physics)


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


class _Arrays:
    """Per-Geometry constants handed to the kernels, computed once."""

    def __init__(self, geo: Geometry):
        self.prm = _param_vector(geo.physics, geo.pitch)
        self.R, self.G = _reach_tables(geo.physics, INTERCEPT_HORIZON)
        self.team = np.ascontiguousarray(geo.team, dtype=np.int64)
        self.role = np.ascontiguousarray(geo.roster.role, dtype=np.int64)
        self.sign = np.ascontiguousarray(geo.sign, dtype=np.float64)
        self.home = np.ascontiguousarray(geo.roster.home, dtype=np.float64)
        self.n_players = int(self.team.shape[0])
        self.players: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        self.cols: dict[tuple[bytes, int], np.ndarray] = {}


_ARRAYS: dict[int, tuple[weakref.ref, _Arrays]] = {}


def _arrays(geo: Geometry) -> _Arrays:
    """The cached :class:`_Arrays` of ``geo`` (keyed by identity; dropped with the Geometry)."""
    hit = _ARRAYS.get(id(geo))
    if hit is None or hit[0]() is not geo:
        key = id(geo)
        hit = _ARRAYS[key] = (weakref.ref(geo, lambda _, k=key: _ARRAYS.pop(k, None)),
                              _Arrays(geo))
    return hit[1]


def _check_players(players: np.ndarray, n_players: int) -> np.ndarray:
    p = np.asarray(players)
    if p.ndim != 1 or not np.issubdtype(p.dtype, np.integer):
        raise TypeError(f"players must be a 1-D integer array of player indices, got "
                        f"dtype {p.dtype} and shape {p.shape}")
    if p.size and (p.min() < 0 or p.max() >= n_players):
        raise ValueError(f"player indices must be in [0, {n_players}), got {p.tolist()}")
    return np.ascontiguousarray(p, dtype=np.int64)


def _players_cols(A: _Arrays, players, n_players: int) -> tuple[np.ndarray, np.ndarray]:
    """Validated players (N,) int64 and the columns ``0 .. N-1``; cached per players array."""
    key = players.tobytes() if (isinstance(players, np.ndarray) and players.dtype == np.int64
                                and players.ndim == 1) else None
    hit = A.players.get(key) if key is not None else None
    if hit is None or n_players != A.n_players:
        if n_players != A.n_players:
            raise ValueError(f"state has {n_players} players, the roster {A.n_players}")
        p = _check_players(players, n_players)
        hit = (p, np.arange(p.shape[0], dtype=np.int64))
        if len(A.players) < 64:
            A.players[p.tobytes()] = hit
    return hit


def _param(x, shape: tuple[int, ...], name: str, dtype=float) -> np.ndarray:
    try:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=dtype), shape))
    except ValueError:
        raise ValueError(f"{name} must be broadcastable to shape {shape}, "
                         f"got shape {np.shape(x)}") from None


def _check_finite(x: np.ndarray, name: str) -> None:
    if not np.isfinite(x).all():
        raise ValueError(f"{name} must be finite (no NaN or inf)")


_MATES: weakref.WeakKeyDictionary[Geometry, np.ndarray] = weakref.WeakKeyDictionary()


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


# ----------------------------------------------------------------------------- scalar rules

@jit
def _unit(x, y):
    """``(x, y) / max(|(x, y)|, 1e-9)`` (a zero vector stays zero) and the norm."""
    n = np.sqrt(x * x + y * y)
    r = max(n, 1e-9)
    return x / r, y / r, n


@jit
def _seek(px, py, vx, vy, tx, ty, sprint, min_speed, prm):
    """Arrive steering of one player at (px, py) with velocity (vx, vy): move and facing."""
    ux, uy, dist = _unit(tx - px, ty - py)
    d, dt = prm[_PDEC], prm[_DT]
    top = prm[_STOP] if sprint else prm[_TOP]
    inv_acc = 1.0 / ((prm[_SACC] if sprint else prm[_ACC]) * dt)
    # arrive profile dist (1 - d) / dt, at least min_speed, at most top and dist / dt
    speed = min(max(dist * ((1.0 - d) / dt), min_speed), min(dist * (1.0 / dt), top))
    mx = (ux * speed - d * vx) * inv_acc
    my = (uy * speed - d * vy) * inv_acc
    m = max(np.sqrt(mx * mx + my * my), 1.0)
    if dist > FACE_MIN_DIST:
        return mx / m, my / m, ux, uy
    return mx / m, my / m, 0.0, 0.0


@jit
def _intent(kind, px, py, vx, vy, tx, ty, wx, wy, sprint, min_speed, loft, owner, bx, by, prm):
    """One player's controls from his primitive intent, as a tuple for :func:`_store`.

    ``kind``: ``KIND_SEEK`` (arrive at ``t``), ``KIND_DRIBBLE`` (dribble along
    ``w``) or ``KIND_KICK`` (kick with velocity ``w``: the owner kicks and
    brakes, anyone else sprints to the ball (bx, by) with kick set). Returns
    (move x, move y, face x, face y, sprint, dribble, kick, kick_vel x, kick_vel y, loft).
    """
    is_kick = kind == KIND_KICK
    is_drib = kind == KIND_DRIBBLE
    own_kick = is_kick and owner
    if is_kick:
        if owner:
            tx, ty = px, py
        else:
            tx, ty, sprint, min_speed = bx, by, True, prm[_STOP]
    if is_drib:
        sprint = False
    mx, my, fx, fy = _seek(px, py, vx, vy, tx, ty, sprint, min_speed, prm)
    if is_drib or own_kick:
        ux, uy, _ = _unit(wx, wy)
        if is_drib:
            mx, my = ux, uy
        fx, fy = ux, uy
    if not is_kick:
        wx, wy = 0.0, 0.0
    return mx, my, fx, fy, sprint, is_drib, is_kick, wx, wy, is_kick and loft


@jit
def _store(b, n, it, tackle, catch, move, c_sprint, c_dribble, face, kick, kick_vel, kick_loft,
           c_tackle, c_catch):
    """Write an :func:`_intent` tuple, ``tackle`` and ``catch`` into column ``n`` of env ``b``."""
    move[b, n, 0], move[b, n, 1] = it[0], it[1]
    face[b, n, 0], face[b, n, 1] = it[2], it[3]
    c_sprint[b, n] = it[4]
    c_dribble[b, n] = it[5]
    kick[b, n] = it[6]
    kick_vel[b, n, 0], kick_vel[b, n, 1] = it[7], it[8]
    kick_loft[b, n] = it[9]
    c_tackle[b, n] = tackle
    c_catch[b, n] = catch


@jit
def _path_setup(bvx, bvy, air, prm):
    """Ball speed, airborne steps left ``A = ceil(ball_air)`` and the landing factor of a path."""
    A = np.ceil(air) if air > 0.0 else 0.0
    return np.sqrt(bvx * bvx + bvy * bvy), A, (prm[_LAND] if A > 0.0 else 1.0)


@jit
def _path_factor(k, f, speed, A, land, owned, prm):
    """Velocity factor of step ``k + 1`` of the predicted ball path, and step ``k + 2``'s ``f``.

    ``f`` is the decay factor (1 for k = 0): ``ball_air_decay^k`` while airborne,
    then ``ball_air_decay^A * land * ball_decay^(k - A)``; 0 once a rolling ball
    is slower than ``ball_stop_speed``; 1 for an owned ball.
    """
    fac = f
    if owned:
        fac = 1.0
    elif k >= A and k > 0 and speed * fac < prm[_BSTOP]:
        fac = 0.0
    if k + 1 < A:
        f *= prm[_ADEC]
    elif k + 1 == A:
        f *= prm[_ADEC] * land
    else:
        f *= prm[_BDEC]
    return fac, f


@jit
def _ball_path_into(bx, by, bvx, bvy, air, owned, prm, out):
    """Predicted ball positions after 0 .. H steps into ``out`` (H + 1, 2) (predict_ball_path)."""
    speed, A, land = _path_setup(bvx, bvy, air, prm)
    f, disp = 1.0, 0.0
    out[0, 0], out[0, 1] = bx, by
    for k in range(out.shape[0] - 1):
        fac, f = _path_factor(k, f, speed, A, land, owned, prm)
        disp += fac * prm[_DT]
        out[k + 1, 0], out[k + 1, 1] = bx + bvx * disp, by + bvy * disp


@jit
def _intercept(px, py, vx, vy, bx, by, bvx, bvy, air, owned, R, G, prm):
    """Earliest reachable point of the predicted ball path: point, step and the speed it needs.

    The path is followed step by step (as :func:`_ball_path_into`) up to the
    horizon ``H = len(R) - 1``; its final point if no step is reachable.
    """
    H = R.shape[0] - 1
    speed, A, land = _path_setup(bvx, bvy, air, prm)
    f, disp = 1.0, 0.0
    ix, iy, steps = bx, by, H
    for k in range(H + 1):
        if k > 0:
            fac, f = _path_factor(k - 1, f, speed, A, land, owned, prm)
            disp += fac * prm[_DT]
        ix, iy = bx + bvx * disp, by + bvy * disp
        dx, dy = ix - (px + vx * G[k]), iy - (py + vy * G[k])
        if np.sqrt(dx * dx + dy * dy) <= R[k] + prm[_CTRLR]:
            steps = k
            break
    dx, dy = ix - px, iy - py
    need = min(np.sqrt(dx * dx + dy * dy) / (max(steps, 1) * prm[_DT]), prm[_STOP])
    return ix, iy, steps, need


@jit
def _pass_velocity(sx, sy, rpx, rpy, rvx, rvy, lofted, arrive_speed, prm):
    """Kick velocity of a pass from (sx, sy) to a receiver at rp moving with rv, leading him."""
    d, dt, k, vmax = prm[_BDEC], prm[_DT], prm[_LOFTK], prm[_MAXKICK]
    c1 = (1.0 - d) / dt
    ax, ay = rpx, rpy
    for _ in range(2):
        D = np.sqrt((ax - sx) ** 2 + (ay - sy) ** 2)
        if lofted:
            T = k * dt * lofted_kick_speed(D, k, dt, vmax)
        else:
            v_g = ground_kick_speed(D, arrive_speed, d, dt, vmax)
            if d <= 0.0:  # the ball stops after its first step
                T = dt
            elif d < 1.0:
                ratio = max(1.0 - D * c1 / v_g, d ** INTERCEPT_HORIZON)
                T = np.log(ratio) * (dt / np.log(d))
            else:  # no rolling friction: constant speed
                T = D / v_g
        ax, ay = rpx + rvx * T, rpy + rvy * T
    ux, uy, D = _unit(ax - sx, ay - sy)
    if lofted:
        v = lofted_kick_speed(D, k, dt, vmax)
    else:
        v = ground_kick_speed(D, arrive_speed, d, dt, vmax)
    return ux * v, uy * v


@jit
def _shot_velocity(bx, by, tx, ty, power, prm):
    """Kick velocity of a shot from the ball at (bx, by) at (tx, ty): ``power * max_kick_speed``."""
    ux, uy, _ = _unit(tx - bx, ty - by)
    v = power * prm[_MAXKICK]
    return ux * v, uy * v


@jit
def _goal_point(k, sign, ball_y, inset, prm):
    """Point ``k`` (0 centre, 1 near post, 2 far post) of the goal attacked along ``sign``."""
    py = prm[_GW2] - inset
    side = py if ball_y >= 0.0 else -py
    y = 0.0 if k == 0 else (side if k == 1 else -side)
    return sign * prm[_HL], y


@jit
def _skill_intent(b, p, op, tx, ty, recv, flag, power, pos, vel, ball_pos, ball_vel, ball_air,
                  ball_owner, prm, R, G):
    """The :func:`_intent` of player ``p`` of env ``b`` performing skill ``op``.

    ``OP_HOLD``; ``OP_SEEK`` to (tx, ty), sprinting if ``flag``; ``OP_INTERCEPT``
    (the owner holds, sprinting if ``flag``); ``OP_DRIBBLE`` along (tx, ty);
    ``OP_PASS`` to ``recv``, lofted if ``flag``; ``OP_SHOOT`` at (tx, ty) with ``power``.
    """
    px, py, vx, vy = pos[b, p, 0], pos[b, p, 1], vel[b, p, 0], vel[b, p, 1]
    bx, by = ball_pos[b, 0], ball_pos[b, 1]
    owner = ball_owner[b] == p
    kind, gx, gy, wx, wy = KIND_SEEK, px, py, 0.0, 0.0
    sprint, min_speed, loft = False, 0.0, False
    if op == OP_SEEK:
        gx, gy, sprint = tx, ty, flag
    elif op == OP_INTERCEPT:
        if owner:
            sprint = flag
        else:
            gx, gy, _, min_speed = _intercept(px, py, vx, vy, bx, by, ball_vel[b, 0],
                                              ball_vel[b, 1], ball_air[b], ball_owner[b] >= 0,
                                              R, G, prm)
            sprint = True
    elif op == OP_DRIBBLE:
        kind, wx, wy = KIND_DRIBBLE, tx, ty
    elif op == OP_PASS:
        kind, loft = KIND_KICK, flag
        wx, wy = _pass_velocity(bx, by, pos[b, recv, 0], pos[b, recv, 1], vel[b, recv, 0],
                                vel[b, recv, 1], flag, PASS_ARRIVE_SPEED, prm)
    elif op == OP_SHOOT:
        kind = KIND_KICK
        wx, wy = _shot_velocity(bx, by, tx, ty, power, prm)
    return _intent(kind, px, py, vx, vy, gx, gy, wx, wy, sprint, min_speed, loft, owner, bx, by,
                   prm)


# ----------------------------------------------------------------------------- kernels

@jit
def _skill_ops_kernel(op, xy, recv, flag, power, players, cols, pos, vel, ball_pos, ball_vel,
                      ball_air, ball_owner, prm, R, G, move, c_sprint, c_dribble, face, kick,
                      kick_vel, kick_loft, c_tackle, c_catch):
    B, N = recv.shape
    for b in range(B):
        for m in range(N):
            it = _skill_intent(b, players[m], op, xy[b, m, 0], xy[b, m, 1], recv[b, m],
                               flag[b, m], power[b, m], pos, vel, ball_pos, ball_vel, ball_air,
                               ball_owner, prm, R, G)
            _store(b, cols[m], it, False, False, move, c_sprint, c_dribble, face, kick, kick_vel,
                   kick_loft, c_tackle, c_catch)


@jit
def _skill_actions_kernel(actions, players, cols, pos, vel, ball_pos, ball_vel, ball_air,
                          ball_owner, sign, home, mates, dribble_dirs, prm, R, G, move, c_sprint,
                          c_dribble, face, kick, kick_vel, kick_loft, c_tackle, c_catch):
    B, N = actions.shape
    for b in range(B):
        for m in range(N):
            a, p = actions[b, m], players[m]
            op, tx, ty, recv = OP_HOLD, 0.0, 0.0, 0
            if a == 1:
                op, tx, ty = OP_SEEK, home[p, 0], home[p, 1]
            elif a == 2:
                op = OP_INTERCEPT
            elif 3 <= a <= 10:
                op, tx, ty = OP_DRIBBLE, dribble_dirs[a - 3, 0] * sign[p], dribble_dirs[a - 3, 1] * sign[p]
            elif 11 <= a <= 13:
                op = OP_SHOOT
                tx, ty = _goal_point(a - 11, sign[p], ball_pos[b, 1], POST_INSET, prm)
            elif a >= N_FIXED_SKILLS:
                op, recv = OP_PASS, mates[p, a - N_FIXED_SKILLS]
            it = _skill_intent(b, p, op, tx, ty, recv, False, 1.0, pos, vel, ball_pos, ball_vel,
                               ball_air, ball_owner, prm, R, G)
            _store(b, cols[m], it, False, False, move, c_sprint, c_dribble, face, kick, kick_vel,
                   kick_loft, c_tackle, c_catch)


@jit
def _path_kernel(ball_pos, ball_vel, ball_air, ball_owner, prm, out):
    for b in range(out.shape[0]):
        _ball_path_into(ball_pos[b, 0], ball_pos[b, 1], ball_vel[b, 0], ball_vel[b, 1],
                        ball_air[b], ball_owner[b] >= 0, prm, out[b])


@jit
def _intercept_kernel(players, pos, vel, ball_pos, ball_vel, ball_air, ball_owner, prm, R, G,
                      point, steps):
    B, N = steps.shape
    for b in range(B):
        for m in range(N):
            p = players[m]
            point[b, m, 0], point[b, m, 1], steps[b, m], _ = _intercept(
                pos[b, p, 0], pos[b, p, 1], vel[b, p, 0], vel[b, p, 1], ball_pos[b, 0],
                ball_pos[b, 1], ball_vel[b, 0], ball_vel[b, 1], ball_air[b], ball_owner[b] >= 0,
                R, G, prm)


@jit
def _pass_kernel(receivers, lofted, arrive_speed, pos, vel, ball_pos, prm, out):
    B, N = receivers.shape
    for b in range(B):
        for m in range(N):
            r = receivers[b, m]
            out[b, m, 0], out[b, m, 1] = _pass_velocity(
                ball_pos[b, 0], ball_pos[b, 1], pos[b, r, 0], pos[b, r, 1], vel[b, r, 0],
                vel[b, r, 1], lofted[b, m], arrive_speed, prm)


@jit
def _goal_targets_kernel(players, sign, ball_pos, inset, prm, out):
    B, N = out.shape[0], out.shape[1]
    for b in range(B):
        for m in range(N):
            for k in range(3):
                out[b, m, k, 0], out[b, m, k, 1] = _goal_point(k, sign[players[m]], ball_pos[b, 1],
                                                               inset, prm)


def _run_ops(state: WorldState, geo: Geometry, p: np.ndarray, op: int, xy=None, recv=None,
             flag=None, power=None) -> Controls:
    """Controls (B, N) of skill ``op`` for the validated players ``p`` with (B, N, ...) args."""
    A = _arrays(geo)
    B, N = state.n_envs, p.shape[0]
    xy = np.zeros((B, N, 2)) if xy is None else xy
    recv = np.zeros((B, N), dtype=np.int64) if recv is None else recv
    flag = np.zeros((B, N), dtype=bool) if flag is None else flag
    power = np.ones((B, N)) if power is None else power
    c = Controls.idle(B, N)
    _skill_ops_kernel(op, xy, recv, flag, power, p, np.arange(N, dtype=np.int64), state.pos,
                      state.vel, state.ball_pos, state.ball_vel, state.ball_air, state.ball_owner,
                      A.prm, A.R, A.G, c.move, c.sprint, c.dribble, c.face, c.kick, c.kick_vel,
                      c.kick_loft, c.tackle, c.catch)
    return c


# ----------------------------------------------------------------------------- primitives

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
    H = _check_horizon(horizon)
    out = np.empty((state.n_envs, H + 1, 2))
    _path_kernel(state.ball_pos, state.ball_vel, state.ball_air, state.ball_owner,
                 _physics_params(physics), out)
    return out


def _check_horizon(horizon) -> int:
    if not isinstance(horizon, (int, np.integer)) or isinstance(horizon, bool) or horizon < 0:
        raise ValueError(f"horizon must be an integer >= 0 (steps), got {horizon!r}")
    return int(horizon)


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
    H = _check_horizon(horizon)
    R, G = _reach_tables(geo.physics, H)
    B, N = state.n_envs, p.shape[0]
    point, steps = np.empty((B, N, 2)), np.empty((B, N), dtype=np.int64)
    _intercept_kernel(p, state.pos, state.vel, state.ball_pos, state.ball_vel, state.ball_air,
                      state.ball_owner, _arrays(geo).prm, R, G, point, steps)
    return point, steps


def pass_velocity(state: WorldState, geo: Geometry, players: np.ndarray,
                  receivers: np.ndarray, lofted: np.ndarray | bool = False,
                  arrive_speed: float = PASS_ARRIVE_SPEED) -> np.ndarray:
    """Kick velocity (B, N, 2) of a pass from the ball to each receiver (B, N), leading him.

    The aim point is ``r + r_vel * T`` (receiver position and velocity), ``T``
    the travel time of the kick to the aim point (see the module docstring),
    refined by two fixed-point iterations. Speeds are capped at
    ``max_kick_speed``; an out-of-range ground pass falls short.
    """
    p = _check_players(players, state.n_players)
    B, N = state.n_envs, p.shape[0]
    r = _check_receivers(receivers, (B, N), state.n_players)
    lofted = _param(lofted, (B, N), "lofted", bool)
    if not (np.isfinite(arrive_speed) and arrive_speed > 0):
        raise ValueError(f"arrive_speed must be a finite speed > 0 (m/s), got {arrive_speed!r}")
    out = np.empty((B, N, 2))
    _pass_kernel(r, lofted, float(arrive_speed), state.pos, state.vel, state.ball_pos,
                 _arrays(geo).prm, out)
    return out


def _check_receivers(receivers, shape, n_players: int) -> np.ndarray:
    r = np.asarray(receivers)
    if not np.issubdtype(r.dtype, np.integer):
        raise TypeError(f"receivers must be integer player indices, got dtype {r.dtype}")
    r = _param(r, shape, "receivers", np.int64)
    if r.size and (r.min() < 0 or r.max() >= n_players):
        raise ValueError(f"receivers must be in [0, {n_players})")
    return r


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
    sprint = _param(sprint, (B, N), "sprint", bool)
    return _run_ops(state, geo, p, OP_SEEK, xy=target, flag=sprint)


def go_home(state: WorldState, geo: Geometry, players: np.ndarray,
            sprint: np.ndarray | bool = False) -> Controls:
    """Go to each player's roster home position. Returns Controls (B, N)."""
    p, B, N = _setup(state, players)
    return go_to(state, geo, p, np.broadcast_to(geo.roster.home[p], (B, N, 2)), sprint)


def hold(state: WorldState, geo: Geometry, players: np.ndarray) -> Controls:
    """Stand still: brake to a standstill (no kick, no dribble). Returns Controls (B, N)."""
    return _run_ops(state, geo, _check_players(players, state.n_players), OP_HOLD)


def dribble(state: WorldState, geo: Geometry, players: np.ndarray,
            direction: np.ndarray) -> Controls:
    """Dribble mode on, full power along ``direction`` (B, N, 2), facing it.

    A zero direction keeps the facing and gives no move command. Without the
    ball the player just runs in dribble mode. Returns Controls (B, N).
    """
    p, B, N = _setup(state, players)
    direction = _param(direction, (B, N, 2), "direction")
    _check_finite(direction, "direction")
    return _run_ops(state, geo, p, OP_DRIBBLE, xy=direction)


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
    r = _check_receivers(receivers, (B, N), state.n_players)
    if (r == p[None, :]).any():
        raise ValueError("a player cannot pass to himself (receiver == passer)")
    lofted = _param(lofted, (B, N), "lofted", bool)
    return _run_ops(state, geo, p, OP_PASS, recv=r, flag=lofted)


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
    return _run_ops(state, geo, p, OP_SHOOT, xy=target, power=power)


def intercept(state: WorldState, geo: Geometry, players: np.ndarray) -> Controls:
    """Sprint to the earliest reachable point of the ball's predicted path.

    The ball owner himself holds (brakes). See :func:`intercept_point`.
    Returns Controls (B, N).
    """
    p, B, N = _setup(state, players)
    return _run_ops(state, geo, p, OP_INTERCEPT, flag=np.ones((B, N), dtype=bool))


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


def goal_targets(state: WorldState, geo: Geometry, players: np.ndarray,
                 inset: float = POST_INSET) -> np.ndarray:
    """Centre, near-post and far-post points of each player's target goal, (B, N, 3, 2).

    The near post is the one on the ball's side (``y >= 0`` counts as the
    +y side); the post points lie ``inset`` inside the posts.
    """
    p = _check_players(players, state.n_players)
    A = _arrays(geo)
    out = np.empty((state.n_envs, p.shape[0], 3, 2))
    _goal_targets_kernel(p, A.sign, state.ball_pos, float(inset), A.prm, out)
    return out


def skill_controls(state: WorldState, geo: Geometry, players: np.ndarray,
                   actions: np.ndarray) -> Controls:
    """Controls (B, N) of the discrete skill ``actions`` (B, N) int (table in the module doc).

    Raises
    ------
    ValueError
        If an action is outside ``[0, n_skill_actions(roster, player))``.
    """
    p = _check_players(players, state.n_players)
    c = Controls.idle(state.n_envs, p.shape[0])
    skill_controls_into(state, geo, p, actions, c, np.arange(p.shape[0], dtype=np.int64))
    return c


def skill_controls_into(state: WorldState, geo: Geometry, players: np.ndarray,
                        actions: np.ndarray, out: Controls, cols: np.ndarray) -> None:
    """:func:`skill_controls` written into columns ``cols`` (N,) of ``out`` (B, P) in place.

    Every field of those columns is written; the other columns are untouched.
    """
    A = _arrays(geo)
    p, _ = _players_cols(A, players, state.n_players)
    B, N = state.n_envs, p.shape[0]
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
    cols = _check_cols(cols, N, out, A)
    _skill_actions_kernel(a, p, cols, state.pos, state.vel, state.ball_pos, state.ball_vel,
                          state.ball_air, state.ball_owner, A.sign, A.home, mates, _DRIBBLE_DIRS,
                          A.prm, A.R, A.G, out.move, out.sprint, out.dribble, out.face, out.kick,
                          out.kick_vel, out.kick_loft, out.tackle, out.catch)


def _check_cols(cols, n: int, out: Controls, A: _Arrays | None = None) -> np.ndarray:
    """Output columns (N,) int64 inside ``out``'s player axis (cached in ``A`` when given)."""
    width = out.move.shape[1]
    if A is not None and isinstance(cols, np.ndarray) and cols.dtype == np.int64:
        key = (cols.tobytes(), width)
        hit = A.cols.get(key)
        if hit is None:
            hit = _check_cols(cols, n, out)
            if len(A.cols) < 64:
                A.cols[key] = hit
        elif hit.shape[0] != n:
            raise TypeError(f"cols must be a 1-D integer array of {n} output columns, got "
                            f"shape {cols.shape}")
        return hit
    c = np.asarray(cols)
    if c.shape != (n,) or not np.issubdtype(c.dtype, np.integer):
        raise TypeError(f"cols must be a 1-D integer array of {n} output columns, got dtype "
                        f"{c.dtype} and shape {c.shape}")
    if n and (c.min() < 0 or c.max() >= width):
        raise ValueError(f"cols must be in [0, {width}), got {c.tolist()}")
    return np.ascontiguousarray(c, dtype=np.int64)
