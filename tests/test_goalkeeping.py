"""The four goalkeeping strategies: hand-computed geometry and a save-rate behaviour test."""

import numpy as np
import pytest

from soccer2d import goalkeeping as G
from soccer2d import skills as S
from soccer2d.config import PhysicsConfig, PitchConfig
from soccer2d.controls import Controls
from soccer2d.physics import Geometry, step
from soccer2d.state import FORWARD, GOALKEEPER, Roster, WorldState

K = np.array([1])


def keeper_world(ball, B=1, goal_width=7.32, **phys):
    """Team 0 forward (player 0), team 1 keeper (player 1) defending x = +52.5."""
    roster = Roster(team=np.array([0, 1]), role=np.array([FORWARD, GOALKEEPER]),
                    home=np.array([[30.0, 0.0], [51.5, 0.0]]), names=("F", "GK"))
    geo = Geometry(roster, PitchConfig(goal_width=goal_width), PhysicsConfig(**phys))
    s = WorldState.zeros(B, 2)
    s.pos[:] = [[0.0, 30.0], [51.5, 0.0]]
    s.ball_pos[:] = ball
    s.keys[:] = np.arange(1, B + 1, dtype=np.uint64)
    return s, geo


def targets(s, geo, strategy, predicted_y=None):
    return G.strategy_targets(s, geo, K, np.array([[strategy]]), predicted_y)[0, 0]


def test_ball_straight_in_front():
    s, geo = keeper_world([30.0, 0.0])
    # goal line x = 52.5, the ball 22.5 m in front on the centre line
    np.testing.assert_allclose(targets(s, geo, G.LINE), [52.25, 0.0])      # 52.5 - 0.25
    np.testing.assert_allclose(targets(s, geo, G.BISECTOR), [51.0, 0.0])   # 1.5 m out
    # NARROW: frac = (35 - 22.5) / (35 - 10) = 0.5 -> r = 1.5 + (6 - 1.5) * 0.5 = 3.75
    np.testing.assert_allclose(targets(s, geo, G.NARROW), [48.75, 0.0])
    # PREDICT y = 2: c = (52.5, 2), b - c = (-22.5, -2), |b - c| = 22.5887
    # -> c + 1.5 (b - c) / |b - c| = (52.5 - 1.49410, 2 - 0.13281)
    np.testing.assert_allclose(targets(s, geo, G.PREDICT, np.array([[2.0]])),
                               [51.00590, 1.86719], atol=1e-5)


def test_bisector_at_a_known_angle():
    # goal width 6 (posts at y = -3, +3), goal line x = 52.5, ball at (48.5, 6):
    # |b p1| = sqrt(4^2 + 9^2) = sqrt(97) = 9.84886, |b p2| = sqrt(4^2 + 3^2) = 5
    # q_y = 3 (9.84886 - 5) / (9.84886 + 5) = 0.97964
    s, geo = keeper_world([48.5, 6.0], goal_width=6.0)
    q = G.bisector_point(s.ball_pos[0], 52.5, 3.0)
    np.testing.assert_allclose(q, [52.5, 0.97964], atol=1e-5)
    # the bisector splits the angle p1-b-p2 in two equal halves
    b = s.ball_pos[0]
    ang = lambda u, v: np.arccos(u @ v / np.linalg.norm(u) / np.linalg.norm(v))
    np.testing.assert_allclose(ang(np.array([52.5, -3.0]) - b, q - b),
                               ang(q - b, np.array([52.5, 3.0]) - b))
    # BISECTOR: q + 1.5 (b - q) / |b - q|; b - q = (-4, 5.02036), |b - q| = 6.41903
    np.testing.assert_allclose(targets(s, geo, G.BISECTOR),
                               [52.5 - 1.5 * 4 / 6.41903, 0.97964 + 1.5 * 5.02036 / 6.41903],
                               atol=1e-5)
    # LINE clamps y to the posts
    np.testing.assert_allclose(targets(s, geo, G.LINE), [52.25, 3.0])
    # NARROW: |b - q| = 6.419 < NARROW_NEAR -> r = min(6, 6.41903 - 1) = 5.41903
    np.testing.assert_allclose(targets(s, geo, G.NARROW),
                               [52.5 - 5.41903 * 4 / 6.41903, 0.97964 + 5.41903 * 5.02036 / 6.41903],
                               atol=1e-5)


