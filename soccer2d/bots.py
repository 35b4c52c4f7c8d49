"""Built-in rule-based bots for every role, vectorized over envs and players.

:func:`bot_controls` applies each listed player's role rule in one compiled
kernel, a loop over envs and players with scalar math (see
:mod:`soccer2d._jit`); each env is computed from its own state only, so env
``i`` of a batch gets exactly the controls a batch of one with that env's
state gets. :func:`bot_controls_into` writes them straight into an env's full
controls buffer. The bots are deterministic functions of the state. They serve as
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

Implementation: the rules are written once, in :func:`_bot_kernel`, and use
the scalar helpers of :mod:`soccer2d.skills` (arrive steering, ball-path
prediction, interception, pass velocity, goal points) and
:mod:`soccer2d.goalkeeping` (strategy targets, shot blocking); the owner's
rule is evaluated for the owner only.
"""

from __future__ import annotations

import numpy as np

from . import goalkeeping as gk
from ._jit import jit
from .controls import Controls
from .physics import Geometry
from .skills import (_BOXW, _DT, _HL, _HW, _LOFTK, _MAXKICK, _PDEPTH, _STOP, KIND_DRIBBLE,
                     KIND_KICK, KIND_SEEK, PASS_ARRIVE_SPEED, POST_INSET, _arrays, _check_cols,
                     _goal_point, _intent, _intercept, _pass_velocity, _players_cols, _store,
                     _unit)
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
KEEPER_STRATEGIES = (gk.LINE, gk.BISECTOR, gk.NARROW)


# ----------------------------------------------------------------------------- scalar rules

@jit
def _dist(pos, b, q, x, y):
    """Distance of env ``b``'s player ``q`` to the point (x, y)."""
    return np.sqrt((pos[b, q, 0] - x) ** 2 + (pos[b, q, 1] - y) ** 2)


@jit
def _clearance(ax, ay, ex, ey, pos, b, team, t):
    """Min distance of env ``b``'s players not of team ``t`` to the segment a -> e (inf if none)."""
    dx, dy = ex - ax, ey - ay
    dd = max(dx * dx + dy * dy, 1e-12)
    best = np.inf
    for q in range(pos.shape[1]):
        if team[q] == t:
            continue
        rx, ry = pos[b, q, 0] - ax, pos[b, q, 1] - ay
        s = min(max((rx * dx + ry * dy) / dd, 0.0), 1.0)
        qx, qy = rx - s * dx, ry - s * dy
        best = min(best, np.sqrt(qx * qx + qy * qy))
    return best


@jit
def _openness(b, q, pos, team):
    """*open(q)*: player q's distance to his nearest opponent (inf if none)."""
    best = np.inf
    for r in range(pos.shape[1]):
        if team[r] != team[q]:
            dx, dy = pos[b, r, 0] - pos[b, q, 0], pos[b, r, 1] - pos[b, q, 1]
            best = min(best, np.sqrt(dx * dx + dy * dy))
    return best


