"""Built-in rule-based bots for every role, vectorized over envs and players.

:func:`bot_controls` computes every role's rule for all listed players with
array math (all distances once per call) and selects each player's by his
role with ``np.where``; there is no Python loop over players or envs, so env
``i`` of a batch gets exactly the controls a batch of one with that env's
state gets. The bots are deterministic functions of the state. They serve as
opponents and as "bot" teammates (the coordination paper's independent
training "alongside 'bots' controlling the other attacking players").

Shared quantities: the *nearest* player of a team is its outfield player
closest to the ball (the keeper is never the nearest); *open(j)* is player
j's distance to his nearest opponent; a *lane* from the ball to a point is
*clear* when no opponent is within ``LANE_CLEAR`` of the segment.
The *best receiver* of a passer is the teammate (not a keeper) between
``PASS_MIN`` and ``PASS_MAX`` away who maximises
``min(open, 10) + 0.25 * (his advance towards the opponent goal over the passer)``.

Rules
-----
Goalkeeper
    Position with a goalkeeping strategy (``keeper_strategy``, default
    ``BISECTOR``, :mod:`soccer2d.goalkeeping`), catch always on. A free ball
    heading into his goal (:func:`~soccer2d.goalkeeping.shot_block_point`):
    sprint to the block point. A free ball inside his penalty area slower
    than ``KEEPER_COLLECT_SPEED`` that he is closer to than every opponent:
    intercept it. With the ball: pass to the best receiver if he is more than
    ``KEEPER_PASS_OPEN`` open and the lane is clear, else a lofted clearance
    ``CLEAR_DIST`` up-field towards the ball's side.
Defender
    *Active* if he is his team's nearest player, or the ball is in his half
    and he is his team's defender closest to the ball. Active and the ball
    free: intercept. Active and an opponent has it: sprint at the ball
    (standing tackles happen in reach) and slide (``tackle``) when the ball is
    within ``SLIDE_DIST`` and the carrier is goal-side of him (nearer to his
    goal) or within ``DANGER_DIST`` of it. Otherwise hold a line between
    the ball and his goal: ``goal + unit(ball - goal) * depth``,
    ``depth = min(clip(0.45 |ball - goal|, 6, 30), max(|ball - goal| - 3, 2))``
    (so he stays 3 m goal-side of the ball), shifted across by half his home
    ``y``. With the ball a defender plays the midfielder's rule (range 20 m).
Midfielder / forward
    With the ball: shoot at the goal point (centre, near or far post) with
    the clearest lane when within the shooting range (forward 22 m,
    midfielder 20 m) and that lane is ``SHOT_CLEAR`` clear, or always inside
    ``SHOOT_ALWAYS``; else, when pressed (an opponent within ``PRESS_DIST``
    ahead of him), pass to the best receiver if the lane is clear and the
    receiver is more open than ``PRESS_DIST``; else dribble towards the goal
    centre, steering away from the nearest opponent ahead within 5 m.
    Without the ball: the team's nearest player intercepts a free ball or
    presses an opposing carrier; the others take support positions: home
    shifted by ``(0.5 ball_x, 0.3 ball_y)``, plus ``ADVANCE`` (forward 8 m,
    midfielder 4 m) towards the opponent goal when his team has the ball,
    held 2 m inside the lines.

Implementation: the rules for the ball owner are computed for the owner of
each env only (one per env); a block of rules (shooting lanes, passing
options, interception paths, the keeper's reaction) runs only if some env
needs it, so an env's controls never depend on the other envs. Vectors are
complex numbers internally (see :mod:`soccer2d.skills`).
"""

from __future__ import annotations

import weakref

import numpy as np

from . import goalkeeping as gk
from .controls import Controls
from .physics import Geometry
from .skills import (KIND_DRIBBLE, KIND_KICK, KIND_SEEK, POST_INSET, _assemble, _c,
                     _check_players, _cunit, _intercept_pairs, _pass_c)
from .state import DEFENDER, FORWARD, GOALKEEPER, WorldState

PASS_MIN, PASS_MAX = 4.0, 35.0
LANE_CLEAR = 2.0
KEEPER_PASS_OPEN = 5.0
KEEPER_COLLECT_SPEED = 8.0
CLEAR_DIST = 40.0
SLIDE_DIST = 2.0
DANGER_DIST = 20.0
SHOT_CLEAR = 2.5  # m: more than a keeper's catch radius (2 m) off the shot line
SHOOT_ALWAYS = 8.0
PRESS_DIST = 3.0
AVOID_DIST = 5.0
SHOOT_RANGE_FORWARD, SHOOT_RANGE_OTHER = 22.0, 20.0
ADVANCE_FORWARD, ADVANCE_OTHER = 8.0, 4.0

