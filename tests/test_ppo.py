"""hila.coordination.ppo: PPO (Stable-Baselines3) in the four coordination modes."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import soccer2d
import torch
from hila.coordination import MODES
from hila.coordination.ppo import RECORD_KEYS, train_ppo
from hila.coordination.ppo_config import PAPER_CONSTANTS, ppo_kwargs_for
from hila.coordination.ppo_eval import curve_times, window_means
from hila.coordination.ppo_lockstep import lockstep_rollout, make_env_free_ppo, train_lockstep
from hila.coordination.ppo_team import build_ppo_team
from soccer2d.sb3 import make_sb3_vec

TINY = {"n_steps": 16}          # rollouts of 16 steps: tiny, fast runs
SS = np.random.SeedSequence(0)


@pytest.fixture(autouse=True)
def _one_thread():
    torch.set_num_threads(1)


def _team(mode, scenario="academy_3_vs_1", **kw):
    return build_ppo_team(mode, scenario, seed=SS, n_envs=2, ppo_kwargs=TINY, **kw)


# --- wiring -----------------------------------------------------------------------------

def test_concurrent_has_one_model_per_attacker_on_a_shared_batch_with_the_team_reward():
    team = _team("concurrent")
    assert len(team.models) == 3 and len({id(m) for m in team.models}) == 3
    assert team.drives == [(0,), (1,), (2,)]
    env, = team.train_envs
    assert env.layout == "agents" and env.vec.controlled.tolist() == [0, 1, 2]
    assert env.vec.rewards == "scoring,checkpoints"
    for m in team.models:
        assert m.n_envs == 2 and m.observation_space.shape == (115,) and m.action_space.n == 19
        assert m.learning_rate == PAPER_CONSTANTS["learning_rate"] and m.gamma == 0.993
        assert m.ent_coef == 0.01 and m.clip_range(1.0) == 0.27
    # different networks (own seeds), same shared reward in every buffer
    w = [next(m.policy.parameters()).detach().numpy().copy() for m in team.models]
    assert not np.array_equal(w[0], w[1])
    state = {"obs": env.reset(), "starts": np.ones(env.num_envs, dtype=bool)}
    st = env.vec.state                                        # the CM on the ball 20 m forward:
    st.pos[:, 1], st.ball_pos[:], st.ball_owner[:] = (20.0, 0.0), (20.3, 0.0), 1
    lockstep_rollout(team.models, env, state)                 # the checkpoints are paid
    rewards = [m.rollout_buffer.rewards for m in team.models]
    assert np.any(rewards[0] != 0)
    for r in rewards[1:]:
        np.testing.assert_array_equal(r, rewards[0])
    acts = np.stack([m.rollout_buffer.actions[:, :, 0] for m in team.models])
    assert not np.array_equal(acts[0], acts[1])               # each model acts for its own player


def test_lockstep_with_one_model_is_sb3s_own_learn():
    """N = 1: the lockstep driver does exactly what PPO.learn does (same buffer, same weights)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger

    kw = ppo_kwargs_for(2, TINY)
    env_a = make_sb3_vec("academy_1_vs_1", 2, layout="agents", seed=9, rewards="scoring,checkpoints")
    a = make_env_free_ppo("MlpPolicy", env_a.observation_space, env_a.action_space, 2, seed=9, **kw)
    train_lockstep([a], env_a, rollouts=1)
    env_b = make_sb3_vec("academy_1_vs_1", 2, layout="single", seed=9, rewards="scoring,checkpoints")
    b = PPO("MlpPolicy", env_b, seed=9, device="cpu", **kw)
    b.set_logger(Logger(folder=None, output_formats=[]))
    b.learn(16 * 2)
    for field in ("observations", "actions", "rewards", "values", "log_probs", "advantages"):
        np.testing.assert_array_equal(getattr(a.rollout_buffer, field), getattr(b.rollout_buffer, field))
    for pa, pb in zip(a.policy.parameters(), b.policy.parameters()):
        torch.testing.assert_close(pa, pb, rtol=0, atol=0)
    assert a.num_timesteps == b.num_timesteps == 32