@jit
def _owner_play(b, o, pos, vel, ball_pos, team, role, sign, prm):
    """What the ball owner ``o`` of env ``b`` does: (kind, kick velocity or dribble direction, loft)."""
    ox, oy = pos[b, o, 0], pos[b, o, 1]
    bx, by = ball_pos[b, 0], ball_pos[b, 1]
    t, osgn, o_gk = team[o], sign[o], role[o] == GOALKEEPER
    goal_x = osgn * prm[_HL]
    dgoal = np.sqrt((goal_x - ox) ** 2 + oy * oy)
    shoot = dgoal <= SHOOT_ALWAYS and not o_gk
    reach = SHOOT_RANGE_FORWARD if role[o] == FORWARD else SHOOT_RANGE_OTHER
    if shoot or (dgoal <= reach and not o_gk):
        # Shots: the clearest of centre / near post / far post.
        best, bk = -np.inf, 0
        for k in range(3):
            qx, qy = _goal_point(k, osgn, by, POST_INSET, prm)
            c = _clearance(bx, by, qx, qy, pos, b, team, t)
            if c > best:
                best, bk = c, k
        if shoot or best >= SHOT_CLEAR:
            qx, qy = _goal_point(bk, osgn, by, POST_INSET, prm)
            ux, uy, _ = _unit(qx - bx, qy - by)
            return KIND_KICK, ux * prm[_MAXKICK], uy * prm[_MAXKICK], False
    # Pressed: an opponent within PRESS_DIST ahead (towards the goal).
    gux, guy, _ = _unit(goal_x - ox, -oy)
    dj, j = np.inf, -1
    for q in range(pos.shape[1]):
        if team[q] != t:
            rx, ry = pos[b, q, 0] - ox, pos[b, q, 1] - oy
            if rx * gux + ry * guy > 0.0:
                d = np.sqrt(rx * rx + ry * ry)
                if d < dj:
                    dj, j = d, q
    if o_gk or dj <= PRESS_DIST:
        # The best receiver: a teammate (not a keeper) PASS_MIN..PASS_MAX away.
        r, best = -1, -np.inf
        for q in range(pos.shape[1]):
            if team[q] != t or q == o or role[q] == GOALKEEPER:
                continue
            rx, ry = pos[b, q, 0] - ox, pos[b, q, 1] - oy
            d = np.sqrt(rx * rx + ry * ry)
            if d < PASS_MIN or d > PASS_MAX:
                continue
            score = min(_openness(b, q, pos, team), 10.0) + 0.25 * osgn * rx
            if score > best:
                r, best = q, score
        if r >= 0 and _clearance(bx, by, pos[b, r, 0], pos[b, r, 1], pos, b, team, t) >= LANE_CLEAR \
                and _openness(b, r, pos, team) > (KEEPER_PASS_OPEN if o_gk else PRESS_DIST):
            kx, ky = _pass_velocity(bx, by, pos[b, r, 0], pos[b, r, 1], vel[b, r, 0], vel[b, r, 1],
                                    False, PASS_ARRIVE_SPEED, prm)
            return KIND_KICK, kx, ky, False
        if o_gk:
            # The keeper's lofted clearance up-field, towards the ball's side.
            ux, uy, cd = _unit(-goal_x + osgn * CLEAR_DIST - bx, (15.0 if by >= 0.0 else -15.0) - by)
            v = min(np.sqrt(cd / (prm[_LOFTK] * prm[_DT])), prm[_MAXKICK])
            return KIND_KICK, ux * v, uy * v, True
    # Dribble to goal, steering away from the nearest opponent ahead within AVOID_DIST.
    w, s = 0.0, 1.0
    if j >= 0:
        rx, ry = pos[b, j, 0] - ox, pos[b, j, 1] - oy
        s = -1.0 if ry * gux - rx * guy >= 0.0 else 1.0        # opponent on my left: go right
        w = min(max((AVOID_DIST - dj) * (1.2 / AVOID_DIST), 0.0), 1.2)
    ux, uy, _ = _unit(gux - s * w * guy, guy + s * w * gux)
    return KIND_DRIBBLE, ux, uy, False