def test_team_0_keeper_mirrors():
    roster = Roster(team=np.array([0, 1]), role=np.array([GOALKEEPER, FORWARD]),
                    home=np.zeros((2, 2)), names=("GK", "F"))
    geo = Geometry(roster, PitchConfig(), PhysicsConfig())
    s = WorldState.zeros(1, 2)
    s.ball_pos[:] = [-30.0, 0.0]
    out = G.strategy_targets(s, geo, np.array([0]), np.array([[G.BISECTOR]]))
    np.testing.assert_allclose(out[0, 0], [-51.0, 0.0])


def test_narrow_comes_out_as_the_ball_approaches_and_stays_in_the_box():
    xs = np.linspace(0.0, 51.0, 40)
    s, geo = keeper_world(np.stack([xs, np.full_like(xs, 4.0)], 1), B=40)
    t = G.strategy_targets(s, geo, K, np.full((40, 1), G.NARROW))[:, 0]
    q = G.bisector_point(s.ball_pos, 52.5, 3.66)
    r = np.linalg.norm(t - q, axis=1)
    far = np.linalg.norm(s.ball_pos - q, axis=1) > 11.0
    assert (np.diff(r[far]) >= -1e-9).all()  # distance from the line grows as the ball comes
    assert (t[:, 0] >= 52.5 - 16.5).all() and (t[:, 0] <= 52.5).all()
    assert (np.linalg.norm(t - s.ball_pos, axis=1) >= 1.0 - 1e-9).all()


def test_covered_angle_by_hand():
    # ball 10 m in front of a 6 m goal, keeper 5 m from the ball on the centre line, reach 1:
    # goal angle = 2 atan(3 / 10) = 0.58320; keeper disc = 2 asin(1 / 5) = 0.40272
    ball, keeper = np.array([42.5, 0.0]), np.array([47.5, 0.0])
    np.testing.assert_allclose(G.goal_angle(ball, 52.5, 3.0), 2 * np.arctan(0.3))
    np.testing.assert_allclose(G.covered_angle(ball, keeper, 52.5, 3.0, 1.0), 2 * np.arcsin(0.2))
    # a keeper beside the ball covers it all; a keeper far off to the side nothing
    np.testing.assert_allclose(G.covered_angle(ball, ball + [0.5, 0.0], 52.5, 3.0, 1.0),
                               2 * np.arctan(0.3))
    assert G.covered_angle(ball, np.array([47.5, 20.0]), 52.5, 3.0, 1.0) == 0.0
    # keeper off centre, disc half-covering: bearing 0.3 rad at 5 m -> [0.0986, 0.5014] ∩ [-0.2916, 0.2916]
    k = ball + 5.0 * np.array([np.cos(0.3), np.sin(0.3)])
    np.testing.assert_allclose(G.covered_angle(ball, k, 52.5, 3.0, 1.0),
                               np.arctan(0.3) - (0.3 - np.arcsin(0.2)))


@pytest.mark.parametrize("ball", [(36.0, 0.0), (36.0, 8.0), (40.0, -12.0), (25.0, 5.0)])
def test_narrow_covers_at_least_as_much_as_bisector(ball):
    s, geo = keeper_world(ball)
    cov = {k: G.covered_angle(s.ball_pos[0], targets(s, geo, k), 52.5, 3.66, 2.0)
           for k in (G.LINE, G.BISECTOR, G.NARROW)}
    assert cov[G.NARROW] >= cov[G.BISECTOR] - 1e-12
    assert cov[G.BISECTOR] > 0.0


def test_ball_on_a_post_and_on_the_goal_line_give_finite_targets():
    for ball in ([52.5, 3.66], [52.5, -3.66], [52.5, 0.0], [52.5, 20.0], [51.5, 0.0]):
        s, geo = keeper_world(ball)
        for k in range(4):
            t = targets(s, geo, k, np.array([[0.0]]))
            assert np.isfinite(t).all()
    s, geo = keeper_world([52.5, 3.66])
    np.testing.assert_allclose(targets(s, geo, G.BISECTOR), [52.5, 3.66])  # q is the post


