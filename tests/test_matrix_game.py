"""Tests of hila.envs.matrix_game and HILA behaviour tests on it."""

import numpy as np
import pytest

from hila.cycle import make_q_agents, run_cycles
from hila.envs.matrix_game import KeyAgentsGame, coordination_payoff, weakest_link_payoff
from hila.learners.automata import LearningAutomaton
from hila.mas import Agent, HilaEnvironment


def test_payoffs_by_hand():
    # weakest link, 2 key agents, 3 actions: (min(a0, a1) + 1) / 3
    np.testing.assert_allclose(weakest_link_payoff(2, 3),
                               np.array([[1, 1, 1], [1, 2, 2], [1, 2, 3]]) / 3)
    # coordination: (a + 1) / 3 on the diagonal, 0 elsewhere
    np.testing.assert_allclose(coordination_payoff(2, 3), np.diag([1, 2, 3]) / 3)


def test_env_protocol_reward_and_memberships():
    env = KeyAgentsGame(n_agents=4, n_actions=3, key_agents=(1, 3))
    assert isinstance(env, HilaEnvironment)
    env.reset(np.random.default_rng(0))
    assert env.interaction_memberships() is None and env.target_memberships() is None
    np.testing.assert_array_equal(env.observe(), [0, 0, 0, 0])
    R, done, info = env.step(np.array([0, 2, 0, 1]))
    # key actions (2, 1): (min + 1) / 3 = 2/3; the non-key agents' actions do not matter
    assert done and R == pytest.approx(2 / 3) and info["key_actions"] == (2, 1)
    assert env.step(np.array([2, 2, 1, 1]))[0] == pytest.approx(2 / 3)
    M = np.zeros((4, 4))
    M[1, 3] = M[3, 1] = 0.0  # key agents played 2 and 1: no coordination
    np.testing.assert_array_equal(env.interaction_memberships(), M)
    env.step(np.array([0, 1, 0, 1]))
    M[1, 3] = M[3, 1] = 1.0
    np.testing.assert_array_equal(env.interaction_memberships(), M)
    np.testing.assert_array_equal(env.target_memberships()[:, 0], [0, 1, 0, 1])
    np.testing.assert_array_equal(env.optimal_joint_action(), [0, 2, 0, 2])


def test_contexts_shift_the_optimum():
    env = KeyAgentsGame(n_agents=2, n_actions=3, n_contexts=3)
    # context c: best action (2 + c) % 3
    assert [env.optimal_joint_action(c)[0] for c in range(3)] == [2, 0, 1]
    seen = set()
    rng = np.random.default_rng(1)
    for _ in range(30):
        env.reset(rng)
        seen.add(int(env.observe()[0]))
    assert seen == {0, 1, 2}


def test_env_errors():
    with pytest.raises(ValueError, match="key_agents"):
        KeyAgentsGame(n_agents=2, key_agents=(0, 2))
    with pytest.raises(ValueError, match="payoff must be one of"):
        KeyAgentsGame(payoff="prisoners")
    with pytest.raises(ValueError, match="shape"):
        KeyAgentsGame(n_agents=3, n_actions=2, payoff=np.zeros((2, 2)))
    env = KeyAgentsGame(n_agents=2, n_actions=2)
    env.reset(np.random.default_rng(0))
    with pytest.raises(ValueError, match="range"):
        env.step(np.array([0, 5]))


def test_hila_learns_the_optimal_joint_action_and_weights_concentrate():
    hits = 0
    for seed in range(5):
        env = KeyAgentsGame(n_agents=5, n_actions=3, key_agents=(0, 1))
        rng = np.random.default_rng(seed)
        drv, recs = run_cycles(env, make_q_agents(env, rng, epsilon=0.1), 200, rng)
        W = drv.weights()
        # the collaborative knowledge singles out the two agents whose actions matter:
        # H'[key] -> 1, H'[others] -> 0, so W -> [.5, .5, 0, 0, 0]
        assert W[:2].sum() > 0.99 and np.allclose(W[0], W[1])
        assert recs[0].W[0] == pytest.approx([0.2] * 5)  # H'(0) = .5 everywhere: uniform
        greedy = drv.greedy_joint_action()
        hits += bool(np.array_equal(greedy[:2], env.optimal_joint_action()[:2]))
        if np.array_equal(greedy[:2], [2, 2]):
            # the team's greedy play earns the optimum, R = 1
            assert np.mean([r.R[0] for r in recs[-20:]]) > 0.8
    assert hits >= 4


def _automata_team(env, rng, weighting):
    agents = [Agent(env.n_local_states[i] * 3, env.n_actions[i],
                    LearningAutomaton(env.n_local_states[i] * 3, env.n_actions[i],
                                      reward_rate=0.2, rng=child), n_planning=0)
              for i, child in enumerate(rng.spawn(env.n_agents))]
    return run_cycles(env, agents, 150, rng, weighting=weighting)


def test_hila_weights_learn_faster_than_equal_weights():
    # L_R-I moves the probabilities by reward_rate * r_i: HILA gives the two key agents
    # r_i -> R / 2, equal weights R / 5, so HILA's key agents learn ~2.5x faster.
    means = {}
    for weighting in ("hila", "equal"):
        totals = []
        for seed in range(8):
            env = KeyAgentsGame(n_agents=5, n_actions=3)
            _, recs = _automata_team(env, np.random.default_rng(seed), weighting)
            totals.append(np.mean([r.R[0] for r in recs]))
        means[weighting] = np.mean(totals)
    assert means["hila"] > means["equal"] + 0.05
