"""Exact transition probabilities of soccer2d.grid."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soccer2d.grid import (
    LITTMAN_1994,
    E,
    GridSoccerRules,
    N,
    S,
    STAND,
    W,
    apply_moves,
    dense_transition_model,
    parse_text,
    resolve_moves,
    step_table,
    transition_outcomes,
    transition_table,
)


@pytest.fixture(scope="module")
def model():
    return dense_transition_model()


def test_dense_model_rows_are_distributions_for_every_state(model):
    P, R = model
    assert P.shape == (760, 5, 5, 760) and R.shape == (760, 5, 5)
    assert P.min() >= 0.0
    np.testing.assert_allclose(P.sum(axis=-1), 1.0, atol=1e-12)
    assert np.all(np.abs(R) <= 1.0)
    # A goal needs a holder at a goal mouth, so most cells have no reward at all.
    assert 0 < np.count_nonzero(R) < R.size / 10


def test_outcome_lists_match_the_dense_model_for_every_state(model):
    P, R = model
    rows = []  # (s, a_A, a_B, next, prob, reward) of every listed outcome
    for s in range(LITTMAN_1994.n_states):
        for a_a, a_b in itertools.product(range(5), repeat=2):
            rows += [(s, a_a, a_b, t, p, r) for t, p, r in transition_outcomes(s, (a_a, a_b))]
    s, a_a, a_b, t, p, r = (np.array(col) for col in zip(*rows))
    assert np.all(p > 0)
    cell = (s * 5 + a_a) * 5 + a_b
    # Every (state, joint action) lists outcomes summing to 1 ...
    np.testing.assert_allclose(np.bincount(cell, weights=p, minlength=760 * 25), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.bincount(cell, weights=p * r, minlength=760 * 25), R.reshape(-1), atol=1e-15)
    # ... and each listed probability is P's (a (next, reward) pair is listed once,
    # but a next state may come with two rewards: sum those first).
    key, inverse = np.unique(cell * 760 + t, return_inverse=True)
    summed = np.bincount(inverse, weights=p)
    np.testing.assert_allclose(summed, P.reshape(-1, 760)[key // 760, key % 760], atol=1e-15)


@pytest.mark.parametrize("shape", [(4, 5, 1), (3, 4, 1), (5, 6, 1), (1, 2, 1), (2, 2, 1)])
def test_array_rules_equal_reference_rules_exhaustively(shape):
    # step_table runs the engine's array rules on every (state, joint action,
    # order, holder after reset); transition_table runs the single-board
    # reference on the same grid of chance outcomes, in the same order.
    rules = GridSoccerRules(*shape)
    next_ref, reward_ref = transition_table(rules)
    next_vec, reward_vec = step_table(rules)
    assert np.array_equal(next_vec.reshape(next_ref.shape), next_ref)
    assert np.array_equal(reward_vec.reshape(reward_ref.shape), reward_ref)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from([(4, 5, 2), (3, 6, 3), (2, 3, 2), (5, 4, 2)]), st.data())
def test_array_rules_equal_reference_rules_k_v_k(shape, data):
    rules = GridSoccerRules(*shape)
    n = rules.n_players
    state = data.draw(st.integers(0, rules.n_states - 1))
    actions = data.draw(st.lists(st.integers(0, 4), min_size=n, max_size=n))
    order = data.draw(st.permutations(range(n)))
    pos, holder = rules.decode(np.int64(state))
    p_ref, h_ref, team_ref = resolve_moves(rules, pos.tolist(), int(holder), actions, order)
    squares = (pos[:, 0] * rules.width + pos[:, 1])[None]
    sq, h_vec, team_vec = apply_moves(rules, squares, np.array([holder]), np.array([actions]), np.array([order]))
    assert team_vec[0] == team_ref
    if team_ref == -1:
        assert np.array_equal(sq[0], [r * rules.width + c for r, c in p_ref]) and h_vec[0] == h_ref


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_two_v_two_outcomes_sum_to_one(data):
    rules = GridSoccerRules(4, 5, 2)
    state = data.draw(st.integers(0, rules.n_states - 1))
    actions = data.draw(st.lists(st.integers(0, 4), min_size=4, max_size=4))
    outcomes = transition_outcomes(state, actions, rules)
    probs = np.array([p for _, p, _ in outcomes])
    assert abs(probs.sum() - 1.0) < 1e-12
    # 4! orders and 4 holders after a goal: every probability is a multiple of 1/96.
    np.testing.assert_allclose(probs * 96, np.round(probs * 96), atol=1e-9)
    assert all(0 <= t < rules.n_states for t, _, _ in outcomes)


def test_order_matters_gives_two_outcomes_of_one_half():
    # A (ball) at (1,1) E, B at (1,3) W. A first (prob 1/2): A on (1,2) with the
    # ball. B first (prob 1/2): B on (1,2), A bumps and loses the ball.
    start = parse_text(".....\n.A.b.\n.....\n.....")
    a_first = parse_text(".....\n..Ab.\n.....\n.....")
    b_first = parse_text(".....\n.aB..\n.....\n.....")
    assert transition_outcomes(start, (E, W)) == sorted([(a_first, 0.5, 0.0), (b_first, 0.5, 0.0)])


def test_goal_resets_with_possession_at_random():
    # A (ball) at (2,4) moves E: goal in both orders (prob 1), +1 for A, then the
    # start board with A (state 217) or B (597) holding the ball, 1/2 each.
    start = parse_text("b....\n.....\n....A\n.....")
    assert transition_outcomes(start, (E, S)) == [(217, 0.5, 1.0), (597, 0.5, 1.0)]
    # B (ball) at (1,0) moves W; A moves into... nothing relevant: -1 for A.
    start = parse_text(".....\nB....\n.....\n...a.")
    assert transition_outcomes(start, (N, W)) == [(217, 0.5, -1.0), (597, 0.5, -1.0)]


def test_goal_in_one_order_only():
    # a (no ball) at (2,4) moves E; B (ball) at (2,3) moves E into a.
    # B first (1/2): B bumps into the stationary a, the ball passes to A, then
    # A carries it E out of the goal mouth: goal, +1, reset (1/4 per holder).
    # A first (1/2): a moves E off the board without the ball (nothing); then B
    # bumps into a and the ball passes to A: A holds at (2,4), no goal yet.
    start = parse_text(".....\n.....\n...Ba\n.....")
    a_first = parse_text(".....\n.....\n...bA\n.....")
    expected = sorted([(217, 0.25, 1.0), (597, 0.25, 1.0), (a_first, 0.5, 0.0)])
    assert transition_outcomes(start, (E, E)) == expected


def test_model_is_symmetric_under_half_turn_and_team_swap(model):
    # Turning the board 180 degrees and swapping the team labels maps the game
    # onto itself (start squares, goal rows and attacking ends map onto each
    # other; N<->S, W<->E), with team A's reward negated.
    P, R = model
    rules = LITTMAN_1994
    pos, holder = rules.decode(np.arange(rules.n_states))
    turned = np.stack([rules.height - 1 - pos[..., 0], rules.width - 1 - pos[..., 1]], axis=-1)
    rot = rules.encode(turned[:, ::-1], 1 - holder)
    flip = np.array([S, N, E, W, STAND])
    # Q[s, x, y] = P[rot s, flip x, flip y]; with (x, y) = (a_B, a_A) it must equal P[s, a_A, a_B] on rot s'.
    Q = P[rot[:, None, None], flip[None, :, None], flip[None, None, :]].transpose(0, 2, 1, 3)
    assert np.array_equal(Q[..., rot], P)
    QR = R[rot[:, None, None], flip[None, :, None], flip[None, None, :]].transpose(0, 2, 1)
    assert np.array_equal(QR, -R)


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="state must be"):
        transition_outcomes(760, (0, 0))
    with pytest.raises(ValueError, match="actions must be 2 ints"):
        transition_outcomes(0, (0, 5))
    with pytest.raises(ValueError, match="actions must be 2 ints"):
        transition_outcomes(0, (0,))
    with pytest.raises(ValueError, match="team_size == 1"):
        dense_transition_model(GridSoccerRules(4, 5, 2))
    with pytest.raises(ValueError, match="transition_outcomes"):
        transition_table(GridSoccerRules(4, 5, 2))


def test_cached_arrays_are_read_only(model):
    P, _ = model
    with pytest.raises(ValueError):
        P[0, 0, 0, 0] = 1.0
