"""The rules soccer2d models on Google Research Football: hand-computed steps and invariants.

Each rule is named after the GRF behaviour it follows (see the docstrings of
soccer2d/physics.py, soccer2d/bots.py, soccer2d/actions/grf.py and
soccer2d/scenarios/academy.py).
"""

import numpy as np
import pytest

import soccer2d
from soccer2d import bots
from soccer2d.actions.grf import grf_controls

RIGHT = 5   # GRF action "right"
from soccer2d.config import GRF_PHYSICS, PhysicsConfig, PitchConfig
from soccer2d.controls import Controls
from soccer2d.physics import Geometry, _duel_likeliness, step
from soccer2d.state import DEFENDER, GOALKEEPER, MIDFIELDER, Roster, WorldState


def world(positions, teams, roles=None, **phys):
    P = len(positions)
    roles = roles or [MIDFIELDER] * P
    roster = Roster(team=np.array(teams), role=np.array(roles),
                    home=np.array(positions, dtype=float), names=tuple(f"p{i}" for i in range(P)))
    geo = Geometry(roster, PitchConfig(), PhysicsConfig(noise=False, **{**GRF_PHYSICS, **phys}))
    s = WorldState.zeros(1, P)
    s.pos[:] = np.array(positions, dtype=float)
    s.ball_pos[:] = [0.0, 30.0]
    s.keys[:] = 1
    return s, geo


def test_sprint_from_rest_follows_grf_profile():
    s, geo = world([(-40.0, 0.0)], [0])
    c = Controls.idle(1, 1)
    c.move[0, 0] = [1.0, 0.0]
    c.sprint[0, 0] = True
    speeds = []
    for _ in range(11):
        step(s, c, geo)
        speeds.append(s.vel[0, 0, 0])
    # v_n = a dt (1 - d^n) / (1 - d), a = 11.9, d = 0.847:
    # 1.19 / 0.153 = 7.7778; n = 3: 7.7778 * (1 - 0.847^3 = 0.3924) = 3.052;
    # n = 5: 7.7778 * (1 - 0.4359) = 4.387; n = 11: 7.7778 * (1 - 0.1610) = 6.526 (GRF: 2.8, 4.4, 6.9)
    np.testing.assert_allclose([speeds[2], speeds[4], speeds[10]], [3.052, 4.387, 6.526], atol=2e-3)
    for _ in range(40):
        step(s, c, geo)
    np.testing.assert_allclose(s.vel[0, 0, 0], 7.6)     # GRF's reached sprint speed


def test_ball_carrier_is_capped_at_092_of_his_mode():
    s, geo = world([(-40.0, 0.0), (-40.0, 10.0)], [0, 0])
    s.ball_owner[0] = 0
    s.last_touch[0] = 0
    c = Controls.idle(1, 2)
    c.move[0, :] = [1.0, 0.0]
    for _ in range(60):
        step(s, c, geo)
    # normal run: 5.0 m/s; with the ball 0.92 * 5.0 = 4.6 m/s
    np.testing.assert_allclose(s.vel[0, :, 0], [4.6, 5.0])


def test_duel_likeliness_is_zero_behind_the_carrier_and_one_in_front():
    pos = np.array([[[0.0, 0.0], [2.0, 0.0]]])
    # tackler at 0, carrier at 2: ball at 3 (far side): cos = 1 -> 1 - (0.5 + 0.5) = 0
    assert _duel_likeliness(pos, 0, 0, 1, 3.0, 0.0) == pytest.approx(0.0)
    # ball at 1 (tackler's side): cos = -1 -> 1 - 0 = 1
    assert _duel_likeliness(pos, 0, 0, 1, 1.0, 0.0) == pytest.approx(1.0)
    # ball beside the carrier at (2, 1): cos = 0 -> 0.5
    assert _duel_likeliness(pos, 0, 0, 1, 2.0, 1.0) == pytest.approx(0.5)


def _tackle_setup(ball_x):
    # carrier (team 0) at (0, 0) owning the ball at (ball_x, 0); tackler (team 1) at (1, 0)
    s, geo = world([(0.0, 0.0), (1.0, 0.0)], [0, 1], tackle_prob=1.0)
    s.ball_owner[0] = 0
    s.last_touch[0] = 0
    s.facing[0, 0] = [np.sign(ball_x), 0.0]
    s.ball_pos[0] = [ball_x, 0.0]
    return s, geo


