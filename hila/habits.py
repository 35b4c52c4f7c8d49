"""Shooting-habit statistics of opponent forwards (HILA, section 4.1, "Goaltending").

HILA: "The goalie should observe and make statistics of the shooting habit of
the opponent forwards, predict their shooting tendency and adjust his own
interception point to the ball." The paper gives no formula; this is ours.

The goal mouth ``[-half_goal, +half_goal]`` (the ``y`` where a shot crosses
the goal line) is cut into ``n_bins`` equal parts (3: the low-``y`` third,
the centre third, the high-``y`` third). Per shooter ``i`` and bin ``k`` the
statistics are the number of observed shots ``n[i, k]`` and the sum of their
crossing ``y``, ``s[i, k]``. A symmetric prior of ``prior`` pseudo-shots per
bin, each at the bin's centre ``c_k``, gives

* the *tendency* (the shooter's bin probabilities)
  ``p[i, k] = (n[i, k] + prior) / (sum_k n[i, k] + n_bins * prior)``;
* the *predicted crossing* ``y_hat[i] = (s[i, k*] + prior * c_k*) / (n[i, k*] + prior)``,
  the smoothed mean ``y`` of the shooter's most frequent bin
  ``k* = argmax_k (n[i, k] + prior)``. Ties go to the bin nearest the centre of
  the goal (then the lower ``y``), so a shooter never seen is predicted to aim
  at the centre (``y_hat = 0`` for an odd ``n_bins``).

The prior keeps one early shot from dominating: with ``prior = 1`` a single
shot to the left makes the left bin the most frequent one (2 vs 1) and its
prediction the mean of that shot and the bin centre.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ShotHabits"]


class ShotHabits:
    """Per-shooter counts of where shots cross the goal line, and the predicted side.

    Parameters
    ----------
    n_shooters : int
        Number of shooters ``I`` (>= 1), identified by index ``0 .. I - 1``.
    half_goal : float
        Half the goal width (> 0); crossings are ``y`` in ``[-half_goal, half_goal]``.
    n_bins : int
        Number of equal parts of the goal mouth (>= 1; default 3, the thirds).
    prior : float
        Pseudo-shots per bin at the bin centre (>= 0; default 1).

    Attributes
    ----------
    counts : numpy.ndarray, float, shape (I, n_bins)
        Observed shots per shooter and bin.
    sums : numpy.ndarray, float, shape (I, n_bins)
        Sum of the observed crossing ``y`` per shooter and bin.
    edges : numpy.ndarray, float, shape (n_bins + 1,)
        Bin edges from ``-half_goal`` to ``half_goal``.
    centres : numpy.ndarray, float, shape (n_bins,)
        Bin centres.
    """

    def __init__(self, n_shooters: int, half_goal: float, *, n_bins: int = 3,
                 prior: float = 1.0) -> None:
        for name, v, low in (("n_shooters", n_shooters, 1), ("n_bins", n_bins, 1)):
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {v!r}")
        if not np.isfinite(half_goal) or half_goal <= 0:
            raise ValueError(f"half_goal must be a finite number > 0, got {half_goal!r}")
        if not np.isfinite(prior) or prior < 0:
            raise ValueError(f"prior must be a finite number >= 0, got {prior!r}")
        self.n_shooters, self.n_bins = int(n_shooters), int(n_bins)
        self.half_goal, self.prior = float(half_goal), float(prior)
        self.edges = np.linspace(-self.half_goal, self.half_goal, self.n_bins + 1)
        self.centres = 0.5 * (self.edges[:-1] + self.edges[1:])
        self.counts = np.zeros((self.n_shooters, self.n_bins))
        self.sums = np.zeros((self.n_shooters, self.n_bins))
        # Tie-break order: nearest the goal centre first, then lower y.
        self._rank = np.lexsort((np.arange(self.n_bins), np.abs(self.centres)))

    def _shooters(self, shooter) -> np.ndarray:
        i = np.asarray(shooter)
        if i.dtype.kind not in "iu":
            raise TypeError(f"shooter must be integer indices, got dtype {i.dtype}")
        if i.size and ((i < 0).any() or (i >= self.n_shooters).any()):
            raise ValueError(f"shooter must be in [0, {self.n_shooters}), got {np.unique(i).tolist()}")
        return i.astype(np.int64)

    def bin_of(self, y: np.ndarray | float) -> np.ndarray:
        """Bin index of crossings ``y`` (any shape); ``y = half_goal`` is in the last bin.

        Raises ``ValueError`` for a ``y`` outside the goal mouth or not finite
        (the caller decides what a wide shot counts as).
        """
        y = np.asarray(y, dtype=float)
        if not np.isfinite(y).all() or (np.abs(y) > self.half_goal).any():
            raise ValueError(f"crossing y must be finite and in [-{self.half_goal}, {self.half_goal}]")
        k = np.floor((y + self.half_goal) / (2.0 * self.half_goal) * self.n_bins).astype(np.int64)
        return np.minimum(k, self.n_bins - 1)

    def observe(self, shooter: np.ndarray | int, y: np.ndarray | float) -> None:
        """Record shots: ``shooter`` int (K,) (or scalar) crossed the goal line at ``y`` (K,)."""
        i = np.atleast_1d(self._shooters(shooter))
        yy = np.atleast_1d(np.asarray(y, dtype=float))
        if i.shape != yy.shape or i.ndim != 1:
            raise ValueError(f"shooter and y must have the same shape (K,), got {i.shape} and {yy.shape}")
        k = self.bin_of(yy)
        np.add.at(self.counts, (i, k), 1.0)
        np.add.at(self.sums, (i, k), yy)

    def tendency(self) -> np.ndarray:
        """Bin probabilities ``p`` (I, n_bins), rows on the simplex (uniform before any shot).

        With ``prior = 0`` a shooter never seen gets the uniform row.
        """
        n = self.counts + self.prior
        tot = n.sum(axis=1, keepdims=True)
        return np.where(tot > 0, n / np.where(tot > 0, tot, 1.0), 1.0 / self.n_bins)

    def most_frequent_bin(self) -> np.ndarray:
        """``k*`` per shooter, int (I,): the argmax of ``counts + prior``, ties to the centre."""
        n = (self.counts + self.prior)[:, self._rank]          # bins in tie-break order
        return self._rank[np.argmax(n, axis=1)]                 # argmax takes the first maximum

    def predict(self, shooter: np.ndarray | int | None = None) -> np.ndarray:
        """Predicted crossing ``y_hat`` of ``shooter`` (any shape; ``None``: all, shape (I,)).

        Values lie in ``[-half_goal, half_goal]`` (a mean of points of one bin).
        """
        k = self.most_frequent_bin()
        rows = np.arange(self.n_shooters)
        num = self.sums[rows, k] + self.prior * self.centres[k]
        den = self.counts[rows, k] + self.prior
        y_hat = np.where(den > 0, num / np.where(den > 0, den, 1.0), self.centres[k])
        if shooter is None:
            return y_hat
        return y_hat[self._shooters(shooter)]
