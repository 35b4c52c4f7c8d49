"""Minimax-Q for two-player zero-sum Markov games (Littman 1994).

The learner (maximiser) picks ``a``, the opponent (minimiser) picks ``o``, the
learner receives ``r`` (the opponent ``-r``). Littman's update, for
``(s, a, o, r, s')``::

    Q(s, a, o) <- Q(s, a, o) + alpha * [r + gamma * V(s') - Q(s, a, o)]

then the mixed policy and value of the matrix game ``Q(s, ., .)``::

    pi(s) = argmax_{pi in simplex} min_o sum_a pi_a Q(s, a, o)
    V(s)  = min_o sum_a pi(s)_a Q(s, a, o)

found by the linear program (variables ``pi_1..pi_A, v``; maximise ``v``)::

    minimise  -v
    subject to v - sum_a pi_a Q(s, a, o) <= 0   for every o
               sum_a pi_a = 1,  0 <= pi_a <= 1,  v free

solved with ``scipy.optimize.linprog(method="highs")``. ``V(s') := 0`` when ``s'``
is terminal. Acting samples from ``pi(s)`` with probability ``1 - epsilon``
and uniformly otherwise (Littman's "explor" parameter).
"""

from __future__ import annotations

from typing import Union

import numpy as np
from scipy.optimize import linprog

from hila.learners._state import Stateful, schedule_description
from hila.learners._tabular import (
    check_count,
    check_real,
    check_step_size,
    check_table,
    check_unit,
    common_shape,
    done_batch,
    index_batch,
    is_index,
    reward_batch,
)
from hila.schedules import Schedule
from hila.learners.value_table import check_hyperparameters
from hila.selection import sample_categorical

__all__ = ["solve_matrix_game", "minimax_q_update", "MinimaxQLearner"]


def solve_matrix_game(payoff: np.ndarray) -> tuple[np.ndarray, float]:
    """Maximin mixed strategy and value of a zero-sum matrix game for the row player.

    Parameters
    ----------
    payoff : array_like, shape (A, O)
        ``payoff[a, o]``: what the row player (maximiser) gets when it plays ``a``
        and the column player plays ``o``. Finite.

    Returns
    -------
    pi : numpy.ndarray, shape (A,)
        Row player's maximin strategy (non-negative, sums to 1).
    value : float
        ``max_pi min_o pi @ payoff[:, o]``.
    """
    M = np.asarray(payoff)
    if M.dtype.kind not in "biuf":
        raise TypeError(f"payoff must be an array of real numbers, got dtype {M.dtype}")
    M = M.astype(np.float64, copy=False)
    if M.ndim != 2 or 0 in M.shape:
        raise ValueError(f"payoff must have shape (A, O) with A, O >= 1, got {M.shape}")
    if not np.isfinite(M).all():
        raise ValueError("payoff must be finite")
    n_actions, n_opponent = M.shape
    # The maximin strategy does not change with the scale of the payoffs; HiGHS treats
    # entries above 1e20 as infinite and drops those below 1e-9, so extreme payoffs are
    # rescaled to max |payoff| = 1 for the LP (the value is computed on the original M).
    scale = float(np.abs(M).max())
    M_lp = M / scale if scale > 0.0 and not 1e-3 <= scale <= 1e3 else M
    c = np.zeros(n_actions + 1)
    c[-1] = -1.0
    A_ub = np.hstack([-M_lp.T, np.ones((n_opponent, 1))])
    b_ub = np.zeros(n_opponent)
    A_eq = np.ones((1, n_actions + 1))
    A_eq[0, -1] = 0.0
    bounds = [(0.0, 1.0)] * n_actions + [(None, None)]
    result = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=[1.0], bounds=bounds, method="highs")
    if result.status != 0:  # cannot happen for a finite matrix: the LP is feasible and bounded
        raise RuntimeError(f"linprog failed on the matrix game: {result.message}")
    pi = np.clip(result.x[:n_actions], 0.0, None)  # remove solver round-off below 0
    pi = pi / pi.sum()
    value = float(np.min(pi @ M))
    return pi, value