def test_centralized_is_one_model_with_the_joint_action():
    team = _team("centralized")
    m, = team.models
    assert team.drives == [(0, 1, 2)]
    assert m.action_space.nvec.tolist() == [19, 19, 19]
    assert m.observation_space.shape == (3 * 115,) and m.n_envs == 2
    assert team.train_envs[0].vec.rewards == "scoring,checkpoints"


def test_parameter_sharing_is_one_model_over_agents_as_envs_with_the_player_index():
    team = _team("parameter_sharing")
    m, = team.models
    assert m.n_envs == 2 * 3 and m.action_space.n == 19
    assert m.observation_space.shape == (115 + 3,)
    assert m.batch_size == 16 * 6 // 8                           # GRF's 8 minibatches of the rollout
    rows = team.train_envs[0].reset()
    np.testing.assert_array_equal(rows[:, 115:], np.tile(np.eye(3), (2, 1)))


def test_independent_trains_each_attacker_with_bots_really_playing_the_others():
    team = _team("independent_with_bots")
    assert len(team.models) == 3 and team.drives == [(0,), (1,), (2,)]
    for k, (m, env) in enumerate(zip(team.models, team.train_envs)):
        assert env.layout == "single" and env.vec.controlled.tolist() == [k]
        assert set(env.vec.bots.tolist()) == {0, 1, 2, 3, 4} - {k}
        assert m.get_env() is env and m.n_envs == 2
    # The bots act on the other attackers: after one step they are where the bots put them
    # (a bots-only batch from the same seed), not where an idle player would stand.
    env = team.train_envs[0]
    env.seed(4)
    env.reset()
    env.step(np.zeros(2, dtype=np.int64))
    bots = soccer2d.make_vec("academy_3_vs_1", 2, seed=4, controlled=())
    bots.reset()
    bots.step(np.zeros((2, 0), dtype=np.int64))
    idle = soccer2d.make_vec("academy_3_vs_1", 2, seed=4)
    idle.reset()
    idle.step(np.zeros((2, 3), dtype=np.int64))
    others = [1, 2]
    np.testing.assert_array_equal(env.vec.state.pos[:, others], bots.state.pos[:, others])
    assert not np.allclose(env.vec.state.pos[:, others], idle.state.pos[:, others])
    # In evaluation the agents play every attacker together, each model on its own player.
    ev = team.eval_env(2, seed=0)
    assert ev.vec.controlled.tolist() == [0, 1, 2] and set(ev.vec.bots.tolist()) == {3, 4}
    assert ev.vec.rewards == "scoring"
    for j, m in enumerate(team.models):
        m.predict = (lambda obs, deterministic=False, _j=j: (np.full(len(obs), 10 + _j), None))
    np.testing.assert_array_equal(team.act(ev.reset()), [10, 11, 12, 10, 11, 12])


# --- records ----------------------------------------------------------------------------

def _tiny(mode, seed=0, scenario="academy_2_vs_1"):
    return train_ppo(mode, scenario, timesteps=48, seed=seed, n_envs=2, curve_points=5, eval_episodes=3,
                     ppo_kwargs=TINY, env_kwargs={"time_limit": 30})


@pytest.mark.parametrize("mode", MODES)
def test_train_ppo_returns_the_record(mode):
    rec = _tiny(mode)
    assert tuple(rec) == RECORD_KEYS
    assert rec["timesteps"] == 64                            # 48 rounded up to 2 rollouts of 16 x 2
    assert rec["curve_t"] == [13, 26, 38, 51, 64]
    assert len(rec["curve_reward"]) == 5 and all(isinstance(x, float) for x in rec["curve_reward"])
    assert all(math.isnan(x) or x in (-1.0, 0.0, 1.0) or -1 <= x <= 1 for x in rec["curve_reward"])
    # episodes of 30 steps end in the third window on: measured, not NaN
    assert not math.isnan(rec["curve_reward"][-1])
    assert len(rec["eval_returns"]) == 3 and set(rec["eval_returns"]) <= {-1.0, 0.0, 1.0}
    assert rec["obs"] == "simple" and rec["learner"] == "ppo"
    assert rec["train_seconds"] > 0 and rec["timesteps_per_s"] > 0
    if mode == "independent_with_bots":
        assert set(rec["player_curves"]) == {"0", "1"}
        assert all(len(c) == 5 for c in rec["player_curves"].values())
    else:
        assert rec["player_curves"] == {}


