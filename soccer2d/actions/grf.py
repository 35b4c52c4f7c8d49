"""Google Research Football's default discrete action set (19 actions).

GRF (Kurach et al. 2019, ``gfootball/env/football_action_set.py``) names its
default set ``action_set_v1``: idle, eight directions, long / high / short
pass, shot, sprint, release_direction, release_sprint, sliding, dribble,
release_dribble. The coordination paper says 21 actions; GRF's ``v2`` set
adds ``builtin_ai`` (20), and the count of 21 matches no released default set,
so we implement the 19 of ``v1`` and record the difference in
``docs/paper-map.md``.

As in GRF, direction, sprint and dribble are *sticky*: a direction action
keeps the player running that way until ``release_direction`` or another
direction; ``idle`` changes nothing. "Top" is +y (the upper touchline in our
rendering). Passes pick the teammate best aligned with the player's running
direction (his facing when standing; with ``grf_controls`` behind him too): short passes prefer near teammates and
roll; long passes prefer far teammates and roll; high passes are lofted.
A shot aims just inside the post on the side away from the keeper. With
``grf_controls`` a shot is GRF's held button (``HumanController``): while the
ball's owner keeps sending ``shot`` it is buffered (no kick); the command goes
out when he sends anything else or after ``SHOT_GAUGE_STEPS`` held steps (GRF:
more than 500 ms), and the ball is kicked ``SHOT_TOUCH_STEPS`` later (the shot
animation), at a speed that grows with the hold (:func:`shot_power`); losing the
ball cancels it, and a shot without the ball is not buffered as a held shot: a pass or shot pressed
by a player without the ball waits (at most ``ONE_TOUCH_STEPS``) and is played
as his first touch, GRF's one-touch buffer. Without ``grf_controls`` a shot is kicked at once at
full speed. Keepers catch automatically, as in GRF. With ``grf_controls`` a controlled player who is
his team's man for a loose ball is steered onto it (GRF's magnet, :func:`_magnet_kernel`). Kick actions do nothing unless the player
can kick the ball (see :mod:`soccer2d.physics`).
"""

from __future__ import annotations

import numpy as np

from ..controls import Controls
from ..input_checks import refuse_masked
from .._jit import jit
from ..kicking import ground_kick_speed, lofted_kick_speed
from ..physics import Geometry
from ..state import WorldState

ACTION_NAMES = (
    "idle", "left", "top_left", "top", "top_right", "right", "bottom_right", "bottom",
    "bottom_left", "long_pass", "high_pass", "short_pass", "shot", "sprint",
    "release_direction", "release_sprint", "sliding", "dribble", "release_dribble",
)
N_ACTIONS = len(ACTION_NAMES)
IDLE, LONG_PASS, HIGH_PASS, SHORT_PASS, SHOT = 0, 9, 10, 11, 12
SPRINT, RELEASE_DIRECTION, RELEASE_SPRINT, SLIDING, DRIBBLE, RELEASE_DRIBBLE = 13, 14, 15, 16, 17, 18

_S = np.sqrt(0.5)
#: Unit vector of each action (zero for non-direction actions).
DIRECTIONS = np.zeros((N_ACTIONS, 2))
DIRECTIONS[1:9] = [(-1, 0), (-_S, _S), (0, 1), (_S, _S), (1, 0), (_S, -_S), (0, -1), (-_S, -_S)]
_IS_DIR = np.zeros(N_ACTIONS, dtype=bool)
_IS_DIR[1:9] = True


