"""The PettingZoo interface: PettingZoo's API and seed tests, a determinism test
that compares every agent at every step, agreement with the Gymnasium env and
the VecEnv, names, episode end and bad input."""

import numpy as np
import pytest
from gymnasium import spaces
from pettingzoo.test import parallel_api_test, parallel_seed_test

import soccer2d
from soccer2d.gym_env import Soccer2DEnv
from soccer2d.observations import TABULAR_SIZE, raw
from soccer2d.pettingzoo_env import parallel_env

DRILLS = ["academy_1_vs_1", "academy_2_vs_1", "academy_3_vs_1", "goalie_drill", "passing_drill"]


@pytest.mark.parametrize("name", DRILLS)
def test_parallel_api_test(name):
    parallel_api_test(soccer2d.parallel_env(name), num_cycles=1000)


@pytest.mark.parametrize("obs, action_mode", [("raw", "commands"), ("tabular", "skills"),
                                              ("minimap", "grf")])
def test_parallel_api_test_obs_and_action_modes(obs, action_mode):
    env = parallel_env("academy_1_vs_1", controlled=(0, 1, 2), obs=obs, action_mode=action_mode,
                       time_limit=60)
    parallel_api_test(env, num_cycles=100)


def test_parallel_api_test_full_match_both_teams():
    env = parallel_env("full_match", controlled=tuple(range(22)), length_steps=300)
    parallel_api_test(env, num_cycles=1000)


@pytest.mark.parametrize("name", ["academy_3_vs_1", "goalie_drill"])
def test_parallel_seed_test(name):
    parallel_seed_test(lambda: parallel_env(name))


def play(env, seed, n_steps):
    """Every step's (obs, rewards, terminations, truncations) dicts; reset() between episodes."""
    for i, a in enumerate(env.possible_agents):
        env.action_space(a).seed(100 + i)
    out = []
    obs, _ = env.reset(seed=seed)
    out.append(obs)
    for _ in range(n_steps):
        if not env.agents:
            obs, _ = env.reset()
            out.append(obs)
            continue
        step = env.step({a: env.action_space(a).sample() for a in env.agents})
        out.append(step[:4])
    return out


@pytest.mark.parametrize("name", ["goalie_drill", "passing_drill", "academy_3_vs_1"])
def test_same_seed_identical_for_every_agent_over_300_steps(name):
    a, b = play(parallel_env(name), 2, 300), play(parallel_env(name), 2, 300)
    agents = parallel_env(name).possible_agents
    assert len(a) == len(b) == 301
    compared = 0
    for x, y in zip(a, b):
        x = x if isinstance(x, tuple) else (x,)
        y = y if isinstance(y, tuple) else (y,)
        assert len(x) == len(y)
        for dx, dy in zip(x, y):
            assert sorted(dx) == sorted(dy) == sorted(agents)   # every agent, every dict
            for agent in agents:
                np.testing.assert_array_equal(dx[agent], dy[agent])
                compared += 1
    assert compared >= 300 * len(agents)
    ends = sum(1 for x in a if isinstance(x, tuple) and all(x[2].values()) or
               isinstance(x, tuple) and all(x[3].values()))
    assert ends >= 1                                   # episodes ended and restarted
    first = agents[0]
    assert len({x[0][first].tobytes() if isinstance(x, tuple) else x[first].tobytes()
                for x in a}) > 100                     # observations really changed


def test_different_seeds_differ():
    a, b = play(parallel_env("goalie_drill"), 1, 5), play(parallel_env("goalie_drill"), 2, 5)
    assert not np.array_equal(a[0]["right_0"], b[0]["right_0"])


def test_equals_centralized_gym_env_and_vecenv_env_0():
    seed, N = 6, 3
    pz = parallel_env("academy_3_vs_1")
    gym = Soccer2DEnv("academy_3_vs_1", controlled=(0, 1, 2))
    vec = soccer2d.make_vec("academy_3_vs_1", 1, seed=seed, autoreset=False)
    o, _ = pz.reset(seed=seed)
    g, _ = gym.reset(seed=seed)
    v, _ = vec.reset()
    rng = np.random.default_rng(1)
    steps = 0
    while pz.agents:
        a = rng.integers(0, 19, size=(1, N))
        o, r, te, tr, _ = pz.step(dict(zip(pz.agents, a[0])))
        g, rg, teg, trg, _ = gym.step(a[0])
        v, rv, tev, trv, _ = vec.step(a)
        steps += 1
        for i, agent in enumerate(pz.possible_agents):
            np.testing.assert_array_equal(o[agent], g[i])
            np.testing.assert_array_equal(o[agent], v[0, i])
            assert r[agent] == rg == float(rv[0, i])
            assert (te[agent], tr[agent]) == (teg, trg) == (bool(tev[0]), bool(trv[0]))
    assert steps >= 1 and pz.agents == []