_SHOT_Y = np.array([0.0, 1.0, -1.0])
_CACHE: "weakref.WeakKeyDictionary[Geometry, dict]" = weakref.WeakKeyDictionary()


class _Consts:
    """Constant arrays of a (roster, players) pair, computed once and cached."""

    def __init__(self, geo: Geometry, players: np.ndarray):
        team_all = geo.team
        P = team_all.shape[0]
        role_all = geo.roster.role
        self.P = P
        self.team = team_all[players]
        role = role_all[players]
        self.is_gk = role == GOALKEEPER
        self.is_def = role == DEFENDER
        self.is_att = ~self.is_gk & ~self.is_def
        self.any_gk, self.any_def, self.any_att = (bool(self.is_gk.any()), bool(self.is_def.any()),
                                                   bool(self.is_att.any()))
        self.sign = geo.sign[players]
        self.L = geo.pitch.half_length
        self.own_goal = -self.sign * self.L                                  # complex (N,)
        self.home = geo.roster.home[players, 0] + 1j * geo.roster.home[players, 1]
        self.advance = np.where(role == FORWARD, ADVANCE_FORWARD, ADVANCE_OTHER) * self.sign
        same = team_all[:, None] == team_all[None, :]
        self.opp_all = ~same                                                 # (P, P)
        self.recv_all = same & ~np.eye(P, dtype=bool) & ~geo.is_gk[None, :]  # (P, P)
        self.opp_mask = self.opp_all[players]                                # (N, P)
        outfield = ~geo.is_gk
        self.out_by_team = np.stack([(team_all == k) & outfield for k in (0, 1)])   # (2, P)
        self.def_by_team = np.stack([(team_all == k) & (role_all == DEFENDER) for k in (0, 1)])
        self.range_all = np.where(role_all == FORWARD, SHOOT_RANGE_FORWARD, SHOOT_RANGE_OTHER)
        self.slot_of = np.full(P, -1, dtype=np.int64)
        self.slot_of[players] = np.arange(players.shape[0])
        self.team_ext = np.append(team_all, -1)          # team_ext[-1] = -1: a free ball
        self.other_team = 1 - self.team
        inf = np.inf
        self.out_pen = np.where(self.out_by_team, 0.0, inf)                  # (2, P)
        self.def_pen = np.where(self.def_by_team, 0.0, inf)
        self.opp_pen = np.where(self.opp_mask, 0.0, inf)                     # (N, P)
        self.outfield = ~self.is_gk
        self.def_shift = 0.5j * self.home.imag
        self.mixed = int(self.any_att) + int(self.any_def) + int(self.any_gk) > 1
        self.lim_x = self.L - 2.0
        self.lim_y = geo.pitch.half_width - 2.0


def _consts(geo: Geometry, players, n_players: int) -> tuple[np.ndarray, _Consts]:
    per = _CACHE.get(geo)
    if per is None:
        per = _CACHE[geo] = {}
    key = players.tobytes() if isinstance(players, np.ndarray) and players.dtype == np.int64 \
        else None
    hit = per.get(key) if key is not None else None
    if hit is None or n_players != hit[1].P:
        p = _check_players(players, n_players)
        if n_players != geo.team.shape[0]:
            raise ValueError(f"state has {n_players} players, the roster {geo.team.shape[0]}")
        hit = (p, _Consts(geo, p))
        per[p.tobytes()] = hit
    return hit