def test_a_shielded_ball_cannot_be_tackled():
    # ball held on the far side (-0.5, 0): the carrier stands between it and the tackler
    s, geo = _tackle_setup(-0.5)
    step(s, Controls.idle(1, 2), geo)
    assert s.ball_owner[0] == 0
    # the same ball on the tackler's side is won (tackle_prob 1, noise off: pressure reaches 1)
    s, geo = _tackle_setup(0.5)
    step(s, Controls.idle(1, 2), geo)
    assert s.ball_owner[0] == 1


def test_sprinting_carrier_is_tackled_twice_as_often_as_a_dribbler():
    # noise off: pressure grows by p per step in reach, the tackle succeeds at 1.
    # tackle_prob 0.25: sprinting 0.25 * 1.5 = 0.375 -> 3 steps; dribbling 0.25 * 0.75 -> 6 steps
    def steps_to_win(sprint):
        s, geo = world([(0.0, 0.0), (1.0, 0.0)], [0, 1], tackle_prob=0.25)
        s.ball_owner[0], s.last_touch[0] = 0, 0
        c = Controls.idle(1, 2)
        c.sprint[0, 0], c.dribble[0, 0] = sprint, not sprint
        for k in range(1, 20):
            s.pos[0] = [(0.0, 0.0), (1.0, 0.0)]
            s.vel[0] = 0.0
            s.facing[0, 0] = [1.0, 0.0]
            step(s, c, geo)
            if s.ball_owner[0] == 1:
                return k
        return None
    assert steps_to_win(True) == 3
    assert steps_to_win(False) == 6


def test_magnet_steers_the_teams_man_onto_a_loose_ball():
    # player 0 (team 0) at (-5, 4) pressing "right"; the ball free at (0, 0); the opponent far away
    s, geo = world([(-5.0, 4.0), (30.0, 0.0)], [0, 1])
    s.ball_pos[0] = [0.0, 0.0]
    c = grf_controls(s, geo, np.array([0]), np.array([[RIGHT]]))
    # steered straight at the ball: unit(5, -4) = (0.781, -0.625)
    np.testing.assert_allclose(c.move[0, 0], [5 / np.sqrt(41), -4 / np.sqrt(41)])
    # an opponent nearer the ball: no magnet, the stick's direction
    s.pos[0, 1] = [1.0, 0.0]
    c = grf_controls(s, geo, np.array([0]), np.array([[RIGHT]]))
    np.testing.assert_allclose(c.move[0, 0], [1.0, 0.0])


def test_defend_point_is_equidistant_on_the_goal_line():
    # carrier at (0, 0), own goal of the presser at (52.5, 0), presser at (10, 0):
    # t = |D-C|^2 / (2 (D-C).u) = 100 / 20 = 5, plus 0.8 towards goal: (5.8, 0)
    tx, ty = bots._defend_point(10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 52.5)
    assert (tx, ty) == pytest.approx((5.8, 0.0))
    # presser off the line at (6, 8): t = 100 / 12 = 8.333 -> (9.133, 0); carrier velocity (2, 0)
    # adds 0.14 * 2 = 0.28
    tx, ty = bots._defend_point(6.0, 8.0, 0.0, 0.0, 2.0, 0.0, 52.5)
    assert (tx, ty) == pytest.approx((100 / 12 + 0.8 + 0.28, 0.0))


def _come_out(positions, teams, roles, ball, ball_vel=(0.0, 0.0), walk=False):
    P = len(positions)
    pos = np.array([positions], dtype=float)
    vel = np.zeros((1, P, 2))
    prm = soccer2d.skills._arrays(world([(0, 0)] * P, teams, roles)[1]).prm
    on, tx, ty, w = bots._keeper_come_out(0, 1, 0, pos, vel, np.array([ball], dtype=float),
                                          np.array([ball_vel], dtype=float), np.array(teams),
                                          52.5, prm)
    return (on, tx, ty, w) if walk else (on, tx, ty)


