"""The Gymnasium interface: registered IDs pass Gymnasium's checker, seeding, the
gym env equals env 0 of a VecEnv, team reward, bounds and bad actions."""

import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from gymnasium.utils.env_checker import check_env

import soccer2d
from soccer2d.actions import commands
from soccer2d.gym_env import Soccer2DEnv, decode_commands, raw_bounds, simple_bounds
from soccer2d.observations import TABULAR_SIZE
from soccer2d.registration import ENV_IDS, register_envs

register_envs()
IDS = sorted(ENV_IDS)


def make(env_id, **kw):
    return gymnasium.make(env_id, **kw).unwrapped


@pytest.mark.parametrize("obs", ["simple", "raw", "tabular"])
@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id, obs):
    env = make(env_id, obs=obs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # any checker warning fails the test
        check_env(env)


@pytest.mark.parametrize("action_mode", ["grf", "skills", "commands"])
def test_check_env_minimap_and_action_modes(action_mode):
    env = make("soccer2d/Academy3v1Centralized-v0", obs="minimap", action_mode=action_mode)
    assert env.observation_space == spaces.Box(0, 255, (3, 72, 96, 16), np.uint8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_spaces_single_and_centralized():
    one = make("soccer2d/Academy3v1-v0")
    assert one.action_space == spaces.Discrete(19)
    assert one.observation_space.shape == (115,) and one.observation_space.dtype == np.float32
    cen = make("soccer2d/Academy3v1Centralized-v0")
    assert cen.action_space == spaces.MultiDiscrete([19, 19, 19])
    assert cen.observation_space.shape == (3, 115)
    tab = make("soccer2d/Academy2v1Centralized-v0", obs="tabular", action_mode="skills")
    assert tab.observation_space == spaces.MultiDiscrete([TABULAR_SIZE] * 2)
    n = tab.vec.n_actions
    assert tab.action_space == spaces.MultiDiscrete(np.broadcast_to(n, (2,)))
    assert make("soccer2d/GoalieDrill-v0", obs="tabular").observation_space == \
        spaces.Discrete(TABULAR_SIZE)
    assert make("soccer2d/FullMatch-v0", obs="raw").observation_space.shape == (4 * 22 + 4,)
    assert make("soccer2d/Academy1v1-v0", action_mode="commands").action_space == \
        spaces.Box(-1, 1, (3,), np.float32)
    # The registered players: first attacker / keeper / first passer / kick-off CF.
    assert make("soccer2d/Academy3v1-v0").vec.controlled.tolist() == [0]
    gd = make("soccer2d/GoalieDrill-v0").vec
    assert gd.roster.names[gd.controlled[0]] == "GK"
    assert make("soccer2d/FullMatch-v0").vec.controlled.tolist() == [9]


def test_registration_is_idempotent():
    assert register_envs() == []                       # all already registered above
    assert all(i in gymnasium.registry for i in IDS)
    assert register_envs() == []


def test_make_after_import_soccer2d_in_a_fresh_interpreter():
    code = ("import gymnasium, soccer2d\n"
            "e = gymnasium.make('soccer2d/Academy3v1-v0'); e.reset(seed=0); e.step(0)\n"
            "e = gymnasium.make('soccer2d:soccer2d/Academy3v1Centralized-v0', obs='raw')\n"
            "print(e.observation_space.shape)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(3, 24)"              # 3 agents x (4 * 5 players + 4)


def test_module_prefix_alone_registers():
    code = ("import gymnasium\n"
            "e = gymnasium.make('soccer2d:soccer2d/GoalieDrill-v0'); print(e.action_space)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "Discrete(19)"


def test_kwargs_pass_through_make():
    env = make("soccer2d/Academy3v1-v0", obs="tabular", action_mode="skills", controlled=(1,),
               time_limit=5)
    assert env.vec.obs_name == "tabular" and env.vec.controlled.tolist() == [1]
    env.reset(seed=0)
    ends = [env.step(0)[3] for _ in range(5)]
    assert ends == [False] * 4 + [True]               # truncated at the 5-step time limit


def run(env, seed, n_steps, action_rng):
    """(obs, reward, terminated, truncated) of every step, reset() between episodes."""
    out = []
    obs, _ = env.reset(seed=seed)
    out.append((obs, 0.0, False, False))
    for _ in range(n_steps):
        obs, r, te, tr, _ = env.step(env.action_space.sample() if action_rng is None
                                     else action_rng(env))
        out.append((obs, r, te, tr))
        if te or tr:
            obs, _ = env.reset()
            out.append((obs, 0.0, False, False))
    return out


@pytest.mark.parametrize("env_id", ["soccer2d/GoalieDrill-v0", "soccer2d/Academy3v1Centralized-v0"])
def test_same_seed_same_actions_identical_over_300_steps(env_id):
    envs = [make(env_id), make(env_id)]
    for e in envs:
        e.action_space.seed(5)
    a, b = (run(e, 3, 300, None) for e in envs)
    assert len(a) == len(b) >= 301
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:] == y[1:]
    assert sum(x[2] or x[3] for x in a) >= 1          # crossed at least one episode end
    assert len({x[0].tobytes() for x in a}) > 100      # the state really moved


def test_different_seeds_differ():
    a = run(make("soccer2d/GoalieDrill-v0"), 1, 20, lambda e: 0)
    b = run(make("soccer2d/GoalieDrill-v0"), 2, 20, lambda e: 0)
    assert not np.array_equal(a[0][0], b[0][0])       # random forward placement


def test_reset_seed_makes_np_random_and_equal_starts():
    env = make("soccer2d/GoalieDrill-v0")
    o1, _ = env.reset(seed=9)
    state = env.np_random.bit_generator.state
    o2, _ = env.reset()                                # continues the stream: a new placement
    o3, _ = env.reset(seed=9)
    np.testing.assert_array_equal(o1, o3)
    assert not np.array_equal(o1, o2)
    assert env.np_random.bit_generator.state == state
    ref = np.random.default_rng(9)
    ref.integers(0, 2**63, size=1, dtype=np.uint64)   # the key drawn for the env
    assert env.np_random.bit_generator.state == ref.bit_generator.state


@pytest.mark.parametrize("name, controlled, obs", [
    ("goalie_drill", None, "simple"),
    ("academy_3_vs_1", (0, 1, 2), "raw"),
    ("passing_drill", (0,), "minimap"),
])
def test_gym_env_equals_vecenv_env_0(name, controlled, obs):
    seed = 4
    kw = {} if controlled is None else {"controlled": controlled}
    env = Soccer2DEnv(name, obs=obs, **kw)
    vec = soccer2d.make_vec(name, 3, seed=seed, obs=obs, **kw)   # autoreset on
    rng = np.random.default_rng(0)
    g, _ = env.reset(seed=seed)
    v, _ = vec.reset()
    N = vec.n_agents
    squeeze = (lambda x: x[0, 0]) if N == 1 else (lambda x: x[0])
    np.testing.assert_array_equal(g, squeeze(v))
    episodes = 0
    for t in range(250):
        a = rng.integers(0, 19, size=(3, N))
        g, r, te, tr, info = env.step(a[0, 0] if N == 1 else a[0])
        v, rv, tev, trv, iv = vec.step(a)
        assert (r, te, tr) == (float(rv[0, 0]), bool(tev[0]), bool(trv[0]))
        np.testing.assert_array_equal(info["score"], iv["score"][0] if not (te or tr)
                                      else iv["final_score"][0])
        if te or tr:
            np.testing.assert_array_equal(g, squeeze(iv["final_obs"]))
            g, _ = env.reset()                          # unseeded: continues like autoreset
            episodes += 1
        np.testing.assert_array_equal(g, squeeze(v))
    assert episodes >= 1


def test_goal_pays_the_team_reward_to_the_gym_agent():
    env = make("soccer2d/Academy3v1Centralized-v0")
    env.reset(seed=0)
    s, L = env.vec.state, env.vec.pitch.half_length
    s.pos[0, 3:] = [[0.0, 30.0], [0.0, -30.0]]          # defenders out of the way
    s.ball_owner[0] = -1
    s.ball_pos[0] = [L - 1.0, 0.0]
    s.ball_vel[0] = [20.0, 0.0]
    # x: 51.5 + 20 * 0.1 = 53.5 > 52.5, crossing the right goal line at y = 0,
    # inside the posts (|y| < 3.66): a goal for team 0, +1 for the attackers.
    obs, r, te, tr, info = env.step(np.zeros(3, dtype=np.int64))
    assert (r, te, tr, info["goal"]) == (1.0, True, False, 0)
    assert info["score"].tolist() == [1, 0]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3, dtype=np.int64))


def test_simple_bounds_hand_computed():
    vec = make("soccer2d/Academy1v1-v0").vec
    hi = simple_bounds(vec) / (1 + 1e-6)
    # x: (52.5 + 3) / 52.5; y: (34 + 3) / 52.5; movement: 8.5 m/s * 0.1 s / 52.5
    np.testing.assert_allclose(hi[[0, 1, 44, 45]], [55.5 / 52.5, 37 / 52.5] * 2)
    np.testing.assert_allclose(hi[[22, 23, 66, 87]], 0.85 / 52.5)
    # ball: (52.5 + 3 + 0.5) / 52.5, (34 + 3 + 0.5) / 52.5; 30 m/s * 0.1 s / 52.5
    np.testing.assert_allclose(hi[[88, 89]], [56.0 / 52.5, 37.5 / 52.5])
    np.testing.assert_allclose(hi[91:94], 3.0 / 52.5)
    np.testing.assert_allclose(hi[94:], 1.0)
    np.testing.assert_allclose(raw_bounds(vec)[[0, 1, 6, 12, 13, 14]] / (1 + 1e-6),
                               [55.5, 37.0, 8.5, 56.0, 37.5, 30.0])


@pytest.mark.parametrize("env_id, action_mode", [("soccer2d/FullMatch-v0", "grf"),
                                                 ("soccer2d/Academy2v1Centralized-v0", "commands")])
def test_observations_stay_in_their_space(env_id, action_mode):
    for obs in ("simple", "raw"):
        env = make(env_id, obs=obs, action_mode=action_mode)
        env.action_space.seed(0)
        for x in run(env, 0, 600, None):
            assert x[0] in env.observation_space


def test_decode_commands_hand_computed():
    a = np.array([[-1.0, 0.5, -0.5],     # (a0 + 1) * 3 = 0   -> none, args dropped
                  [-0.5, 0.5, -0.5],     # 1.5 -> dash: power 100 * 0.5, direction 180 * -0.5
                  [-0.1, -0.25, 0.7],    # 2.7 -> turn: moment 180 * -0.25
                  [0.2, -1.0, 1.0],      # 3.6 -> kick: power 50 * (-1 + 1), direction 180
                  [0.4, 0.3, 0.3],       # 4.2 -> catch
                  [1.0, 0.3, 0.3]])      # 6 -> last bin, tackle
    expected = [[commands.NONE, 0, 0], [commands.DASH, 50, -90], [commands.TURN, -45, 0],
                [commands.KICK, 0, 180], [commands.CATCH, 0, 0], [commands.TACKLE, 0, 0]]
    np.testing.assert_allclose(decode_commands(a), expected)


_PASSING = soccer2d.make_vec("passing_drill", 1, seed=0, action_mode="commands")
_PASSING.reset()
_PASSING.step(np.zeros((1, 4, 3)))                      # past kick-off: move is no longer allowed


@settings(max_examples=200, deadline=None)
@given(arrays(np.float32, (1, 4, 3), elements=st.floats(-1, 1, width=32)))
def test_every_point_of_the_command_box_is_a_valid_command(a):
    native = decode_commands(a)
    commands.validate(native, (1, 4), _PASSING.state, _PASSING.geo)   # raises if invalid
    assert set(native[..., 0].ravel().tolist()) <= {0.0, 1.0, 2.0, 3.0, 4.0, 6.0}


def test_commands_mode_dash_follows_the_physics():
    env = make("soccer2d/Academy1v1-v0", action_mode="commands", obs="raw")
    env.reset(seed=0)
    ph = env.vec.physics
    x0 = env.vec.state.pos[0, 0, 0]                   # the CM faces +x
    # [-0.5, 1, 0] decodes to dash(power 100, direction 0): v <- d v + accel dt, x <- x + v dt
    # (defaults d = 0.9, accel dt = 0.6: v = 0.6, 1.14, 1.626, ...; x = 0.06, 0.174, 0.3366, ...).
    v = x = 0.0
    for _ in range(5):
        obs, *_ = env.step(np.array([-0.5, 1.0, 0.0], dtype=np.float32))
        v = ph.player_decay * v + ph.accel * ph.dt
        x += v * ph.dt
        assert obs[0] == pytest.approx(x0 + x, abs=1e-5)   # raw: player 0's x in metres


@pytest.mark.parametrize("action, match", [
    (19, r"\[0, n\) with n = 19"), (-1, r"\[0, n\)"), (np.nan, "finite"), (2.5, "whole"),
    (np.array([1, 2]), r"shape \(\)"),
])
def test_bad_discrete_action_raises_value_error(action, match):
    env = make("soccer2d/Academy3v1-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


@pytest.mark.parametrize("action, match", [
    (np.array([0, 0, 19]), r"n = \[19, 19, 19\]"), (np.array([0, 1]), r"shape \(3,\)"),
    (np.array([0.0, np.nan, 1.0]), "finite"),
])
def test_bad_centralized_action_raises_value_error(action, match):
    env = make("soccer2d/Academy3v1Centralized-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


@pytest.mark.parametrize("action, match", [
    (np.array([0.0, 1.5, 0.0]), r"\[-1, 1\]"), (np.array([0.0, np.nan, 0.0]), "finite"),
    (np.zeros(2), r"shape \(3,\)"),
])
def test_bad_command_action_raises_value_error(action, match):
    env = make("soccer2d/Academy1v1-v0", action_mode="commands")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


def test_bad_constructor_arguments():
    with pytest.raises(TypeError, match="reset"):
        Soccer2DEnv("academy_3_vs_1", seed=0)
    with pytest.raises(ValueError, match="both"):
        Soccer2DEnv("academy_1_vs_1", controlled=(0, 1))
    with pytest.raises(ValueError, match="at least one"):
        Soccer2DEnv("academy_1_vs_1", controlled=())
    with pytest.raises(ValueError, match="render_mode"):
        Soccer2DEnv("academy_1_vs_1", render_mode="human")
    with pytest.raises(ValueError, match="seed"):
        Soccer2DEnv("academy_1_vs_1").reset(seed=-1)
    with pytest.raises(RuntimeError, match="reset"):
        Soccer2DEnv("academy_1_vs_1").step(0)           # before reset: the VecEnv refuses
    with pytest.raises(TypeError, match="integers"):
        e = Soccer2DEnv("academy_1_vs_1")
        e.reset(seed=0)
        e.step(True)


def test_render_rgb_array():
    env = make("soccer2d/Academy3v1-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.step(5)
    assert frame.shape == env.render().shape
    assert make("soccer2d/Academy3v1-v0").render() is None