def _clearance(a: np.ndarray, b: np.ndarray, pts: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Min distance of the masked points ``pts`` (..., P) to the segments a -> b (...) (complex)."""
    d = b - a
    dd = np.maximum(d.real ** 2 + d.imag ** 2, 1e-12)
    rel = pts - a[..., None]
    s = np.clip((rel * np.conj(d)[..., None]).real / dd[..., None], 0.0, 1.0)
    return np.where(mask, np.abs(rel - s * d[..., None]), np.inf).min(-1)


def bot_controls(state: WorldState, geo: Geometry, players: np.ndarray,
                 keeper_strategy: int = gk.BISECTOR) -> Controls:
    """The rule-based bots' controls (B, N) for ``players`` (N,) (rules in the module doc).

    Parameters
    ----------
    state, geo : the world and its geometry.
    players : int (N,)
        Any players; each follows the rule of his roster role.
    keeper_strategy : int
        Positioning of bot keepers: ``goalkeeping.LINE``, ``BISECTOR`` or
        ``NARROW`` (``PREDICT`` needs a prediction, so it is not offered).

    Returns
    -------
    Controls (B, N)
    """
    if keeper_strategy not in (gk.LINE, gk.BISECTOR, gk.NARROW):
        raise ValueError("keeper_strategy must be goalkeeping.LINE, BISECTOR or NARROW, "
                         f"got {keeper_strategy!r}")
    p, C = _consts(geo, players, state.n_players)
    ph = geo.physics
    B, N = state.n_envs, p.shape[0]
    z = _c(state.pos)                                                 # (B, P)
    bz = _c(state.ball_pos)                                           # (B,)
    me = z[:, p]
    owner = state.ball_owner
    o = np.maximum(owner, 0)
    owned = owner >= 0
    mine = owner[:, None] == p                                        # (B, N)
    owner_team = C.team_ext[owner]                                    # -1 when free
    team_has = owner_team[:, None] == C.team
    opp_has = owner_team[:, None] == C.other_team
    any_free = not owned.all()

    d_ball_all = np.abs(z - bz[:, None])                              # (B, P)
    d_ball = d_ball_all[:, p]
    # the team's nearest outfield player (additive masks: 0 or inf)
    tmin = (d_ball_all[:, None, :] + C.out_pen).min(-1)               # (B, 2)
    active = (d_ball <= tmin[:, C.team] + 1e-9) & C.outfield          # never a keeper

    # ---- default positions
    target = me
    if C.any_att:
        sup = C.home + (bz.real * 0.5 + bz.imag * 0.3j)[:, None]
        if not owned.all() or not (owner_team == -1).all():
            sup = sup + np.where(team_has, C.advance, 0.0)
        sup = (np.minimum(np.maximum(sup.real, -C.lim_x), C.lim_x)
               + 1j * np.minimum(np.maximum(sup.imag, -C.lim_y), C.lim_y))
        target = np.where(C.is_att, sup, target) if C.mixed else sup
    if C.any_def:
        dmin = (d_ball_all[:, None, :] + C.def_pen).min(-1)
        in_own_half = bz.real[:, None] * C.sign < 0.0
        active |= (d_ball <= dmin[:, C.team] + 1e-9) & in_own_half & C.is_def
        bg = bz[:, None] - C.own_goal
        dist = np.abs(bg)
        depth = np.minimum(np.minimum(np.maximum(0.45 * dist, 6.0), 30.0),
                           np.maximum(dist - 3.0, 2.0))
        line = C.own_goal + bg * (depth / np.maximum(dist, 1e-9)) + C.def_shift
        target = np.where(C.is_def, line, target) if C.mixed else line
    if C.any_gk:
        kp = gk._targets_c(state, geo, C.sign, keeper_strategy, None)
        target = np.where(C.is_gk, kp, target) if C.mixed else kp
    kind = np.zeros((B, N), dtype=np.int64)                           # KIND_SEEK
    vec = np.zeros((B, N), complex)
    sprint = False
    min_speed = 0.0
    loft = False
    tackle = None

    # ---- off the ball: intercept a free ball, press a carrier, block a shot
    chase = active & ~owned[:, None]
    if C.any_gk and any_free:
        bspeed = np.abs(_c(state.ball_vel))
        opp_near = (d_ball_all[:, None, :] + C.opp_pen).min(-1)
        depth_b = (bz.real[:, None] + C.sign * C.L) * C.sign          # ball's depth from own line
        in_box = (depth_b >= 0.0) & (depth_b <= geo.pitch.penalty_depth) & (
            np.abs(bz.imag)[:, None] <= geo.box_half_w)
        chase = chase | (C.is_gk & ~owned[:, None] & (bspeed < KEEPER_COLLECT_SPEED)[:, None]
                         & (d_ball < opp_near) & in_box)
    if chase.any():
        rr, kk = np.nonzero(chase)
        point, _, need = _intercept_pairs(state, geo, rr, p[kk])
        target = target.copy()
        target[rr, kk] = point
        min_speed = np.zeros((B, N))
        min_speed[rr, kk] = need
        sprint = chase
    press = active & opp_has
    if press.any():
        target = np.where(press, bz[:, None], target)
        sprint = sprint | press
        min_speed = np.where(press, ph.sprint_top_speed, min_speed)
        if C.any_def:
            cg = np.abs(z[np.arange(B), o][:, None] - C.own_goal)     # carrier to my goal
            mg = np.abs(me - C.own_goal)
            tackle = press & C.is_def & (d_ball <= SLIDE_DIST) & ((cg < mg) | (cg < DANGER_DIST))
    if C.any_gk and any_free:
        block, on = gk._block_c(state, geo, p, C.sign)
        react = C.is_gk & on
        if react.any():
            target = np.where(react, block, target)
            sprint = sprint | react

    # ---- the ball owner (at most one per env); each block only runs where needed
    slot = np.where(owned, C.slot_of[o], -1)
    if (slot >= 0).any():
        rows = np.arange(B)
        oz = z[rows, o]                                               # (B,)
        osign = geo.sign[o]
        o_gk = geo.is_gk[o]
        rel = z - oz[:, None]                                         # (B, P)
        dist = np.abs(rel)
        opp_m = C.opp_all[o]                                          # (B, P)
        goal = osign * C.L
        dgoal = np.abs(goal - oz)
        shoot = (dgoal <= SHOOT_ALWAYS) & ~o_gk
        in_range = (dgoal <= C.range_all[o]) & ~o_gk & ~shoot
        su = np.zeros(B, complex)
        if in_range.any() or shoot.any():
            # Shots: the clearest of centre / near post / far post.
            py = geo.pitch.goal_width / 2.0 - POST_INSET
            side = np.where(bz.imag >= 0.0, py, -py)
            goals = goal[:, None] + 1j * side[:, None] * _SHOT_Y                 # (B, 3)
            clear = _clearance(np.broadcast_to(bz[:, None], goals.shape), goals, z[:, None, :],
                               opp_m[:, None, :])
            best = clear.argmax(-1)
            su, _ = _cunit(goals[rows, best] - bz)
            shoot = shoot | (in_range & (clear[rows, best] >= SHOT_CLEAR))
        # Pressed: an opponent within PRESS_DIST ahead (towards the goal).
        gu, _ = _cunit(goal - oz)
        opp_ahead = opp_m & ((rel * np.conj(gu)[:, None]).real > 0.0)
        d_ahead = np.where(opp_ahead, dist, np.inf)
        j = d_ahead.argmin(-1)
        dj = d_ahead[rows, j]
        want_pass = o_gk | ((dj <= PRESS_DIST) & ~shoot)
        kicks = shoot.copy()
        kickv = su * ph.max_kick_speed
        lofts = np.zeros(B, dtype=bool)
        if want_pass.any():
            open_all = np.where(C.opp_all, np.abs(z[:, :, None] - z[:, None, :]), np.inf).min(-1)
            ok = C.recv_all[o] & (dist >= PASS_MIN) & (dist <= PASS_MAX)
            score = np.where(ok, np.minimum(open_all, 10.0) + 0.25 * osign[:, None] * rel.real,
                             -np.inf)
            r = score.argmax(-1)
            lane = _clearance(bz, z[rows, r], z, opp_m)
            recv_open = open_all[rows, r]
            can_pass = ok[rows, r] & (lane >= LANE_CLEAR)
            passes = want_pass & can_pass & (recv_open > np.where(o_gk, KEEPER_PASS_OPEN,
                                                                  PRESS_DIST))
            if passes.any():
                kickv = np.where(passes, _pass_c(state, geo, bz, r), kickv)
                kicks = kicks | passes
            clears = o_gk & ~passes
            if clears.any():
                # The keeper's lofted clearance up-field, towards the ball's side.
                cp = -goal + osign * CLEAR_DIST + 15j * np.where(bz.imag >= 0.0, 1.0, -1.0)
                cu, cd = _cunit(cp - bz)
                k = max(ph.loft_steps_per_mps, 1e-9)
                kickv = np.where(clears, cu * np.minimum(np.sqrt(cd / (k * ph.dt)),
                                                         ph.max_kick_speed), kickv)
                kicks = kicks | clears
                lofts = clears
        drib = ~kicks
        if drib.any():
            # Dribble to goal, steering away from the nearest opponent ahead within AVOID_DIST.
            left = (rel[rows, j] * np.conj(gu)).imag >= 0.0           # opponent on my left
            w = np.where(np.isfinite(dj), np.clip((AVOID_DIST - dj) * (1.2 / AVOID_DIST), 0.0, 1.2),
                         0.0)
            ddir, _ = _cunit(gu * (1.0 + np.where(left, -1j, 1j) * w))
            kickv = np.where(drib, ddir, kickv)
        kind = np.where(mine, np.where(kicks, KIND_KICK, KIND_DRIBBLE)[:, None], kind)
        vec = np.where(mine, kickv[:, None], vec)
        loft = mine & lofts[:, None]

    return _assemble(state, geo, p, kind, target, vec, sprint, min_speed, loft, owner=mine,
                     tackle=tackle, catch=C.is_gk[None].repeat(B, 0))
