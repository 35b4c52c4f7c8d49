"""What every value-based tabular learner holds: the table, its hyper-parameters, the counter, the rng.

:class:`EpsilonGreedyTable` is the one shared piece of Q-learning, SARSA,
Dyna-Q and the joint-action learner: it validates the hyper-parameters, owns
``Q`` (S, A), ``n_updates`` and the Generator, and acts epsilon-greedily.
Each learner adds only its own ``update`` rule. ``state_dict()`` /
``load_state_dict()`` (:class:`~hila.learners._state.Stateful`) save and restore
``Q``, the counters and the Generator's state.
"""

from __future__ import annotations

from typing import Union

import numpy as np

from hila.learners._state import Stateful, schedule_description
from hila.learners._tabular import check_count, check_real, check_rng, check_step_size, check_unit, state_rows
from hila.schedules import Constant, Schedule, as_schedule
from hila.selection import _epsilon_greedy_list, epsilon_greedy

_FLOAT64 = np.dtype(np.float64)
_GENERATOR = np.random.Generator


def check_hyperparameters(alpha: float, gamma: float, epsilon: Union[float, Schedule],
                          rng: np.random.Generator):
    """Validate (alpha in (0, 1], gamma in [0, 1], epsilon in [0, 1] or a schedule, a Generator)."""
    if not callable(epsilon):
        check_unit("epsilon", epsilon)  # a probability (a schedule is checked when evaluated)
    return (check_step_size("alpha", alpha), check_unit("gamma", gamma),
            as_schedule(epsilon, "epsilon"), check_rng(rng))


class EpsilonGreedyTable(Stateful):
    """A table ``Q`` (S, A) with epsilon-greedy acting.

    Parameters
    ----------
    n_states, n_actions : int
        Table size ``S`` and ``A`` (>= 1).
    alpha : float
        Step size in (0, 1].
    gamma : float
        Discount in [0, 1].
    epsilon : float or callable
        Exploration probability in [0, 1], or a schedule ``f(step) -> float``
        evaluated at ``step = n_updates`` (the number of ``update`` calls so far).
    rng : numpy.random.Generator
        Source of all randomness of this learner.
    initial_value : float
        Initial value of every ``Q[s, a]`` (default 0).
    """

    def __init__(self, n_states: int, n_actions: int, *, alpha: float, gamma: float,
                 epsilon: Union[float, Schedule], rng: np.random.Generator,
                 initial_value: float = 0.0) -> None:
        n_states = check_count("n_states", n_states)
        n_actions = check_count("n_actions", n_actions)
        self.alpha, self.gamma, self.epsilon, self.rng = check_hyperparameters(alpha, gamma, epsilon, rng)
        self.Q = np.full((n_states, n_actions), check_real("initial_value", initial_value))
        self.n_updates = 0

    def act(self, state: Union[int, np.ndarray], *, explore: bool = True) -> Union[int, np.ndarray]:
        """Epsilon-greedy action(s) for ``state`` (int -> int, (B,) -> (B,)).

        ``explore=False`` acts greedily (ties still broken at random).
        """
        if explore:
            schedule, step = self.epsilon, self.n_updates
            # A constant schedule's value, without the call (which only checks the step).
            epsilon = schedule.value if type(schedule) is Constant and type(step) is int and step >= 0 \
                else schedule(step)
        else:
            epsilon = 0.0
        Q, rng = self.Q, self.rng
        if (type(state) is int and type(Q) is np.ndarray and Q.dtype is _FLOAT64 and Q.ndim == 2
                and type(rng) is _GENERATOR and type(epsilon) is float and 0.0 <= epsilon <= 1.0):
            n_states, n_actions = Q.shape
            if 0 <= state < n_states and 0 < n_actions <= 64:
                # One state: what epsilon_greedy(Q[state], ...) does on its lean path, minus its checks.
                return _epsilon_greedy_list(Q[state].tolist(), epsilon, rng)
        return epsilon_greedy(state_rows(Q, state), epsilon, rng)

    # --- state (hila.learners._state.Stateful) ----------------------------------------
    def _state_tables(self) -> dict[str, np.ndarray]:
        return {"Q": self.Q}

    def _state_config(self) -> dict:
        return {"shape": list(self.Q.shape), "alpha": self.alpha, "gamma": self.gamma,
                "epsilon": schedule_description(self.epsilon)}
