"""Linear learning automata L_R-I and L_R-P (Narendra & Thathachar 1989, ch. 4).

An automaton keeps action probabilities ``p = probs[s]`` (one row of the
simplex per state) and, after taking action ``a`` and receiving a
reinforcement ``r`` in ``[-1, 1]``, moves ``p``:

* reward (``r > 0``), both schemes, with ``c = reward_rate * r``::

      p <- p + c * (e_a - p)

  (``e_a`` is the unit vector of ``a``: ``p_a`` grows, all others shrink by the factor ``1 - c``);
* penalty (``r < 0``): L_R-I ("reward-inaction") leaves ``p`` unchanged; L_R-P
  ("reward-penalty"), with ``c = penalty_rate * |r|``::

      p_a <- (1 - c) p_a
      p_j <- (1 - c) p_j + c / (A - 1)          for j != a

* ``r = 0``: unchanged.

The graded reinforcement ``r`` in ``[-1, 1]`` (an S-model automaton) fits
HILA, whose effective reward ``r_i(t) = W_i(t) * R(t)`` (section 3.2, step 6)
lies in ``[-1, 1]`` when ``R`` does, because the weights ``W_i`` are in ``[0, 1]``.
A 0/1 reward of a P-model automaton is the special case ``r in {-1, +1}``.

Both updates map the simplex onto itself exactly (the sum stays
``(1 - c) * 1 + c = 1``); the rows are renormalised only to remove the float
rounding drift, which is below 1e-12 per step (tested).
"""

from __future__ import annotations

from typing import Union

import numpy as np

from hila.learners._state import Stateful
from hila.learners._tabular import (
    check_count,
    check_rng,
    check_step_size,
    check_table,
    check_unit,
    common_shape,
    index_batch,
    reward_batch,
    state_rows,
)
from hila.selection import sample_categorical

__all__ = [
    "linear_reward_inaction_update",
    "linear_reward_penalty_update",
    "LearningAutomaton",
]


def linear_reward_inaction_update(
    probs: np.ndarray,
    s: Union[int, np.ndarray],
    a: Union[int, np.ndarray],
    r: Union[float, np.ndarray],
    reward_rate: float,
    *,
    renormalise: bool = True,
) -> None:
    """L_R-I update in place (Narendra & Thathachar 1989).

    ``r > 0``: ``probs[s] <- probs[s] + reward_rate * r * (e_a - probs[s])``; ``r <= 0``: unchanged.

    Parameters
    ----------
    probs : numpy.ndarray, float, shape (S, A)
        Action probabilities; each row updated must be on the simplex (within 1e-9).
    s, a : int or int array, shape (B,)
        States and actions taken.
    r : float or float array, shape (B,)
        Reinforcement in ``[-1, 1]``.
    reward_rate : float
        Step size ``a`` in (0, 1].
    renormalise : bool
        Divide each updated row by its sum (removes float drift only).

    Notes
    -----
    A batch with repeated states is applied in batch order, as if the samples
    came one after another (each state's k-th sample sees its first k - 1 updates).
    """
    _automaton_update(probs, s, a, r, check_step_size("reward_rate", reward_rate), 0.0, renormalise)


def linear_reward_penalty_update(
    probs: np.ndarray,
    s: Union[int, np.ndarray],
    a: Union[int, np.ndarray],
    r: Union[float, np.ndarray],
    reward_rate: float,
    penalty_rate: float,
    *,
    renormalise: bool = True,
) -> None:
    """L_R-P update in place (Narendra & Thathachar 1989).

    ``r > 0``: as :func:`linear_reward_inaction_update`. ``r < 0``, with ``c = penalty_rate * |r|``:
    ``p_a <- (1 - c) p_a`` and ``p_j <- (1 - c) p_j + c / (A - 1)`` for ``j != a``.

    Parameters
    ----------
    probs : numpy.ndarray, float, shape (S, A), A >= 2
        Action probabilities, rows on the simplex.
    s, a : int or int array, shape (B,)
        States and actions taken.
    r : float or float array, shape (B,)
        Reinforcement in ``[-1, 1]``.
    reward_rate : float
        Reward step size ``a`` in (0, 1].
    penalty_rate : float
        Penalty step size ``b`` in [0, 1] (``b = 0`` is L_R-I).
    renormalise : bool
        Divide each updated row by its sum (removes float drift only).

    Notes
    -----
    Repeated states in a batch are applied in batch order (see L_R-I).
    """
    _automaton_update(
        probs,
        s,
        a,
        r,
        check_step_size("reward_rate", reward_rate),
        check_unit("penalty_rate", penalty_rate),
        renormalise,
    )


