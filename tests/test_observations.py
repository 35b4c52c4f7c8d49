"""Observation layouts checked against hand-computed values."""

import numpy as np

import soccer2d
from soccer2d import observations as O
from soccer2d.config import PhysicsConfig, PitchConfig
from soccer2d.physics import Geometry
from soccer2d.state import DEFENDER, GOALKEEPER, MIDFIELDER, Roster, WorldState


def setup():
    # team 0: two mids; team 1: a defender and a keeper
    roster = Roster(team=np.array([0, 0, 1, 1]), role=np.array([MIDFIELDER, MIDFIELDER, DEFENDER, GOALKEEPER]),
                    home=np.zeros((4, 2)), names=("a", "b", "c", "d"))
    geo = Geometry(roster, PitchConfig(), PhysicsConfig())
    s = WorldState.zeros(1, 4)
    s.pos[0] = [[10.5, 5.25], [0.0, -10.0], [21.0, 0.0], [50.0, 1.0]]
    s.vel[0] = [[1.0, 0.0], [0.0, 0.0], [-2.0, 0.0], [0.0, 0.0]]
    s.ball_pos[0] = [11.0, 5.25]
    s.ball_owner[0] = 0
    return s, geo


def test_raw_layout():
    s, geo = setup()
    r = O.raw(s)
    assert r.shape == (1, 4 * 4 + 4) and r.dtype == np.float32
    np.testing.assert_allclose(r[0, :8], s.pos[0].ravel())
    np.testing.assert_allclose(r[0, 8:16], s.vel[0].ravel())
    np.testing.assert_allclose(r[0, 16:18], [11.0, 5.25])


def test_simple115_layout_left_agent():
    s, geo = setup()
    o = O.SimpleLayout(geo, np.array([0]))(s)[0, 0]
    assert o.shape == (115,)
    # positions / 52.5: player a (10.5, 5.25) -> (0.2, 0.1)
    np.testing.assert_allclose(o[0:2], [0.2, 0.1], rtol=1e-6)
    # movement per step: v * dt / 52.5 = 1 * 0.1 / 52.5
    np.testing.assert_allclose(o[22], 0.1 / 52.5, rtol=1e-6)
    # opponents start at 44: defender (21, 0) -> (0.4, 0)
    np.testing.assert_allclose(o[44:46], [0.4, 0.0], atol=1e-7)
    # ball (11, 5.25, 0) / 52.5; ownership one-hot: own team
    np.testing.assert_allclose(o[88:91], [11 / 52.5, 0.1, 0.0], rtol=1e-6)
    np.testing.assert_array_equal(o[94:97], [0, 1, 0])
    # active player one-hot (slot 0) and game mode normal
    assert o[97] == 1 and o[98:108].sum() == 0 and o[108] == 1


def test_simple115_right_agent_sees_mirrored_world():
    s, geo = setup()
    o = O.SimpleLayout(geo, np.array([2]))(s)[0, 0]
    # the defender is first of his own team: (21, 0) rotated 180 degrees -> (-0.4, 0)
    np.testing.assert_allclose(o[0:2], [-0.4, 0.0], atol=1e-7)
    # opponents (team 0) at 44: player a mirrored (-0.2, -0.1)
    np.testing.assert_allclose(o[44:46], [-0.2, -0.1], rtol=1e-6)
    np.testing.assert_array_equal(o[94:97], [0, 0, 1])


def test_tabular_encoding_by_hand():
    s, geo = setup()
    idx = O.tabular(s, geo, np.array([0, 1]))[0]
    # agent a at (10.5, 5.25): x-zone 1 (0-15), y-zone 3 (3.66-10), possession 0 (self),
    # nearest outfield opponent: defender at distance 11.7 > 10 -> pressure 0, ball dir 0 (own)
    expect_a = (((1 * 5 + 3) * 4 + 0) * 4 + 0) * 9 + 0
    # agent b at (0, -10): x-zone 1 (0 <= x < 15), y-zone 1 (-10 is the edge: -10..-3.66),
    # possession 1 (teammate); defender at distance sqrt(21^2 + 10^2) > 10 -> 0;
    # ball at (11, 5.25) - (0, -10) = (11, 15.25): angle 54 deg -> sector 1 (45 deg) + 1 = 2
    expect_b = (((1 * 5 + 1) * 4 + 1) * 4 + 0) * 9 + 2
    assert idx.tolist() == [expect_a, expect_b]
    assert 0 <= idx.min() and idx.max() < O.TABULAR_SIZE


def test_tabular_pressure_bins():
    s, geo = setup()
    s.pos[0, 2] = [13.5, 5.25]   # defender 3 m straight ahead of a -> close ahead
    assert O.tabular(s, geo, np.array([0]))[0, 0] // 9 % 4 == 1
    s.pos[0, 2] = [17.5, 5.25]   # 7 m ahead -> far ahead
    assert O.tabular(s, geo, np.array([0]))[0, 0] // 9 % 4 == 2
    s.pos[0, 2] = [4.5, 5.25]    # 6 m behind -> elsewhere
    assert O.tabular(s, geo, np.array([0]))[0, 0] // 9 % 4 == 3


def test_minimap_planes():
    s, geo = setup()
    f = O.minimap_frame(s, geo, np.array([0]))[0, 0]
    assert f.shape == (72, 96, 4) and f.dtype == np.uint8
    # two own players, two opponents, one ball, one active (cells may not coincide here)
    assert (f[..., 0] == 255).sum() == 2 and (f[..., 1] == 255).sum() == 2
    assert (f[..., 2] == 255).sum() == 1 and (f[..., 3] == 255).sum() == 1
    # player a at (10.5, 5.25): col = (10.5 + 52.5) / 105 * 96 = 57.6 -> 57;
    # row = (34 - 5.25) / 68 * 72 = 30.44 -> 30
    assert f[30, 57, 0] == 255 and f[30, 57, 3] == 255


def test_minimap_stacks_four_frames_oldest_first():
    env = soccer2d.make_vec("academy_1_vs_1", 1, seed=0, obs="minimap")
    o0, _ = env.reset()
    assert o0.shape == (1, 1, 72, 96, 16)
    # at reset the first frame is repeated
    for k in range(1, 4):
        np.testing.assert_array_equal(o0[..., 4 * k:4 * k + 4], o0[..., 0:4])
    o1, *_ = env.step(np.full((1, 1), 5))
    np.testing.assert_array_equal(o1[..., 0:12], o0[..., 4:16])


def test_obs_shapes_through_env():
    for name, shape in [("raw", (3, 24)), ("simple", (3, 115)), ("tabular", (3,))]:
        env = soccer2d.make_vec("academy_3_vs_1", 2, seed=0, obs=name)
        o, _ = env.reset()
        assert o.shape == (2,) + shape
        assert env.obs_shape == shape[1:]
