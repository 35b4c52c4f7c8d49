"""Skills: hand-computed steps, ballistics, and behaviour with the real physics."""

import numpy as np
import pytest

import soccer2d
from soccer2d import skills as S
from soccer2d.config import PhysicsConfig, PitchConfig
from soccer2d.controls import FIELDS, Controls
from soccer2d.physics import Geometry, step
from soccer2d.state import FORWARD, GOALKEEPER, MIDFIELDER, Roster, WorldState

# The constants the hand computations below use, pinned here.
PH = dict(dt=0.1, accel=6.0, sprint_accel=9.0, top_speed=6.0, sprint_top_speed=8.5,
          player_decay=0.9, ball_decay=0.95, max_kick_speed=30.0, ball_stop_speed=0.2)


def world(positions, teams, roles=None, noise=False, B=1, **phys):
    P = len(positions)
    roles = roles or [MIDFIELDER] * P
    roster = Roster(team=np.array(teams), role=np.array(roles),
                    home=np.array(positions, dtype=float), names=tuple(f"p{i}" for i in range(P)))
    geo = Geometry(roster, PitchConfig(), PhysicsConfig(noise=noise, **{**PH, **phys}))
    s = WorldState.zeros(B, P)
    s.pos[:] = np.array(positions, dtype=float)
    s.ball_pos[:] = [0.0, 30.0]
    s.keys[:] = np.arange(1, B + 1, dtype=np.uint64)
    return s, geo


def run(s, geo, players, skill, n, *args, **kw):
    """Apply ``skill`` to ``players`` (everyone else idle) for n steps; return the events."""
    events = []
    for _ in range(n):
        c = Controls.idle(s.n_envs, s.n_players)
        c.overwrite(players, skill(s, geo, players, *args, **kw))
        events.append(step(s, c, geo))
    return events


P0 = np.array([0])


def test_go_to_one_step_from_rest_and_braking():
    s, geo = world([(0.0, 0.0)], [0])
    c = S.go_to(s, geo, P0, np.array([[[10.0, 0.0]]]))
    # dist 10: v_des = min(6, 10 * (1 - 0.9) / 0.1) = 6; u = (6 - 0.9 * 0) / (6 * 0.1) = 10 -> clipped to 1
    np.testing.assert_allclose(c.move[0, 0], [1.0, 0.0])
    np.testing.assert_allclose(c.face[0, 0], [1.0, 0.0])
    s.pos[0, 0] = [9.5, 0.0]
    s.vel[0, 0] = [1.0, 0.0]
    c = S.go_to(s, geo, P0, np.array([[[10.0, 0.0]]]))
    # dist 0.5: v_des = 0.5 * 0.1 / 0.1 = 0.5; u = (0.5 - 0.9 * 1) / 0.6 = -2/3 (brake)
    np.testing.assert_allclose(c.move[0, 0], [-2.0 / 3.0, 0.0])
    full = Controls.idle(1, 1)
    full.overwrite(P0, c)
    step(s, full, geo)
    # v = 0.9 * 1 + 6 * 0.1 * (-2/3) = 0.5; x = 9.5 + 0.05
    np.testing.assert_allclose(s.vel[0, 0], [0.5, 0.0])
    np.testing.assert_allclose(s.pos[0, 0], [9.55, 0.0])


@pytest.mark.parametrize("sprint", [False, True])
@pytest.mark.parametrize("v0", [0.0, 6.0, 8.5])
def test_go_to_arrives_without_overshoot(sprint, v0):
    s, geo = world([(0.0, 0.0)], [0])
    s.vel[0, 0] = [v0, 0.0]
    target = np.array([[[12.0, 0.0]]])
    xs = []
    for _ in range(80):
        run(s, geo, P0, S.go_to, 1, target, sprint)
        xs.append(s.pos[0, 0, 0])
    assert max(xs) <= 12.0 + 1e-9
    assert abs(xs[-1] - 12.0) < 0.05
    assert np.linalg.norm(s.vel[0, 0]) < 0.1


