"""The batched engine soccer2d.grid.GridSoccer: sampling, auto-reset, validation."""

from __future__ import annotations

import numpy as np
import pytest

from soccer2d.grid import (
    LITTMAN_1994,
    E,
    GridSoccer,
    GridSoccerRules,
    N,
    S,
    STAND,
    W,
    parse_text,
    transition_outcomes,
    transition_table,
)

MODES = [True, False]  # use_table


def empirical_vs_exact(keys_seen: np.ndarray, keys_exact: np.ndarray, probs_exact: np.ndarray, n: int, cells: int):
    """Compare outcome frequencies with exact probabilities, cell by cell.

    ``keys_*`` identify (cell, outcome) pairs; every cell was sampled ``n`` times.
    Each frequency must be within 5 binomial standard errors of its
    probability, sqrt(p (1 - p) / n) (plus 1/n for p near 0 or 1); an outcome
    never seen has frequency 0 and an impossible one probability 0.
    """
    seen, counts = np.unique(keys_seen, return_counts=True)
    keys = np.union1d(seen, keys_exact)
    freq = np.zeros(keys.shape)
    freq[np.searchsorted(keys, seen)] = counts / n
    prob = np.zeros(keys.shape)
    np.add.at(prob, np.searchsorted(keys, keys_exact), probs_exact)
    assert keys.size >= cells
    tol = 5 * np.sqrt(prob * (1 - prob) / n) + 1.0 / n
    worst = np.argmax(np.abs(freq - prob) - tol)
    assert np.all(np.abs(freq - prob) <= tol), (keys[worst], freq[worst], prob[worst])


