"""Tabular softmax policy gradient: REINFORCE with an optional baseline (Williams 1992).

Policy: ``pi(a | s) = exp(theta[s, a]) / sum_b exp(theta[s, b])`` on a table of
preferences ``theta`` (S, A). The gradient of ``log pi(a | s)`` with respect to
``theta[s]`` is ``e_a - pi(. | s)``, so the REINFORCE step for a return ``G``
(Williams 1992; Sutton & Barto 2018, sections 13.3-13.4) is::

    theta[s] <- theta[s] + alpha * (G - b(s)) * (e_a - pi(. | s))

where ``b(s)`` is a baseline (0 for plain REINFORCE). With a learned baseline
it is a per-state running estimate of the return,
``b(s) <- b(s) + baseline_rate * (G - b(s))``, updated after the policy step.
"""

from __future__ import annotations

from typing import Optional, Union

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
from hila.selection import sample_categorical, softmax

__all__ = ["reinforce_update", "discounted_returns", "SoftmaxPolicyGradient"]


def reinforce_update(
    theta: np.ndarray,
    s: Union[int, np.ndarray],
    a: Union[int, np.ndarray],
    G: Union[float, np.ndarray],
    alpha: float,
    baseline: Union[float, np.ndarray] = 0.0,
) -> Union[float, np.ndarray]:
    """REINFORCE step on softmax preferences, in place (Williams 1992).

    ``theta[s] += alpha * (G - baseline) * (e_a - softmax(theta[s]))``

    Batched semantics: every gradient is computed from ``theta`` before the
    update and the increments of samples sharing a state are summed (the
    gradient of a whole episode at fixed ``theta``).

    Parameters
    ----------
    theta : numpy.ndarray, float, shape (S, A)
        Preferences, updated in place.
    s, a : int or int array, shape (B,)
        States and actions taken.
    G : float or float array, shape (B,)
        Returns (or any weight of the score function); finite.
    alpha : float
        Step size > 0 (and finite).
    baseline : float or float array, shape (B,)
        Subtracted from ``G``; it changes the variance, not the expected step.

    Returns
    -------
    float or numpy.ndarray, shape (B,)
        The advantages ``G - baseline`` used.
    """
    check_table("theta", theta, 2)
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float, np.integer, np.floating)):
        raise TypeError(f"alpha must be a real number > 0, got {type(alpha).__name__}")
    if not (0.0 < alpha < np.inf):
        raise ValueError(f"alpha must be finite and > 0, got {alpha}")
    n_states, n_actions = theta.shape
    s = index_batch("s", s, n_states)
    a = index_batch("a", a, n_actions)
    shape = common_shape(s=s, a=a)
    advantage = reward_batch("G", G, shape) - reward_batch("baseline", baseline, shape)
    s1, a1, adv1 = np.atleast_1d(s, a, advantage)
    grad_log_pi = -softmax(theta[s1])
    grad_log_pi[np.arange(s1.size), a1] += 1.0
    np.add.at(theta, s1, (alpha * adv1)[:, None] * grad_log_pi)
    return float(adv1[0]) if not shape else advantage


def discounted_returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """Returns ``G_t = sum_k gamma**k * r_{t+k}`` of one episode.

    Parameters
    ----------
    rewards : array_like, shape (T,)
        Rewards ``r_0 .. r_{T-1}`` (``r_t`` follows the action at step ``t``).
    gamma : float
        Discount in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (T,)
    """
    gamma = check_unit("gamma", gamma)
    rewards = np.asarray(rewards, dtype=np.float64)
    if rewards.ndim != 1 or not np.isfinite(rewards).all():
        raise ValueError(f"rewards must be a finite 1-D array (T,), got shape {rewards.shape}")
    returns = np.empty_like(rewards)
    running = 0.0
    for t in range(rewards.size - 1, -1, -1):
        running = rewards[t] + gamma * running
        returns[t] = running
    return returns