def test_go_to_moves_towards_target_every_step():
    s, geo = world([(3.0, -4.0)], [0])
    target = np.array([[[-20.0, 15.0]]])
    d = [np.linalg.norm(s.pos[0, 0] - target[0, 0])]
    for _ in range(30):
        run(s, geo, P0, S.go_to, 1, target)
        d.append(np.linalg.norm(s.pos[0, 0] - target[0, 0]))
    assert all(b < a for a, b in zip(d, d[1:]))


def test_go_home_goes_to_roster_home():
    s, geo = world([(5.0, 5.0), (-10.0, 2.0)], [0, 0])
    s.pos[0] = [[0.0, 0.0], [0.0, 0.0]]
    run(s, geo, np.array([0, 1]), S.go_home, 100)
    np.testing.assert_allclose(s.pos[0], [[5.0, 5.0], [-10.0, 2.0]], atol=0.05)


def test_hold_brakes():
    s, geo = world([(0.0, 0.0)], [0])
    s.vel[0, 0] = [3.0, 0.0]
    run(s, geo, P0, S.hold, 1)
    # u = (0 - 0.9 * 3) / 0.6 = -4.5 -> clipped to -1: v = 2.7 - 0.6 = 2.1
    np.testing.assert_allclose(s.vel[0, 0], [2.1, 0.0])
    run(s, geo, P0, S.hold, 20)
    assert np.linalg.norm(s.vel[0, 0]) < 1e-6


def test_dribble_sets_mode_direction_and_facing():
    s, geo = world([(0.0, 0.0)], [0])
    s.ball_owner[:] = 0
    c = S.dribble(s, geo, P0, np.array([[[0.0, -2.0]]]))
    assert c.dribble[0, 0] and not c.kick[0, 0]
    np.testing.assert_allclose(c.move[0, 0], [0.0, -1.0])
    np.testing.assert_allclose(c.face[0, 0], [0.0, -1.0])
    run(s, geo, P0, S.dribble, 20, np.array([[[0.0, -1.0]]]))
    assert s.ball_owner[0] == 0 and s.pos[0, 0, 1] < -3.0
    # the ball sits dribble_offset (0.5 m) in front of the feet, along the facing
    np.testing.assert_allclose(s.ball_pos[0], s.pos[0, 0] + [0.0, -0.5])


def test_pass_velocity_ballistics_and_reception():
    s, geo = world([(0.0, 0.0), (20.5, 0.0)], [0, 0])
    s.ball_owner[:] = 0
    s.ball_pos[:] = [0.5, 0.0]
    c = S.pass_to(s, geo, P0, np.array([[1]]))
    # stationary receiver 20 m from the ball: v = D (1 - d) / dt + v_arr = 20 * 0.05 / 0.1 + 3 = 13
    np.testing.assert_allclose(c.kick_vel[0, 0], [13.0, 0.0])
    assert c.kick[0, 0] and not c.kick_loft[0, 0]
    ev = run(s, geo, np.array([0]), S.pass_to, 1, np.array([[1]]))
    assert ev[0].kicker[0] == 0
    won = None
    for i in range(30):
        e = step(s, Controls.idle(1, 2), geo)
        if e.winner[0] >= 0:
            won = e.winner[0]
            break
    assert won == 1


def test_pass_leads_a_moving_receiver():
    s, geo = world([(0.0, 0.0), (15.0, -8.0)], [0, 0])
    s.ball_owner[:] = 0
    s.ball_pos[:] = [0.5, 0.0]
    s.vel[0, 1] = [0.0, 4.0]
    c = S.pass_to(s, geo, P0, np.array([[1]]))
    assert c.kick_vel[0, 0, 1] > -8.0 / 15.0 * c.kick_vel[0, 0, 0]  # aims ahead of him
    full = Controls.idle(1, 2)
    full.overwrite(P0, c)
    full.move[0, 1] = [0.0, 1.0]
    won = None
    for i in range(40):
        e = step(s, full, geo)
        full = Controls.idle(1, 2)
        full.move[0, 1] = [0.0, 0.6]  # keeps ~4 m/s: v = 0.9 v + 0.36 -> 3.6
        if e.winner[0] >= 0:
            won = e.winner[0]
            break
    assert won == 1