@jit
def _bot_kernel(players, cols, keeper_strategy, pos, vel, ball_pos, ball_vel, ball_air, ball_owner,
                team, role, sign, home, prm, R, G, move, c_sprint, c_dribble, face, kick, kick_vel,
                kick_loft, c_tackle, c_catch):
    B, P, N = pos.shape[0], pos.shape[1], players.shape[0]
    L = prm[_HL]
    lim_x, lim_y = L - 2.0, prm[_HW] - 2.0
    for b in range(B):
        bx, by = ball_pos[b, 0], ball_pos[b, 1]
        bvx, bvy = ball_vel[b, 0], ball_vel[b, 1]
        o = ball_owner[b]
        owned = o >= 0
        owner_team = team[o] if owned else -1
        # Per team: the nearest outfield player's and the nearest defender's distance to the ball.
        out0, out1, def0, def1 = np.inf, np.inf, np.inf, np.inf
        for q in range(P):
            d = _dist(pos, b, q, bx, by)
            if role[q] != GOALKEEPER:
                if team[q] == 0:
                    out0 = min(out0, d)
                else:
                    out1 = min(out1, d)
            if role[q] == DEFENDER:
                if team[q] == 0:
                    def0 = min(def0, d)
                else:
                    def1 = min(def1, d)
        for m in range(N):
            p = players[m]
            t, r, sgn = team[p], role[p], sign[p]
            px, py, vx, vy = pos[b, p, 0], pos[b, p, 1], vel[b, p, 0], vel[b, p, 1]
            gx = -sgn * L                                          # own goal (gx, 0)
            d_ball = _dist(pos, b, p, bx, by)
            active = r != GOALKEEPER and d_ball <= (out0 if t == 0 else out1) + 1e-9
            if r == DEFENDER and d_ball <= (def0 if t == 0 else def1) + 1e-9 and bx * sgn < 0.0:
                active = True
            # Default positions.
            if r == GOALKEEPER:
                tx, ty = gk._strategy_target(bx, by, sgn, keeper_strategy, 0.0, prm)
            elif r == DEFENDER:
                dist = np.sqrt((bx - gx) ** 2 + by * by)
                depth = min(min(max(0.45 * dist, 6.0), 30.0), max(dist - 3.0, 2.0))
                k = depth / max(dist, 1e-9)
                tx, ty = gx + (bx - gx) * k, by * k + 0.5 * home[p, 1]
            else:
                tx, ty = home[p, 0] + 0.5 * bx, home[p, 1] + 0.3 * by
                if owner_team == t:
                    tx += (ADVANCE_FORWARD if r == FORWARD else ADVANCE_OTHER) * sgn
                tx, ty = min(max(tx, -lim_x), lim_x), min(max(ty, -lim_y), lim_y)
            kind, wx, wy, loft = KIND_SEEK, 0.0, 0.0, False
            sprint, min_speed, tackle = False, 0.0, False
            # Off the ball: intercept a free ball, press a carrier, block a shot.
            chase = active and not owned
            if r == GOALKEEPER and not owned:
                opp_near = np.inf
                for q in range(P):
                    if team[q] != t:
                        opp_near = min(opp_near, _dist(pos, b, q, bx, by))
                depth_b = (bx + sgn * L) * sgn                     # the ball's depth from his line
                in_box = 0.0 <= depth_b <= prm[_PDEPTH] and abs(by) <= prm[_BOXW]
                chase = (np.sqrt(bvx * bvx + bvy * bvy) < KEEPER_COLLECT_SPEED
                         and d_ball < opp_near and in_box)
            if chase:
                tx, ty, _, min_speed = _intercept(px, py, vx, vy, bx, by, bvx, bvy, ball_air[b],
                                                  owned, R, G, prm)
                sprint = True
            if active and owned and owner_team != t:
                tx, ty, sprint, min_speed = bx, by, True, prm[_STOP]
                if r == DEFENDER:
                    cg = np.sqrt((pos[b, o, 0] - gx) ** 2 + pos[b, o, 1] ** 2)   # carrier to my goal
                    mg = np.sqrt((px - gx) ** 2 + py * py)
                    tackle = d_ball <= SLIDE_DIST and (cg < mg or cg < DANGER_DIST)
            if r == GOALKEEPER and not owned:
                qx, qy, on = gk._shot_block(bx, by, bvx, bvy, True, px, py, sgn, 1.0, prm)
                if on:
                    tx, ty, sprint = qx, qy, True
            if p == o:
                kind, wx, wy, loft = _owner_play(b, o, pos, vel, ball_pos, team, role, sign, prm)
            it = _intent(kind, px, py, vx, vy, tx, ty, wx, wy, sprint, min_speed, loft, p == o,
                         bx, by, prm)
            _store(b, cols[m], it, tackle, r == GOALKEEPER, move, c_sprint, c_dribble, face, kick,
                   kick_vel, kick_loft, c_tackle, c_catch)


# ----------------------------------------------------------------------------- public

def _check_keeper_strategy(keeper_strategy) -> int:
    if type(keeper_strategy) is int and 0 <= keeper_strategy <= 2:    # LINE, BISECTOR, NARROW
        return keeper_strategy
    if isinstance(keeper_strategy, (bool, np.bool_)) or keeper_strategy not in KEEPER_STRATEGIES:
        raise ValueError("keeper_strategy must be goalkeeping.LINE, BISECTOR or NARROW, "
                         f"got {keeper_strategy!r}")
    return int(keeper_strategy)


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
    ks = _check_keeper_strategy(keeper_strategy)
    A = _arrays(geo)
    p, cols = _players_cols(A, players, state.n_players)
    c = Controls.idle(state.n_envs, p.shape[0])
    _run(state, A, p, cols, ks, c)
    return c


def bot_controls_into(state: WorldState, geo: Geometry, players: np.ndarray, out: Controls,
                      cols: np.ndarray, keeper_strategy: int = gk.BISECTOR) -> None:
    """:func:`bot_controls` written straight into columns ``cols`` (N,) of ``out`` (B, P).

    Every field of those columns is written (they need not be idle); the
    other columns are untouched. ``cols`` is usually ``players`` itself (the
    env's full controls buffer).
    """
    ks = _check_keeper_strategy(keeper_strategy)
    A = _arrays(geo)
    p, _ = _players_cols(A, players, state.n_players)
    _run(state, A, p, _check_cols(cols, p.shape[0], out, A), ks, out)


def _run(state: WorldState, A, p: np.ndarray, cols: np.ndarray, ks: int, c: Controls) -> None:
    _bot_kernel(p, cols, ks, state.pos, state.vel, state.ball_pos, state.ball_vel, state.ball_air,
                state.ball_owner, A.team, A.role, A.sign, A.home, A.prm, A.R, A.G, c.move,
                c.sprint, c.dribble, c.face, c.kick, c.kick_vel, c.kick_loft, c.tackle, c.catch)
