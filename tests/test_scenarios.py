"""Scenario layouts, random placement and the full match's restarts."""

import numpy as np
import pytest

import soccer2d
from soccer2d import restarts
from soccer2d.physics import OUT_GOAL_LINE, OUT_TOUCHLINE, Events
from soccer2d.scenarios import SCENARIOS, get_scenario
from soccer2d.state import GOALKEEPER


@pytest.mark.parametrize("name, attackers", [("academy_1_vs_1", ["CM"]),
                                             ("academy_2_vs_1", ["LM", "RM"]),
                                             ("academy_3_vs_1", ["LM", "CM", "RM"])])
def test_academy_layout_as_figure_1(name, attackers):
    scen = get_scenario(name)
    names = [p.name for p in scen.players]
    assert names == attackers + ["CB", "GK"]
    assert [scen.players[i].name for i in scen.controlled] == attackers
    # attackers start around the centre, ball at the centre; CB and GK in front of the right goal
    for p in scen.players[:len(attackers)]:
        assert p.team == 0 and abs(p.x) <= 2.0
    assert scen.players[-1].role == GOALKEEPER and scen.players[-1].x > 50
    env = soccer2d.make_vec(name, 1, seed=0)
    env.reset()
    assert np.linalg.norm(env.state.ball_pos[0]) <= 0.5 + 1e-9
    if "LM" in attackers:
        lm, rm = names.index("LM"), names.index("RM")
        assert env.state.pos[0, lm, 1] > 0 > env.state.pos[0, rm, 1]  # left is +y


def test_goalie_drill_random_forwards_and_keeper_home():
    env = soccer2d.make_vec("goalie_drill", 200, seed=0, n_forwards=2)
    env.reset()
    s, L = env.state, env.pitch.half_length
    f = s.pos[:, :2]
    assert np.all((f[..., 0] >= L - 35) & (f[..., 0] <= L - 14))
    assert np.all(np.abs(f[..., 1]) <= 20)
    assert f[:, 0, 1].std() > 5          # really random, not one spot
    np.testing.assert_allclose(s.pos[:, 2], [[51.5, 0.0]] * 200)
    # the ball is with one of the forwards, both get it sometimes
    assert set(np.unique(s.ball_owner)) == {0, 1}
    assert env.controlled.tolist() == [2]


def test_every_scenario_describes_itself():
    for name in SCENARIOS:
        text = get_scenario(name).describe()
        assert name in text and "agent" in text or name == "full_match"


def _events(B, **kw):
    base = dict(goal=np.full(B, -1), out=np.zeros(B, dtype=np.int64), out_team=np.full(B, -1),
                caught=np.zeros(B, bool), kicker=np.full(B, -1), winner=np.full(B, -1),
                prev_touch=np.full(B, -1))
    base.update({k: np.asarray(v) for k, v in kw.items()})
    return Events(**base)


def test_throw_in_goes_to_the_other_team_nearest_player():
    env = soccer2d.make_vec("full_match", 1, seed=0, controlled=())
    env.reset()
    s = env.state
    s.ball_pos[0] = [10.0, 34.0]
    s.ball_owner[0] = -1
    restarts.apply(s, _events(1, out=[OUT_TOUCHLINE], out_team=[0]), env.geo)
    taker = s.ball_owner[0]
    assert env.geo.team[taker] == 1 and env.roster.role[taker] != GOALKEEPER
    np.testing.assert_allclose(s.ball_pos[0], [10.0, 33.5])
    np.testing.assert_allclose(s.pos[0, taker], [10.0, 33.5])


def test_goal_kick_and_corner():
    env = soccer2d.make_vec("full_match", 2, seed=0, controlled=())
    env.reset()
    s = env.state
    s.ball_pos[:] = [[52.5, 20.0], [52.5, -20.0]]
    # env 0: team 0 (attacking the right goal) last touched -> goal kick for team 1's keeper
    # env 1: team 1 (defending it) last touched -> corner for team 0
    restarts.apply(s, _events(2, out=[OUT_GOAL_LINE, OUT_GOAL_LINE], out_team=[0, 1]), env.geo)
    gk1 = [i for i in range(22) if env.geo.team[i] == 1 and env.roster.role[i] == GOALKEEPER][0]
    assert s.ball_owner[0] == gk1
    np.testing.assert_allclose(s.ball_pos[0], [47.0, 0.0])
    assert env.geo.team[s.ball_owner[1]] == 0
    np.testing.assert_allclose(s.ball_pos[1], [52.0, -33.5])


def test_kickoff_after_goal_to_conceding_team():
    env = soccer2d.make_vec("full_match", 1, seed=0, controlled=())
    env.reset()
    s = env.state
    s.pos[0] += 3.0
    restarts.apply(s, _events(1, goal=[0]), env.geo)
    taker = s.ball_owner[0]
    assert env.geo.team[taker] == 1
    np.testing.assert_allclose(s.ball_pos[0], [0.0, 0.0])
    others = np.arange(22) != taker
    np.testing.assert_allclose(s.pos[0, others], env.roster.home[others])


def test_drills_end_when_ball_goes_out():
    env = soccer2d.make_vec("academy_1_vs_1", 1, seed=0)
    env.reset()
    # run straight up to the touchline with the ball
    for _ in range(200):
        obs, r, te, tr, info = env.step(np.array([[3]]))
        if te[0]:
            break
    assert te[0] and info["out"][0] == OUT_TOUCHLINE and r[0, 0] == 0.0


def test_academy_rule_ends_on_possession_change():
    hits = 0
    env = soccer2d.make_vec("academy_1_vs_1", 16, seed=0, academy_rule=True)
    env.reset()
    for _ in range(300):
        obs, r, te, tr, info = env.step(np.zeros((16, 1), dtype=int))  # idle: the CB wins the ball
        hits += int(te.sum())
    assert hits > 0
    env2 = soccer2d.make_vec("academy_1_vs_1", 16, seed=0)
    env2.reset()
    t2 = 0
    for _ in range(300):
        obs, r, te, tr, info = env2.step(np.zeros((16, 1), dtype=int))
        t2 += int(te.sum())
    assert hits > t2


def test_academy_rule_free_kickoff_ball_won_by_defence_ends_episode():
    # 2 v 1 starts with a free ball nobody has touched; it belongs to the attackers
    env = soccer2d.make_vec("academy_2_vs_1", 1, seed=0, academy_rule=True, autoreset=False)
    env.reset()
    cb = env.roster.names.index("CB")
    s = env.state
    s.pos[0, cb] = s.ball_pos[0] + [0.3, 0.0]   # the CB stands on the ball
    s.pos[0, :2] = [[-20.0, 10.0], [-20.0, -10.0]]
    obs, r, te, tr, info = env.step(np.zeros((1, 2), dtype=int))
    assert env.state.ball_owner[0] == cb and te[0]