def minimax_q_update(
    Q: np.ndarray,
    V: np.ndarray,
    pi: np.ndarray,
    s: Union[int, np.ndarray],
    a: Union[int, np.ndarray],
    o: Union[int, np.ndarray],
    r: Union[float, np.ndarray],
    s_next: Union[int, np.ndarray],
    done: Union[bool, np.ndarray],
    alpha: float,
    gamma: float,
) -> Union[float, np.ndarray]:
    """One minimax-Q backup plus the LP re-solve of the updated states, in place (Littman 1994).

    ``Q[s, a, o] += alpha * (r + gamma * (1 - done) * V[s_next] - Q[s, a, o])``, then
    ``pi[s], V[s] = solve_matrix_game(Q[s])`` for every updated ``s``.

    Batched semantics: all targets use ``V`` before the update; duplicates of
    ``(s, a, o)`` accumulate (``np.add.at``); each distinct ``s`` is re-solved once.

    Parameters
    ----------
    Q : numpy.ndarray, float, shape (S, A, O)
        Joint action values, updated in place.
    V : numpy.ndarray, float, shape (S,)
        State values, updated in place.
    pi : numpy.ndarray, float, shape (S, A)
        Mixed policies, updated in place.
    s, a, o, s_next : int or int array, shape (B,)
        State, own action, opponent action, next state.
    r : float or float array, shape (B,)
        Learner's reward (the opponent's is ``-r``).
    done : bool or bool array, shape (B,)
        True where ``s_next`` is terminal.
    alpha : float
        Step size in (0, 1].
    gamma : float
        Discount in [0, 1].

    Returns
    -------
    float or numpy.ndarray, shape (B,)
        TD errors before the update.
    """
    check_table("Q", Q, 3)
    check_table("V", V, 1)
    check_table("pi", pi, 2)
    n_states, n_actions, n_opponent = Q.shape
    if V.shape != (n_states,) or pi.shape != (n_states, n_actions):
        raise ValueError(
            f"V must have shape ({n_states},) and pi ({n_states}, {n_actions}) for Q of shape "
            f"{Q.shape}, got {V.shape} and {pi.shape}"
        )
    alpha = check_step_size("alpha", alpha)
    gamma = check_unit("gamma", gamma)
    s = index_batch("s", s, n_states)
    a = index_batch("a", a, n_actions)
    o = index_batch("o", o, n_opponent)
    s_next = index_batch("s_next", s_next, n_states)
    shape = common_shape(s=s, a=a, o=o, s_next=s_next)
    r = reward_batch("r", r, shape)
    done = done_batch(done, shape)
    s1, a1, o1, sn1, r1, done1 = np.atleast_1d(s, a, o, s_next, r, done)
    target = np.where(done1, r1 + 0.0, r1 + gamma * V[sn1])
    td = target - Q[s1, a1, o1]
    np.add.at(Q, (s1, a1, o1), (alpha * td).astype(Q.dtype, copy=False))
    for state in np.unique(s1):
        pi[state], V[state] = solve_matrix_game(Q[state])
    return float(td[0]) if not shape else td


class MinimaxQLearner(Stateful):
    """Minimax-Q learner for two-player zero-sum games (Littman 1994).

    Parameters
    ----------
    n_states : int
        Number of states (>= 1).
    n_actions, n_opponent_actions : int
        Own and opponent action counts (>= 1).
    alpha : float
        Step size in (0, 1].
    gamma : float
        Discount in [0, 1].
    epsilon : float or callable
        Probability of a uniformly random action (or a schedule of ``n_updates``).
    rng : numpy.random.Generator
        Source of randomness.
    initial_value : float
        Initial ``Q[s, a, o]`` (Littman used 1); ``V`` starts at the same value and
        ``pi`` uniform, which is the solution of a constant matrix game.

    Attributes
    ----------
    Q : numpy.ndarray, shape (S, A, O)
    V : numpy.ndarray, shape (S,)
    pi : numpy.ndarray, shape (S, A)
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        n_opponent_actions: int,
        *,
        alpha: float,
        gamma: float,
        epsilon: Union[float, Schedule],
        rng: np.random.Generator,
        initial_value: float = 0.0,
    ) -> None:
        n_states = check_count("n_states", n_states)
        n_actions = check_count("n_actions", n_actions)
        n_opponent_actions = check_count("n_opponent_actions", n_opponent_actions)
        self.alpha, self.gamma, self.epsilon, self.rng = check_hyperparameters(alpha, gamma, epsilon, rng)
        value = check_real("initial_value", initial_value)
        self.Q = np.full((n_states, n_actions, n_opponent_actions), value)
        self.V = np.full(n_states, value)
        self.pi = np.full((n_states, n_actions), 1.0 / n_actions)
        self.n_updates = 0

    def act(self, state: Union[int, np.ndarray], *, explore: bool = True) -> Union[int, np.ndarray]:
        """Sample from ``pi[state]``, or uniformly with probability epsilon (int -> int, (B,) -> (B,))."""
        n_states, n_actions = self.pi.shape
        if not is_index(state, n_states):
            state = index_batch("state", state, n_states)
        epsilon = check_unit("epsilon", self.epsilon(self.n_updates)) if explore else 0.0
        # One draw from the mixture (1 - eps) * pi + eps * uniform: the same distribution as
        # "uniform with probability eps, else pi".
        mixed = (1.0 - epsilon) * self.pi[state] + epsilon / n_actions
        return sample_categorical(mixed, self.rng)

    def update(
        self,
        state: Union[int, np.ndarray],
        action: Union[int, np.ndarray],
        opponent_action: Union[int, np.ndarray],
        reward: Union[float, np.ndarray],
        next_state: Union[int, np.ndarray],
        done: Union[bool, np.ndarray],
    ) -> Union[float, np.ndarray]:
        """Apply :func:`minimax_q_update`; return the TD error(s)."""
        td = minimax_q_update(
            self.Q, self.V, self.pi, state, action, opponent_action, reward, next_state, done,
            self.alpha, self.gamma,
        )
        self.n_updates += 1
        return td

    # --- state (state_dict / load_state_dict) ------------------------------------------
    def _state_tables(self) -> dict[str, np.ndarray]:
        return {"Q": self.Q, "V": self.V, "pi": self.pi}

    def _state_config(self) -> dict:
        return {"shape": list(self.Q.shape), "alpha": self.alpha, "gamma": self.gamma,
                "epsilon": schedule_description(self.epsilon)}