def test_strategy_input_errors():
    s, geo = keeper_world([30.0, 0.0])
    with pytest.raises(ValueError, match="strategy"):
        G.strategy_targets(s, geo, K, np.array([[4]]))
    with pytest.raises(ValueError, match="predicted_y"):
        G.strategy_targets(s, geo, K, np.array([[G.PREDICT]]))
    with pytest.raises(ValueError, match="goal mouth"):
        G.strategy_targets(s, geo, K, np.array([[G.PREDICT]]), np.array([[5.0]]))
    with pytest.raises(TypeError):
        G.strategy_targets(s, geo, K, np.array([[1.0]]))


def test_shot_block_point():
    s, geo = keeper_world([42.5, 0.0])
    s.pos[0, 1] = [51.0, 1.0]
    s.ball_vel[:] = [20.0, 0.0]
    point, on = G.shot_block_point(s, geo, K)
    # the ball's line is y = 0: the foot of the perpendicular from (51, 1) is (51, 0)
    assert on[0, 0]
    np.testing.assert_allclose(point[0, 0], [51.0, 0.0])
    s.ball_vel[:] = [-20.0, 0.0]
    assert not G.shot_block_point(s, geo, K)[1][0, 0]
    s.ball_vel[:] = [20.0, 10.0]  # crosses the line at y = 5 > 3.66 + 1: wide
    assert not G.shot_block_point(s, geo, K)[1][0, 0]


def test_strategy_controls_go_to_target_and_catch():
    s, geo = keeper_world([30.0, 10.0])
    c = G.strategy_controls(s, geo, K, np.array([[G.NARROW]]))
    assert c.catch[0, 0] and not c.kick[0, 0]
    tgt = targets(s, geo, G.NARROW)
    d = (tgt - s.pos[0, 1]) / np.linalg.norm(tgt - s.pos[0, 1])
    np.testing.assert_allclose(c.face[0, 0], d)


def save_counts(strategy, y0, B=300, react=False):
    """Full-power shots from the edge of the box at seeded random targets in the goal."""
    s, geo = keeper_world([0.0, 0.0], B=B)
    rng = np.random.default_rng(0)
    ty = rng.uniform(-3.3, 3.3, B)
    s.pos[:, 0, 0] = 35.5
    s.pos[:, 0, 1] = y0(rng, B)
    s.ball_pos[:] = s.pos[:, 0] + [0.5, 0.0]
    s.ball_owner[:] = 0
    st = np.full((B, 1), strategy)
    s.pos[:, 1] = G.strategy_targets(s, geo, K, st)[:, 0]   # keeper in position
    F = np.array([0])
    c = Controls.idle(B, 2)
    c.overwrite(F, S.shoot_at(s, geo, F, np.stack([np.full(B, 52.5), ty], 1)[:, None]))
    saves = goals = 0
    done = np.zeros(B, dtype=bool)
    for _ in range(30):
        c.overwrite(K, G.strategy_controls(s, geo, K, st, react=react))
        ev = step(s, c, geo)
        saves += int((ev.caught & ~done).sum())
        goals += int(((ev.goal == 0) & ~done).sum())
        done |= ev.caught | (ev.goal >= 0) | (ev.out > 0)
        c = Controls.idle(B, 2)
    return saves, goals


def test_bisector_and_narrow_save_more_than_line_from_the_box_edge():
    # 300 seeded shots from x = 36 (the edge of the box), y uniform in [-10, 10]
    wide = lambda rng, B: rng.uniform(-10.0, 10.0, B)
    saves = [save_counts(k, wide)[0] for k in (G.LINE, G.BISECTOR, G.NARROW)]
    assert saves[1] > saves[0] + 30
    assert saves[2] > saves[1] + 15
    # straight shots (from y = 0): coming out (NARROW) beats both
    central = lambda rng, B: np.zeros(B)
    saves = [save_counts(k, central)[0] for k in (G.LINE, G.BISECTOR, G.NARROW)]
    assert saves[2] > max(saves[0], saves[1])
