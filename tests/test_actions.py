"""The GRF action set and the basic commands, one rule at a time."""

import numpy as np
import pytest

from soccer2d.actions import commands, grf
from soccer2d.config import PhysicsConfig, PitchConfig
from soccer2d.physics import Geometry, step
from soccer2d.state import GOALKEEPER, MIDFIELDER, Roster, WorldState


def setup(positions, teams, roles=None):
    P = len(positions)
    roster = Roster(team=np.array(teams), role=np.array(roles or [MIDFIELDER] * P),
                    home=np.array(positions, float), names=tuple(str(i) for i in range(P)))
    geo = Geometry(roster, PitchConfig(), PhysicsConfig(noise=False))
    s = WorldState.zeros(1, P)
    s.pos[0] = positions
    s.ball_pos[0] = [0.0, 30.0]
    return s, geo


def test_grf_names_and_count():
    assert grf.N_ACTIONS == 19
    assert grf.ACTION_NAMES[0] == "idle" and grf.ACTION_NAMES[12] == "shot"
    assert grf.ACTION_NAMES[18] == "release_dribble"
    # directions are unit vectors; "top" is +y, "left" is -x
    np.testing.assert_allclose(np.linalg.norm(grf.DIRECTIONS[1:9], axis=1), 1.0)
    np.testing.assert_allclose(grf.DIRECTIONS[3], [0, 1])
    np.testing.assert_allclose(grf.DIRECTIONS[1], [-1, 0])


def test_direction_is_sticky_until_released():
    s, geo = setup([(0.0, 0.0)], [0])
    players = np.array([0])
    c = grf.grf_controls(s, geo, players, np.array([[5]]))   # right
    np.testing.assert_allclose(c.move[0, 0], [1, 0])
    c = grf.grf_controls(s, geo, players, np.array([[0]]))   # idle keeps running right
    np.testing.assert_allclose(c.move[0, 0], [1, 0])
    c = grf.grf_controls(s, geo, players, np.array([[14]]))  # release_direction
    np.testing.assert_allclose(c.move[0, 0], [0, 0])


def test_sprint_and_dribble_are_sticky():
    s, geo = setup([(0.0, 0.0)], [0])
    p = np.array([0])
    c = grf.grf_controls(s, geo, p, np.array([[grf.SPRINT]]))
    step(s, c, geo)
    c = grf.grf_controls(s, geo, p, np.array([[grf.IDLE]]))
    assert c.sprint[0, 0]
    c = grf.grf_controls(s, geo, p, np.array([[grf.RELEASE_SPRINT]]))
    assert not c.sprint[0, 0]
    step(s, c, geo)
    c = grf.grf_controls(s, geo, p, np.array([[grf.DRIBBLE]]))
    step(s, c, geo)
    assert grf.grf_controls(s, geo, p, np.array([[grf.IDLE]])).dribble[0, 0]
    assert not grf.grf_controls(s, geo, p, np.array([[grf.RELEASE_DRIBBLE]])).dribble[0, 0]


def test_short_pass_goes_to_aligned_teammate_at_ballistic_speed():
    # passer at the origin running right; mates at (15, 0) (aligned) and (0, 15) (not)
    s, geo = setup([(0.0, 0.0), (15.0, 0.0), (0.0, 15.0)], [0, 0, 0])
    s.ball_owner[0] = 0
    p = np.array([0])
    grf.grf_controls(s, geo, p, np.array([[5]]))            # run right
    c = grf.grf_controls(s, geo, p, np.array([[grf.SHORT_PASS]]))
    assert c.kick[0, 0] and not c.kick_loft[0, 0]
    kv = c.kick_vel[0, 0]
    # aim at the receiver (standing, so no lead): direction +x; speed from the
    # ballistics formula v = D (1 - 0.95) / 0.1 + 3 = 15 * 0.5 + 3 = 10.5 m/s
    np.testing.assert_allclose(kv, [10.5, 0.0])