@pytest.mark.parametrize("mode", ["concurrent", "independent_with_bots"])
def test_same_seed_same_record(mode):
    def without_clock(rec):        # JSON text: NaN windows compare equal, floats exactly
        return json.dumps({k: v for k, v in rec.items() if k not in ("train_seconds", "timesteps_per_s")},
                          sort_keys=True)

    assert without_clock(_tiny(mode)) == without_clock(_tiny(mode))
    # what the record is made of: the same seed trains the same weights, another seed others
    weights = []
    for s in (0, 0, 1):
        team = build_ppo_team(mode, "academy_2_vs_1", seed=np.random.SeedSequence(s), n_envs=2,
                              ppo_kwargs=TINY)
        team.learn(32)
        weights.append(np.concatenate([p.detach().numpy().ravel() for m in team.models
                                       for p in m.policy.parameters()]))
    np.testing.assert_array_equal(weights[0], weights[1])
    assert not np.array_equal(weights[0], weights[2])


@pytest.mark.parametrize("kwargs, error", [
    ({"mode": "joint"}, ValueError),
    ({"scenario": "academy_9_vs_1"}, ValueError),
    ({"obs": "tabular"}, ValueError),
    ({"timesteps": 0}, ValueError),
    ({"seed": -1}, ValueError),
    ({"n_envs": 1.5}, ValueError),
    ({"ppo_kwargs": {"seed": 3}}, TypeError),
    ({"ppo_kwargs": {"learning_rat": 1e-3}}, KeyError),
    ({"env_kwargs": {"rewards": "scoring"}}, TypeError),
])
def test_bad_arguments_are_refused(kwargs, error):
    args = {"mode": "concurrent", "scenario": "academy_1_vs_1", "timesteps": 32, "seed": 0,
            "n_envs": 2, "ppo_kwargs": TINY, **kwargs}
    with pytest.raises(error):
        train_ppo(args.pop("mode"), args.pop("scenario"), **args)


# --- curves and hyperparameters ---------------------------------------------------------

def test_window_means_by_hand():
    ends = curve_times(100, 4)                               # windows (0,25] (25,50] (50,75] (75,100]
    np.testing.assert_array_equal(ends, [25, 50, 75, 100])
    frames = np.array([10, 25, 26, 90, 100])
    scores = np.array([1.0, -1.0, 0.0, 1.0, 0.0])
    # (1 - 1) / 2 = 0; 0 / 1 = 0; nothing in (50, 75]; (1 + 0) / 2 = 0.5
    np.testing.assert_array_equal(window_means(frames, scores, ends), [0.0, 0.0, np.nan, 0.5])


def test_hyperparameters_are_table1_then_grf_defaults():
    kw = ppo_kwargs_for(8)
    assert {k: kw[k] for k in PAPER_CONSTANTS} == PAPER_CONSTANTS
    assert (kw["n_steps"], kw["n_epochs"], kw["batch_size"]) == (128, 4, 128)
    assert (kw["gae_lambda"], kw["vf_coef"], kw["max_grad_norm"], kw["clip_range_vf"]) == (0.95, 0.5, 0.5, 0.27)
    assert ppo_kwargs_for(24)["batch_size"] == 384
    assert ppo_kwargs_for(8, {"batch_size": 64, "learning_rate": 1e-3})["batch_size"] == 64