class SoftmaxPolicyGradient(Stateful):
    """Tabular softmax policy trained by REINFORCE (Williams 1992).

    Parameters
    ----------
    n_states, n_actions : int
        Table size (>= 1).
    alpha : float
        Policy step size > 0.
    gamma : float
        Discount in [0, 1], used by :meth:`update_episode`.
    rng : numpy.random.Generator
        Samples the actions.
    baseline_rate : float, optional
        Step size in (0, 1] of a per-state running-return baseline; ``None``
        (default) for plain REINFORCE.

    Attributes
    ----------
    theta : numpy.ndarray, shape (S, A)
        Preferences (initially 0: uniform policy).
    baseline : numpy.ndarray, shape (S,)
        Baseline ``b(s)`` (stays 0 without ``baseline_rate``).
    """

    def __init__(
        self,
        n_states: int,
        n_actions: int,
        *,
        alpha: float,
        gamma: float,
        rng: np.random.Generator,
        baseline_rate: Optional[float] = None,
    ) -> None:
        n_states = check_count("n_states", n_states)
        n_actions = check_count("n_actions", n_actions)
        if isinstance(alpha, (bool, np.bool_)) or not isinstance(alpha, (int, float, np.integer, np.floating)) \
                or not 0 < alpha < np.inf:
            raise ValueError(f"alpha must be a finite number > 0, got {alpha!r}")
        self.alpha = float(alpha)
        self.gamma = check_unit("gamma", gamma)
        self.baseline_rate = (
            None if baseline_rate is None else check_step_size("baseline_rate", baseline_rate)
        )
        self.rng = check_rng(rng)
        self.theta = np.zeros((n_states, n_actions))
        self.baseline = np.zeros(n_states)
        self.n_updates = 0

    def policy(self, state: Union[int, np.ndarray]) -> np.ndarray:
        """``pi(. | state)``: shape (A,) for an int, (B, A) for (B,)."""
        return softmax(state_rows(self.theta, state))

    def act(self, state: Union[int, np.ndarray]) -> Union[int, np.ndarray]:
        """Sample action(s) from the softmax policy (int -> int, (B,) -> (B,))."""
        return sample_categorical(self.policy(state), self.rng)

    def update(
        self,
        state: Union[int, np.ndarray],
        action: Union[int, np.ndarray],
        G: Union[float, np.ndarray],
    ) -> Union[float, np.ndarray]:
        """One REINFORCE step per sample with return ``G``; returns the advantages.

        For a bandit (one-step episodes) ``G`` is the reward.
        """
        s = index_batch("state", state, self.theta.shape[0])
        advantage = reinforce_update(
            self.theta, s, action, G, self.alpha, baseline=self.baseline[s]
        )
        if self.baseline_rate is not None:
            np.add.at(self.baseline, np.atleast_1d(s), self.baseline_rate * np.atleast_1d(advantage))
        self.n_updates += 1
        return advantage

    def update_episode(
        self, states: np.ndarray, actions: np.ndarray, rewards: np.ndarray
    ) -> np.ndarray:
        """REINFORCE on one finished episode (Sutton & Barto 2018, section 13.3).

        Step ``t`` is weighted by ``gamma**t * (G_t - b(s_t))``, all computed at the
        ``theta`` and baseline before this call.

        Parameters
        ----------
        states, actions : int arrays, shape (T,)
            ``s_t`` and ``a_t``.
        rewards : float array, shape (T,)
            ``r_t`` received after ``a_t``.

        Returns
        -------
        numpy.ndarray, shape (T,)
            The returns ``G_t``.
        """
        s = np.atleast_1d(index_batch("states", states, self.theta.shape[0]))
        returns = discounted_returns(rewards, self.gamma)
        if returns.shape != s.shape:
            raise ValueError(f"rewards must have shape {s.shape} like states, got {returns.shape}")
        discount = self.gamma ** np.arange(s.size)
        advantage = returns - self.baseline[s]
        reinforce_update(self.theta, s, actions, discount * advantage, self.alpha)
        if self.baseline_rate is not None:
            np.add.at(self.baseline, s, self.baseline_rate * advantage)
        self.n_updates += 1
        return returns

    # --- state (state_dict / load_state_dict) ------------------------------------------
    def _state_tables(self) -> dict[str, np.ndarray]:
        return {"theta": self.theta, "baseline": self.baseline}

    def _state_config(self) -> dict:
        return {"shape": list(self.theta.shape), "alpha": self.alpha, "gamma": self.gamma,
                "baseline_rate": self.baseline_rate}