def test_keeper_comes_out_at_a_lone_carrier_in_his_half():
    # team 1 keeper (player 1) at (51.5, 0), a defender at (0, 20); team 0 carrier at (38, 0) with
    # the ball at (38.5, 0). C = 0.4 * 38 + 0.6 * 38.5 = 38.3, d = 14.2; shooting point
    # 20 * 14.2 / 40 = 7.1 m from goal, d_thr = 7.1 short of C, at (45.4, 0); the defender is
    # 49.6 m from it (> d_thr + 1): out. No other opponent: bias 1, offset 14.2 - 0.5 = 13.7:
    # the target is (52.5 - 13.7, 0) = (38.8, 0), half a metre in front of C.
    roles = [MIDFIELDER, GOALKEEPER, DEFENDER]
    on, tx, ty = _come_out([(38.0, 0.0), (51.5, 0.0), (0.0, 20.0)], [0, 1, 1], roles, (38.5, 0.0))
    assert on and (tx, ty) == pytest.approx((38.8, 0.0))
    # from far out too (GRF caps nothing): carrier at (5, 0), ball (5.5, 0): C = 5.3, d = 47.2,
    # offset 46.7 -> target (5.8, 0)
    on, tx, ty = _come_out([(5.0, 0.0), (51.5, 0.0), (0.0, 20.0)], [0, 1, 1], roles, (5.5, 0.0))
    assert on and (tx, ty) == pytest.approx((5.8, 0.0))
    # the defender at the shooting point: he covers it, the keeper stays
    on, _, _ = _come_out([(38.0, 0.0), (51.5, 0.0), (45.4, 0.0)], [0, 1, 1], roles, (38.5, 0.0))
    assert not on
    # the ball in the other half: never
    on, _, _ = _come_out([(-5.0, 0.0), (51.5, 0.0), (0.0, 20.0)], [0, 1, 1], roles, (-4.5, 0.0))
    assert not on


def test_keeper_comes_out_less_with_a_second_attacker_near_goal():
    # as above, plus a second attacker (player 3) at (42.5, 0), 10 m from goal: his threshold
    # h_thr = 10 - 24 * 10 / 48 = 5, his point (47.5, 0); the keeper's nearest teammate to it
    # (the defender) is 51.54 m away: s = NormalizedClamp(46.54, 0, 2) = 1;
    # h = 0.7 (1 - NormalizedClamp(5 / 7.1, 1, 1.5)) = 0.7; bias = 0.3;
    # offset 0.3 * 13.7 = 4.11: target (48.39, 0)
    roles = [MIDFIELDER, GOALKEEPER, DEFENDER, MIDFIELDER]
    on, tx, ty = _come_out([(38.0, 0.0), (51.5, 0.0), (0.0, 20.0), (42.5, 0.0)], [0, 1, 1, 0],
                           roles, (38.5, 0.0))
    assert on and (tx, ty) == pytest.approx((52.5 - 0.3 * 13.7, 0.0))


def test_keeper_reads_the_ball_600_ms_ahead_and_walks_back_on_the_line():
    roles = [MIDFIELDER, GOALKEEPER, DEFENDER]
    # The ball at (-2, 0) rolling at (10, 0): the keeper (51.5, 0) is 53.5 m from it, t = 53.5 / 8
    # = 6.6875 s, lead 0.6 + 0.2 t = 1.9375 s = 19.375 steps; rolled
    # 0.1 (1 - 0.95^19.375) / 0.05 = 1.2606 s of its speed: predicted at (10.606, 0), in his half,
    # so he comes out although the ball itself is not there yet.
    on, tx, ty = _come_out([(-2.5, 0.0), (51.5, 0.0), (0.0, 20.0)], [0, 1, 1], roles, (-2.0, 0.0),
                           ball_vel=(10.0, 0.0))
    lead = 0.1 * (1.0 - 0.95 ** ((0.6 + 0.2 * 53.5 / 8.0) / 0.1)) / 0.05
    c = 0.4 * -2.5 + 0.6 * (-2.0 + 10.0 * lead)        # the carrier stands still
    assert on and (tx, ty) == pytest.approx((c + 0.5, 0.0))
    # the same ball at rest: still in the other half, he stays
    on, _, _ = _come_out([(-2.5, 0.0), (51.5, 0.0), (0.0, 20.0)], [0, 1, 1], roles, (-2.0, 0.0))
    assert not on
    # target (38.8, 0) as in the first test (C = 38.3): from his line he sprints out ...
    def walks(keeper):
        on, tx, _, walk = _come_out([(38.0, 0.0), keeper, (0.0, 20.0)], [0, 1, 1], roles,
                                    (38.5, 0.0), walk=True)
        assert on and tx == pytest.approx(38.8)
        return walk
    assert not walks((51.5, 0.0))
    # ... and walks back to it when he is past it, within 1 m of the line, goal side of C
    assert walks((38.6, 0.3))
    assert not walks((38.6, 1.5))          # 1.5 m off the line
    assert not walks((37.0, 0.3))          # in front of C


def _collects(vel_player, vel_ball, **phys):
    """Player 0 at (0, 0), a free ball 0.9 m ahead at (0.9, 0): does one step give it to him?"""
    s, geo = world([(0.0, 0.0), (0.0, 30.0)], [0, 1], **phys)
    s.ball_pos[0] = [0.9, 0.0]
    s.vel[0, 0] = vel_player
    s.ball_vel[0] = vel_ball
    step(s, Controls.idle(1, 2), geo)        # no command: both drift on (player decay 0.847)
    return s.ball_owner[0] == 0