def test_agent_names_unique_stable_and_spaces_cached():
    env = parallel_env("full_match", controlled=tuple(range(22)))
    assert env.possible_agents == [f"left_{k}" for k in range(11)] + [f"right_{k}" for k in range(11)]
    assert parallel_env("academy_3_vs_1", controlled=(2,)).possible_agents == ["left_2"]
    assert parallel_env("goalie_drill").possible_agents == ["right_0"]
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_space(a)
        assert env.action_space(a) is env.action_space(a)
    assert env.action_space("left_0") == spaces.Discrete(19)
    assert env.observation_space("right_3").shape == (115,)
    tab = parallel_env("passing_drill", obs="tabular", action_mode="skills")
    assert tab.observation_space("left_0") == spaces.Discrete(TABULAR_SIZE)
    obs, infos = tab.reset(seed=0)
    assert isinstance(obs["left_1"], np.int64) and obs["left_1"] in tab.observation_space("left_1")
    assert infos["left_1"]["player"] == 1 and infos["left_1"]["label"] == "P2"
    with pytest.raises(KeyError, match="left_0"):
        env.action_space("nobody")


def test_agents_end_together_then_step_needs_reset():
    env = parallel_env("academy_2_vs_1", time_limit=3)
    env.reset(seed=0)
    assert env.agents == ["left_0", "left_1"]
    for t in range(3):
        assert env.agents == ["left_0", "left_1"]
        _, _, te, tr, _ = env.step({"left_0": 0, "left_1": 0})
    assert tr == {"left_0": True, "left_1": True} and not any(te.values())
    assert env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    env.reset()
    assert env.agents == ["left_0", "left_1"]


def test_goal_rewards_each_attacker():
    env = parallel_env("academy_2_vs_1")
    env.reset(seed=0)
    s, L = env.vec.state, env.vec.pitch.half_length
    s.pos[0, 2:] = [[0.0, 30.0], [0.0, -30.0]]          # CB and GK out of the way
    s.ball_owner[0] = -1
    s.ball_pos[0] = [L - 1.0, 1.0]
    s.ball_vel[0] = [20.0, 0.0]
    # 51.5 + 20 * 0.1 = 53.5 > 52.5 at y = 1 (< 3.66, inside the posts): team 0 scores.
    _, r, te, _, infos = env.step({"left_0": 0, "left_1": 0})
    assert r == {"left_0": 1.0, "left_1": 1.0} and all(te.values())
    assert infos["left_0"]["goal"] == 0 and env.agents == []


def test_bad_actions_raise():
    env = parallel_env("academy_3_vs_1")
    env.reset(seed=0)
    good = {a: 0 for a in env.agents}
    with pytest.raises(KeyError, match="missing"):
        env.step({"left_0": 0})
    with pytest.raises(KeyError, match="unknown"):
        env.step({**good, "right_9": 0})
    with pytest.raises(ValueError, match=r"left_1 must be in \[0, n\) with n = 19"):
        env.step({**good, "left_1": 19})
    with pytest.raises(ValueError, match="finite"):
        env.step({**good, "left_2": np.nan})
    with pytest.raises(ValueError, match=r"shape \(\)"):
        env.step({**good, "left_2": [1, 2]})
    cmd = parallel_env("academy_1_vs_1", action_mode="commands")
    cmd.reset(seed=0)
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        cmd.step({"left_0": np.array([0.0, 2.0, 0.0])})
    with pytest.raises(TypeError, match="reset"):
        parallel_env("academy_1_vs_1", seed=1)


def test_state_is_the_raw_world_vector_and_render():
    env = parallel_env("academy_3_vs_1", render_mode="rgb_array")
    env.reset(seed=0)
    env.step({a: 5 for a in env.agents})
    st = env.state()
    np.testing.assert_array_equal(st, raw(env.vec.state)[0])
    assert st in env.state_space and st.shape == (4 * 5 + 4,)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert parallel_env("academy_3_vs_1").render() is None
