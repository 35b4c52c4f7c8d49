"""Tests for the coordination modes (hila.coordination) over soccer2d."""

import numpy as np
import pytest
import soccer2d
from hypothesis import given
from hypothesis import strategies as st

from hila.coordination import (
    CentralizedTeam,
    ConcurrentTeam,
    SharedTeam,
    build,
    central_state,
    central_state_count,
    combine,
    distinct_rounds,
    evaluate,
    focus_player,
    successor_obs,
    train,
    train_independent,
)
from hila.learners import JointActionQLearner, QLearner, SarsaLearner
from hila.schedules import linear

S = 3600  # soccer2d tabular states: 5 x-zones * 5 y-zones * 4 possession * 4 pressure * 9 ball dirs


def tab(x=0, y=2, poss=3, press=0, bdir=1):
    """A tabular state from its five digits (soccer2d.observations.tabular's mixed radix)."""
    return (((x * 5 + y) * 4 + poss) * 4 + press) * 9 + bdir


# --- wiring -----------------------------------------------------------------------


def test_centralized_is_one_joint_learner_over_all_players():
    team = build("centralized", "academy_2_vs_1", seed=0)
    assert isinstance(team, CentralizedTeam) and len(team.learners) == 1
    (learner,) = team.learners
    assert isinstance(learner, JointActionQLearner)
    assert learner.action_sizes == (19, 19)
    assert learner.Q.shape == (2 * S, 19 ** 2)  # focus player (2) x its state; 19^N joint actions
    assert team.controlled == (0, 1) and team.drives == ((0, 1),)
    a = team.act(np.array([[tab(), tab(y=1)]] * 5))
    assert a.shape == (5, 2) and a.dtype == np.int64 and 0 <= a.min() and a.max() < 19
    # sizes of the centralized state for 3 attackers, without allocating the 3v1 table
    assert central_state_count(3, "focus") == 3 * S and central_state_count(3, "first") == S


def test_concurrent_is_one_learner_per_player():
    team = build("concurrent", "academy_3_vs_1", seed=0)
    assert isinstance(team, ConcurrentTeam) and len(team.learners) == 3
    assert all(isinstance(l, QLearner) and l.Q.shape == (S, 19) for l in team.learners)
    assert len({id(l) for l in team.learners}) == 3 and len({id(l.rng) for l in team.learners}) == 3
    assert team.drives == ((0,), (1,), (2,))
    assert [team.learner_of(p) for p in (0, 1, 2)] == list(team.learners)
    with pytest.raises(KeyError, match="not driven"):
        team.learner_of(3)  # the centre-back is a bot