def test_a_free_ball_is_owned_only_after_a_touch():
    # GRF owns a ball to its last toucher: standing next to it, or moving away, is no touch
    assert not _collects([0.0, 0.0], [0.0, 0.0])
    assert not _collects([-0.5, 0.0], [0.0, 0.0])     # drifts to x = -0.042, still in reach
    # moving into it, or it rolling into him, is
    assert _collects([2.0, 0.0], [0.0, 0.0])
    assert _collects([0.0, 0.0], [-3.0, 0.0])
    # without touch_to_collect any player in reach collects it
    assert _collects([0.0, 0.0], [0.0, 0.0], touch_to_collect=False)
    assert _collects([-0.5, 0.0], [0.0, 0.0], touch_to_collect=False)


def _one_touch(actions, ball_at, **phys):
    """Player 0 (team 0, no ball) at (0, 0), a teammate at (-20, 0), an opponent far away.
    ``ball_at[t]`` places the free, still ball before step t (None: leave it at (0, 30)).
    Returns the (step, kick velocity) of each kick his controls ask for, and the state."""
    s, geo = world([(0.0, 0.0), (-20.0, 0.0), (30.0, 30.0)], [0, 0, 1], **phys)
    kicks = []
    for t, a in enumerate(actions, start=1):
        if ball_at[t - 1] is not None:
            s.ball_pos[0] = ball_at[t - 1]
        c = grf_controls(s, geo, np.array([0]), np.array([[a]]))
        if c.kick[0, 0]:
            kicks.append((t, tuple(c.kick_vel[0, 0])))
    return kicks, s


def test_a_buffered_kick_is_asked_while_the_ball_is_loose_and_dropped_after_its_steps():
    from soccer2d.actions.grf import ONE_TOUCH_STEPS, SHORT_PASS
    # pressed at step 1 with the ball 3 m away: buffered, and asked (the physics plays it at
    # his first touch), back to the teammate (-x)
    kicks, s = _one_touch([SHORT_PASS], [(3.0, 0.0)])
    assert [k for k, _ in kicks] == [1] and kicks[0][1][0] < 0
    assert s.one_touch[0, 0] == SHORT_PASS and s.one_touch_steps[0, 0] == ONE_TOUCH_STEPS
    # no touch (the controls alone move nobody): asked every step, dropped after ONE_TOUCH_STEPS
    kicks, s = _one_touch([SHORT_PASS] + [RIGHT] * ONE_TOUCH_STEPS,
                          [(3.0, 0.0)] * (ONE_TOUCH_STEPS + 1))
    assert [k for k, _ in kicks] == list(range(1, ONE_TOUCH_STEPS + 1))
    assert s.one_touch[0, 0] == 0 and s.one_touch_steps[0, 0] == 0
    # not asked while somebody owns the ball
    s, geo = world([(0.0, 0.0), (-20.0, 0.0), (3.0, 0.0)], [0, 0, 1])
    s.ball_owner[0] = 2
    assert not grf_controls(s, geo, np.array([0]), np.array([[SHORT_PASS]])).kick[0, 0]
    assert s.one_touch[0, 0] == SHORT_PASS


def _kickoff(actions, **kw):
    """GRF-modelled 1 v 1 kick-off (the CM at (0, 0), the ball free 1.05 m ahead): per step
    the ball's owner, the possession (``owned_team``), the ball's x and the CM's buffer."""
    env = soccer2d.make_vec("academy_1_vs_1", 1, seed=0, calibrated=True, rules="academy",
                            **GRF_PHYSICS, **kw)
    env.reset()
    out = []
    for a in actions:
        env.step(np.array([[a]]))
        s = env.state
        out.append((int(s.ball_owner[0]), int(s.owned_team[0]), float(s.ball_pos[0, 0]),
                    int(s.one_touch[0, 0])))
    return out


def test_a_kick_pressed_at_kick_off_is_played_first_time_and_is_nobodys_possession():
    # GRF 2.10.2 (benchmarks/peers/grf_first_touch_probe.py): a pass or a shot pressed at
    # kick-off, then idle or a direction, leaves without ball_owned_team ever being set
    from soccer2d.actions.grf import IDLE, SHORT_PASS, SHOT
    for first, then, way in ((SHORT_PASS, IDLE, -1), (SHORT_PASS, RIGHT, -1), (SHOT, IDLE, 1)):
        steps = _kickoff([first] + [then] * 7)
        assert all(owner == -1 and owned == -1 for owner, owned, _, _ in steps), steps
        assert way * (steps[-1][2] - 1.05) > 5.0                  # kicked: gone 5 m the pass/shot way
        assert steps[-1][3] == 0                                  # the buffer is spent
    # a direction alone collects the ball: possession
    steps = _kickoff([RIGHT] * 3)
    assert steps[-1][:2] == (0, 0)