def test_lofted_pass_speed():
    s, geo = world([(0.0, 0.0), (40.5, 0.0)], [0, 0])
    s.ball_owner[:] = 0
    s.ball_pos[:] = [0.5, 0.0]
    c = S.pass_to(s, geo, P0, np.array([[1]]), lofted=True)
    # v = sqrt(D / (k dt)) = sqrt(40 / (0.4 * 0.1)) = sqrt(1000) = 31.6 -> capped at 30
    np.testing.assert_allclose(c.kick_vel[0, 0], [30.0, 0.0])
    assert c.kick_loft[0, 0]


def test_pass_to_self_or_out_of_range_raises():
    s, geo = world([(0.0, 0.0), (5.0, 0.0)], [0, 0])
    with pytest.raises(ValueError, match="himself"):
        S.pass_to(s, geo, P0, np.array([[0]]))
    with pytest.raises(ValueError, match="receivers"):
        S.pass_to(s, geo, P0, np.array([[7]]))
    with pytest.raises(ValueError, match="player indices"):
        S.hold(s, geo, np.array([3]))
    with pytest.raises(TypeError):
        S.hold(s, geo, np.array([0.0]))


def test_player_without_ball_runs_to_it_and_kicks_first_time():
    s, geo = world([(0.0, 0.0), (30.0, 10.0)], [0, 0])
    s.ball_pos[:] = [6.0, 0.0]
    c = S.shoot_at(s, geo, P0, np.array([[[52.5, 0.0]]]))
    assert c.kick[0, 0] and c.sprint[0, 0]
    np.testing.assert_allclose(c.move[0, 0], [1.0, 0.0])
    ev = run(s, geo, P0, S.shoot_at, 30, np.array([[[52.5, 0.0]]]))
    kicked = [e.kicker[0] for e in ev]
    assert 0 in kicked


def test_shoot_at_points_at_target_with_power():
    s, geo = world([(30.0, 5.0)], [0])
    s.ball_owner[:] = 0
    s.ball_pos[:] = [30.5, 5.0]
    c = S.shoot_at(s, geo, P0, np.array([[[52.5, -3.0]]]), power=0.5)
    d = np.array([22.0, -8.0])
    # direction (22, -8) / |(22, -8)|, speed 0.5 * 30 = 15
    np.testing.assert_allclose(c.kick_vel[0, 0], 15.0 * d / np.linalg.norm(d))
    np.testing.assert_allclose(c.face[0, 0], d / np.linalg.norm(d))
    with pytest.raises(ValueError, match="power"):
        S.shoot_at(s, geo, P0, np.array([[[52.5, -3.0]]]), power=1.5)


def test_predict_ball_path_decay_model():
    s, geo = world([(0.0, -20.0)], [0])
    s.ball_pos[:] = [0.0, 0.0]
    s.ball_vel[:] = [10.0, 0.0]
    path = S.predict_ball_path(s, geo.physics, 40)
    # x(3) = x0 + v dt (1 - d^3) / (1 - d) = 1 * (1 - 0.857375) / 0.05 = 2.8525
    np.testing.assert_allclose(path[0, 3], [2.8525, 0.0])
    # matches the physics step by step (no players near the path)
    for n in range(1, 20):
        step(s, Controls.idle(1, 1), geo)
        np.testing.assert_allclose(path[0, n], s.ball_pos[0], atol=1e-9)


def test_predict_lofted_ball_path():
    s, geo = world([(0.0, 0.0)], [0])
    s.ball_pos[:] = [0.0, 20.0]
    s.ball_vel[:] = [20.0, 0.0]
    s.ball_air[:] = 3.0
    path = S.predict_ball_path(s, geo.physics, 10)
    for n in range(1, 11):
        step(s, Controls.idle(1, 1), geo)
        np.testing.assert_allclose(path[0, n], s.ball_pos[0], atol=1e-9)


def test_intercept_wins_a_rolling_ball():
    s, geo = world([(10.0, -8.0)], [0])
    s.ball_pos[:] = [0.0, 0.0]
    s.ball_vel[:] = [12.0, 0.0]
    ev = run(s, geo, P0, S.intercept, 60)
    assert any(e.winner[0] == 0 for e in ev)