def test_parameter_sharing_one_table_gets_n_transitions_per_env_step():
    team = build("parameter_sharing", "academy_3_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.0)
    assert isinstance(team, SharedTeam) and len(team.learners) == 1 and team.drives == ((0, 1, 2),)
    (learner,) = team.learners
    B, N = 4, 3
    obs = np.arange(B * N, dtype=np.int64).reshape(B, N) * 7  # 12 distinct states
    actions = np.full((B, N), 5)
    rewards = np.ones((B, N), dtype=np.float32)
    next_obs = np.full((B, N), S - 1)
    team.update(obs, actions, rewards, next_obs, np.zeros(B, dtype=bool))
    # every one of the B * N = 12 (state, action) pairs: Q = 0 + 0.5 * (1 + 0.9 * 0 - 0) = 0.5
    assert learner.n_updates == 1  # one batched update per env step
    assert np.count_nonzero(learner.Q) == B * N
    np.testing.assert_array_equal(learner.Q[obs.ravel(), 5], 0.5)
    # acting: each player on its own observation, shape (B, N)
    learner.Q[7, 2] = 9.0
    assert team.act(obs, explore=False)[0, 1] == 2


def test_parameter_sharing_with_agent_index_tells_players_apart():
    team = build("parameter_sharing", "academy_2_vs_1", seed=0, append_agent_index=True,
                 alpha=1.0, gamma=0.0, epsilon=0.0)
    (learner,) = team.learners
    assert learner.Q.shape == (2 * S, 19)
    obs = np.array([[10, 10]])  # both players see the same state 10
    team.update(obs, np.array([[3, 4]]), np.ones((1, 2)), obs, np.array([True]))
    # player 0 -> row 0 * 3600 + 10, player 1 -> row 1 * 3600 + 10 = 3610
    assert learner.Q[10, 3] == 1.0 and learner.Q[3610, 4] == 1.0 and np.count_nonzero(learner.Q) == 2


def test_independent_trains_each_player_with_bots_then_evaluates_together(monkeypatch):
    made = []
    real_make_vec = soccer2d.make_vec

    def spy(*args, **kwargs):
        env = real_make_vec(*args, **kwargs)
        made.append(env)
        return env

    monkeypatch.setattr(soccer2d, "make_vec", spy)
    teams, histories = train_independent("academy_2_vs_1", (0, 1), 3, seed=0, num_envs=4)
    assert len(made) == 2 and len(teams) == 2 and len(histories) == 2
    # player 0 (LM) trains with a bot on player 1 (RM), and vice versa; CB, GK are bots too
    assert tuple(made[0].controlled) == (0,) and tuple(made[0].bots) == (1, 2, 3)
    assert tuple(made[1].controlled) == (1,) and tuple(made[1].bots) == (0, 2, 3)
    assert [t.controlled for t in teams] == [(0,), (1,)]
    assert all(t.learners[0].n_updates == 3 for t in teams)
    together = combine(teams)
    assert together.mode == "independent_with_bots" and together.controlled == (0, 1)
    assert together.learners == (teams[0].learners[0], teams[1].learners[0])  # the trained objects
    env = together.make_env(2, seed=0)
    assert tuple(env.controlled) == (0, 1) and tuple(env.bots) == (2, 3)  # agents on both attackers
    result = evaluate(together, episodes=3, seed=0)
    assert result["returns"].shape == (3,) and set(result["returns"]) <= {-1.0, 0.0, 1.0}
    assert result["std"] == np.std(result["returns"])  # population std, as the paper's Tables 2-5



def test_train_independent_same_seed_same_learners():
    kwargs = dict(seed=5, num_envs=8, env_kwargs={"rewards": "scoring,checkpoints"}, epsilon=0.5)
    (first, _), (second, _) = (train_independent("academy_2_vs_1", (0, 1), 150, **kwargs) for _ in range(2))
    assert all(np.count_nonzero(t.learners[0].Q) for t in first)  # checkpoint rewards were learnt
    assert all(a.learners[0].Q.tobytes() == b.learners[0].Q.tobytes() for a, b in zip(first, second))


def test_combine_a_subset_leaves_the_rest_to_bots():
    lm = build("independent_with_bots", "academy_3_vs_1", seed=0, players=(0,))
    rm = build("independent_with_bots", "academy_3_vs_1", seed=1, players=(2,))
    env = combine([lm, rm]).make_env(1)
    assert tuple(env.controlled) == (0, 2) and tuple(env.bots) == (1, 3, 4)  # the CM is a bot (Table 3)
    with pytest.raises(ValueError, match="distinct players"):
        combine([lm, lm])
    with pytest.raises(ValueError, match="one player per learner"):
        build("independent_with_bots", "academy_3_vs_1", seed=0, players=(0, 2))


# --- rewards and hand-checked updates ------------------------------------------------


def test_shared_reward_reaches_every_concurrent_learner():
    team = build("concurrent", "academy_3_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.1)
    obs = np.array([[tab(x=1), tab(x=2), tab(x=3)], [tab(y=0), tab(y=1), tab(y=3)]])
    actions = np.array([[1, 2, 3], [4, 5, 6]])
    rewards = np.array([[1.0, 1.0, 1.0], [-1.0, -1.0, -1.0]], dtype=np.float32)  # env pays the team
    team.update(obs, actions, rewards, obs, np.array([True, True]))
    for i, learner in enumerate(team.learners):
        # terminal: Q = 0 + 0.5 * (r - 0) = +0.5 in env 0 and -0.5 in env 1, for each learner
        assert learner.Q[obs[0, i], actions[0, i]] == 0.5
        assert learner.Q[obs[1, i], actions[1, i]] == -0.5
        assert np.count_nonzero(learner.Q) == 2


def test_shared_reward_from_the_env_is_the_same_for_all_players():
    env = soccer2d.make_vec("academy_3_vs_1", 8, seed=0, obs="tabular", rewards="scoring,checkpoints")
    env.reset()
    paid = False
    for _ in range(40):
        _, rewards, *_ = env.step(np.full((8, 3), 5))  # everyone runs at goal: checkpoints pay
        assert (rewards == rewards[:, :1]).all()
        paid |= bool((rewards != 0).any())
    assert paid


def test_concurrent_update_equals_the_learners_own_update():
    team = build("concurrent", "academy_2_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.1)
    twin = QLearner(S, 19, alpha=0.5, gamma=0.9, epsilon=0.1, rng=np.random.default_rng(0))
    s, s_next = tab(x=1, poss=0, bdir=0), tab(x=2, poss=0, bdir=0)
    for learner in (*team.learners, twin):
        learner.Q[s_next] = 0.0
        learner.Q[s_next, 7] = 0.5
    obs, next_obs = np.array([[s, s], [s, s]]), np.array([[s_next, s_next], [s_next, s_next]])
    actions = np.array([[5, 5], [6, 6]])
    team.update(obs, actions, np.array([[1.0, 1.0], [1.0, 1.0]]), next_obs, np.array([False, True]))
    twin.update(obs[:, 0], actions[:, 0], np.array([1.0, 1.0]), next_obs[:, 0], np.array([False, True]))
    # env 0 not terminal: Q[s, 5] = 0 + 0.5 * (1 + 0.9 * 0.5 - 0) = 0.725
    # env 1 terminal:     Q[s, 6] = 0 + 0.5 * (1 - 0)             = 0.5
    for learner in team.learners:
        assert learner.Q[s, 5] == pytest.approx(0.725) and learner.Q[s, 6] == pytest.approx(0.5)
        np.testing.assert_array_equal(learner.Q, twin.Q)


def test_centralized_update_hand_computed():
    team = build("centralized", "academy_2_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.1)
    (learner,) = team.learners
    # player 1 holds the ball (possession digit 0), so it is the focus: state = 1 * 3600 + its obs
    obs = np.array([[tab(poss=1, bdir=3), tab(x=1, poss=0, bdir=0)]])
    next_obs = np.array([[tab(poss=1, bdir=4), tab(x=2, poss=0, bdir=0)]])
    assert focus_player(obs)[0] == 1
    s, s_next = S + obs[0, 1], S + next_obs[0, 1]
    assert central_state(obs)[0] == s
    learner.Q[s_next, 100] = 2.0
    team.update(obs, np.array([[3, 7]]), np.array([[1.0, 1.0]]), next_obs, np.array([False]))
    # joint index of (3, 7) = 3 * 19 + 7 = 64; Q[s, 64] = 0.5 * (1 + 0.9 * 2 - 0) = 1.4
    assert learner.Q[s, 64] == pytest.approx(1.4) and np.count_nonzero(learner.Q) == 2
    # nobody holds the ball: the focus is column 0
    assert central_state(np.array([[tab(poss=3), tab(poss=3)]]))[0] == tab(poss=3)


def test_duplicate_pairs_in_a_batch_are_learnt_one_after_another():
    obs, actions = np.array([[5], [5], [6]]), np.array([[2], [2], [2]])  # envs 0 and 1 share (5, 2)
    rewards, done = np.ones((3, 1)), np.ones(3, dtype=bool)
    seq = build("concurrent", "academy_1_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.1)
    summed = build("concurrent", "academy_1_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.1,
                   sequential=False)
    seq.update(obs, actions, rewards, obs, done)
    summed.update(obs, actions, rewards, obs, done)
    # one after another: 0 + 0.5 * (1 - 0) = 0.5, then 0.5 + 0.5 * (1 - 0.5) = 0.75
    # summed (the rule's batched semantics): 0 + 0.5 * (1 - 0) + 0.5 * (1 - 0) = 1.0
    assert seq.learners[0].Q[5, 2] == 0.75 and summed.learners[0].Q[5, 2] == 1.0
    assert seq.learners[0].Q[6, 2] == 0.5 == summed.learners[0].Q[6, 2]
    assert seq.learners[0].n_updates == 1  # one env step, one tick of the epsilon schedule


@given(st.lists(st.integers(0, 6), max_size=40))
def test_distinct_rounds_partition_rows_without_repeats(keys):
    keys = np.array(keys, dtype=np.int64)
    rounds = distinct_rounds(keys)
    rows = np.concatenate(rounds) if rounds else np.zeros(0, dtype=np.int64)
    assert sorted(rows.tolist()) == list(range(keys.size))  # every row exactly once
    for r in rounds:
        assert np.unique(keys[r]).size == r.size  # no key twice in a round
    assert len(rounds) == (np.bincount(keys).max() if keys.size else 0)


def test_centralized_flat_learner_matches_the_joint_action_learner():
    def flat_q(n_states, n_actions, *, rng):
        return QLearner(n_states, n_actions, alpha=0.5, gamma=0.9, epsilon=0.0, rng=rng)

    joint = build("centralized", "academy_2_vs_1", seed=0, alpha=0.5, gamma=0.9, epsilon=0.0)
    flat = build("centralized", "academy_2_vs_1", seed=0, learner=flat_q)
    assert isinstance(flat.learners[0], QLearner) and flat.learners[0].Q.shape == (2 * S, 361)
    obs = np.array([[tab(poss=0, bdir=0), tab(poss=1, bdir=2)], [tab(y=1), tab(y=3)]])
    actions = np.array([[18, 0], [2, 11]])  # flat joint indices 18 * 19 + 0 = 342 and 2 * 19 + 11 = 49
    for team in (joint, flat):
        team.learners[0].Q[obs[0, 0], 342] = 3.0  # a greedy joint action in env 0's central state
        team.update(obs, actions, np.ones((2, 2)), obs, np.array([False, True]))
    np.testing.assert_array_equal(joint.learners[0].Q, flat.learners[0].Q)
    # env 0: Q[s, 342] = 3 + 0.5 * (1 + 0.9 * 3 - 3) = 3.35; env 1 terminal: Q[s', 49] = 0.5 * 1 = 0.5
    assert flat.learners[0].Q[obs[0, 0], 342] == pytest.approx(3.35)
    assert flat.learners[0].Q[obs[1, 0], 49] == pytest.approx(0.5)
    np.testing.assert_array_equal(flat.act(obs[:1], explore=False), [[18, 0]])
    np.testing.assert_array_equal(joint.act(obs[:1], explore=False), [[18, 0]])


class _ScriptedEnv:
    """One env whose first step ends the episode: obs 10 -> final obs 20, auto-reset obs 30."""

    controlled, bots, obs_name, action_mode = np.array([0]), np.array([1, 2]), "tabular", "grf"
    num_envs, n_agents, agent_team = 1, 1, np.array([0])

    def __init__(self, terminated):
        self.terminated, self.actions = terminated, []

    def reset(self, seed=None):
        return np.array([[10]]), {}

    def step(self, actions):
        self.actions.append(int(actions[0, 0]))
        info = {"done": np.array([True]), "final_obs": np.array([[20]]), "goal": np.array([-1])}
        term = np.array([self.terminated])
        return np.array([[30]]), np.array([[1.0]], dtype=np.float32), term, ~term, info


@pytest.mark.parametrize("terminated", [True, False])
def test_train_bootstraps_from_final_obs_only_on_truncation(terminated):
    team = build("independent_with_bots", "academy_1_vs_1", seed=0, players=(0,),
                 alpha=1.0, gamma=0.5, epsilon=0.0)
    (learner,) = team.learners
    learner.Q[20] = 2.0   # the true last state
    learner.Q[30] = 10.0  # the next episode's first state: must never be bootstrapped from
    env = _ScriptedEnv(terminated)
    history = train(team, env, 1)
    a = env.actions[0]
    # terminated: Q[10, a] = 1 (no bootstrap); truncated: Q[10, a] = 1 + 0.5 * max Q[20] = 1 + 0.5 * 2 = 2
    assert learner.Q[10, a] == (1.0 if terminated else 2.0)
    assert history["returns"].tolist() == [1.0] and history["timestep"].tolist() == [1]


def test_successor_obs_swaps_in_final_obs_of_ended_envs():
    next_obs = np.array([[1, 2], [3, 4]])
    info = {"done": np.array([False, True]), "final_obs": np.array([[9, 9], [7, 8]])}
    np.testing.assert_array_equal(successor_obs(next_obs, info), [[1, 2], [7, 8]])
    assert successor_obs(next_obs, {"done": np.array([False, False])}) is next_obs


# --- SARSA, determinism, validation ------------------------------------------------


def test_sarsa_teams_need_next_actions_and_train():
    team = build("parameter_sharing", "academy_2_vs_1", seed=0, learner="sarsa")
    assert team.on_policy and isinstance(team.learners[0], SarsaLearner)
    obs = np.zeros((1, 2), dtype=np.int64)
    with pytest.raises(ValueError, match="next_actions"):
        team.update(obs, np.zeros((1, 2), dtype=np.int64), np.zeros((1, 2)), obs, np.array([False]))
    history = train(team, team.make_env(4, seed=0), 5)
    assert team.learners[0].n_updates == 5 and history["returns"].ndim == 1
    central = build("centralized", "academy_2_vs_1", seed=0, learner="sarsa")
    assert central.on_policy and central.learners[0].Q.shape == (2 * S, 361)
    train(central, central.make_env(4, seed=0), 5)
    assert central.learners[0].n_updates == 5


@pytest.mark.parametrize("mode", ["centralized", "concurrent", "parameter_sharing"])
def test_same_seed_same_results(mode):
    probe = np.array([[tab(x=x, y=y), tab(x=x, y=4 - y)] for x in range(5) for y in range(5)])

    def run(seed):
        team = build(mode, "academy_2_vs_1", seed=seed, epsilon=0.5)
        history = train(team, team.make_env(16, seed=seed, rewards="scoring,checkpoints"), 150)
        returns = evaluate(team, episodes=4, seed=3)["returns"]
        return [l.Q.copy() for l in team.learners], history, returns, team.act(probe)

    (q1, h1, e1, a1), (q2, h2, e2, a2), (q3, _, _, a3) = run(0), run(0), run(1)
    assert any(np.count_nonzero(q) for q in q1)  # something was learnt (checkpoint rewards)
    for a, b in zip(q1, q2):
        assert a.tobytes() == b.tobytes()
    assert all(h1[k].tobytes() == h2[k].tobytes() for k in h1) and e1.tobytes() == e2.tobytes()
    assert a1.tobytes() == a2.tobytes()
    assert a1.tobytes() != a3.tobytes() or any(a.tobytes() != c.tobytes() for a, c in zip(q1, q3))


def test_bad_input_raises():
    with pytest.raises(ValueError, match="mode must be one of"):
        build("telepathic", "academy_2_vs_1", seed=0)
    with pytest.raises(ValueError, match="scenario must be one of"):
        build("concurrent", "academy_9_vs_1", seed=0)
    with pytest.raises(ValueError, match="learner must be one of"):
        build("concurrent", "academy_2_vs_1", seed=0, learner="ppo")
    team = build("concurrent", "academy_2_vs_1", seed=0)
    with pytest.raises(ValueError, match="env controls players"):
        train(team, soccer2d.make_vec("academy_2_vs_1", 2, obs="tabular", controlled=(0,)), 1)
    with pytest.raises(ValueError, match=r"shape \(B, 2\)"):
        team.act(np.zeros((3, 3), dtype=np.int64))
    with pytest.raises(TypeError, match="integer tabular states"):
        team.act(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="is fixed by the team"):
        team.make_env(2, obs="simple")


# --- behaviour ---------------------------------------------------------------------


def test_q_learner_beats_a_uniformly_random_policy_on_1_vs_1():
    # Scoring reward only; returns in {-1, 0, 1}. The bots win the ball from a random player and
    # score on the empty goal, so a random policy loses almost every episode; a Q-learner
    # trained for 2000 batched steps of 256 envs (512k timesteps) learns to lose less often.
    # gamma = 0.9: with 0.1 s steps and coarse tabular states most actions loop in the same
    # state, and a smaller discount widens the action gap.
    random_team = build("concurrent", "academy_1_vs_1", seed=99, epsilon=1.0)  # uniform over 19
    baseline = evaluate(random_team, episodes=200, seed=1000, explore=True)
    means = []
    for seed in (0, 1, 2):
        team = build("concurrent", "academy_1_vs_1", seed=seed, alpha=0.1, gamma=0.9,
                     epsilon=linear(1.0, 0.05, 1000))
        history = train(team, team.make_env(256, seed=seed), 2000)
        assert history["timestep"][-1] <= 2000 * 256 and set(history["scoring"]) <= {-1.0, 0.0, 1.0}
        result = evaluate(team, episodes=200, seed=1000)  # greedy, the same 200 episode seeds
        means.append(result["mean"])
        assert result["mean"] > baseline["mean"], (seed, result["mean"], baseline["mean"])
    assert np.mean(means) >= baseline["mean"] + 0.05, (means, baseline["mean"])