def test_a_buffered_kick_draws_him_to_the_ball_without_a_direction():
    from soccer2d.actions.grf import IDLE, SHORT_PASS, _magnet_kernel
    s, geo = world([(0.0, 0.0), (-20.0, 0.0), (30.0, 30.0)], [0, 0, 1])
    s.ball_pos[0] = (0.0, 3.0)
    c = grf_controls(s, geo, np.array([0]), np.array([[SHORT_PASS]]))
    np.testing.assert_allclose(c.move[0, 0], [0.0, 1.0])         # forced magnet: straight at it
    s.one_touch[0, 0] = 0                                         # without a buffer: no magnet
    c = grf_controls(s, geo, np.array([0]), np.array([[IDLE]]))
    np.testing.assert_array_equal(c.move[0, 0], [0.0, 0.0])
    # a nearer opponent does not stop the forced magnet (it does stop the usual one)
    s, geo = world([(0.0, 0.0), (-20.0, 0.0), (0.0, 4.0)], [0, 0, 1])
    s.ball_pos[0] = (0.0, 3.0)
    s.one_touch[0, 0] = SHORT_PASS
    move, face = np.zeros((1, 1, 2)), np.zeros((1, 1, 2))
    _magnet_kernel(np.array([0]), np.array([0]), s.pos, s.ball_pos, s.ball_vel, s.ball_owner,
                   s.stun, geo.team, geo.is_gk, move, face, s.one_touch)
    np.testing.assert_allclose(move[0, 0], [0.0, 1.0])
    s.one_touch[0, 0] = 0
    move[:] = [[[1.0, 0.0]]]
    _magnet_kernel(np.array([0]), np.array([0]), s.pos, s.ball_pos, s.ball_vel, s.ball_owner,
                   s.stun, geo.team, geo.is_gk, move, face, s.one_touch)
    np.testing.assert_array_equal(move[0, 0], [1.0, 0.0])


def test_a_buffered_shot_leaves_at_one_step_power():
    from soccer2d.actions.grf import SHOT, shot_power
    kicks, _ = _one_touch([SHOT, RIGHT], [(3.0, 0.0), (0.5, 0.0)])
    assert [k for k, _ in kicks] == [1, 2]
    for _, v in kicks:
        assert np.hypot(*v) == pytest.approx(30 * (0.6 + 0.4 * shot_power(1)))


def test_the_one_touch_buffer_is_grf_controls_only():
    from soccer2d.actions.grf import SHORT_PASS
    kicks, s = _one_touch([SHORT_PASS], [(3.0, 0.0)], grf_controls=False)
    assert s.one_touch[0, 0] == 0 and [k for k, _ in kicks] == [1]   # asked at once, as before


def test_state_check_bounds_the_one_touch_buffer():
    from soccer2d.state_check import check_world_state
    env = soccer2d.make_vec("academy_1_vs_1", 1, seed=0, calibrated=True, **GRF_PHYSICS)
    env.reset()
    fields = {k: getattr(env.state, k) for k in env.state.__dataclass_fields__}
    check_world_state(fields, n_players=4, pitch=env.pitch, physics=env.physics,
                      time_limit=env.time_limit)
    for name, bad in (("one_touch", 5), ("one_touch_steps", 21)):
        broken = dict(fields)
        broken[name] = fields[name].copy()
        broken[name][0, 0] = bad
        with pytest.raises(ValueError, match=name):
            check_world_state(broken, n_players=4, pitch=env.pitch, physics=env.physics,
                              time_limit=env.time_limit)


@pytest.mark.parametrize("drill", ["academy_1_vs_1", "academy_2_vs_1", "academy_3_vs_1"])
def test_academy_drills_field_an_attacking_keeper_and_grf_rules(drill):
    env = soccer2d.make_vec(drill, 4, seed=0, calibrated=True, **GRF_PHYSICS)
    names = env.roster.names
    assert names[-3:] == ("CB", "GK", "AGK")
    assert env.geo.is_gk[-1] and env.geo.team[-1] == 0
    assert int(env.geo.is_gk[env.controlled].sum()) == 0       # agents never get the keeper
    scen = env.scenario
    assert (scen.end_on_out, scen.restarts, scen.end_on_possession_change) == (False, True, False)
    academy = soccer2d.make_vec(drill, 4, seed=0, calibrated=True, rules="academy").scenario
    assert (academy.end_on_out, academy.restarts, academy.end_on_possession_change) == \
        (True, False, True)
    with pytest.raises(ValueError, match="rules must be one of"):
        soccer2d.make_vec(drill, 1, calibrated=True, rules="fifa")
    with pytest.raises(ValueError, match="calibrated=True"):
        soccer2d.make_vec(drill, 1, rules="academy")      # the default layout has no rule sets