def test_intercept_point_is_reachable_earliest():
    s, geo = world([(10.0, 0.0)], [0])
    s.ball_pos[:] = [0.0, 0.0]
    s.ball_vel[:] = [5.0, 0.0]
    point, steps = S.intercept_point(s, geo, P0)
    # The ball rolls towards him and stops at x = 10 (1 - 0.95^n) -> 10 m. The earliest
    # reachable step is the first n with |x(n) - 10| <= R(n) + control_radius (1 m),
    # R(n) the distance of a sprint from rest (he stands still: no glide term).
    R, _ = S._reach_tables(geo.physics, S.INTERCEPT_HORIZON)
    x = 10.0 * (1 - 0.95 ** np.arange(41))
    n = int(np.argmax(np.abs(x - 10.0) <= R + 1.0))
    assert steps[0, 0] == n
    # By hand: sprint from rest v_k = 0.9 v_(k-1) + 0.9 -> R(11) = 4.342, R(12) = 4.988;
    # x(11) = 4.312 (gap 5.688 > 5.342), x(12) = 4.596 (gap 5.404 <= 5.988): n = 12.
    assert n == 12
    np.testing.assert_allclose(point[0, 0], [x[n], 0.0], atol=1e-9)


def test_skill_action_table():
    roster = Roster(team=np.array([0, 0, 0, 1, 1]), role=np.array([2, 2, 2, 1, 0]),
                    home=np.zeros((5, 2)), names=("a", "b", "c", "d", "e"))
    assert S.n_skill_actions(roster, 0) == 16 and S.n_skill_actions(roster, 4) == 15
    names = S.skill_action_names(roster, 1)
    assert names[:14] == S.SKILL_NAMES and names[14:] == ("pass_0_a", "pass_1_c")


def test_skill_controls_maps_each_action():
    s, geo = world([(0.0, 0.0), (10.0, 5.0), (-30.0, 0.0)], [0, 0, 1], [FORWARD, FORWARD, GOALKEEPER])
    s.ball_owner[:] = 0
    s.ball_pos[:] = [0.5, 0.0]
    n = S.n_skill_actions(geo.roster, 0)
    assert n == 15
    for a in range(n):
        c = S.skill_controls(s, geo, P0, np.array([[a]]))
        assert all(np.isfinite(getattr(c, f)).all() for f in ("move", "face", "kick_vel"))
        if 3 <= a <= 10:
            ang = np.deg2rad(45.0 * (a - 3))
            np.testing.assert_allclose(c.move[0, 0], [np.cos(ang), np.sin(ang)], atol=1e-12)
            assert c.dribble[0, 0]
        if a == 11:
            np.testing.assert_allclose(c.kick_vel[0, 0], [30.0, 0.0])
        if a in (12, 13):
            # ball at y = 0 counts as the +y side: near post aims at y = 3.66 - 1 = 2.66
            y = 2.66 if a == 12 else -2.66
            d = np.array([52.0, y])
            np.testing.assert_allclose(c.kick_vel[0, 0], 30.0 * d / np.linalg.norm(d))
        if a == 14:
            ref = S.pass_to(s, geo, P0, np.array([[1]]))
            np.testing.assert_allclose(c.kick_vel, ref.kick_vel)
    # team 1: dribble_0 is towards -x (his attacking direction)
    c = S.skill_controls(s, geo, np.array([2]), np.array([[3]]))
    np.testing.assert_allclose(c.move[0, 0], [-1.0, 0.0])
    with pytest.raises(ValueError, match="skill actions"):
        S.skill_controls(s, geo, P0, np.array([[15]]))
    with pytest.raises(ValueError, match="skill actions"):
        S.skill_controls(s, geo, np.array([2]), np.array([[14]]))  # no teammate to pass to


def test_skill_controls_equals_the_skills():
    s, geo = world([(0.0, 0.0), (10.0, 5.0)], [0, 0])
    s.ball_pos[:] = [4.0, 3.0]
    s.ball_vel[:] = [-3.0, 1.0]
    s.vel[0, 0] = [1.0, 2.0]
    for a, ref in ((0, S.hold(s, geo, P0)), (1, S.go_home(s, geo, P0)),
                   (2, S.intercept(s, geo, P0))):
        c = S.skill_controls(s, geo, P0, np.array([[a]]))
        np.testing.assert_allclose(c.move, ref.move)
        np.testing.assert_array_equal(c.sprint, ref.sprint)


