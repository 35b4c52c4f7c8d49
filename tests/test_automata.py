"""Tests for the linear learning automata L_R-I and L_R-P (Narendra & Thathachar 1989)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hila.learners import (
    LearningAutomaton,
    linear_reward_inaction_update,
    linear_reward_penalty_update,
)


def table():
    return np.array([[0.5, 0.3, 0.2], [1 / 3, 1 / 3, 1 / 3]])


def test_reward_step_hand_computed():
    p = table()
    linear_reward_inaction_update(p, 0, 1, 0.5, 0.2)
    # c = a * r = 0.2 * 0.5 = 0.1; p <- p + 0.1 * (e_1 - p)
    # = [0.5 - 0.05, 0.3 + 0.07, 0.2 - 0.02] = [0.45, 0.37, 0.18]
    np.testing.assert_allclose(p[0], [0.45, 0.37, 0.18], rtol=1e-14)
    np.testing.assert_array_equal(p[1], table()[1])


def test_reward_inaction_ignores_penalties_and_zero():
    p = table()
    linear_reward_inaction_update(p, np.array([0, 1]), np.array([0, 2]), np.array([-1.0, 0.0]), 0.5)
    np.testing.assert_array_equal(p, table())


def test_penalty_step_hand_computed():
    p = table()
    linear_reward_penalty_update(p, 0, 0, -1.0, 0.2, 0.1)
    # c = b * |r| = 0.1; p_0 = 0.9 * 0.5 = 0.45
    # p_1 = 0.9 * 0.3 + 0.1 / 2 = 0.32; p_2 = 0.9 * 0.2 + 0.05 = 0.23
    np.testing.assert_allclose(p[0], [0.45, 0.32, 0.23], rtol=1e-14)


def test_reward_penalty_reward_step_equals_reward_inaction():
    p1, p2 = table(), table()
    linear_reward_inaction_update(p1, 0, 2, 0.8, 0.3)
    linear_reward_penalty_update(p2, 0, 2, 0.8, 0.3, 0.7)
    assert p1.tobytes() == p2.tobytes()


def test_repeated_states_in_a_batch_apply_in_order():
    p_batch, p_seq = table(), table()
    s, a, r = np.array([0, 1, 0, 0]), np.array([1, 2, 0, 1]), np.array([0.5, -0.5, -1.0, 1.0])
    linear_reward_penalty_update(p_batch, s, a, r, 0.2, 0.1)
    for i in range(4):
        linear_reward_penalty_update(p_seq, int(s[i]), int(a[i]), float(r[i]), 0.2, 0.1)
    assert p_batch.tobytes() == p_seq.tobytes()


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda p: linear_reward_inaction_update(p, 0, 0, 1.5, 0.1), r"\[-1, 1\]"),
        (lambda p: linear_reward_inaction_update(p, 0, 0, 0.5, 0.0), r"\(0, 1\]"),
        (lambda p: linear_reward_penalty_update(p, 0, 0, 0.5, 0.1, 1.5), r"\[0, 1\]"),
        (lambda p: linear_reward_inaction_update(p, 0, 3, 0.5, 0.1), "out of range"),
        (lambda p: linear_reward_penalty_update(p * 2, 0, 0, 0.5, 0.1, 0.1), "sum to 1"),
        (lambda p: linear_reward_penalty_update(p[:, :1] * 0 + 1, 0, 0, -0.5, 0.1, 0.1), "2 actions"),
    ],
)
def test_bad_input_raises(call, match):
    with pytest.raises(ValueError, match=match):
        call(table())


reinforcements = st.lists(
    st.tuples(st.integers(0, 3), st.floats(-1.0, 1.0)), min_size=1, max_size=60
)


@settings(max_examples=100, deadline=None)
@given(
    steps=reinforcements,
    reward_rate=st.floats(1e-3, 1.0),
    penalty_rate=st.floats(0.0, 1.0),
)
def test_probabilities_stay_on_the_simplex_under_any_reinforcement(steps, reward_rate, penalty_rate):
    p = np.full((1, 4), 0.25)
    for a, r in steps:
        raw = p.copy()
        linear_reward_penalty_update(raw, 0, a, r, reward_rate, penalty_rate, renormalise=False)
        # the update itself keeps the sum at 1 up to float rounding
        assert abs(raw.sum() - 1.0) < 1e-12
        linear_reward_penalty_update(p, 0, a, r, reward_rate, penalty_rate)
        assert (p >= 0.0).all() and (p <= 1.0).all()
        assert abs(p.sum() - 1.0) < 1e-12
        np.testing.assert_allclose(p, raw, rtol=0, atol=1e-12)  # renormalising only removed drift


@settings(max_examples=60, deadline=None)
@given(a=st.integers(0, 2), r=st.floats(-1.0, 1.0), s=st.integers(0, 1),
       rates=st.tuples(st.floats(1e-3, 1.0), st.floats(0.0, 1.0)))
def test_batch_of_one_equals_scalar_update(a, r, s, rates):
    p1, p2 = table(), table()
    linear_reward_penalty_update(p1, s, a, r, *rates)
    linear_reward_penalty_update(p2, np.array([s]), np.array([a]), np.array([r]), *rates)
    assert p1.tobytes() == p2.tobytes()


@settings(max_examples=60, deadline=None)
@given(a=st.tuples(st.integers(0, 2), st.integers(0, 2)), r=st.tuples(st.floats(-1, 1), st.floats(-1, 1)))
def test_batch_with_distinct_states_equals_sequential(a, r):
    p_batch, p_seq = table(), table()
    linear_reward_penalty_update(p_batch, np.array([1, 0]), np.array(a), np.array(r), 0.3, 0.2)
    linear_reward_penalty_update(p_seq, 1, a[0], r[0], 0.3, 0.2)
    linear_reward_penalty_update(p_seq, 0, a[1], r[1], 0.3, 0.2)
    assert p_batch.tobytes() == p_seq.tobytes()


def run_bandit(automaton, means, steps, seed):
    g = np.random.default_rng(seed)
    for _ in range(steps):
        a = automaton.act(0)
        automaton.update(0, a, 1.0 if g.random() < means[a] else -1.0)  # P-model: +1 / -1


def test_reward_inaction_converges_to_the_best_arm():
    la = LearningAutomaton(1, 3, reward_rate=0.05, rng=np.random.default_rng(0))
    assert la.scheme == "L_R-I"
    run_bandit(la, [0.2, 0.8, 0.5], 3000, seed=1)
    assert la.probs[0, 1] > 0.95


def test_reward_epsilon_penalty_prefers_the_best_arm():
    la = LearningAutomaton(1, 3, reward_rate=0.05, penalty_rate=0.01, rng=np.random.default_rng(0))
    assert la.scheme == "L_R-P"
    run_bandit(la, [0.2, 0.8, 0.5], 3000, seed=1)
    assert la.probs[0, 1] > 0.7


def test_penalised_action_loses_probability_to_the_others():
    la = LearningAutomaton(1, 2, reward_rate=0.1, penalty_rate=0.1, rng=np.random.default_rng(0))
    for _ in range(50):
        la.update(0, 0, -1.0)
    # p_0 <- 0.9 p_0 each time: 0.5 * 0.9 ** 50 ~ 0.0026
    assert la.probs[0, 0] == pytest.approx(0.5 * 0.9**50, rel=1e-9)


def test_batched_act_shape_and_range():
    la = LearningAutomaton(3, 4, reward_rate=0.1, rng=np.random.default_rng(0))
    a = la.act(np.array([0, 1, 2, 2]))
    assert a.shape == (4,) and a.dtype == np.int64 and ((0 <= a) & (a < 4)).all()


def test_same_seed_gives_identical_tables():
    def run(seed):
        la = LearningAutomaton(1, 3, reward_rate=0.05, penalty_rate=0.02, rng=np.random.default_rng(seed))
        run_bandit(la, [0.3, 0.6, 0.5], 500, seed=seed + 1)
        return la

    l1, l2, l3 = run(5), run(5), run(6)
    assert l1.n_updates == l2.n_updates == 500
    assert l1.probs.tobytes() == l2.probs.tobytes()
    assert l1.probs.tobytes() != l3.probs.tobytes()