def validate(actions: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Check a (B, N) integer array of GRF actions; return it as int64."""
    refuse_masked(actions, "GRF actions")
    try:
        a = np.asarray(actions)
    except ValueError as exc:  # a ragged nested sequence
        raise ValueError(f"GRF actions must be a rectangular array of shape {shape}: {exc}") from None
    if a.shape != shape:
        raise ValueError(f"GRF actions must have shape {shape} (envs, controlled players), "
                         f"got {a.shape}")
    if a.dtype.kind not in "iu":
        # Whole-number floats are accepted; the range is checked before the cast to int64.
        if not (a.dtype.kind == "f" and np.all(np.isfinite(a)) and np.all(a == np.round(a))):
            raise TypeError(f"GRF actions must be integers in [0, {N_ACTIONS - 1}], "
                            f"got dtype {a.dtype}")
    if a.size and (a.min() < 0 or a.max() >= N_ACTIONS):
        raise ValueError(f"GRF actions must be in [0, {N_ACTIONS - 1}] ({', '.join(ACTION_NAMES)}), "
                         f"got values in [{a.min()}, {a.max()}]")
    return a.astype(np.int64, copy=False)


#: GRF's held shot (``grf_controls``; ``HumanController::RequestCommand``): the shot command goes
#: out when the button is released or once it has been held more than 500 ms (the 6th step),
#: and the shot animation touches the ball SHOT_TOUCH_STEPS steps later (measured on GRF by
#: ``benchmarks/peers/grf_shot_probe.py``: 3 steps from a one-step press to the kick, 7 from a
#: long hold).
SHOT_GAUGE_STEPS, SHOT_TOUCH_STEPS = 6, 2
#: Speed of a GRF shot: ``max_kick * (SHOT_BASE + (1 - SHOT_BASE) * power)`` with GRF's power
#: ``clamp(((100 k - 60) / 940) ** 0.6, 0.01, 1)`` for a hold of k steps (0.15 for one step,
#: 0.70 for a full hold). SHOT_BASE from the same probe: a one-step shot leaves at about
#: 19 m/s, a held one in "run and shoot" at 28-31 m/s (max_kick 30).
SHOT_BASE = 0.6
#: GRF's one-touch buffer (``grf_controls``; ``HumanController``): a pass or shot pressed by a
#: player without the ball is kept (GRF cancels the buffer after 2000 ms) and played as his
#: first touch: the magnet takes him to the loose ball (``forceMagnet``, see
#: :func:`_magnet_kernel`) and the physics kicks it once he is within ``kickable_radius``,
#: before he owns it (so, as in GRF's ``ball_owned_team``, a first-time pass or shot is
#: nobody's possession); a ball he owns plays it at once. A buffered shot leaves at the
#: power of a one-step press. Measured on GRF 2.10.2 (``peers/grf_first_touch_probe.py``): a
#: pass or a shot pressed at kick-off, then idle or a direction, is played within 3-6 steps
#: and ``ball_owned_team`` stays -1 throughout; a direction alone gives possession.
ONE_TOUCH_STEPS = 20


@jit
def shot_power(held: int) -> float:
    """GRF's shot power for a shot held ``held`` steps of 100 ms (``gaugeFactor ** 0.6``)."""
    gauge = min(max((100.0 * held - 60.0) / 940.0, 0.0), 1.0)
    return min(max(gauge ** 0.6, 0.01), 1.0)


@jit
def _grf_kernel(actions, players, cols, pos, vel, facing, sticky_dir, sprint_state, dribble_state,
                ball_owner, shot_hold, shot_touch, team, is_gk, directions, is_dir,
                goal_half_width, half_length, ball_decay, dt, max_kick, loft_k, grf_ctrl, move,
                sprint, dribble, face, kick, kick_vel, kick_loft, tackle, catch, ball_pos, ball_vel,
                ball_air, one_touch, one_touch_steps):
    B, N = actions.shape
    P = pos.shape[1]
    for b in range(B):
        for m in range(N):
            a = actions[b, m]
            p = players[m]
            n = cols[m]   # the column of the output controls
            shoot_now = False
            one_shot, fired = False, False
            ka = a        # the kick action this step (a buffered one-touch kick may replace it)
            if grf_ctrl:
                # GRF's one-touch buffer: a kick pressed without the ball waits for his touch.
                kick_press = LONG_PASS <= a <= SHOT
                if ball_owner[b] != p and kick_press:
                    one_touch[b, p], one_touch_steps[b, p] = a, ONE_TOUCH_STEPS
                elif one_touch_steps[b, p] > 0 and not kick_press:
                    one_touch_steps[b, p] -= 1
                    if one_touch_steps[b, p] == 0:
                        one_touch[b, p] = 0
                if one_touch[b, p] > 0 and (ball_owner[b] == p
                                            or (ball_owner[b] < 0 and ball_air[b] <= 0.0)):
                    # Played as if pressed with the ball: at once if he owns it; at a loose
                    # ball it is asked every step and the physics plays it at his first
                    # touch, before he owns the ball (spend_one_touch then clears it).
                    ka = one_touch[b, p]
                    one_shot, fired = ka == SHOT, True
                    shot_hold[b, p], shot_touch[b, p] = 0, 0
                    if ball_owner[b] == p:
                        one_touch[b, p], one_touch_steps[b, p] = 0, 0
            if grf_ctrl and not one_shot:
                # GRF's held shot: buffer while held (only by the ball's owner), command on release
                # or after SHOT_GAUGE_STEPS, touch SHOT_TOUCH_STEPS later; losing the ball cancels.
                if shot_touch[b, p] > 0:
                    shot_touch[b, p] -= 1
                    shoot_now = shot_touch[b, p] == 0
                elif ball_owner[b] != p:
                    shot_hold[b, p] = 0
                elif a == SHOT:
                    shot_hold[b, p] += 1
                    if shot_hold[b, p] >= SHOT_GAUGE_STEPS:
                        shot_touch[b, p] = SHOT_TOUCH_STEPS
                elif shot_hold[b, p] > 0:
                    shot_touch[b, p] = SHOT_TOUCH_STEPS
            # Sticky direction, sprint and dribble.
            if is_dir[a]:
                sticky_dir[b, p, 0], sticky_dir[b, p, 1] = directions[a, 0], directions[a, 1]
            elif a == RELEASE_DIRECTION:
                sticky_dir[b, p, 0], sticky_dir[b, p, 1] = 0.0, 0.0
            sx, sy = sticky_dir[b, p, 0], sticky_dir[b, p, 1]
            move[b, n, 0], move[b, n, 1] = sx, sy
            face[b, n, 0], face[b, n, 1] = sx, sy
            sprint[b, n] = (sprint_state[b, p] or a == SPRINT) and a != RELEASE_SPRINT
            dribble[b, n] = (dribble_state[b, p] or a == DRIBBLE) and a != RELEASE_DRIBBLE
            tackle[b, n] = a == SLIDING
            catch[b, n] = is_gk[p]
            if grf_ctrl and ball_owner[b] != p and not fired and LONG_PASS <= a <= SHOT:
                continue   # buffered for his first touch: no kick this step
            if grf_ctrl and (ka == SHOT or shot_touch[b, p] > 0) and not shoot_now and not one_shot:
                continue   # buffering or in the shot's animation: no kick this step
            if (ka < LONG_PASS or ka > SHOT) and not shoot_now:
                continue
            kick[b, n] = True
            px, py = pos[b, p, 0], pos[b, p, 1]
            if ka == SHOT or shoot_now:
                speed = max_kick
                if shoot_now:
                    speed = max_kick * (SHOT_BASE + (1.0 - SHOT_BASE) * shot_power(shot_hold[b, p]))
                    shot_hold[b, p] = 0
                elif one_shot:
                    speed = max_kick * (SHOT_BASE + (1.0 - SHOT_BASE) * shot_power(1))
                # Just inside the post away from the opposing keeper (if any).
                gx = half_length if team[p] == 0 else -half_length
                gk_y = 0.0
                for j in range(P):
                    if is_gk[j] and team[j] != team[p]:
                        gk_y = pos[b, j, 1]
                        break
                ty = -(goal_half_width - 0.6) if gk_y > py else goal_half_width - 0.6
                dx, dy = gx - px, ty - py
                d = np.sqrt(dx * dx + dy * dy)
                kick_vel[b, n, 0], kick_vel[b, n, 1] = dx / d * speed, dy / d * speed
                continue
            # Pass: the teammate best matching the running direction (facing when still) and
            # the pass's distance; with grf_controls whatever his bearing (GRF's AI_GetPass
            # always picks one, so a lone attacker's pass goes back to his keeper).
            ax, ay = (sx, sy) if (sx != 0.0 or sy != 0.0) else (facing[b, p, 0], facing[b, p, 1])
            far = ka == LONG_PASS or ka == HIGH_PASS
            best, tx, ty = -np.inf, px + ax * 20.0, py + ay * 20.0
            for j in range(P):
                if j == p or team[j] != team[p]:
                    continue
                rx, ry = pos[b, j, 0] - px, pos[b, j, 1] - py
                dist = np.sqrt(rx * rx + ry * ry)
                cosang = (rx * ax + ry * ay) / max(dist, 1e-6)
                if cosang <= -0.2 and not grf_ctrl:
                    continue
                score = cosang + (dist / 60.0 if far else -dist / 40.0)
                if score > best:
                    best = score
                    tx, ty = pos[b, j, 0] + vel[b, j, 0] * 0.6, pos[b, j, 1] + vel[b, j, 1] * 0.6
            dx, dy = tx - px, ty - py
            dist = np.sqrt(dx * dx + dy * dy)
            ux, uy = (dx / dist, dy / dist) if dist > 1e-9 else (0.0, 0.0)
            if ka == HIGH_PASS:
                v = lofted_kick_speed(dist, loft_k, dt, max_kick)
                kick_loft[b, n] = True
            else:
                v = ground_kick_speed(dist, 5.0 if ka == LONG_PASS else 3.0, ball_decay, dt, max_kick)
            kick_vel[b, n, 0], kick_vel[b, n, 1] = ux * v, uy * v


#: The magnet's look-ahead: the ball's position this many seconds ahead per metre away, at most
#: MAGNET_MAX_LEAD seconds (a rough time-to-ball at a run's speed).
MAGNET_LEAD_PER_M, MAGNET_MAX_LEAD = 1.0 / 6.0, 1.0


@jit
def spend_one_touch(kicker, one_touch, one_touch_steps):
    """Clear the one-touch buffer of the player the physics just saw kick, in every env.

    ``kicker`` (B,) is the physics' kicker event of the step (-1: nobody kicked); only
    controlled players ever hold a buffer, so a bot's kick clears nothing.
    """
    for b in range(kicker.shape[0]):
        k = kicker[b]
        if k >= 0:
            one_touch[b, k], one_touch_steps[b, k] = 0, 0


@jit
def _magnet_kernel(players, cols, pos, ball_pos, ball_vel, ball_owner, stun, team, is_gk, move,
                   face, one_touch):
    """GRF's magnet: a controlled player who is his team's man for a loose ball runs onto it.

    GRF steers the agent's player towards the ball while he is his team's
    designated possession player and his team has "best possession"
    (``PlayerController::_MovementCommand`` with ``use_magnet``, auto bias 1): a
    direction pressed near a loose ball brings him onto it. Here: the ball is
    free, the player's stick has a direction, he is his team's outfield player
    nearest the ball and nearer to it than every opponent who is on his feet (a
    diving keeper or a sliding player is no rival). Then his move and
    facing point at the ball's position ``min(d * MAGNET_LEAD_PER_M,
    MAGNET_MAX_LEAD)`` seconds ahead (straight-line, no decay); his speed mode
    is his own. A player with a buffered one-touch kick gets the magnet whatever
    his stick and whoever is nearer: GRF's ``HumanController`` passes
    ``forceMagnet`` while an action is buffered (``actionMode == 2``), and
    ``_MovementCommand`` then sends him to the ball with full auto bias.
    """
    B, N = move.shape[0], players.shape[0]
    P = pos.shape[1]
    for b in range(B):
        if ball_owner[b] >= 0:
            continue
        bx, by = ball_pos[b, 0], ball_pos[b, 1]
        for m in range(N):
            p, n = players[m], cols[m]
            forced = one_touch[b, p] > 0
            if is_gk[p] or (move[b, n, 0] == 0.0 and move[b, n, 1] == 0.0 and not forced):
                continue
            d = np.sqrt((pos[b, p, 0] - bx) ** 2 + (pos[b, p, 1] - by) ** 2)
            nearest = True
            for q in range(0 if forced else P):       # a forced magnet asks nobody
                if q == p or (team[q] == team[p] and is_gk[q]) or stun[b, q] > 0:
                    continue
                dq = np.sqrt((pos[b, q, 0] - bx) ** 2 + (pos[b, q, 1] - by) ** 2)
                if dq < d or (dq == d and q < p and team[q] == team[p]):   # ties: lower index
                    nearest = False
                    break
            if not nearest:
                continue
            lead = min(d * MAGNET_LEAD_PER_M, MAGNET_MAX_LEAD)
            tx = bx + ball_vel[b, 0] * lead - pos[b, p, 0]
            ty = by + ball_vel[b, 1] * lead - pos[b, p, 1]
            dt = np.sqrt(tx * tx + ty * ty)
            if dt > 1e-9:
                move[b, n, 0], move[b, n, 1] = tx / dt, ty / dt
                face[b, n, 0], face[b, n, 1] = tx / dt, ty / dt


def grf_controls(s: WorldState, geo: Geometry, players: np.ndarray, actions: np.ndarray) -> Controls:
    """Controls (B, N) for ``players`` (N,) taking validated GRF ``actions`` (B, N).

    Updates the sticky direction of those players in ``s.sticky_dir``
    (``s.sprint`` and ``s.dribble`` are read as the modes in force; the
    physics stores the new ones). Pass speeds follow :mod:`soccer2d.kicking`.
    """
    B, N = actions.shape
    c = Controls.idle(B, N)
    grf_controls_into(s, geo, players, actions, c, np.arange(N))
    return c


def grf_controls_into(s: WorldState, geo: Geometry, players: np.ndarray, actions: np.ndarray,
                      out: Controls, cols: np.ndarray) -> None:
    """Write the controls of ``players`` into columns ``cols`` of ``out`` (which must be idle there)."""
    ph = geo.physics
    c = out
    _grf_kernel(actions, players, cols, s.pos, s.vel, s.facing, s.sticky_dir, s.sprint, s.dribble,
                s.ball_owner, s.shot_hold, s.shot_touch, geo.team, geo.is_gk, DIRECTIONS, _IS_DIR,
                geo.pitch.goal_width / 2.0,
                geo.pitch.half_length, ph.ball_decay, ph.dt, ph.max_kick_speed,
                ph.loft_steps_per_mps, ph.grf_controls, c.move, c.sprint, c.dribble, c.face, c.kick,
                c.kick_vel, c.kick_loft, c.tackle, c.catch, s.ball_pos, s.ball_vel, s.ball_air, s.one_touch,
                s.one_touch_steps)
    if ph.grf_controls:
        _magnet_kernel(players, cols, s.pos, s.ball_pos, s.ball_vel, s.ball_owner, s.stun, geo.team,
                       geo.is_gk, c.move, c.face, s.one_touch)
