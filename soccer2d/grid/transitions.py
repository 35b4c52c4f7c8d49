"""Exact transition probabilities of grid soccer (Littman 1994, Sec. 5; generalised in :mod:`.game`).

One step has two sources of chance: the order the ``2k`` moves are executed
in (each of the ``(2k)!`` orders with probability ``1/(2k)!``) and, after a
goal, the player given the ball at the reset (each of the ``2k`` with
probability ``1/(2k)``). So for a state ``s`` and joint action ``a``::

    P(s' | s, a) = sum over orders o of 1/(2k)! * (
        [no goal under o] * [s' = moved(s, a, o)]
        + [goal under o] * sum over holders c of 1/(2k) * [s' = start(c)] )

and team A's reward is +1 / -1 for a goal by A / B under ``o``, else 0.

The rules here are written a second time, in plain Python on one board
(:func:`resolve_moves`), independent of the array rules that drive the engine
(:func:`soccer2d.grid.game.apply_moves`); the tests check the two agree.
The draw of ``GridSoccer(draw_probability=...)`` is a way of ending training
games, not a move rule, and is not part of these probabilities.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from .rules import LITTMAN_1994, NO_TEAM, STAND, GridSoccerRules

#: (row change, col change) of N, S, W, E; rows grow southwards.
_STEPS = {0: (-1, 0), 1: (1, 0), 2: (0, -1), 3: (0, 1)}

#: Largest number of single-board move resolutions :func:`transition_table` will run.
TRANSITION_TABLE_LIMIT = 5_000_000


def resolve_moves(
    rules: GridSoccerRules,
    positions: Sequence[tuple[int, int]],
    holder: int,
    actions: Sequence[int],
    order: Sequence[int],
) -> tuple[list[tuple[int, int]], int, int]:
    """Run the moves of one step on one board, in ``order``.

    Parameters
    ----------
    rules : GridSoccerRules
    positions : sequence of 2k (row, col)
        Team A's players first.
    holder : int
        Player holding the ball.
    actions : sequence of 2k int
        0..4 = N, S, W, E, stand.
    order : sequence of 2k int
        A permutation of the players: whose move runs first, second, ...

    Returns
    -------
    positions : list of 2k (row, col)
    holder : int
    scorer : int
        0 (team A) or 1 (team B) if that team scored (the moves after the goal
        are not executed), else -1.
    """
    h, w, k = rules.height, rules.width, rules.team_size
    pos = [tuple(p) for p in positions]
    for player in order:
        act = actions[player]
        if act == STAND:
            continue
        dr, dc = _STEPS[act]
        r, c = pos[player]
        to = (r + dr, c + dc)
        if not (0 <= to[0] < h and 0 <= to[1] < w):
            team = 0 if player < k else 1
            attacked_end = w if team == 0 else -1
            if holder == player and r in rules.goal_rows and to[1] == attacked_end:
                return pos, holder, team
            continue  # off the board elsewhere: the move does not happen
        if to in pos:
            # Bump: no move; a carrier loses the ball to the stationary player.
            if holder == player:
                holder = pos.index(to)
            continue
        pos[player] = to
    return pos, holder, NO_TEAM


def _check_state_actions(rules: GridSoccerRules, state: int, actions: Sequence[int]) -> tuple[int, ...]:
    if isinstance(state, bool) or not isinstance(state, (int, np.integer)) or not 0 <= state < rules.n_states:
        raise ValueError(f"state must be an int in 0..{rules.n_states - 1}, got {state!r}")
    acts = tuple(actions)
    if len(acts) != rules.n_players or not all(
        isinstance(x, (int, np.integer)) and not isinstance(x, bool) and 0 <= x <= STAND for x in acts
    ):
        raise ValueError(
            f"actions must be {rules.n_players} ints in 0..4 (N, S, W, E, stand), team A first; got {acts!r}"
        )
    return tuple(int(x) for x in acts)


def transition_outcomes(
    state: int, actions: Sequence[int], rules: GridSoccerRules = LITTMAN_1994
) -> list[tuple[int, float, float]]:
    """All outcomes of one step from ``state`` under the joint action ``actions``.

    Parameters
    ----------
    state : int
        In ``range(rules.n_states)``.
    actions : sequence of 2k int
        Team A's players first; 0..4 = N, S, W, E, stand.
    rules : GridSoccerRules

    Returns
    -------
    list of (next_state, probability, reward_a)
        Sorted by (next_state, reward_a), one entry per distinct pair;
        probabilities sum to 1. ``reward_a`` is team A's reward (team B gets
        its negative).
    """
    acts = _check_state_actions(rules, state, actions)
    positions, holder = rules.decode(np.int64(state))
    positions = [tuple(p) for p in positions.tolist()]
    orders = list(itertools.permutations(range(rules.n_players)))
    p_order = 1.0 / len(orders)
    starts = rules.start_states.tolist()
    merged: dict[tuple[int, float], float] = {}
    moved_pos, moved_holder = [], []
    for order in orders:
        pos, hold, scorer = resolve_moves(rules, positions, int(holder), acts, order)
        if scorer == NO_TEAM:
            moved_pos.append(pos)
            moved_holder.append(hold)
        else:
            reward = 1.0 if scorer == 0 else -1.0
            for start in starts:
                key = (start, reward)
                merged[key] = merged.get(key, 0.0) + p_order / len(starts)
    if moved_pos:
        for moved in rules.encode(np.array(moved_pos), np.array(moved_holder)).tolist():
            key = (moved, 0.0)
            merged[key] = merged.get(key, 0.0) + p_order
    return [(s, p, r) for (s, r), p in sorted(merged.items())]


@lru_cache(maxsize=4)
def transition_table(rules: GridSoccerRules = LITTMAN_1994) -> tuple[np.ndarray, np.ndarray]:
    """Every chance outcome of every (state, joint action), by enumeration.

    Outcome ``m = order * 2k + c`` of ``(s, j)`` is the move order
    ``itertools.permutations(range(2k))[order]`` followed, if it scores, by a
    reset with player ``c`` holding the ball; each has probability
    ``1 / ((2k)! * 2k)``. Joint action ``j = sum_i a_i 5**(2k-1-i)`` (player
    0 most significant).

    Returns
    -------
    next_states : int64 (n_states, 5**(2k), (2k)! * 2k)
    rewards_a : float64 (n_states, 5**(2k), (2k)! * 2k)
        Team A's reward.

    Both are read-only and cached per ``rules``. Cost: ``n_states * 5**(2k) *
    (2k)!`` single-board resolutions (38 000 for Littman's game); larger
    games raise ``ValueError`` (use :func:`transition_outcomes` per state).
    """
    n_s, n_j, n_p, n_o = rules.n_states, rules.n_joint_actions, rules.n_players, rules.n_orders
    work = n_s * n_j * n_o
    if work > TRANSITION_TABLE_LIMIT:
        raise ValueError(
            f"transition_table would resolve {work} boards (> {TRANSITION_TABLE_LIMIT}); "
            "use transition_outcomes(state, actions, rules) for the states you need"
        )
    positions, holders = rules.decode(np.arange(n_s))
    positions, holders = positions.tolist(), holders.tolist()
    joints = list(itertools.product(range(STAND + 1), repeat=n_p))
    orders = list(itertools.permutations(range(n_p)))
    moved_pos = np.empty((n_s, n_j, n_o, n_p, 2), dtype=np.int64)
    moved_holder = np.empty((n_s, n_j, n_o), dtype=np.int64)
    scorer = np.empty((n_s, n_j, n_o), dtype=np.int64)
    for s in range(n_s):
        for j, acts in enumerate(joints):
            for o, order in enumerate(orders):
                pos, hold, team = resolve_moves(rules, positions[s], holders[s], acts, order)
                moved_pos[s, j, o] = pos
                moved_holder[s, j, o] = hold
                scorer[s, j, o] = team
    moved = rules.encode(moved_pos, moved_holder)
    goal = (scorer != NO_TEAM)[..., None]
    next_states = np.where(goal, rules.start_states, moved[..., None]).reshape(n_s, n_j, n_o * n_p)
    reward = np.where(scorer == 0, 1.0, np.where(scorer == 1, -1.0, 0.0))
    rewards_a = np.repeat(reward, n_p, axis=-1)
    next_states.setflags(write=False)
    rewards_a.setflags(write=False)
    return next_states, rewards_a


@lru_cache(maxsize=2)
def dense_transition_model(rules: GridSoccerRules = LITTMAN_1994) -> tuple[np.ndarray, np.ndarray]:
    """Dense ``P`` and ``R`` of a 1 v 1 game.

    Returns
    -------
    P : float64 (n_states, 5, 5, n_states)
        ``P[s, a_A, a_B, s']``; each ``P[s, a_A, a_B]`` sums to 1.
    R : float64 (n_states, 5, 5)
        Team A's expected reward ``sum_{s'} P * r``; team B's is ``-R``.

    Read-only, cached per ``rules``. Littman's game: 760 x 5 x 5 x 760
    (115 MB).
    """
    if rules.team_size != 1:
        raise ValueError(
            f"dense_transition_model is for team_size == 1, got {rules.team_size}; use transition_table"
        )
    next_states, rewards_a = transition_table(rules)
    n_s, n_j, n_m = next_states.shape
    P = np.zeros((n_s, n_j, n_s))
    s_idx = np.arange(n_s)[:, None, None]
    j_idx = np.arange(n_j)[None, :, None]
    np.add.at(P, (s_idx, j_idx, next_states), 1.0 / n_m)
    R = rewards_a.mean(axis=-1)
    P = P.reshape(n_s, 5, 5, n_s)
    R = R.reshape(n_s, 5, 5)
    P.setflags(write=False)
    R.setflags(write=False)
    return P, R