def test_first_touch_is_no_change_of_possession_under_grf_rule():
    # 1 v 1 under the academy rules: the ball starts free, owned by nobody; a CB who reaches it
    # first takes the first possession, which ends nothing.
    env = soccer2d.make_vec("academy_1_vs_1", 1, seed=0, calibrated=True, rules="academy",
                            **GRF_PHYSICS)
    env.reset()
    s = env.state
    s.pos[0, 1] = [1.6, 0.0]          # the CB stands beside the free ball at (1.05, 0)
    s.pos[0, 0] = [-20.0, 0.0]
    _, _, term, _, info = env.step(np.zeros((1, 1), dtype=np.int64))
    assert env.state.ball_owner[0] == 1 and not term[0]
    # then the CM wins it back (stepping into the loose ball: a touch): a change of possession
    # (CB -> CM) ends the episode
    env.state.pos[0, 0] = env.state.ball_pos[0] + [0.5, 0.0]
    env.state.vel[0, 0] = [-1.0, 0.0]
    env.state.pos[0, 1] = [30.0, 0.0]
    env.state.ball_owner[0] = -1
    env.state.ball_vel[0] = 0.0
    env.state.cooldown[0] = 0
    _, _, term, _, info = env.step(np.zeros((1, 1), dtype=np.int64))
    assert term[0]


SHOT = 12   # GRF action "shot"


def _shot_controls(hold_steps, total_steps, owner=True):
    """Player 0 (team 0, the ball's owner) sends "shot" for ``hold_steps`` steps, then
    "right"; returns the step (1-based) and speed of each kick his controls ask for."""
    s, geo = world([(30.0, 0.0), (51.0, 0.0)], [0, 1], roles=[MIDFIELDER, GOALKEEPER])
    s.ball_owner[0] = 0 if owner else -1
    kicks = []
    for t in range(1, total_steps + 1):
        a = SHOT if t <= hold_steps else RIGHT
        c = grf_controls(s, geo, np.array([0]), np.array([[a]]))
        if c.kick[0, 0]:
            kicks.append((t, float(np.hypot(*c.kick_vel[0, 0]))))
    return kicks, s


def test_grf_shot_power_by_hold():
    from soccer2d.actions.grf import shot_power
    # ((100 k - 60) / 940) ** 0.6: k = 1: (40 / 940) ** 0.6 = 0.0426 ** 0.6 = 0.1504;
    # k = 5: (440 / 940) ** 0.6 = 0.46809 ** 0.6 = exp(0.6 ln 0.46809) = 0.63415; k >= 10: 1
    assert shot_power(1) == pytest.approx(0.1504, abs=1e-4)
    assert shot_power(5) == pytest.approx(0.63415, abs=1e-5)
    assert shot_power(10) == 1.0 and shot_power(0) == 0.01


def test_a_one_step_shot_is_kicked_three_steps_later_and_weak():
    # pressed at step 1, released at step 2 (the command), touched 2 steps later: step 4
    kicks, s = _shot_controls(1, 8)
    assert [k for k, _ in kicks] == [4]
    # 30 * (0.6 + 0.4 * 0.1504) = 19.80 m/s
    assert kicks[0][1] == pytest.approx(30 * (0.6 + 0.4 * 0.15044), rel=1e-3)
    assert s.shot_hold[0, 0] == 0 and s.shot_touch[0, 0] == 0


def test_a_held_shot_goes_out_after_500_ms_at_more_power():
    # held throughout: the command at the 6th held step (gauge > 500 ms), the touch at step 8,
    # power (540 / 940) ** 0.6 = 0.7172: 30 * (0.6 + 0.4 * 0.7172) = 26.61 m/s; then held again
    # from the 9th step, a second shot would need a new hold
    kicks, _ = _shot_controls(20, 8)
    assert [k for k, _ in kicks] == [8]
    assert kicks[0][1] == pytest.approx(30 * (0.6 + 0.4 * (540 / 940) ** 0.6), rel=1e-3)


