"""Tests for the joint-action (centralised) Q-learner."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hila.learners import (
    JointActionQLearner,
    joint_action_index,
    joint_action_q_update,
    joint_action_tuple,
    q_learning_update,
)

# Claus & Boutilier (1998) climbing game: the optimum (0, 0) is surrounded by heavy penalties
CLIMBING = np.array([[11.0, -30.0, 0.0], [-30.0, 7.0, 6.0], [0.0, 0.0, 5.0]])


def test_index_conversions_hand_computed():
    # sizes (2, 3): index = a_1 * 3 + a_2
    assert joint_action_index(np.array([1, 2]), (2, 3)) == 5
    assert joint_action_index(np.array([0, 1]), (2, 3)) == 1
    np.testing.assert_array_equal(joint_action_index(np.array([[1, 0], [0, 2]]), (2, 3)), [3, 2])
    np.testing.assert_array_equal(joint_action_tuple(5, (2, 3)), [1, 2])
    np.testing.assert_array_equal(joint_action_tuple(np.array([0, 4]), (2, 3)), [[0, 0], [1, 1]])
    # three players (2, 3, 4): index = (a_1 * 3 + a_2) * 4 + a_3 = (1 * 3 + 2) * 4 + 3 = 23
    assert joint_action_index(np.array([1, 2, 3]), (2, 3, 4)) == 23


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(1, 5), min_size=1, max_size=4).flatmap(
    lambda sizes: st.tuples(st.just(sizes), st.tuples(*(st.integers(0, n - 1) for n in sizes)))))
def test_index_round_trip(sizes_and_actions):
    sizes, actions = sizes_and_actions
    index = joint_action_index(np.array(actions), sizes)
    assert 0 <= index < int(np.prod(sizes))
    np.testing.assert_array_equal(joint_action_tuple(index, sizes), actions)


def test_bad_joint_actions_raise():
    with pytest.raises(ValueError, match="out of range"):
        joint_action_index(np.array([2, 0]), (2, 3))
    with pytest.raises(ValueError, match="shape"):
        joint_action_index(np.array([0, 0, 0]), (2, 3))
    with pytest.raises(ValueError, match="out of range"):
        joint_action_tuple(6, (2, 3))
    with pytest.raises(ValueError, match="action_sizes"):
        JointActionQLearner(1, (), alpha=0.1, gamma=0.9, epsilon=0.1, rng=np.random.default_rng(0))


def test_one_step_hand_computed():
    Q = np.zeros((2, 6))
    Q[1] = [0.0, 4.0, 0.0, 0.0, 0.0, 1.0]
    td = joint_action_q_update(Q, 0, np.array([1, 2]), 1.0, 1, False, 0.5, 0.5, (2, 3))
    # joint index of (1, 2) = 1 * 3 + 2 = 5; target = 1 + 0.5 * max Q[1] = 1 + 2 = 3
    # td = 3 - 0 = 3; Q[0, 5] = 0 + 0.5 * 3 = 1.5
    assert td == pytest.approx(3.0)
    assert Q[0, 5] == pytest.approx(1.5) and np.count_nonzero(Q[0]) == 1


@settings(max_examples=60, deadline=None)
@given(q=st.lists(st.floats(-3, 3), min_size=12, max_size=12), a=st.tuples(st.integers(0, 1), st.integers(0, 2)),
       r=st.floats(-5, 5), done=st.booleans())
def test_equals_q_learning_on_the_flat_index_and_batch_of_one(q, a, r, done):
    Q1 = np.array(q).reshape(2, 6)
    Q2, Q3 = Q1.copy(), Q1.copy()
    joint_action_q_update(Q1, 0, np.array(a), r, 1, done, 0.3, 0.9, (2, 3))
    q_learning_update(Q2, 0, a[0] * 3 + a[1], r, 1, done, 0.3, 0.9)
    joint_action_q_update(Q3, np.array([0]), np.array([a]), np.array([r]), np.array([1]),
                          np.array([done]), 0.3, 0.9, (2, 3))
    assert Q1.tobytes() == Q2.tobytes() == Q3.tobytes()


def test_act_returns_one_action_per_player():
    learner = JointActionQLearner(3, (2, 3, 4), alpha=0.1, gamma=0.9, epsilon=0.5, rng=np.random.default_rng(0))
    a = learner.act(1)
    assert a.shape == (3,) and a.dtype == np.int64
    batch = learner.act(np.array([0, 1, 2, 2, 0]))
    assert batch.shape == (5, 3)
    assert ((batch >= 0) & (batch < np.array([2, 3, 4]))).all()
    assert learner.Q.shape == (3, 24)


def test_greedy_action_decodes_the_best_joint_index():
    learner = JointActionQLearner(1, (2, 3), alpha=0.1, gamma=0.9, epsilon=0.0, rng=np.random.default_rng(0))
    learner.Q[0, 4] = 1.0  # (1, 1)
    np.testing.assert_array_equal(learner.act(0), [1, 1])


def test_finds_the_optimum_of_the_climbing_game():
    learner = JointActionQLearner(1, (3, 3), alpha=0.1, gamma=0.0, epsilon=0.3, rng=np.random.default_rng(1))
    for _ in range(1500):
        a = learner.act(0)
        learner.update(0, a, CLIMBING[a[0], a[1]], 0, True)
    np.testing.assert_array_equal(learner.act(0, explore=False), [0, 0])
    assert learner.Q[0, 0] == pytest.approx(11.0, abs=0.5)


def test_same_seed_gives_identical_tables():
    def run(seed):
        learner = JointActionQLearner(1, (3, 3), alpha=0.1, gamma=0.0, epsilon=0.3, rng=np.random.default_rng(seed))
        noise = np.random.default_rng(seed + 1)
        for _ in range(300):
            a = learner.act(0)
            learner.update(0, a, CLIMBING[a[0], a[1]] + noise.normal(), 0, True)
        return learner

    l1, l2, l3 = run(2), run(2), run(3)
    assert l1.n_updates == l2.n_updates == 300
    assert l1.Q.tobytes() == l2.Q.tobytes()
    assert l1.Q.tobytes() != l3.Q.tobytes()
