"""The physics of the continuous world, for a whole batch at once.

One call of :func:`step` advances every env by ``dt`` (0.1 s) in this order:

1. **Stun.** Players stunned by a sliding tackle cannot move this step.
2. **Players** (semi-implicit Euler). ``v <- decay * v + a * u * dt`` where
   ``u`` is the move command (norm <= 1) and ``a`` the normal or sprint
   acceleration; the speed is then capped at the top speed of the player's mode
   (dribble < normal < sprint), times ``carry_speed_factor`` for the ball carrier
   (GRF's 0.92); ``x <- x + v * dt``. Players are held inside the
   lines plus a margin (the velocity component into the wall is zeroed).
   With no command the speed only decays.
3. **Dribbling.** An owned ball sits ``dribble_offset`` in front of its owner's
   feet (along his facing) and moves with him.
4. **Kicks.** One kicker per env: the owner if he kicks, else the nearest
   player within ``kickable_radius`` of a free grounded ball. The ball leaves
   with the intended velocity (its speed capped at ``max_kick_speed``) rotated by Gaussian angular noise of standard
   deviation ``kick_noise_deg * speed / max_kick_speed`` (noise on). A lofted
   kick stays airborne ``loft_steps_per_mps * speed`` steps. The kicker
   cannot touch the ball for ``kick_cooldown_steps``.
5. **Ball flight.** A free ball moves ``x <- x + v dt``, then
   ``v <- decay * v`` (rolling or airborne decay); below ``ball_stop_speed`` a
   rolling ball stops. When a lofted ball lands its speed is multiplied by
   ``landing_factor``.
6. **Lines.** The ball's path this step (the segment from where it started the
   step, or left the kicker's foot, to its new position) is tested against the
   goal lines and touchlines: crossing a goal line between the posts is a goal
   for the attacking team; elsewhere it is out of play (touchline / goal line).
7. **Contests** along the same segment, before the ball reaches a line:
   *tackles* (an opponent of the owner within ``tackle_radius``, or
   ``sliding_radius`` when sliding, wins the ball with ``tackle_prob`` per step,
   times ``sprint_tackle_factor`` against a sprinting carrier or
   ``dribble_tackle_factor`` against one in dribble mode, or ``sliding_prob``;
   a standing tackle also needs GRF's duel likeliness of at least
   ``tackle_duel_min``: nobody tackles through a carrier who shields the ball,
   see :func:`_duel_likeliness`);
   *collection* of a free grounded ball by a player within ``control_radius``
   of its path (certain below ``trap_speed``, else ``intercept_prob``; with
   ``touch_to_collect`` only while he and the ball close on each other, GRF's
   ownership by touch);
   a goalkeeper inside his own penalty area with ``catch`` set takes a free
   ball (grounded or airborne) within ``catch_radius`` with ``catch_prob``,
   unless ``back_pass_catch`` is off and a teammate kicked it last (GRF's keeper uses his hands only when "no
   teammate intentionally kicked it to him", ``_KeeperDeflectCommand``; a back
   pass must be collected like any ball). A ball faster than ``parry_speed``
   is not held but parried: it goes back out at ``parry_factor`` of its speed and
   stays loose (GRF's keeper owns a ball only within 6 m/s of his own speed;
   a parry leaves it at nobody's, so play goes on), and the keeper is down for
   ``sliding_stun_steps`` after the dive. Either is a save (``caught``).
   With noise on, each contest succeeds with its probability; with noise off
   it succeeds once the player's accumulated pressure (``+p`` per step in
   reach) reaches 1. Among the successful players the nearest wins.
   A ball won before it reaches a line cancels that goal or out; a ball that
   starts the step beyond a line (won by a player standing beyond it) is out
   of play where it is, and nobody can win it back.

Player-player collisions are not modelled. Noise comes from the per-env
counter-based streams of :mod:`soccer2d.rng`, so env ``i`` of a batch is
identical to a single env with the same key.

The rules are written once, in :func:`_step_kernel`, as loops over envs and
players compiled by numba (see :mod:`soccer2d._jit`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import rng as _rng
from ._jit import jit
from .config import PhysicsConfig, PitchConfig
from .controls import Controls
from .state import GOALKEEPER, Roster, WorldState

NO_OUT, OUT_TOUCHLINE, OUT_GOAL_LINE = 0, 1, 2


@dataclass
class Events:
    """What happened in one step, per env.

    Attributes
    ----------
    goal : int (B,)
        Team that scored (0 or 1), -1 if none.
    out : int (B,)
        ``NO_OUT``, ``OUT_TOUCHLINE`` or ``OUT_GOAL_LINE``.
    out_team : int (B,)
        Team of the last player to touch the ball before it went out (-1).
    caught : bool (B,)
        A goalkeeper took a free ball last touched by an opponent (a save).
    kicker : int (B,)
        Player who kicked this step, -1 if none.
    winner : int (B,)
        Player who won the ball this step (collection, interception,
        tackle, catch), -1 if none.
    prev_touch : int (B,)
        ``last_touch`` at the start of the step.
    """

    goal: np.ndarray
    out: np.ndarray
    out_team: np.ndarray
    caught: np.ndarray
    kicker: np.ndarray
    winner: np.ndarray
    prev_touch: np.ndarray


# Indices into the packed parameter vector handed to the kernel.
(_DT, _ACC, _SACC, _TOP, _STOP, _DTOP, _PDEC, _BDEC, _ADEC, _BSTOP, _KNOISE, _KICKR,
 _CTRLR, _TRAP, _PINT, _TACKR, _PTACK, _DFAC, _SLIDR, _PSLIDE, _STUN, _CATCHR, _PCATCH,
 _COOL, _OFFSET, _LOFT, _LAND, _NOISE, _XLIM, _YLIM, _HL, _HW, _GW, _BOXW, _MAXKICK,
 _SFAC, _DUEL, _CARRY, _PARRY, _PFAC, _BPC, _TOUCH) = range(42)


class Geometry:
    """Constants derived from a roster and the configs, computed once."""

    def __init__(self, roster: Roster, pitch: PitchConfig, physics: PhysicsConfig):
        self.roster, self.pitch, self.physics = roster, pitch, physics
        self.team = roster.team.astype(np.int64)
        self.is_gk = roster.role == GOALKEEPER
        self.sign = np.where(self.team == 0, 1.0, -1.0)  # attacking direction along x
        self.x_lim = pitch.half_length + pitch.margin
        self.y_lim = pitch.half_width + pitch.margin
        own_goal_x = -self.sign * pitch.half_length
        self.box_x_lo = np.where(self.team == 0, own_goal_x, own_goal_x - pitch.penalty_depth)
        self.box_x_hi = np.where(self.team == 0, own_goal_x + pitch.penalty_depth, own_goal_x)
        self.box_half_w = pitch.penalty_width / 2.0
        ph = physics
        self.params = np.array([
            ph.dt, ph.accel, ph.sprint_accel, ph.top_speed, ph.sprint_top_speed,
            ph.dribble_top_speed, ph.player_decay, ph.ball_decay, ph.ball_air_decay,
            ph.ball_stop_speed, np.deg2rad(ph.kick_noise_deg) / ph.max_kick_speed,
            ph.kickable_radius, ph.control_radius, ph.trap_speed, ph.intercept_prob,
            ph.tackle_radius, ph.tackle_prob, ph.dribble_tackle_factor, ph.sliding_radius,
            ph.sliding_prob, ph.sliding_stun_steps, ph.catch_radius, ph.catch_prob,
            ph.kick_cooldown_steps, ph.dribble_offset, ph.loft_steps_per_mps, ph.landing_factor,
            1.0 if ph.noise else 0.0, self.x_lim, self.y_lim, pitch.half_length,
            pitch.half_width, pitch.goal_width, self.box_half_w, ph.max_kick_speed,
            ph.sprint_tackle_factor, ph.tackle_duel_min, ph.carry_speed_factor, ph.parry_speed,
            ph.parry_factor, 1.0 if ph.back_pass_catch else 0.0,
            1.0 if ph.touch_to_collect else 0.0,
        ], dtype=np.float64)


@jit
def _first_crossing(sx, sy, ex, ey, L, W):
    """``(t, kind)`` where the segment from (sx, sy) to (ex, ey) first crosses a line.

    ``t`` is the fraction of the segment travelled; ``kind`` is 0 (no line),
    1 (a touchline), 2 (the right goal line) or 3 (the left one).
    """
    dx, dy = ex - sx, ey - sy
    t_cross, kind = np.inf, 0
    if sx <= L and ex > L:
        t_cross, kind = (L - sx) / dx, 2
    elif sx >= -L and ex < -L:
        t_cross, kind = (-L - sx) / dx, 3
    if sy <= W and ey > W:
        t = (W - sy) / dy
        if t < t_cross:
            t_cross, kind = t, 1
    elif sy >= -W and ey < -W:
        t = (-W - sy) / dy
        if t < t_cross:
            t_cross, kind = t, 1
    return t_cross, kind


@jit
def _duel_likeliness(pos, b, p, o, bx, by):
    """GRF's ``CouldWinABallDuelLikeliness`` of player ``p`` against the carrier ``o``.

    ``1 - (0.5 + 0.5 cos θ)``, θ the angle between p -> o and o -> ball: 0 when the
    carrier stands straight between ``p`` and the ball, 1 when the ball is on
    ``p``'s side of him.
    """
    ux, uy = pos[b, o, 0] - pos[b, p, 0], pos[b, o, 1] - pos[b, p, 1]
    wx, wy = bx - pos[b, o, 0], by - pos[b, o, 1]
    nu, nw = np.sqrt(ux * ux + uy * uy), np.sqrt(wx * wx + wy * wy)
    if nu < 1e-9 or nw < 1e-9:
        return 1.0
    return 0.5 - 0.5 * (ux * wx + uy * wy) / (nu * nw)


@jit
def _step_kernel(pos, vel, facing, ball_pos, ball_vel, ball_owner, ball_air, last_touch,
                 score, step_count, cooldown, stun, pressure, sprint, dribble, keys, counters,
                 c_move, c_sprint, c_dribble, c_face, c_kick, c_kick_vel, c_kick_loft,
                 c_tackle, c_catch, team, is_gk, box_x_lo, box_x_hi, prm,
                 ev_goal, ev_out, ev_out_team, ev_caught, ev_kicker, ev_winner, ev_prev):
    B, P = pos.shape[0], pos.shape[1]
    dt = prm[_DT]
    noise = prm[_NOISE] > 0.5
    for b in range(B):
        base = _rng.stream_base(keys[b], counters[b])
        counters[b] += np.uint64(1)
        prev_touch = last_touch[b]
        ev_prev[b] = prev_touch
        bx0, by0 = ball_pos[b, 0], ball_pos[b, 1]

        # 1-2. Stun, facing, players' motion.
        carrier = ball_owner[b]
        for p in range(P):
            stunned = stun[b, p] > 0
            if stunned:
                stun[b, p] -= 1
            mx = 0.0 if stunned else c_move[b, p, 0]
            my = 0.0 if stunned else c_move[b, p, 1]
            if c_face[b, p, 0] != 0.0 or c_face[b, p, 1] != 0.0:
                facing[b, p, 0] = c_face[b, p, 0]
                facing[b, p, 1] = c_face[b, p, 1]
            acc = (prm[_SACC] if c_sprint[b, p] else prm[_ACC]) * dt
            vx = vel[b, p, 0] * prm[_PDEC] + mx * acc
            vy = vel[b, p, 1] * prm[_PDEC] + my * acc
            if c_dribble[b, p]:
                cap = prm[_DTOP]
            elif c_sprint[b, p]:
                cap = prm[_STOP]
            else:
                cap = prm[_TOP]
            if p == carrier:
                cap *= prm[_CARRY]
            sp = np.sqrt(vx * vx + vy * vy)
            if sp > cap:
                vx *= cap / sp
                vy *= cap / sp
            x = pos[b, p, 0] + vx * dt
            y = pos[b, p, 1] + vy * dt
            if abs(x) > prm[_XLIM]:
                x = prm[_XLIM] if x > 0 else -prm[_XLIM]
                vx = 0.0
            if abs(y) > prm[_YLIM]:
                y = prm[_YLIM] if y > 0 else -prm[_YLIM]
                vy = 0.0
            pos[b, p, 0], pos[b, p, 1] = x, y
            vel[b, p, 0], vel[b, p, 1] = vx, vy
            dribble[b, p] = c_dribble[b, p]
            sprint[b, p] = c_sprint[b, p]

        # 3. An owned ball sits at its owner's feet.
        o = ball_owner[b]
        if o >= 0:
            ball_pos[b, 0] = pos[b, o, 0] + facing[b, o, 0] * prm[_OFFSET]
            ball_pos[b, 1] = pos[b, o, 1] + facing[b, o, 1] * prm[_OFFSET]
            ball_vel[b, 0], ball_vel[b, 1] = vel[b, o, 0], vel[b, o, 1]

        # 4. Kicks: the owner first, else the nearest player in reach of a free grounded ball.
        kicker = -1
        best = np.inf
        free_ground = o < 0 and ball_air[b] <= 0.0
        for p in range(P):
            if not c_kick[b, p] or stun[b, p] > 0:
                continue
            if p == o:
                prio = -1.0
            elif free_ground and cooldown[b, p] <= 0:
                dx, dy = ball_pos[b, 0] - pos[b, p, 0], ball_pos[b, 1] - pos[b, p, 1]
                prio = np.sqrt(dx * dx + dy * dy)
                if prio > prm[_KICKR]:
                    continue
            else:
                continue
            if prio < best:
                best = prio
                kicker = p
        ev_kicker[b] = kicker
        if kicker >= 0:
            kx, ky = c_kick_vel[b, kicker, 0], c_kick_vel[b, kicker, 1]
            speed = np.sqrt(kx * kx + ky * ky)
            if speed > prm[_MAXKICK]:  # nobody kicks harder than max_kick_speed
                kx, ky = kx * prm[_MAXKICK] / speed, ky * prm[_MAXKICK] / speed
                speed = prm[_MAXKICK]
            if noise:
                ang = _rng.normal_from_uniform(_rng.draw(base, P), _rng.draw(base, P + 1)) \
                    * prm[_KNOISE] * speed
                ca, sa = np.cos(ang), np.sin(ang)
                kx, ky = kx * ca - ky * sa, kx * sa + ky * ca
            ball_vel[b, 0], ball_vel[b, 1] = kx, ky
            ball_owner[b] = -1
            last_touch[b] = kicker
            cooldown[b, kicker] = int(prm[_COOL]) + 1  # decremented at the end of this step
            ball_air[b] = prm[_LOFT] * speed if c_kick_loft[b, kicker] else 0.0

        # 5. Ball flight. The path starts at the kicker's foot, or where a dribbled ball was.
        owned = ball_owner[b] >= 0
        if owned:
            sx, sy = bx0, by0
        else:
            sx, sy = ball_pos[b, 0], ball_pos[b, 1]
            ball_pos[b, 0] += ball_vel[b, 0] * dt
            ball_pos[b, 1] += ball_vel[b, 1] * dt
            air = ball_air[b] > 0.0
            dec = prm[_ADEC] if air else prm[_BDEC]
            ball_vel[b, 0] *= dec
            ball_vel[b, 1] *= dec
            if air:
                ball_air[b] = max(ball_air[b] - 1.0, 0.0)
                if ball_air[b] <= 0.0:
                    ball_vel[b, 0] *= prm[_LAND]
                    ball_vel[b, 1] *= prm[_LAND]
            elif np.sqrt(ball_vel[b, 0] ** 2 + ball_vel[b, 1] ** 2) < prm[_BSTOP]:
                ball_vel[b, 0] = 0.0
                ball_vel[b, 1] = 0.0
        ex, ey = ball_pos[b, 0], ball_pos[b, 1]
        dx, dy = ex - sx, ey - sy

        # 6. Lines: where the path first crosses a goal line or a touchline.
        L, W = prm[_HL], prm[_HW]
        dead = abs(bx0) > L or abs(by0) > W
        if dead:
            # The ball starts the step beyond a line (won by a player standing
            # outside the lines): out of play where it is, even if its owner
            # turned or kicked it back inside this step.
            sx, sy = bx0, by0
            t_cross = 0.0
            kind = 2 if sx > L else (3 if sx < -L else 1)
        else:
            t_cross, kind = np.inf, 0
            if o >= 0 and kicker >= 0:
                # Dribbled to the foot, then kicked: the dribble may already have
                # carried the ball over a line, and then it is out (or in) there.
                t_cross, kind = _first_crossing(bx0, by0, sx, sy, L, W)
                if kind > 0:
                    sx, sy = bx0 + (sx - bx0) * t_cross, by0 + (sy - by0) * t_cross
                    t_cross, dead = 0.0, True
            if kind == 0:
                t_cross, kind = _first_crossing(sx, sy, ex, ey, L, W)
        goal, out = -1, NO_OUT
        cx, cy = ex, ey
        if kind > 0:
            cx, cy = sx + dx * t_cross, sy + dy * t_cross
            if kind == 1:
                out = OUT_TOUCHLINE
            elif abs(cy) < prm[_GW] / 2.0:
                goal = 0 if kind == 2 else 1
            else:
                out = OUT_GOAL_LINE

        # 7. Contests along the path, before it reaches a line.
        o = ball_owner[b]
        owner_team = team[o] if o >= 0 else -1
        bspeed = np.sqrt(ball_vel[b, 0] ** 2 + ball_vel[b, 1] ** 2)
        p_collect = 1.0 if bspeed < prm[_TRAP] else prm[_PINT]
        p_tackle = prm[_PTACK]
        if o >= 0 and sprint[b, o]:
            p_tackle *= prm[_SFAC]
        elif o >= 0 and dribble[b, o]:
            p_tackle *= prm[_DFAC]
        dd = dx * dx + dy * dy
        winner = -1
        best = np.inf
        for p in range(P):
            rx, ry = sx - pos[b, p, 0], sy - pos[b, p, 1]
            tp = 0.0
            if dd > 0.0:
                tp = min(max(-(rx * dx + ry * dy) / dd, 0.0), 1.0)
            qx, qy = rx + tp * dx, ry + tp * dy
            pdist = np.sqrt(qx * qx + qy * qy)
            ready = cooldown[b, p] <= 0 and stun[b, p] <= 0
            prob = 0.0
            if o >= 0:
                if ready and team[p] != owner_team:
                    if pdist <= prm[_TACKR] and _duel_likeliness(pos, b, p, o, sx, sy) >= prm[_DUEL]:
                        prob = p_tackle
                    if c_tackle[b, p]:
                        stun[b, p] = int(prm[_STUN])
                        if pdist <= prm[_SLIDR]:
                            prob = max(prob, prm[_PSLIDE])
            else:
                closing = prm[_TOUCH] < 0.5 or (
                    (ball_vel[b, 0] - vel[b, p, 0]) * (pos[b, p, 0] - sx)
                    + (ball_vel[b, 1] - vel[b, p, 1]) * (pos[b, p, 1] - sy) > 0.0)
                if ball_air[b] <= 0.0 and ready and pdist <= prm[_CTRLR] and closing:
                    prob = p_collect
                back_pass = prm[_BPC] < 0.5 and prev_touch >= 0 and team[prev_touch] == team[p]
                if is_gk[p] and c_catch[b, p] and stun[b, p] <= 0 and pdist <= prm[_CATCHR] \
                        and not back_pass:
                    px, py = pos[b, p, 0], pos[b, p, 1]
                    if box_x_lo[p] <= px <= box_x_hi[p] and abs(py) <= prm[_BOXW]:
                        prob = max(prob, prm[_PCATCH])
            if tp > t_cross or dead:
                # Nobody wins a ball after it crossed a line, nor one already beyond
                # it (else two players beyond a line could tackle it back and forth),
                # nor one dribbled over a line before the kick.
                prob = 0.0
            if noise:
                success = _rng.draw(base, p) < prob
            else:
                pressure[b, p] = pressure[b, p] + prob if prob > 0.0 else 0.0
                success = pressure[b, p] >= 1.0 - 1e-12
            if success and pdist < best:
                best = pdist
                winner = p
        caught = False
        if winner >= 0 and is_gk[winner] and o < 0 and bspeed > prm[_PARRY] \
                and prev_touch >= 0 and team[prev_touch] != team[winner]:
            # A save of a fast ball is a parry: back out at parry_factor of its speed, loose.
            w = winner
            ball_vel[b, 0] = -ball_vel[b, 0] * prm[_PFAC]
            ball_vel[b, 1] = ball_vel[b, 1] * prm[_PFAC]
            ball_air[b] = 0.0
            last_touch[b] = w
            cooldown[b, w] = int(prm[_COOL]) + 1
            stun[b, w] = int(prm[_STUN])      # down after the dive, as after a slide
            for p in range(P):
                pressure[b, p] = 0.0
            goal, out = -1, NO_OUT
            caught = True
            winner = -1           # a parry wins nobody the ball (no change of possession)
        elif winner >= 0:
            w = winner
            ball_owner[b] = w
            last_touch[b] = w
            ball_air[b] = 0.0
            ball_vel[b, 0], ball_vel[b, 1] = vel[b, w, 0], vel[b, w, 1]
            ball_pos[b, 0] = pos[b, w, 0] + facing[b, w, 0] * prm[_OFFSET]
            ball_pos[b, 1] = pos[b, w, 1] + facing[b, w, 1] * prm[_OFFSET]
            for p in range(P):
                pressure[b, p] = 0.0
            goal, out = -1, NO_OUT
            caught = (is_gk[w] and o < 0 and prev_touch >= 0 and team[prev_touch] != team[w])
        ev_winner[b] = winner
        ev_caught[b] = caught
        ev_goal[b] = goal
        ev_out[b] = out
        ev_out_team[b] = -1
        if goal >= 0 or out != NO_OUT:
            lt = last_touch[b]
            ev_out_team[b] = team[lt] if lt >= 0 else -1
            # The ball stops where it crossed the line; a dribbler loses it.
            ball_pos[b, 0], ball_pos[b, 1] = cx, cy
            ball_vel[b, 0], ball_vel[b, 1] = 0.0, 0.0
            ball_owner[b] = -1
            ball_air[b] = 0.0
            if goal >= 0:
                score[b, goal] += 1
        for p in range(P):
            if cooldown[b, p] > 0:
                cooldown[b, p] -= 1
        step_count[b] += 1


def new_events(n_envs: int) -> tuple[np.ndarray, np.ndarray]:
    """Uninitialised event buffers of one step: int64 (6, B) and bool (B,).

    Rows of the int buffer, in order: ``goal``, ``out``, ``out_team``,
    ``kicker``, ``winner``, ``prev_touch``; the bool buffer is ``caught``.
    Two allocations instead of seven (see :func:`events_from`).
    """
    return np.empty((6, n_envs), np.int64), np.empty(n_envs, np.bool_)


def events_from(ev_int: np.ndarray, ev_caught: np.ndarray) -> Events:
    """The :class:`Events` whose fields are views of the buffers of :func:`new_events`."""
    return Events(goal=ev_int[0], out=ev_int[1], out_team=ev_int[2], caught=ev_caught,
                  kicker=ev_int[3], winner=ev_int[4], prev_touch=ev_int[5])


def step(s: WorldState, c: Controls, geo: Geometry) -> Events:
    """Advance every env of ``s`` by one step in place and report the events."""
    ev_int, ev_caught = new_events(s.pos.shape[0])
    _step_kernel(s.pos, s.vel, s.facing, s.ball_pos, s.ball_vel, s.ball_owner, s.ball_air,
                 s.last_touch, s.score, s.step, s.cooldown, s.stun, s.pressure, s.sprint,
                 s.dribble, s.keys, s.counters, c.move, c.sprint, c.dribble, c.face, c.kick,
                 c.kick_vel, c.kick_loft, c.tackle, c.catch, geo.team, geo.is_gk, geo.box_x_lo,
                 geo.box_x_hi, geo.params, ev_int[0], ev_int[1], ev_int[2], ev_caught, ev_int[3],
                 ev_int[4], ev_int[5])
    return events_from(ev_int, ev_caught)