def test_a_shot_without_the_ball_is_not_held_but_one_touch():
    from soccer2d.actions.grf import shot_power
    kicks, s = _shot_controls(3, 8, owner=False)
    assert s.shot_hold[0, 0] == 0 and s.shot_touch[0, 0] == 0     # no held shot
    # the one-touch shot is asked every step while the ball is loose, at one-step power
    assert [t for t, _ in kicks] == list(range(1, 9))
    assert all(v == pytest.approx(30 * (0.6 + 0.4 * shot_power(1))) for _, v in kicks)


def test_the_shot_buffer_is_grf_controls_only():
    # the default controls kick at once, at full speed
    s, geo = world([(30.0, 0.0), (51.0, 0.0)], [0, 1], roles=[MIDFIELDER, GOALKEEPER],
                   grf_controls=False)
    s.ball_owner[0] = 0
    c = grf_controls(s, geo, np.array([0]), np.array([[SHOT]]))
    assert c.kick[0, 0] and np.hypot(*c.kick_vel[0, 0]) == pytest.approx(30.0)
    assert s.shot_hold[0, 0] == 0


def _field(positions, teams, roles, vel=None, carrier=0):
    P = len(positions)
    pos = np.array([positions], dtype=float)
    v = np.zeros((1, P, 2)) if vel is None else np.array([vel], dtype=float)
    s, geo = world(positions, teams, roles)
    prm = soccer2d.skills._arrays(geo).prm
    sgn = 1.0 if teams[carrier] == 0 else -1.0
    return bots._dribble_force(0, carrier, pos, v, np.array(teams), sgn,
                               bots._mindset(roles[carrier]), prm), geo


def test_dribble_field_is_grfs_weighted_mean_of_unit_vectors():
    # A lone midfielder at the centre spot: only the goal attracts (the lines are more than
    # 20 m away): the weighted mean is the unit vector to goal, times 8 m/s.
    (fx, fy), _ = _field([(0.0, 0.0), (0.0, 30.0)], [0, 0], [MIDFIELDER, MIDFIELDER])
    assert (fx, fy) == pytest.approx((8.0, 0.0))
    # An opponent 5 m straight ahead: repulsion 2 (1 - 5/10) = 1 against the pull
    # 0.725 + 0.05 * 0.5 = 0.75; F = (0.75 - 1) / (0.75 + 1) * 8 = -1.142857 (he backs off).
    (fx, fy), _ = _field([(0.0, 0.0), (5.0, 0.0)], [0, 1], [MIDFIELDER, DEFENDER])
    assert (fx, fy) == pytest.approx((-8.0 * 0.25 / 1.75, 0.0))
    # The opponent's position is taken 0.25 s ahead: running at him at 8 m/s from 7 m, he is
    # seen 5 m away, as above (the carrier's own look-ahead is at rest here).
    (fx, _), _ = _field([(0.0, 0.0), (7.0, 0.0)], [0, 1], [MIDFIELDER, DEFENDER],
                        vel=[(0.0, 0.0), (-8.0, 0.0)])
    assert fx == pytest.approx(-8.0 * 0.25 / 1.75)
    # A touchline 4 m away (y = 30 on a 68 m wide pitch): its spot 5 m beyond, 9 m off,
    # repels with 4 (1 - 9/20)^0.7; the goal pull is drawn towards the centre line of
    # the goal (y * 0.25 at the halfway line).
    (fx, fy), geo = _field([(0.0, 30.0), (0.0, -30.0)], [0, 0], [MIDFIELDER, MIDFIELDER])
    L = geo.pitch.half_length
    w_line = 4.0 * (1.0 - 9.0 / 20.0) ** 0.7
    gx, gy = L, 30.0 * 0.25
    d = np.hypot(gx, gy - 30.0)
    ux, uy = gx / d, (gy - 30.0) / d
    assert (fx, fy) == pytest.approx(((0.75 * ux) / (0.75 + w_line) * 8.0,
                                      (0.75 * uy - w_line) / (0.75 + w_line) * 8.0))


def test_dribble_field_never_exceeds_sprint_speed():
    rng = np.random.default_rng(0)
    for _ in range(200):
        positions = [tuple(rng.uniform([-52, -33], [52, 33])) for _ in range(7)]
        teams = [0, 0, 0, 1, 1, 1, 1]
        roles = [MIDFIELDER, DEFENDER, MIDFIELDER, DEFENDER, DEFENDER, MIDFIELDER, GOALKEEPER]
        vel = rng.normal(0.0, 4.0, size=(7, 2))
        (fx, fy), _ = _field(positions, teams, roles, vel=vel)
        assert np.hypot(fx, fy) <= 8.0 + 1e-9


