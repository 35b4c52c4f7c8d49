"""Feeding a batch to a tabular learner as sequential updates would.

A batched tabular update sums the increments of duplicate ``(s, a)`` pairs
(see :func:`hila.learners.q_learning.q_learning_update`); with many envs in
the same state that multiplies the step size. :func:`distinct_rounds` splits a
batch into rounds without duplicates, to be applied one after another.
"""

from __future__ import annotations

import numpy as np

__all__ = ["distinct_rounds"]


def distinct_rounds(*keys: np.ndarray) -> list[np.ndarray]:
    """Split a batch into rounds in which every key tuple occurs at most once.

    Round ``k`` holds the ``k``-th occurrence (in batch order) of every tuple.
    A batched tabular update sums the increments of duplicate ``(s, a)``
    pairs (:func:`hila.learners.q_learning.q_learning_update`), so a batch of
    ``m`` copies of one pair would move ``Q[s, a]`` by ``m * alpha`` times the
    TD error; applying the rounds one after another gives each sample its own
    step ``alpha``, as sequential updates do.

    Parameters
    ----------
    *keys : int arrays, shape (B,), non-negative

    Returns
    -------
    list of numpy.ndarray of int64
        Indices into the batch, one array per round, covering ``range(B)`` once.
    """
    code = np.zeros(np.shape(keys[0]), dtype=np.int64)
    for k in keys:
        k = np.asarray(k, dtype=np.int64)
        code = code * (int(k.max(initial=0)) + 1) + k
    order = np.argsort(code, kind="stable")
    sorted_code = code[order]
    starts = np.r_[0, np.flatnonzero(np.diff(sorted_code)) + 1]
    lengths = np.diff(np.r_[starts, sorted_code.size])
    rank = np.empty_like(order)
    rank[order] = np.arange(sorted_code.size) - np.repeat(starts, lengths)
    return [np.flatnonzero(rank == r) for r in range(int(rank.max(initial=-1)) + 1)]