@pytest.mark.parametrize("use_table", MODES)
def test_engine_frequencies_match_exact_transitions_for_every_state_and_action(use_table):
    # Every (state, joint action) of Littman's game, 400 envs each, one step.
    rules = LITTMAN_1994
    next_exact, reward_exact = transition_table(rules)  # (760, 25, 4) equally likely chance outcomes
    reps = 400 if use_table else 100
    cells = rules.n_states * rules.n_joint_actions
    cell = np.repeat(np.arange(cells), reps)
    env = GridSoccer(num_envs=cell.size, use_table=use_table)
    env.reset(seed=1234, states=cell // 25)
    actions = np.stack([(cell % 25) // 5, cell % 5], axis=1)
    states, rewards, terminated, truncated, info = env.step(actions)
    # An outcome is (next state, team A's reward in {-1, 0, 1}).
    seen = (cell * rules.n_states + states) * 3 + (rewards[:, 0].astype(np.int64) + 1)
    exact_cell = np.repeat(np.arange(cells), next_exact.shape[-1])
    reward_key = reward_exact.reshape(-1).astype(np.int64) + 1
    exact = (exact_cell * rules.n_states + next_exact.reshape(-1)) * 3 + reward_key
    empirical_vs_exact(seen, exact, np.full(exact.size, 1 / next_exact.shape[-1]), reps, cells)
    assert np.array_equal(terminated, info["goal"]) and not truncated.any()


def test_two_v_two_engine_frequencies_match_exact_transitions():
    rules = GridSoccerRules(4, 5, 2)
    rng = np.random.default_rng(7)
    n_cells, reps = 25, 2000
    # Two hand-made cells where the order decides a goal, a steal or a pass, then random ones.
    # Cell 0: B1 (ball) moves E into a0 at the east goal mouth, a0 moves E: if B1
    # moves before a0 the ball passes to A0, who then scores (prob 1/2).
    # Cell 1: B0 (ball) between a1 and a0; a1 moves E into B0, B0 moves W into a1,
    # a0 moves W into B0 and b1 moves N into B0's square.
    boards = [
        ".. .. .. .. ..\n.. .. .. B1 a0\n.. a1 .. b0 ..\n.. .. .. .. ..",
        ".. .. .. .. ..\n.. .. a1 B0 a0\n.. .. .. b1 ..\n.. .. .. .. ..",
    ]
    starts = [parse_text(b, rules) for b in boards] + rng.integers(0, rules.n_states, n_cells - 2).tolist()
    joint = rng.integers(0, 5, size=(n_cells, 4))
    joint[0] = [E, S, W, E]
    joint[1] = [W, E, W, N]
    exact_keys, exact_probs = [], []
    for c, (s, a) in enumerate(zip(starts, joint)):
        for t, p, r in transition_outcomes(int(s), a.tolist(), rules):
            exact_keys.append((c * rules.n_states + t) * 3 + int(r) + 1)
            exact_probs.append(p)
    cell = np.repeat(np.arange(n_cells), reps)
    env = GridSoccer(num_envs=cell.size, team_size=2)
    assert not env.use_table
    env.reset(seed=99, states=np.array(starts)[cell])
    states, rewards, *_ = env.step(joint[cell])
    seen = (cell * rules.n_states + states) * 3 + rewards[:, 0].astype(np.int64) + 1
    empirical_vs_exact(seen, np.array(exact_keys), np.array(exact_probs), reps, n_cells)


@pytest.mark.parametrize("use_table", MODES)
def test_reset_starts_from_the_start_board_with_random_possession(use_table):
    env = GridSoccer(num_envs=4000, use_table=use_table)
    states, info = env.reset(seed=0)
    assert states.shape == (4000,) and states.dtype == np.int64 and info == {}
    assert set(np.unique(states).tolist()) == {217, 597}
    # Possession to A with probability 1/2: 5 standard errors of a binomial(4000, 1/2) is 158.
    assert abs(np.count_nonzero(states == 217) - 2000) < 158


@pytest.mark.parametrize("use_table, team_size", [(True, 1), (False, 1), (False, 2)])
def test_same_seed_same_bytes(use_table, team_size):
    runs = []
    for _ in range(2):
        env = GridSoccer(num_envs=16, team_size=team_size, draw_probability=0.05, max_steps=7, use_table=use_table)
        out = [env.reset(seed=5)[0]]
        acts = np.random.default_rng(3).integers(0, 5, size=(60, 16, 2 * team_size))
        for a in acts:
            states, rewards, term, trunc, info = env.step(a)
            out += [states, rewards, term, trunc, info["goal"], info["draw"], info["final_states"]]
        runs.append(b"".join(x.tobytes() for x in out))
    assert runs[0] == runs[1]


@pytest.mark.parametrize("use_table, team_size", [(True, 1), (False, 1), (False, 2)])
def test_rollout_invariants(use_table, team_size):
    env = GridSoccer(num_envs=64, team_size=team_size, draw_probability=0.02, max_steps=50, use_table=use_table)
    rules = env.rules
    env.reset(seed=11)
    rng = np.random.default_rng(12)
    goals_a = goals_b = 0
    for _ in range(300):
        # Attack-minded random play (N, S, W, E, stand): A leans E, B leans W, so goals happen.
        acts = np.concatenate(
            [
                rng.choice(5, size=(64, team_size), p=[0.15, 0.15, 0.1, 0.45, 0.15]),
                rng.choice(5, size=(64, team_size), p=[0.15, 0.15, 0.45, 0.1, 0.15]),
            ],
            axis=1,
        )
        states, rewards, term, trunc, info = env.step(acts)
        goal, draw, final = info["goal"], info["draw"], info["final_states"]
        assert rewards.shape == (64, 2 * team_size) and rewards.dtype == np.float64
        np.testing.assert_array_equal(rewards.sum(axis=1), 0.0)  # zero-sum
        assert np.array_equal(rewards[:, 0] != 0, goal)
        assert np.all(rewards[:, :team_size] == rewards[:, :1]) and np.all(np.abs(rewards) <= 1)
        assert np.array_equal(term, goal | draw) and not np.any(draw & goal) and not np.any(term & trunc)
        assert np.all((states >= 0) & (states < rules.n_states))
        ended = term | trunc
        assert np.all(np.isin(states[ended], rules.start_states))
        assert np.array_equal(final[~ended], states[~ended]) and np.all(final[goal] == -1)
        assert np.all((final[draw | trunc] >= 0))
        assert np.array_equal(env.states, states)
        goals_a += np.count_nonzero(rewards[:, 0] > 0)
        goals_b += np.count_nonzero(rewards[:, 0] < 0)
    assert goals_a > 0 and goals_b > 0


@pytest.mark.parametrize("use_table", MODES)
def test_draws_happen_at_the_given_rate_and_reset(use_table):
    n, p = 20000, 0.3
    env = GridSoccer(num_envs=n, draw_probability=p, use_table=use_table)
    start = parse_text(".....\n.A...\n.....\n...b.")
    env.reset(seed=2, states=np.full(n, start))
    states, rewards, term, trunc, info = env.step(np.full((n, 2), STAND))
    draw = info["draw"]
    # Standing never scores; 5 standard errors of binomial(20000, 0.3) is 324.
    assert abs(np.count_nonzero(draw) - p * n) < 324
    assert np.array_equal(term, draw) and not rewards.any() and not trunc.any()
    assert np.all(np.isin(states[draw], [217, 597])) and np.all(states[~draw] == start)
    assert np.all(info["final_states"] == start)


@pytest.mark.parametrize("use_table", MODES)
def test_a_goal_is_never_a_draw(use_table):
    # A (ball) at (2,4) moves E: a goal in both orders, so no env may report a draw.
    n = 2000
    env = GridSoccer(num_envs=n, draw_probability=0.5, use_table=use_table)
    env.reset(seed=4, states=np.full(n, parse_text(".....\n.....\n....A\n.b...")))
    states, rewards, term, trunc, info = env.step(np.tile([E, STAND], (n, 1)))
    assert info["goal"].all() and not info["draw"].any() and term.all()
    assert np.all(rewards == [1.0, -1.0])
    # The next step from the start boards draws at rate 1/2 (5 standard errors: 112).
    _, _, _, _, info = env.step(np.full((n, 2), STAND))
    assert abs(np.count_nonzero(info["draw"]) - n / 2) < 112


@pytest.mark.parametrize("use_table", MODES)
def test_truncation_after_max_steps(use_table):
    env = GridSoccer(num_envs=3, max_steps=3, use_table=use_table)
    start = parse_text(".....\n.A...\n.....\n...b.")
    env.reset(seed=0, states=np.full(3, start))
    stand = np.full((3, 2), STAND)
    for step in range(1, 7):
        states, rewards, term, trunc, info = env.step(stand)
        # Steps 3 and 6 end the game by truncation; the env is reset to a start board.
        assert np.all(trunc == (step % 3 == 0)) and not term.any()
        if step == 3:
            assert np.all(info["final_states"] == start) and np.all(np.isin(states, [217, 597]))


def test_goal_counts_as_a_game_end_for_max_steps():
    # A (ball) at (2,4) scores with E on step 1; the step counter restarts, so the
    # next truncation comes 2 steps after the goal, not at step 2.
    env = GridSoccer(num_envs=1, max_steps=2)
    env.reset(seed=0, states=[parse_text(".....\n.....\n....A\n.b...")])
    _, rewards, term, trunc, _ = env.step([[E, STAND]])
    assert rewards.tolist() == [[1.0, -1.0]] and term[0] and not trunc[0]
    _, _, term, trunc, _ = env.step([[STAND, STAND]])
    assert not term[0] and not trunc[0]
    _, _, term, trunc, _ = env.step([[STAND, STAND]])
    assert trunc[0]


def test_single_game_bump_and_goal_by_hand():
    # num_envs=1: B (ball) at (1,0) moves W through its goal mouth: -1 for A, +1 for B.
    env = GridSoccer()
    env.reset(seed=0, states=[parse_text(".....\nB....\n.....\n...a.")])
    states, rewards, term, trunc, info = env.step(np.array([[STAND, W]]))
    assert rewards.tolist() == [[-1.0, 1.0]] and term.tolist() == [True]
    assert states[0] in (217, 597) and info["final_states"].tolist() == [-1]


@pytest.mark.parametrize(
    "actions, match",
    [
        (np.zeros((2, 2), dtype=np.int64), "shape"),
        (np.zeros((1, 3), dtype=np.int64), "shape"),
        (np.zeros((1, 2)), "integers"),
        (np.zeros((1, 2), dtype=bool), "integers"),
        (np.array([[0, 5]]), "in 0..4"),
        (np.array([[-1, 0]]), "in 0..4"),
        (np.array([[0, 255]], dtype=np.uint8), "in 0..4"),
    ],
)
def test_bad_actions_raise(actions, match):
    env = GridSoccer()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(actions)


def test_bad_arguments_raise():
    with pytest.raises(RuntimeError, match="reset"):
        GridSoccer().step([[0, 0]])
    with pytest.raises(ValueError, match="draw_probability"):
        GridSoccer(draw_probability=1.0)
    with pytest.raises(ValueError, match="max_steps"):
        GridSoccer(max_steps=0)
    with pytest.raises(ValueError, match="num_envs"):
        GridSoccer(num_envs=0)
    with pytest.raises(ValueError, match="use_table=True"):
        GridSoccer(team_size=2, use_table=True)
    env = GridSoccer(num_envs=2)
    with pytest.raises(ValueError, match="states must be in"):
        env.reset(seed=0, states=[0, 760])
    with pytest.raises(ValueError, match="shape"):
        env.reset(seed=0, states=[0])


def test_small_integer_actions_are_accepted():
    env = GridSoccer(num_envs=2)
    env.reset(seed=0)
    states, *_ = env.step(np.array([[E, W], [STAND, STAND]], dtype=np.uint8))
    assert states.shape == (2,)


@pytest.mark.parametrize("draw_probability, max_steps", [(0.0, None), (0.05, None), (0.0, 9), (0.05, 9)])
def test_one_game_fast_path_equals_the_batched_lookup(draw_probability, max_steps):
    """One game in table mode steps on Python ints; it must give the batched path's bytes."""
    fast = GridSoccer(1, draw_probability=draw_probability, max_steps=max_steps)
    slow = GridSoccer(1, draw_probability=draw_probability, max_steps=max_steps)
    assert fast._one is not None
    slow._one = None                                 # force the batched lookup
    for env in (fast, slow):
        env.reset(seed=3)
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(3000):
        a = rng.integers(0, 5, size=(1, 2))
        out_fast, out_slow = fast.step(a), slow.step(a)
        for x, y in zip(out_fast[:4], out_slow[:4]):
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()
        assert sorted(out_fast[4]) == sorted(out_slow[4])
        for key in out_fast[4]:
            assert np.asarray(out_fast[4][key]).tobytes() == np.asarray(out_slow[4][key]).tobytes(), key
        assert fast.states.tobytes() == slow.states.tobytes()
        ended += int(out_fast[2][0] or out_fast[3][0])
        out_fast[0][0] = -7                          # the caller owns the arrays it gets
    assert ended > 20                                # episodes really ended and reset
