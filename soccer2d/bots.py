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

GRF rule set (``ai="grf"``, the academy drills' bots)
    Modelled on Google Research Football's built-in AI (``ElizaController``,
    ``DefaultDefenseStrategy``, ``GoalieDefaultStrategy``), on the keeper and
    defender rules above with these changes. *With the ball* every outfield
    player follows :func:`_owner_play`: shoot inside GRF's shooting zone, panic
    clearance (mind-set 0 near his own goal), pass to a better-rated teammate,
    else dribble along GRF's force field (:func:`_dribble_force`: the weighted mean
    of the goal's pull and the pushes of his five nearest opponents and of the
    nearer touchline and goal line), at the speed level it asks for. *Against a carrier*: a
    defender man-marks a runner ahead of the carrier (:func:`_marked_runner`),
    else anyone within the hunt radius ``(10 + 10 (1 - mind-set)) * 0.72`` and
    among his team's two nearest presses to GRF's defend point
    (:func:`_defend_point`) and slides only at 0.7-1.6 m with duel likeliness
    >= 0.7; a defender off the ball holds GRF's defensive line (:func:`_trap_depth`)
    on the ball-goal line instead of the classic ``depth``. A keeper waits
    ``KEEPER_LINE_DISTANCE`` (10 m) out while the ball is in
    the other half, comes out at a carrier in his half whom no teammate covers
    (:func:`_keeper_come_out`, reading the ball 0.6 s and more ahead, walking when he
    goes back along the line), and slides at 0.7-1.6 m with duel likeliness >= 0.7
    as a defender does (GRF's keeper queues the same sliding command).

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
from . import physics
from .physics import Geometry
from .skills import (_BDEC, _BOXW, _DT, _HL, _HW, _LOFTK, _MAXKICK, _PDEPTH, _STOP, _TOP, KIND_DRIBBLE,
                     KIND_KICK, KIND_SEEK, PASS_ARRIVE_SPEED, POST_INSET, _arrays, _check_cols,
                     _goal_point, _intent, _intercept, _pass_velocity, _players_cols, _store,
                     _unit)
from .state import DEFENDER, FORWARD, GOALKEEPER, MIDFIELDER, WorldState

PASS_MIN, PASS_MAX = 4.0, 35.0
# GRF's on-ball AI (elizacontroller.cpp, AIfunctions.cpp; see _owner_play).
SHOT_ZONE_DEPTH, SHOT_ZONE_RADIUS = 7.0, 14.0   # idealShotPosFactor > 0.1
PANIC_DIST = 16.0                                # goalCloseness of the panic clearance
PASS_MARGIN = 2.0                                # a receiver this much better rated: pass
KEEPER_PASS_RATING = 0.7                         # GRF rates a pass to the keeper x0.7
# AI_GetBestDribbleMovement: 0.7 + dribble_offensiveness 0.5 * 0.05 (+ mind-set * 0.05).
DRIBBLE_GOAL_PULL, DRIBBLE_MIND_PULL, DRIBBLE_CENTER_MAGNET = 0.725, 0.05, 0.5
DRIBBLE_OPPONENTS, DRIBBLE_LOOKAHEAD = 5, 0.25
DRIBBLE_REPEL, DRIBBLE_REPEL_SCALE = 2.0, 10.0
DRIBBLE_LINE_REPEL, DRIBBLE_LINE_SCALE, DRIBBLE_LINE_EXP, DRIBBLE_LINE_OFFSET = 4.0, 20.0, 0.7, 5.0
GRF_SPRINT_VELOCITY = 8.0
SPEED_PER_FORCE = 2.6                            # distanceToVelocityMultiplier
IDLE_DRIBBLE_SWITCH, DRIBBLE_WALK_SWITCH, WALK_SPRINT_SWITCH = 1.8, 4.2, 6.0
# GRF's defending AI (default_def.cpp, playercontroller.cpp, goalie_default.cpp).
HUNT_FACTOR = 0.72           # 0.3 + 0.7 * difficulty, GRF's academy right team (0.6)
DEFEND_BACK, DEFEND_LEAD = 0.8, 0.14
SLIDE_MIN, SLIDE_MAX, SLIDE_DUEL = 0.7, 1.6, 0.7
MARK_DIST, MARK_GAP = 10.0, 1.5
CARRIER_LEAD, MATE_LEAD = 0.32, 0.24   # goalie_default.cpp: positions this far ahead (s)
# teamAIcontroller.cpp Process: the defensive line (offside trap).
TRAP_START, TRAP_FORCE, TRAP_OFFSET = 40.0, 6.0, 25.0
TRAP_BALL_LEAD, TRAP_CARRIER_LEAD, TRAP_CAUTION = 0.7, 0.15, 4.0
KEEPER_LINE_DISTANCE = 10.0             # goalie_default.cpp: lineDistance, ball in the other half
BALL_LEAD, BALL_LEAD_PER_TIME = 0.6, 0.2     # goalie_default.cpp: Predict(600 + 0.2 t_ball ms)
KEEPER_WALK_LINE = 1.0                 # goalie_default.cpp: walks back along the line within 1 m
LANE_CLEAR = 2.0
KEEPER_PASS_OPEN = 5.0
KEEPER_COLLECT_SPEED = 8.0
CLEAR_DIST = 40.0
SLIDE_DIST = 2.0
DANGER_DIST = 20.0
SHOT_CLEAR = 1.5  # m: more than a keeper's catch radius (1.2 m) off the shot line
SHOOT_ALWAYS = 8.0
PRESS_DIST = 3.0
AVOID_DIST = 5.0
SHOOT_RANGE_FORWARD, SHOOT_RANGE_OTHER = 22.0, 20.0
ADVANCE_FORWARD, ADVANCE_OTHER = 8.0, 4.0
KEEPER_STRATEGIES = (gk.LINE, gk.BISECTOR, gk.NARROW)
#: The two rule sets: the classic rules, and the rules modelled on GRF's built-in AI
#: (``ai="grf"``, the academy drills' default; see the module doc).
AI_CLASSIC, AI_GRF = 0, 1
AI_NAMES = ("classic", "grf")
SHOT_CLEAR_CLASSIC = 2.5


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
def _mindset(r):
    """GRF's on-ball mind-set of a role (``AI_GetMindSet``): keeper and defender 0,
    midfielder 0.5, forward 1."""
    if r == FORWARD:
        return 1.0
    if r == MIDFIELDER:
        return 0.5
    return 0.0


@jit
def _line_weight(d):
    """The weight of a line's repeller ``d`` m away in GRF's dribble field:
    ``4 clamp(1 - d / 20) ^ 0.7``."""
    return DRIBBLE_LINE_REPEL * min(max(1.0 - d / DRIBBLE_LINE_SCALE, 0.0), 1.0) ** DRIBBLE_LINE_EXP


@jit
def _dribble_force(b, o, pos, vel, team, sgn, mind, prm):
    """GRF's dribble force field (``AI_GetBestDribbleMovement``, ``AI_GetForceFieldMovement``)
    on the carrier ``o``: his desired movement (m/s), the weighted mean of unit vectors
    times GRF's ``sprintVelocity`` (8 m/s).

    Evaluated at his position ``DRIBBLE_LOOKAHEAD`` (0.25 s) ahead. Spots and weights:
    each of his ``DRIBBLE_OPPONENTS`` (5) nearest opponents, at his position 0.25 s
    ahead, repels with ``2 * clamp(1 - d / 10, 0, 1)``; the nearer touchline and the
    nearer goal line, each a spot 5 m beyond the line level with him, repel with
    ``4 * clamp(1 - d / 20, 0, 1) ** 0.7``; the opponents' goal, at
    ``y_me * 0.5 * 0.5 (1 - (|x_me| / L)^2)`` on its line, attracts with the constant
    weight ``0.7 + 0.025 + 0.05 * mind-set``. The result is ``sum w_k u_k / sum w_k * 8``:
    a carrier with nobody near runs at 8 m/s straight on, and only opposing forces that
    nearly cancel slow him (``SPEED_PER_FORCE |F|`` picks the speed level).
    """
    L, W = prm[_HL], prm[_HW]
    ox = pos[b, o, 0] + vel[b, o, 0] * DRIBBLE_LOOKAHEAD
    oy = pos[b, o, 1] + vel[b, o, 1] * DRIBBLE_LOOKAHEAD
    cx, cy = pos[b, o, 0], pos[b, o, 1]
    fx, fy, wsum = 0.0, 0.0, 0.0
    # The nearest opponents (by distance to his position now, ties by index), each 0.25 s
    # ahead: rank k is the nearest after rank k - 1 in that order.
    last_d, last_q = -1.0, -1
    for _ in range(DRIBBLE_OPPONENTS):
        dq, q = np.inf, -1
        for k in range(pos.shape[1]):
            if team[k] == team[o]:
                continue
            d = np.sqrt((pos[b, k, 0] - cx) ** 2 + (pos[b, k, 1] - cy) ** 2)
            if (d > last_d or (d == last_d and k > last_q)) and d < dq:
                dq, q = d, k
        if q < 0:
            break
        last_d, last_q = dq, q
        qx = pos[b, q, 0] + vel[b, q, 0] * DRIBBLE_LOOKAHEAD
        qy = pos[b, q, 1] + vel[b, q, 1] * DRIBBLE_LOOKAHEAD
        rx, ry, d = _unit(ox - qx, oy - qy)
        w = DRIBBLE_REPEL * min(max(1.0 - d / DRIBBLE_REPEL_SCALE, 0.0), 1.0)
        fx += w * rx
        fy += w * ry
        wsum += w
    # The touchline and the goal line on his side, each a repeller 5 m beyond the line.
    ly = (W + DRIBBLE_LINE_OFFSET) * (1.0 if cy >= 0.0 else -1.0)
    rx, ry, d = _unit(0.0, oy - ly)
    w = _line_weight(d)
    fx, fy, wsum = fx + w * rx, fy + w * ry, wsum + w
    lx = (L + DRIBBLE_LINE_OFFSET) * (1.0 if cx >= 0.0 else -1.0)
    rx, ry, d = _unit(ox - lx, 0.0)
    w = _line_weight(d)
    fx, fy, wsum = fx + w * rx, fy + w * ry, wsum + w
    # The opponents' goal, drawn towards the centre near the goal line.
    near_line = min(abs(cx) / L, 1.0)
    gy = cy * (1.0 - DRIBBLE_CENTER_MAGNET) * 0.5 * (1.0 - near_line * near_line)
    ux, uy, d = _unit(sgn * L - ox, gy - oy)
    w = DRIBBLE_GOAL_PULL + DRIBBLE_MIND_PULL * mind
    damp = min(d, 1.0)                        # attractorDampingDistance 1 m
    fx += w * ux * damp
    fy += w * uy * damp
    wsum += w
    return fx / wsum * GRF_SPRINT_VELOCITY, fy / wsum * GRF_SPRINT_VELOCITY


@jit
def _owner_play_classic(b, o, pos, vel, ball_pos, team, role, sign, prm):
    """The classic rule of the ball owner ``o`` of env ``b`` (``AI_CLASSIC``, module doc):
    (kind, kick velocity or dribble direction, loft, sprint)."""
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
        if shoot or best >= SHOT_CLEAR_CLASSIC:
            qx, qy = _goal_point(bk, osgn, by, POST_INSET, prm)
            ux, uy, _ = _unit(qx - bx, qy - by)
            return KIND_KICK, ux * prm[_MAXKICK], uy * prm[_MAXKICK], False, False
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
            return KIND_KICK, kx, ky, False, False
        if o_gk:
            # The keeper's lofted clearance up-field, towards the ball's side.
            ux, uy, cd = _unit(-goal_x + osgn * CLEAR_DIST - bx, (15.0 if by >= 0.0 else -15.0) - by)
            v = min(np.sqrt(cd / (prm[_LOFTK] * prm[_DT])), prm[_MAXKICK])
            return KIND_KICK, ux * v, uy * v, True, False
    # Dribble to goal, steering away from the nearest opponent ahead within AVOID_DIST.
    w, s = 0.0, 1.0
    if j >= 0:
        rx, ry = pos[b, j, 0] - ox, pos[b, j, 1] - oy
        s = -1.0 if ry * gux - rx * guy >= 0.0 else 1.0        # opponent on my left: go right
        w = min(max((AVOID_DIST - dj) * (1.2 / AVOID_DIST), 0.0), 1.2)
    ux, uy, _ = _unit(gux - s * w * guy, guy + s * w * gux)
    return KIND_DRIBBLE, ux, uy, False, False


@jit
def _owner_play(b, o, pos, vel, ball_pos, team, role, sign, prm):
    """What the ball owner ``o`` of env ``b`` does, after GRF's on-ball AI (``GetOnTheBallCommands``).

    Returns (kind, x, y, loft, sprint): a kick velocity (``KIND_KICK``), a dribble
    direction (``KIND_DRIBBLE``, dribble speed) or a point to run to with the ball
    (``KIND_SEEK``, normal run or ``sprint``). In order:

    1. *Shot*: inside GRF's shooting zone (within ``SHOT_ZONE_RADIUS`` of the point
       ``SHOT_ZONE_DEPTH`` in front of the goal) at the clearest of centre / near
       post / far post if that lane is ``SHOT_CLEAR`` clear, or always inside
       ``SHOOT_ALWAYS``.
    2. *Panic clearance* (mind-set 0, within ``PANIC_DIST`` of his own goal): a lofted
       kick ``CLEAR_DIST`` up-field.
    3. *Pass* to the best receiver (teammates, the keeper too for mind-set 0) when an
       opponent is within ``PRESS_DIST`` ahead, or when the receiver's rating
       ``min(open, 10) + 0.25 * advance`` beats the carrier's own ``min(open, 10)`` by
       ``PASS_MARGIN`` (GRF passes to a teammate with a better tactical rating);
       the lane must be clear and the receiver open.
    4. *Dribble* along the force field of :func:`_dribble_force`; its speed
       ``2.6 |F|`` picks GRF's speed level (stand below 1.8 m/s, dribble below 4.2,
       run below 6, else sprint). Standing, he faces along ``F``: a carrier held
       off by a defender turns the ball away from him.
    """
    ox, oy = pos[b, o, 0], pos[b, o, 1]
    bx, by = ball_pos[b, 0], ball_pos[b, 1]
    t, osgn, o_gk = team[o], sign[o], role[o] == GOALKEEPER
    mind = _mindset(role[o])
    goal_x = osgn * prm[_HL]
    dgoal = np.sqrt((goal_x - ox) ** 2 + oy * oy)
    zx = goal_x - osgn * SHOT_ZONE_DEPTH
    in_zone = np.sqrt((zx - ox) ** 2 + oy * oy) <= SHOT_ZONE_RADIUS
    shoot = dgoal <= SHOOT_ALWAYS and not o_gk
    if (shoot or in_zone) and not o_gk:
        best, bk = -np.inf, 0
        for k in range(3):
            qx, qy = _goal_point(k, osgn, by, POST_INSET, prm)
            c = _clearance(bx, by, qx, qy, pos, b, team, t)
            if c > best:
                best, bk = c, k
        if shoot or best >= SHOT_CLEAR:
            qx, qy = _goal_point(bk, osgn, by, POST_INSET, prm)
            ux, uy, _ = _unit(qx - bx, qy - by)
            return KIND_KICK, ux * prm[_MAXKICK], uy * prm[_MAXKICK], False, False
    own_gx = -goal_x
    d_own = np.sqrt((own_gx - ox) ** 2 + oy * oy)
    gux, guy, _ = _unit(goal_x - ox, -oy)
    dj = np.inf
    for q in range(pos.shape[1]):
        if team[q] != t:
            rx, ry = pos[b, q, 0] - ox, pos[b, q, 1] - oy
            if rx * gux + ry * guy > 0.0:
                dj = min(dj, np.sqrt(rx * rx + ry * ry))
    if True:
        # The best receiver: a teammate PASS_MIN..PASS_MAX away (keepers only for mind-set 0).
        r, best = -1, -np.inf
        for q in range(pos.shape[1]):
            if team[q] != t or q == o:
                continue
            if role[q] == GOALKEEPER and (mind >= 0.25 or o_gk):
                continue
            rx, ry = pos[b, q, 0] - ox, pos[b, q, 1] - oy
            d = np.sqrt(rx * rx + ry * ry)
            if d < PASS_MIN or d > PASS_MAX:
                continue
            score = min(_openness(b, q, pos, team), 10.0) + 0.25 * osgn * rx
            if role[q] == GOALKEEPER:
                score *= KEEPER_PASS_RATING
            if score > best:
                r, best = q, score
        if r >= 0:
            own = min(_openness(b, o, pos, team), 10.0)
            wanted = o_gk or dj <= PRESS_DIST or (best >= own + PASS_MARGIN and role[r] != GOALKEEPER)
            if wanted and _clearance(bx, by, pos[b, r, 0], pos[b, r, 1], pos, b, team, t) >= LANE_CLEAR \
                    and _openness(b, r, pos, team) > (KEEPER_PASS_OPEN if o_gk else PRESS_DIST):
                kx, ky = _pass_velocity(bx, by, pos[b, r, 0], pos[b, r, 1], vel[b, r, 0],
                                        vel[b, r, 1], False, PASS_ARRIVE_SPEED, prm)
                return KIND_KICK, kx, ky, False, False
    if o_gk or (mind < 0.25 and d_own <= PANIC_DIST):
        # The lofted clearance up-field, towards the ball's side.
        ux, uy, cd = _unit(own_gx + osgn * CLEAR_DIST - bx, (15.0 if by >= 0.0 else -15.0) - by)
        v = min(np.sqrt(cd / (prm[_LOFTK] * prm[_DT])), prm[_MAXKICK])
        return KIND_KICK, ux * v, uy * v, True, False
    fx, fy = _dribble_force(b, o, pos, vel, team, osgn, mind, prm)
    ux, uy, fn = _unit(fx, fy)
    speed = SPEED_PER_FORCE * fn
    if speed < IDLE_DRIBBLE_SWITCH:
        return KIND_SEEK, ox + ux * 0.06, oy + uy * 0.06, False, False
    if speed < DRIBBLE_WALK_SWITCH:
        return KIND_DRIBBLE, ux, uy, False, False
    return KIND_SEEK, ox + ux * 20.0, oy + uy * 20.0, False, speed >= WALK_SPRINT_SWITCH


@jit
def _defend_point(px, py, cx, cy, cvx, cvy, gx):
    """GRF's ``GetDefendPosition``: on the carrier -> own goal line, as far from the
    carrier as from the presser, plus ``DEFEND_BACK`` towards the goal and the
    carrier's velocity times ``DEFEND_LEAD``."""
    ux, uy, _ = _unit(gx - cx, -cy)
    rx, ry = px - cx, py - cy
    along = rx * ux + ry * uy
    t = (rx * rx + ry * ry) / (2.0 * along) if along > 1e-9 else 0.0
    t = min(t, np.sqrt((gx - cx) ** 2 + cy * cy))
    return (cx + ux * (t + DEFEND_BACK) + cvx * DEFEND_LEAD,
            cy + uy * (t + DEFEND_BACK) + cvy * DEFEND_LEAD)


@jit
def _marked_runner(b, p, o, pos, team, role, gx):
    """The runner defender ``p`` man-marks instead of hunting the carrier ``o``, or -1.

    GRF's defenders hunt the carrier only when they are not man-marking
    (``DefaultDefenseStrategy``); in GRF's 2 v 1 the centre-back marks the attacker
    who runs ahead of the carrier and leaves the carrier to the keeper, while in
    its 1 v 1 and 3 v 1 (wingers 15 m wide) he hunts the carrier. The rule here: an
    outfield opponent other than the carrier, nearer to ``p``'s goal than the
    carrier and within ``MARK_DIST`` of him, is marked by the defender of ``p``'s
    team nearest to him; ``p`` marks the nearest such runner he is that defender for.
    """
    cx, cy = pos[b, o, 0], pos[b, o, 1]
    c_goal = np.sqrt((gx - cx) ** 2 + cy * cy)
    best, who = np.inf, -1
    for q in range(pos.shape[1]):
        if team[q] == team[p] or q == o or role[q] == GOALKEEPER:
            continue
        qx, qy = pos[b, q, 0], pos[b, q, 1]
        if np.sqrt((gx - qx) ** 2 + qy * qy) >= c_goal or _dist(pos, b, o, qx, qy) > MARK_DIST:
            continue
        d_me = _dist(pos, b, p, qx, qy)
        nearest = True
        for k in range(pos.shape[1]):
            if k != p and team[k] == team[p] and role[k] == DEFENDER and _dist(pos, b, k, qx, qy) < d_me:
                nearest = False
                break
        if nearest and d_me < best:
            best, who = d_me, q
    return who


@jit
def _normalized_clamp(v, lo, hi):
    """GRF's ``NormalizedClamp``: ``(clamp(v, lo, hi) - lo) / (hi - lo)``."""
    return (min(max(v, lo), hi) - lo) / (hi - lo)


@jit
def _rolled(seconds, prm):
    """Seconds of its current speed a rolling ball covers in ``seconds`` under ``ball_decay``:
    ``dt (1 - d^n) / (1 - d)``, ``n = seconds / dt`` (GRF's ``Ball::Predict`` of a free roll)."""
    d = prm[_BDEC]
    return prm[_DT] * (1.0 - d ** (seconds / prm[_DT])) / (1.0 - d)


@jit
def _slides(b, p, o, d_ball, pos, bx, by):
    """GRF's ``_SlidingCommand`` for ``p`` against the carrier ``o``: the ball 0.7-1.6 m away
    and duel likeliness >= 0.7."""
    if not SLIDE_MIN <= d_ball <= SLIDE_MAX:
        return False
    return physics._duel_likeliness(pos, b, p, o, bx, by) >= SLIDE_DUEL


@jit
def _trap_depth(b, t, o, pos, vel, bx, by, bvx, bvy, team, side, prm):
    """GRF's defensive line of team ``t`` (``TeamAIController::Process``, ``offsideTrapX``) as a
    depth ``z = side * x`` (``side`` = +1 if his goal is at +x; z = L on his goal line).

    The deepest of: ``L - 40`` (startDistance 30 + 20 * offensiveness 0.5); the ball's
    depth plus ``25 (1 - NormalizedClamp(z_ball, L - 65, L - 6))`` (it falls back less as
    the ball nears his goal); the ball's depth 0.7 s ahead; the opponents' man on the
    ball (the owner, else the opponent nearest the ball) 0.15 s ahead plus 4 m. GRF's
    fourth term (no more than 4 m in front of a teammate slacking behind the line) is
    left out.
    """
    L = prm[_HL]
    zb = side * bx
    z = L - TRAP_START
    bias = _normalized_clamp(zb, L - TRAP_START - TRAP_OFFSET, L - TRAP_FORCE)
    z = max(z, zb + TRAP_OFFSET * (1.0 - bias))
    z = max(z, side * (bx + bvx * _rolled(TRAP_BALL_LEAD, prm)))
    c = o
    if c < 0 or team[c] == t:
        dc = np.inf
        for q in range(pos.shape[1]):
            if team[q] != t:
                d = np.sqrt((pos[b, q, 0] - bx) ** 2 + (pos[b, q, 1] - by) ** 2)
                if d < dc:
                    dc, c = d, q
    if c >= 0 and team[c] != t:
        z = max(z, side * (pos[b, c, 0] + vel[b, c, 0] * TRAP_CARRIER_LEAD) + TRAP_CAUTION)
    return min(z, L)


@jit
def _nearest_mate_dist(b, k, pos, vel, team, x, y):
    """Distance from (x, y) to the nearest teammate of ``k`` (not ``k``), each at his position
    0.24 s ahead (GRF: ``GetPosition() + GetMovement() * 0.24``); inf without one."""
    best = np.inf
    for q in range(pos.shape[1]):
        if q != k and team[q] == team[k]:
            best = min(best, np.sqrt((pos[b, q, 0] + vel[b, q, 0] * MATE_LEAD - x) ** 2
                                     + (pos[b, q, 1] + vel[b, q, 1] * MATE_LEAD - y) ** 2))
    return best


@jit
def _keeper_come_out(b, k, o, pos, vel, ball_pos, ball_vel, team, gx, prm):
    """GRF's come-out rule of keeper ``k`` against the carrier ``o`` (``GoalieDefaultStrategy``).

    Returns ``(on, tx, ty, walk)``. The ball is GRF's prediction ``0.6 + 0.2 t`` s ahead
    (``t`` the keeper's time to it at 8 m/s) along its rolling path; only while that
    ball is in the keeper's own half. The carrier is taken 0.32 s ahead and mixed with
    the ball, ``C = 0.4 carrier + 0.6
    ball``; his *shooting point* lies on ``C -> goal`` at ``20 clamp(d / 40, 0, 1)`` m
    from goal (``d = |C - goal|``), ``d_thr`` short of ``C``. The keeper comes out when
    his nearest teammate (0.24 s ahead) is farther than ``d_thr + 1`` from that
    point. How far out: ``bias = clamp(1 - s * h, 0, 1)`` with GRF's second-danger
    terms: the opponent nearest the goal other than the carrier (the *helper*, his
    keeper too) has his own point (threshold 24 m), ``s = NormalizedClamp(m_h - h_thr,
    0, 2)`` when the keeper's nearest teammate to it (``m_h``) is farther than his
    ``h_thr``, else 0, and ``h = 0.7 (1 - NormalizedClamp(h_thr / d_thr, 1, 1.5))``; a
    lone carrier gives ``bias = 1``. The target is ``goal + unit(C - goal) *
    clamp(bias (d - 0.5), 0.7, L)``: with bias 1 the keeper runs to half a metre in
    front of the carrier, from anywhere in his half (GRF caps nothing; the traces of
    GRF's 1 v 1, ``benchmarks/calibration.md``, show its attacking keeper meeting
    the centre-back 15-40 m out). Simplification: GRF's goal end of the line lies
    0.7 m in front of the goal line on the bisector; here it is the goal centre.
    ``walk``: he sprints out, but walks (GRF's ``walkVelocity``) when the target is
    nearer the goal than he is and he is within ``KEEPER_WALK_LINE`` of the line on its
    goal side: a carrier running at him closes in instead of being shadowed.
    """
    # GRF's ball: Predict(600 + 0.2 * time to ball ms), the rolling path under ball_decay.
    bx, by, bvx, bvy = ball_pos[b, 0], ball_pos[b, 1], ball_vel[b, 0], ball_vel[b, 1]
    t_ball = _dist(pos, b, k, bx, by) / GRF_SPRINT_VELOCITY
    roll = _rolled(BALL_LEAD + BALL_LEAD_PER_TIME * t_ball, prm)
    bx, by = bx + bvx * roll, by + bvy * roll
    if bx * gx <= 0.0:
        return False, 0.0, 0.0, False
    ox = pos[b, o, 0] + vel[b, o, 0] * CARRIER_LEAD
    oy = pos[b, o, 1] + vel[b, o, 1] * CARRIER_LEAD
    cx, cy = 0.4 * ox + 0.6 * bx, 0.4 * oy + 0.6 * by
    ux, uy, d = _unit(gx - cx, -cy)
    d_thr = d - 20.0 * min(d / 40.0, 1.0)
    if _nearest_mate_dist(b, k, pos, vel, team, cx + ux * d_thr, cy + uy * d_thr) <= d_thr + 1.0:
        return False, 0.0, 0.0, False
    hd, h = np.inf, -1
    for q in range(pos.shape[1]):
        if team[q] != team[k] and q != o:
            dq = np.sqrt((pos[b, q, 0] + vel[b, q, 0] * CARRIER_LEAD - gx) ** 2
                         + (pos[b, q, 1] + vel[b, q, 1] * CARRIER_LEAD) ** 2)
            if dq < hd:
                hd, h = dq, q
    bias = 1.0
    if h >= 0:
        hx = pos[b, h, 0] + vel[b, h, 0] * CARRIER_LEAD
        hy = pos[b, h, 1] + vel[b, h, 1] * CARRIER_LEAD
        hux, huy, _ = _unit(gx - hx, -hy)
        h_thr = hd - 24.0 * min(hd / 48.0, 1.0)
        m_h = _nearest_mate_dist(b, k, pos, vel, team, hx + hux * h_thr, hy + huy * h_thr)
        second = _normalized_clamp(m_h - h_thr, 0.0, 2.0) if m_h > h_thr else 0.0
        ratio = 0.7 * (1.0 - _normalized_clamp(h_thr / (d_thr + 1e-4), 1.0, 1.5))
        bias = min(max(1.0 - second * ratio, 0.0), 1.0)
    off = min(max(bias * max(d - 0.5, 0.0), 0.7), prm[_HL])
    tx, ty = gx - ux * off, -uy * off
    # Going back towards goal on the line, he walks ("go slower to allow for proper body
    # direction"): target nearer goal than he is, within 1 m of the line, goal side of C.
    kx, ky = pos[b, k, 0], pos[b, k, 1]
    along = (kx - cx) * ux + (ky - cy) * uy
    across = abs((kx - cx) * uy - (ky - cy) * ux)
    walk = (off < np.sqrt((kx - gx) ** 2 + ky * ky) and across < KEEPER_WALK_LINE and along > 0.0)
    return True, tx, ty, walk


@jit
def _bot_kernel(players, cols, keeper_strategy, ai, pos, vel, ball_pos, ball_vel, ball_air, ball_owner,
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
                if ai == AI_GRF and bx * gx < 0.0:
                    # GRF's base position with the ball in the other half: 10 m out.
                    tx, ty = gx + sgn * KEEPER_LINE_DISTANCE, 0.0
            elif r == DEFENDER and ai == AI_GRF:
                # GRF's defensive line (TeamAIController::Process, offsideTrapX) on the
                # ball-goal line, shifted across by half his home y.
                zx = _trap_depth(b, t, o, pos, vel, bx, by, bvx, bvy, team, -sgn, prm)
                tx = -sgn * zx
                k = (tx - gx) / (bx - gx) if abs(bx - gx) > 1e-9 else 0.0
                ty = by * min(max(k, 0.0), 1.0) + 0.5 * home[p, 1]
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
            if ai == AI_CLASSIC and active and owned and owner_team != t:
                tx, ty, sprint, min_speed = bx, by, True, prm[_STOP]
                if r == DEFENDER:
                    cg = np.sqrt((pos[b, o, 0] - gx) ** 2 + pos[b, o, 1] ** 2)   # carrier to my goal
                    mg = np.sqrt((px - gx) ** 2 + py * py)
                    tackle = d_ball <= SLIDE_DIST and (cg < mg or cg < DANGER_DIST)
            if ai == AI_GRF and owned and owner_team != t and r != GOALKEEPER:
                # GRF's hunt: press a carrier within the hunt radius if among the two nearest.
                cx, cy = pos[b, o, 0], pos[b, o, 1]
                d_c = _dist(pos, b, p, cx, cy)
                closer = 0
                for q in range(P):
                    if q != p and team[q] == t and role[q] != GOALKEEPER \
                            and _dist(pos, b, q, cx, cy) < d_c:
                        closer += 1
                mark = _marked_runner(b, p, o, pos, team, role, gx) if r == DEFENDER else -1
                if mark >= 0:
                    # GRF's man-marking: stay goal-side of the runner, leave the carrier.
                    ux, uy, _ = _unit(gx - pos[b, mark, 0], -pos[b, mark, 1])
                    tx, ty = pos[b, mark, 0] + ux * MARK_GAP, pos[b, mark, 1] + uy * MARK_GAP
                    sprint = True
                elif closer < 2 and d_c <= (10.0 + 10.0 * (1.0 - _mindset(r))) * HUNT_FACTOR:
                    tx, ty = _defend_point(px, py, cx, cy, vel[b, o, 0], vel[b, o, 1], gx)
                    sprint = SPEED_PER_FORCE * _dist(pos, b, p, tx, ty) >= WALK_SPRINT_SWITCH
                    tackle = _slides(b, p, o, d_ball, pos, bx, by)
            if ai == AI_GRF and r == GOALKEEPER and owned and owner_team != t:
                out, ox, oy, walk = _keeper_come_out(b, p, o, pos, vel, ball_pos, ball_vel, team,
                                                     gx, prm)
                if out:
                    tx, ty, sprint = ox, oy, not walk
                # The keeper queues GRF's sliding command too (ElizaController, GK branch).
                tackle = _slides(b, p, o, d_ball, pos, bx, by)
            if r == GOALKEEPER and not owned:
                qx, qy, on = gk._shot_block(bx, by, bvx, bvy, True, px, py, sgn, 1.0, prm)
                if on:
                    tx, ty, sprint = qx, qy, True
            if p == o:
                if ai == AI_GRF:
                    kind, wx, wy, loft, spr = _owner_play(b, o, pos, vel, ball_pos, team, role, sign,
                                                          prm)
                else:
                    kind, wx, wy, loft, spr = _owner_play_classic(b, o, pos, vel, ball_pos, team, role,
                                                                  sign, prm)
                if kind == KIND_SEEK:
                    tx, ty, sprint, min_speed = wx, wy, spr, 0.0
                    if spr or abs(wx - px) > 1.0 or abs(wy - py) > 1.0:
                        min_speed = prm[_STOP] if spr else prm[_TOP]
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


def check_ai(ai) -> int:
    """The index of a rule-set name (``"classic"`` or ``"grf"``)."""
    if not isinstance(ai, str) or ai not in AI_NAMES:
        raise ValueError(f"ai must be one of {AI_NAMES}, got {ai!r}")
    return AI_NAMES.index(ai)


def bot_controls(state: WorldState, geo: Geometry, players: np.ndarray,
                 keeper_strategy: int = gk.BISECTOR, ai: str = "classic") -> Controls:
    """The rule-based bots' controls (B, N) for ``players`` (N,) (rules in the module doc).

    Parameters
    ----------
    state, geo : the world and its geometry.
    players : int (N,)
        Any players; each follows the rule of his roster role.
    keeper_strategy : int
        Positioning of bot keepers: ``goalkeeping.LINE``, ``BISECTOR`` or
        ``NARROW`` (``PREDICT`` needs a prediction, so it is not offered).
    ai : {"classic", "grf"}
        The rule set: the classic rules, or those modelled on GRF's built-in AI.

    Returns
    -------
    Controls (B, N)
    """
    ks = _check_keeper_strategy(keeper_strategy)
    k_ai = check_ai(ai)
    A = _arrays(geo)
    p, cols = _players_cols(A, players, state.n_players)
    c = Controls.idle(state.n_envs, p.shape[0])
    _run(state, A, p, cols, ks, k_ai, c)
    return c


def bot_controls_into(state: WorldState, geo: Geometry, players: np.ndarray, out: Controls,
                      cols: np.ndarray, keeper_strategy: int = gk.BISECTOR,
                      ai: str = "classic") -> None:
    """:func:`bot_controls` written straight into columns ``cols`` (N,) of ``out`` (B, P).

    Every field of those columns is written (they need not be idle); the
    other columns are untouched. ``cols`` is usually ``players`` itself (the
    env's full controls buffer).
    """
    ks = _check_keeper_strategy(keeper_strategy)
    k_ai = check_ai(ai)
    A = _arrays(geo)
    p, _ = _players_cols(A, players, state.n_players)
    _run(state, A, p, _check_cols(cols, p.shape[0], out, A), ks, k_ai, out)


def _run(state: WorldState, A, p: np.ndarray, cols: np.ndarray, ks: int, ai: int,
         c: Controls) -> None:
    _bot_kernel(p, cols, ks, ai, state.pos, state.vel, state.ball_pos, state.ball_vel, state.ball_air,
                state.ball_owner, A.team, A.role, A.sign, A.home, A.prm, A.R, A.G, c.move,
                c.sprint, c.dribble, c.face, c.kick, c.kick_vel, c.kick_loft, c.tackle, c.catch)
