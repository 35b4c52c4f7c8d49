"""Tabular SARSA, the on-policy TD control rule (Rummery & Niranjan 1994, "modified connectionist Q-learning").

Update, for a quintuple ``(s, a, r, s', a')`` where ``a'`` is the action the
behaviour policy actually takes in ``s'``::

    Q(s, a) <- Q(s, a) + alpha * [r + gamma * Q(s', a') - Q(s, a)]

with ``Q(s', a') := 0`` when ``s'`` is terminal.
"""

from __future__ import annotations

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
)
from hila.learners.value_table import EpsilonGreedyTable

__all__ = ["sarsa_update", "SarsaLearner"]


def sarsa_update(
    Q: np.ndarray,
    s: Union[int, np.ndarray],
    a: Union[int, np.ndarray],
    r: Union[float, np.ndarray],
    s_next: Union[int, np.ndarray],
    a_next: Union[int, np.ndarray],
    done: Union[bool, np.ndarray],
    alpha: float,
    gamma: float,
) -> Union[float, np.ndarray]:
    """One SARSA backup, in place (Rummery & Niranjan 1994).

    ``Q[s, a] += alpha * (r + gamma * (1 - done) * Q[s_next, a_next] - Q[s, a])``

    Batched semantics are those of :func:`hila.learners.q_learning_update`:
    all targets come from the table before the update and duplicates of
    ``(s, a)`` accumulate (``np.add.at``).

    Parameters
    ----------
    Q : numpy.ndarray, float, shape (S, A)
        Action-value table, updated in place.
    s, a, s_next, a_next : int or int array, shape (B,)
        State, action, next state and the next action chosen by the policy.
        ``a_next`` is ignored in the target where ``done`` but must still be a valid action.
    r : float or float array, shape (B,)
        Rewards (finite); a scalar is broadcast.
    done : bool or bool array, shape (B,)
        True where ``s_next`` is terminal; a scalar is broadcast.
    alpha : float
        Step size in (0, 1].
    gamma : float
        Discount in [0, 1].

    Returns
    -------
    float or numpy.ndarray, shape (B,)
        TD errors before the update.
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
        and is_index(a_next, n_actions)
        and is_plain_done(done)
    ):
        r = check_reward(r)
        q = float(Q[s, a])
        target = r + 0.0 if done else r + gamma * float(Q[s_next, a_next])
        td = target - q
        Q[s, a] = q + alpha * td
        return td
    check_table("Q", Q, 2)
    s = index_batch("s", s, n_states)
    a = index_batch("a", a, n_actions)
    s_next = index_batch("s_next", s_next, n_states)
    a_next = index_batch("a_next", a_next, n_actions)
    shape = common_shape(s=s, a=a, s_next=s_next, a_next=a_next)
    r = reward_batch("r", r, shape)
    done = done_batch(done, shape)
    s1, a1, sn1, an1, r1, done1 = np.atleast_1d(s, a, s_next, a_next, r, done)
    target = np.where(done1, r1 + 0.0, r1 + gamma * Q[sn1, an1])
    td = target - Q[s1, a1]
    add_at_pairs(Q, s1, a1, alpha * td)
    return float(td[0]) if not shape else td


class SarsaLearner(EpsilonGreedyTable):
    """Tabular SARSA learner with epsilon-greedy acting (Rummery & Niranjan 1994).

    On-policy: call ``a_next = act(s_next)`` first, then
    ``update(s, a, r, s_next, a_next, done)``, then take ``a_next``.

    Parameters: those of :class:`~hila.learners.value_table.EpsilonGreedyTable`.
    """

    def update(
        self,
        state: Union[int, np.ndarray],
        action: Union[int, np.ndarray],
        reward: Union[float, np.ndarray],
        next_state: Union[int, np.ndarray],
        next_action: Union[int, np.ndarray],
        done: Union[bool, np.ndarray],
    ) -> Union[float, np.ndarray]:
        """Apply :func:`sarsa_update` to ``self.Q``; return the TD error(s)."""
        td = sarsa_update(
            self.Q, state, action, reward, next_state, next_action, done, self.alpha, self.gamma
        )
        self.n_updates += 1
        return td