def _automaton_update(probs, s, a, r, reward_rate, penalty_rate, renormalise) -> None:
    check_table("probs", probs, 2)
    n_states, n_actions = probs.shape
    if penalty_rate > 0.0 and n_actions < 2:
        raise ValueError("the L_R-P penalty needs at least 2 actions (it spreads c / (A - 1))")
    s = np.atleast_1d(index_batch("s", s, n_states))
    a = np.atleast_1d(index_batch("a", a, n_actions))
    shape = common_shape(s=s, a=a)
    r = reward_batch("r", r, shape)
    if (np.abs(r) > 1.0).any():
        raise ValueError("reinforcement r must be in [-1, 1]")
    rows = probs[s]
    if (rows < 0.0).any() or (np.abs(rows.sum(axis=1) - 1.0) > 1e-9).any():
        raise ValueError("probs rows being updated must be non-negative and sum to 1 (within 1e-9)")
    for selected in _rounds_of_distinct_states(s):
        _update_distinct(probs, s[selected], a[selected], r[selected], reward_rate, penalty_rate, renormalise)


def _rounds_of_distinct_states(s: np.ndarray) -> list[np.ndarray]:
    """Split batch positions into rounds: round k holds each state's k-th occurrence (in batch order)."""
    if s.size <= 1:
        return [np.arange(s.size)]
    order = np.argsort(s, kind="stable")
    s_sorted = s[order]
    positions = np.arange(s.size)
    group_start = np.maximum.accumulate(
        np.where(np.r_[True, s_sorted[1:] != s_sorted[:-1]], positions, 0)
    )
    rank = np.empty_like(positions)
    rank[order] = positions - group_start
    if rank.max() == 0:
        return [positions]
    return [np.flatnonzero(rank == k) for k in range(rank.max() + 1)]


def _update_distinct(probs, s, a, r, reward_rate, penalty_rate, renormalise) -> None:
    n_actions = probs.shape[1]
    p = probs[s]
    e_a = np.zeros_like(p)
    e_a[np.arange(s.size), a] = 1.0
    c_reward = np.where(r > 0.0, reward_rate * r, 0.0)[:, None]
    p = p + c_reward * (e_a - p)
    if penalty_rate > 0.0:
        c_penalty = np.where(r < 0.0, penalty_rate * -r, 0.0)[:, None]
        p = (1.0 - c_penalty) * p + (c_penalty / (n_actions - 1)) * (1.0 - e_a)
    if renormalise:
        p = p / p.sum(axis=1, keepdims=True)
    probs[s] = p


class LearningAutomaton(Stateful):
    """A table of linear learning automata, one per state (L_R-I or L_R-P).

    ``penalty_rate = 0`` gives L_R-I, ``penalty_rate > 0`` gives L_R-P.

    Parameters
    ----------
    n_states : int
        Number of states ``S`` (>= 1); each has its own probability row.
    n_actions : int
        Number of actions ``A`` (>= 1; >= 2 for L_R-P).
    reward_rate : float
        Reward step size in (0, 1].
    penalty_rate : float
        Penalty step size in [0, 1] (default 0, i.e. L_R-I).
    rng : numpy.random.Generator
        Samples the actions.

    Attributes
    ----------
    probs : numpy.ndarray, shape (S, A)
        Action probabilities, initially uniform.
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        *,
        reward_rate: float,
        penalty_rate: float = 0.0,
        rng: np.random.Generator,
    ) -> None:
        n_states = check_count("n_states", n_states)
        n_actions = check_count("n_actions", n_actions)
        self.reward_rate = check_step_size("reward_rate", reward_rate)
        self.penalty_rate = check_unit("penalty_rate", penalty_rate)
        if self.penalty_rate > 0.0 and n_actions < 2:
            raise ValueError("L_R-P (penalty_rate > 0) needs n_actions >= 2")
        self.rng = check_rng(rng)
        self.probs = np.full((n_states, n_actions), 1.0 / n_actions)
        self.n_updates = 0

    @property
    def scheme(self) -> str:
        """``"L_R-I"`` or ``"L_R-P"``."""
        return "L_R-P" if self.penalty_rate > 0.0 else "L_R-I"

    def act(self, state: Union[int, np.ndarray]) -> Union[int, np.ndarray]:
        """Sample action(s) from ``probs[state]`` (int -> int, (B,) -> (B,))."""
        return sample_categorical(state_rows(self.probs, state), self.rng)

    def update(
        self,
        state: Union[int, np.ndarray],
        action: Union[int, np.ndarray],
        reinforcement: Union[float, np.ndarray],
    ) -> None:
        """Apply the L_R-I / L_R-P update with reinforcement in [-1, 1]."""
        linear_reward_penalty_update(
            self.probs, state, action, reinforcement, self.reward_rate, self.penalty_rate
        )
        self.n_updates += 1

    # --- state (state_dict / load_state_dict) ------------------------------------------
    def _state_tables(self) -> dict[str, np.ndarray]:
        return {"probs": self.probs}

    def _state_config(self) -> dict:
        return {"shape": list(self.probs.shape), "reward_rate": self.reward_rate,
                "penalty_rate": self.penalty_rate}