def _keeper_settles(ai):
    """Where the defending keeper settles while an attacker holds the ball still at (-19.5, 0)."""
    s, geo = world([(-20.0, 0.0), (51.5, 0.0), (30.0, 0.0)], [0, 1, 1],
                   [MIDFIELDER, GOALKEEPER, DEFENDER])
    s.ball_pos[0] = [-19.5, 0.0]
    s.ball_owner[0] = 0
    s.last_touch[0] = 0
    for _ in range(80):
        c = Controls.idle(1, 3)
        k = bots.bot_controls(s, geo, np.array([1]), ai=ai)
        c.move[:, 1], c.sprint[:, 1] = k.move[:, 0], k.sprint[:, 0]
        step(s, c, geo)
    return s.pos[0, 1]


def test_grf_keeper_waits_10_m_out_while_the_ball_is_in_the_other_half():
    # GRF's GoalieDefaultStrategy: lineDistance 10 m in front of his goal line (52.5 - 10)
    assert _keeper_settles("grf") == pytest.approx((42.5, 0.0), abs=0.05)
    # the classic keeper keeps to his strategy's spot near the line
    assert _keeper_settles("classic")[0] > 48.0


def test_grf_keeper_slides_at_a_ball_1_m_away_on_his_side():
    # carrier at (40, 0) running at goal, ball 1.2 m ahead at (41.2, 0), keeper at (42.2, 0):
    # the ball is 1.0 m from him (0.7 .. 1.6) and on his side of the carrier (duel 1 >= 0.7)
    def tackles(ai, ball_x):
        s, geo = world([(40.0, 0.0), (42.2, 0.0), (0.0, 20.0)], [0, 1, 1],
                       [MIDFIELDER, GOALKEEPER, DEFENDER])
        s.ball_pos[0] = [ball_x, 0.0]
        s.ball_owner[0] = 0
        return bool(bots.bot_controls(s, geo, np.array([1]), ai=ai).tackle[0, 0])
    assert tackles("grf", 41.2)
    assert not tackles("grf", 41.9)         # 0.3 m: too close for a slide
    assert not tackles("classic", 41.2)


def _trap(ball, ball_vel=(0.0, 0.0), carrier=None, carrier_vel=(0.0, 0.0)):
    """Team 1's line (goal at +x); team 0's player owns the ball when ``carrier`` is given."""
    positions = [carrier or (-40.0, 30.0), (51.5, 0.0), (27.5, 0.0)]
    s, geo = world(positions, [0, 1, 1], [MIDFIELDER, GOALKEEPER, DEFENDER])
    s.vel[0, 0] = carrier_vel
    prm = soccer2d.skills._arrays(geo).prm
    o = 0 if carrier is not None else -1
    return bots._trap_depth(0, 1, o, s.pos, s.vel, ball[0], ball[1], ball_vel[0], ball_vel[1],
                            geo.team, 1.0, prm)


def test_grf_defensive_line_falls_back_with_the_ball():
    # Ball at rest at the centre spot, the nearest opponent far away: NormalizedClamp(0, -12.5,
    # 46.5) = 12.5 / 59; line 0 + 25 (1 - 12.5 / 59) = 19.70 m up (L - 40 = 12.5 is shallower)
    assert _trap((0.0, 0.0)) == pytest.approx(25.0 * (1.0 - 12.5 / 59.0))
    # the ball 30 m up, at his end: NormalizedClamp(30, ..) = 42.5 / 59: 30 + 25 * 16.5 / 59
    assert _trap((30.0, 0.0)) == pytest.approx(30.0 + 25.0 * 16.5 / 59.0)
    # far in the other half: the line stays at L - 40 = 12.5
    assert _trap((-40.0, 0.0)) == pytest.approx(12.5)
    # the ball 0.7 s ahead (7 steps of rolling, 0.1 (1 - 0.95^7) / 0.05 s of its speed) when
    # that is deeper: from (44, 0) at 10 m/s, 44 + 6.034 = 50.03 against 44 + 25 * 2.5 / 59
    roll = 0.1 * (1.0 - 0.95 ** 7) / 0.05
    assert _trap((44.0, 0.0), ball_vel=(10.0, 0.0)) == pytest.approx(44.0 + 10.0 * roll)
    # the man on the ball 0.15 s ahead plus 4 m: at (40, 0) running at 8 m/s, 45.2 against the
    # ball's 40.5 + 25 * 6 / 59 = 43.04
    assert _trap((40.5, 0.0), carrier=(40.0, 0.0), carrier_vel=(8.0, 0.0)) == pytest.approx(45.2)
    # never behind his goal line
    assert _trap((52.0, 0.0), ball_vel=(20.0, 0.0)) == pytest.approx(52.5)
