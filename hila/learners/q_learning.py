"""Tabular Q-learning (Watkins 1989; Watkins & Dayan 1992).

Update, for a transition ``(s, a, r, s')``::

    Q(s, a) <- Q(s, a) + alpha * [r + gamma * max_a' Q(s', a') - Q(s, a)]

with the bootstrap term dropped (``max_a' Q(s', a') := 0``) when ``s'`` is terminal.
"""

from __future__ import annotations

import math
from typing import Union

import numpy as np

from hila.learners._tabular import (
    add_at_pairs,
    check_reward,
    check_step_size,
    check_table,
    check_unit,
    common_shape,
    done_batch,
    index_batch,
    is_index,
    is_plain_done,
    reward_batch,
    row_max,
)
from hila.learners.value_table import EpsilonGreedyTable

__all__ = ["q_learning_update", "QLearner"]

_FLOAT64 = np.dtype(np.float64)
_PLAIN_REAL = (float, int)
_isfinite = math.isfinite


def q_learning_update(
    Q: np.ndarray,
    s: Union[int, np.ndarray],
    a: Union[int, np.ndarray],
    r: Union[float, np.ndarray],
    s_next: Union[int, np.ndarray],
    done: Union[bool, np.ndarray],
    alpha: float,
    gamma: float,
) -> Union[float, np.ndarray]:
    """One Q-learning backup, in place (Watkins 1989).

    ``Q[s, a] += alpha * (r + gamma * (1 - done) * max(Q[s_next]) - Q[s, a])``

    Batched semantics: every TD target and TD error of the batch is computed
    from the table *before* the update; then ``alpha * td_error`` of each
    sample is added to its ``Q[s, a]``. Samples that share the same ``(s, a)``
    accumulate (their increments are summed with ``np.add.at``, none is lost).
    So a batch of one equals the scalar update, and a batch whose ``(s, a)``
    pairs are distinct and whose ``s_next`` rows are not among the updated
    ``s`` (or are terminal) equals the same updates applied one after another.

    Parameters
    ----------
    Q : numpy.ndarray, float, shape (S, A)
        Action-value table, updated in place.
    s, a, s_next : int or int array, shape (B,)
        States, actions taken and next states; ``0 <= s, s_next < S``, ``0 <= a < A``.
    r : float or float array, shape (B,)
        Rewards (finite). A scalar is broadcast to the batch.
    done : bool or bool array, shape (B,)
        True where ``s_next`` is terminal. A scalar is broadcast to the batch.
    alpha : float
        Step size in (0, 1].
    gamma : float
        Discount factor in [0, 1].

    Returns
    -------
    float or numpy.ndarray, shape (B,)
        TD errors ``r + gamma * (1 - done) * max(Q[s_next]) - Q[s, a]`` before the update.
    """
    if type(Q) is not np.ndarray or Q.ndim != 2:
        check_table("Q", Q, 2)
    if not (type(alpha) is float and 0.0 < alpha <= 1.0):
        alpha = check_step_size("alpha", alpha)
    if not (type(gamma) is float and 0.0 <= gamma <= 1.0):
        gamma = check_unit("gamma", gamma)
    n_states, n_actions = Q.shape
    if (
        is_index(s, n_states)
        and is_index(a, n_actions)
        and is_index(s_next, n_states)
        and is_plain_done(done)
    ):
        r = check_reward(r)
        return _q_learning_scalar(Q, s, a, float(Q[s, a]), r, s_next, done, alpha, gamma)
    return _q_learning_batch(Q, s, a, r, s_next, done, alpha, gamma)


def _q_learning_scalar(Q, s, a, q, r, s_next, done, alpha, gamma):
    """The backup of one checked transition (plain ints, ``q = Q[s, a]`` as a float, a
    finite reward): direct indexing and float math, no temporary arrays."""
    if done:
        target = r + 0.0
    else:
        row = Q[s_next]
        target = r + gamma * (max(row.tolist()) if row.shape[0] <= 32 else float(row.max()))
    td = target - q
    Q[s, a] = q + alpha * td
    return td


def _q_learning_batch(Q, s, a, r, s_next, done, alpha, gamma):
    check_table("Q", Q, 2)
    n_states, n_actions = Q.shape
    s = index_batch("s", s, n_states)
    a = index_batch("a", a, n_actions)
    s_next = index_batch("s_next", s_next, n_states)
    shape = common_shape(s=s, a=a, s_next=s_next)
    r = reward_batch("r", r, shape)
    done = done_batch(done, shape)
    s1, a1, sn1 = np.atleast_1d(s, a, s_next)
    r1, done1 = np.atleast_1d(r, done)
    target = np.where(done1, r1 + 0.0, r1 + gamma * row_max(Q, sn1))
    td = target - Q[s1, a1]
    add_at_pairs(Q, s1, a1, alpha * td)
    return float(td[0]) if not shape else td


class QLearner(EpsilonGreedyTable):
    """Tabular Q-learner with epsilon-greedy acting (Watkins 1989).

    Holds the table ``Q`` (S, A), the update counter and the rng; the rule is
    :func:`q_learning_update`.

    Parameters: those of :class:`~hila.learners.value_table.EpsilonGreedyTable`.
    """

    def update(
        self,
        state: Union[int, np.ndarray],
        action: Union[int, np.ndarray],
        reward: Union[float, np.ndarray],
        next_state: Union[int, np.ndarray],
        done: Union[bool, np.ndarray],
    ) -> Union[float, np.ndarray]:
        """Apply :func:`q_learning_update` to ``self.Q``; return the TD error(s)."""
        Q, alpha, gamma = self.Q, self.alpha, self.gamma
        if (type(state) is type(action) is type(next_state) is int and (done is True or done is False)
                and type(reward) in _PLAIN_REAL and type(Q) is np.ndarray and Q.dtype is _FLOAT64 and Q.ndim == 2
                and type(alpha) is type(gamma) is float and 0.0 < alpha <= 1.0 and 0.0 <= gamma <= 1.0):
            # One plain transition: the checks of q_learning_update's scalar path, inline.
            n_states, n_actions = Q.shape
            if 0 <= state < n_states and 0 <= action < n_actions and 0 <= next_state < n_states and _isfinite(reward):
                td = _q_learning_scalar(Q, state, action, Q.item(state, action), reward, next_state, done,
                                        alpha, gamma)
                self.n_updates += 1
                return td
        td = q_learning_update(
            self.Q, state, action, reward, next_state, done, self.alpha, self.gamma
        )
        self.n_updates += 1
        return td