def test_high_pass_is_lofted_and_shot_aims_inside_far_post():
    s, geo = setup([(30.0, 0.0), (50.0, 2.0)], [0, 1], roles=[MIDFIELDER, GOALKEEPER])
    s.ball_owner[0] = 0
    p = np.array([0])
    c = grf.grf_controls(s, geo, p, np.array([[grf.HIGH_PASS]]))
    assert c.kick_loft[0, 0]
    c = grf.grf_controls(s, geo, p, np.array([[grf.SHOT]]))
    # keeper above the shooter (y = 2 > 0) -> aim at y = -(3.66 - 0.6) = -3.06 on x = 52.5
    d = np.array([52.5 - 30.0, -3.06])
    np.testing.assert_allclose(c.kick_vel[0, 0], d / np.linalg.norm(d) * 30.0)


def test_sliding_sets_tackle_and_keepers_always_catch():
    s, geo = setup([(0.0, 0.0), (40.0, 0.0)], [0, 1], roles=[MIDFIELDER, GOALKEEPER])
    c = grf.grf_controls(s, geo, np.array([0, 1]), np.array([[grf.SLIDING, 0]]))
    assert c.tackle[0, 0] and not c.tackle[0, 1]
    assert c.catch[0, 1] and not c.catch[0, 0]


def test_dash_relative_to_body_and_turn():
    s, geo = setup([(0.0, 0.0)], [0])
    s.facing[0, 0] = [0.0, 1.0]                                # facing +y
    p = np.array([0])
    a = commands.validate(np.array([[[commands.DASH, 50.0, -90.0]]]), (1, 1), s, geo)
    c = commands.command_controls(s, geo, p, a)
    # body +y rotated by -90 degrees = +x, at half power
    np.testing.assert_allclose(c.move[0, 0], [0.5, 0.0], atol=1e-12)
    a = commands.validate(np.array([[[commands.TURN, 90.0, 0.0]]]), (1, 1), s, geo)
    c = commands.command_controls(s, geo, p, a)
    np.testing.assert_allclose(c.face[0, 0], [-1.0, 0.0], atol=1e-12)


def test_kick_command_power_and_direction():
    s, geo = setup([(0.0, 0.0)], [0])
    s.ball_owner[0] = 0
    a = commands.validate(np.array([[[commands.KICK, 50.0, 90.0]]]), (1, 1), s, geo)
    c = commands.command_controls(s, geo, np.array([0]), a)
    # facing +x rotated 90 degrees = +y; power 50 -> 0.5 * 30 = 15 m/s
    np.testing.assert_allclose(c.kick_vel[0, 0], [0.0, 15.0], atol=1e-12)
    assert c.kick[0, 0]


def test_move_only_before_kickoff():
    s, geo = setup([(0.0, 0.0)], [0])
    a = commands.validate(np.array([[[commands.MOVE, -10.0, 5.0]]]), (1, 1), s, geo)
    commands.command_controls(s, geo, np.array([0]), a)
    np.testing.assert_allclose(s.pos[0, 0], [-10.0, 5.0])
    s.step[0] = 3
    with pytest.raises(ValueError, match="before kick-off"):
        commands.validate(np.array([[[commands.MOVE, 0.0, 0.0]]]), (1, 1), s, geo)


@pytest.mark.parametrize("cmd, msg", [
    ([commands.DASH, 150.0, 0.0], "dash: argument 1"),
    ([commands.DASH, 50.0, 200.0], "dash: argument 2"),
    ([commands.KICK, -10.0, 0.0], "kick: argument 1"),
    ([commands.TURN, 10.0, 5.0], "turn: argument 2"),
    ([7.0, 0.0, 0.0], "codes"),
    ([1.5, 0.0, 0.0], "codes"),
    ([commands.DASH, np.nan, 0.0], "finite"),
    ([commands.MOVE, 80.0, 0.0], "move"),
])
def test_bad_commands_raise_naming_the_rule(cmd, msg):
    s, geo = setup([(0.0, 0.0)], [0])
    with pytest.raises(ValueError, match=msg):
        commands.validate(np.array([[cmd]]), (1, 1), s, geo)


def test_commands_shape_checked():
    s, geo = setup([(0.0, 0.0)], [0])
    with pytest.raises(ValueError, match="shape"):
        commands.validate(np.zeros((1, 1, 2)), (1, 1), s, geo)