def test_skills_batch_equals_single():
    rng = np.random.default_rng(3)
    B = 12
    s, geo = world([(0.0, 0.0), (10.0, 5.0), (20.0, -5.0), (30.0, 0.0)], [0, 0, 1, 1], B=B)
    s.pos[:] = rng.uniform(-30, 30, (B, 4, 2))
    s.vel[:] = rng.uniform(-4, 4, (B, 4, 2))
    s.ball_pos[:] = rng.uniform(-30, 30, (B, 2))
    s.ball_vel[:] = rng.uniform(-15, 15, (B, 2))
    s.ball_owner[:] = rng.integers(-1, 4, B)
    players = np.array([0, 1, 3])
    actions = rng.integers(0, 15, (B, 3))
    full = S.skill_controls(s, geo, players, actions)
    for i in range(B):
        one = S.skill_controls(s.take(i), geo, players, actions[i:i + 1])
        for f in ("move", "face", "kick_vel", "kick", "sprint", "dribble"):
            np.testing.assert_array_equal(getattr(full, f)[i:i + 1], getattr(one, f))


def test_no_nan_for_degenerate_states():
    s, geo = world([(0.0, 0.0), (0.0, 0.0)], [0, 0])
    s.ball_pos[:] = [0.0, 0.0]  # both players on the ball, at the target, at rest
    P = np.array([0, 1])
    outs = [S.go_to(s, geo, P, np.zeros((1, 2, 2))), S.hold(s, geo, P),
            S.dribble(s, geo, P, np.zeros((1, 2, 2))), S.intercept(s, geo, P),
            S.pass_to(s, geo, P, np.array([[1, 0]])),
            S.shoot_at(s, geo, P, np.zeros((1, 2, 2)))]
    outs += [S.skill_controls(s, geo, P, np.full((1, 2), a)) for a in range(15)]
    for c in outs:
        for f in ("move", "face", "kick_vel"):
            assert np.isfinite(getattr(c, f)).all()
            assert (np.linalg.norm(c.move, axis=-1) <= 1.0 + 1e-12).all()


def test_skill_controls_into_writes_exactly_its_columns():
    rng = np.random.default_rng(4)
    B = 6
    s, geo = world([(0.0, 0.0), (10.0, 5.0), (20.0, -5.0), (30.0, 0.0)], [0, 0, 1, 1], B=B)
    s.pos[:] = rng.uniform(-30, 30, (B, 4, 2))
    s.ball_owner[:] = rng.integers(-1, 4, B)
    players, cols = np.array([3, 0]), np.array([1, 2])
    actions = rng.integers(0, 15, (B, 2))
    ref = S.skill_controls(s, geo, players, actions)
    full = Controls.idle(B, 4)
    full.move[...] = 5.0
    full.kick[...] = True
    S.skill_controls_into(s, geo, players, actions, full, cols)
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(full, f)[:, cols], getattr(ref, f), err_msg=f)
    assert (full.move[:, [0, 3]] == 5.0).all() and full.kick[:, [0, 3]].all()
    with pytest.raises(ValueError, match="skill actions"):
        S.skill_controls_into(s, geo, players, np.full((B, 2), 99), full, cols)


def test_a_pass_with_no_rolling_ball_is_finite():
    # ball_decay 0 (allowed: a probability): the ball stops after one step, so the pass's
    # travel time is one step; the lead used to be log(0) / log(0) = NaN (found by the
    # hostile config test: a keeper's pass with catch_radius 1e6 and ball_decay 0)
    env = soccer2d.make_vec("academy_3_vs_1", 2, seed=1, catch_radius=1e6, ball_decay=0.0)
    env.reset()
    rng = np.random.default_rng(0)
    for _ in range(4):
        env.step(rng.integers(0, 19, (2, env.n_agents)))
        assert np.isfinite(env.state.facing).all() and np.isfinite(env.state.ball_pos).all()
