"""Fuzzy matrices of HILA: the collaborative knowledge H(t) and H'(t).

Source: "A Hybrid Intelligent Learning Algorithm in MAS", section 3.2:
"Agents' collaborative knowledge, i.e. correlation of the interactive behaviors
between the agents and relationship between individual targets and integral
targets, are denoted by fuzzy matrixes H(t), H'(t) respectively."

Conventions used throughout the library
---------------------------------------
* ``H`` has shape ``(n, n)``: ``H[i, j]`` is the membership degree of "agent i's
  behaviour is interactively correlated with agent j" (in passing, section 4.1:
  the probability that ball holder ``i`` passes to ``j``).  Not symmetric in
  general: the row is the initiator.
* ``H_prime`` has shape ``(n, m)``: ``H_prime[i, k]`` is the membership degree of
  "agent i's individual target is related to the team's target k".  ``m = 1``
  (one global target, as in passing) is stored as shape ``(n, 1)``.
* Every entry is a fuzzy membership degree, a finite float in ``[0, 1]``.  Bad
  entries (outside the interval, NaN, inf) raise ``ValueError``; nothing is
  clipped.

The compositions below are the standard fuzzy-relation compositions
(Zadeh 1971): ``(S o R)[i, k] = max_j T(S[i, j], R[j, k])`` with the t-norm
``T = min`` (max-min) or ``T = product`` (max-product).  They are vectorised
numpy versions of ``skfuzzy.fuzzymath.maxmin_composition`` /
``maxprod_composition`` (whose Python double loop costs ~26 us for an 11 x 11
by 11 x 1 product, against ~3 us here); the tests check them against skfuzzy
on random matrices.
"""

from __future__ import annotations

import numpy as np
import skfuzzy

__all__ = [
    "check_membership_matrix",
    "check_H",
    "check_H_prime",
    "initial_H",
    "initial_H_prime",
    "maxmin_composition",
    "maxprod_composition",
    "compose",
    "COMPOSITIONS",
    "triangular_level_memberships",
    "fuzzy_level",
    "closeness_membership",
    "pass_probabilities",
]

COMPOSITIONS = ("maxmin", "maxprod")


def check_membership_matrix(M: np.ndarray, shape: tuple[int, int] | None = None,
                            name: str = "matrix") -> np.ndarray:
    """Validate a fuzzy membership matrix and return it as a float64 array.

    Parameters
    ----------
    M : array_like, shape (rows, cols)
        Membership degrees.
    shape : tuple of int, optional
        Required shape; ``None`` accepts any 2-d shape.
    name : str
        Name used in error messages (``"H"``, ``"H_prime"``, ...).

    Returns
    -------
    numpy.ndarray, shape (rows, cols), dtype float64
        The same values (a new array only when a dtype conversion was needed).

    Raises
    ------
    TypeError
        If ``M`` is not numeric.
    ValueError
        If ``M`` is not 2-d, has the wrong shape, or has an entry that is NaN,
        infinite or outside ``[0, 1]``.
    """
    try:
        arr = np.asarray(M)
    except ValueError as exc:  # a ragged nested sequence
        raise ValueError(f"{name} must be a rectangular 2-d array of membership degrees: {exc}") from None
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be a numeric array of membership degrees in [0, 1], "
                        f"got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    if arr.ndim != 2:
        raise ValueError(f"{name} must be a 2-d array, got shape {arr.shape}; "
                         "a single target is stored as shape (n, 1)")
    if shape is not None and arr.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {arr.shape}")
    if arr.size and not (arr.min() >= 0.0 and arr.max() <= 1.0):  # NaN fails both tests
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} has NaN or infinite entries; membership degrees must be "
                             "finite numbers in [0, 1]")
        raise ValueError(f"{name} entries must lie in [0, 1], got min {arr.min():.6g}, "
                         f"max {arr.max():.6g}")
    return arr


def check_H(H: np.ndarray, n_agents: int | None = None) -> np.ndarray:
    """Validate the interaction matrix ``H(t)``, shape ``(n, n)``, entries in [0, 1].

    Parameters
    ----------
    H : array_like, shape (n, n)
    n_agents : int, optional
        Required ``n``.

    Returns
    -------
    numpy.ndarray, shape (n, n), float64
    """
    arr = check_membership_matrix(H, None, "H")
    if arr.shape[0] != arr.shape[1] or arr.shape[0] < 1:
        raise ValueError(f"H must be square (n_agents, n_agents) with n_agents >= 1, "
                         f"got shape {arr.shape}")
    if n_agents is not None and arr.shape[0] != n_agents:
        raise ValueError(f"H must have shape ({n_agents}, {n_agents}), got {arr.shape}")
    return arr


def check_H_prime(H_prime: np.ndarray, n_agents: int | None = None,
                  n_targets: int | None = None) -> np.ndarray:
    """Validate the target matrix ``H'(t)``, shape ``(n, m)``, entries in [0, 1].

    Parameters
    ----------
    H_prime : array_like, shape (n, m)
        ``m >= 1`` team targets; one target is shape ``(n, 1)``.
    n_agents, n_targets : int, optional
        Required ``n`` and ``m``.

    Returns
    -------
    numpy.ndarray, shape (n, m), float64
    """
    arr = check_membership_matrix(H_prime, None, "H_prime")
    if arr.shape[1] < 1 or arr.shape[0] < 1:
        raise ValueError(f"H_prime must have at least one agent and one target, got {arr.shape}")
    if n_agents is not None and arr.shape[0] != n_agents:
        raise ValueError(f"H_prime must have {n_agents} rows (one per agent), got {arr.shape}")
    if n_targets is not None and arr.shape[1] != n_targets:
        raise ValueError(f"H_prime must have {n_targets} columns (one per target), got {arr.shape}")
    return arr


def _check_init(n: int, name: str) -> None:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"{name} must be a positive integer, got {n!r}")


def _check_value(value: float) -> None:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"value must be a membership degree (a number in [0, 1]), got "
                        f"{type(value).__name__}")


def initial_H(n_agents: int, value: float = 0.0) -> np.ndarray:
    """Initial interaction matrix ``H(0)``: every off-diagonal entry ``value``, diagonal 0.

    The diagonal is 0 because an agent does not interact with itself (the weight
    computation treats self-relation separately, see :func:`hila.weights.interaction_closure`).

    Returns
    -------
    numpy.ndarray, shape (n_agents, n_agents)
    """
    _check_init(n_agents, "n_agents")
    _check_value(value)
    H = np.full((n_agents, n_agents), float(value))
    np.fill_diagonal(H, 0.0)
    return check_H(H)


def initial_H_prime(n_agents: int, n_targets: int = 1, value: float = 0.5) -> np.ndarray:
    """Initial target matrix ``H'(0)``, every entry ``value``.

    Returns
    -------
    numpy.ndarray, shape (n_agents, n_targets)
    """
    _check_init(n_agents, "n_agents")
    _check_init(n_targets, "n_targets")
    _check_value(value)
    return check_H_prime(np.full((n_agents, n_targets), float(value)))


def _relations(S: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two fuzzy relations of shapes (p, q) and (q, r) as float arrays."""
    # Memberships must be finite and in [0, 1] (a NaN or 5.0 would be silently absorbed by min/max).
    S, R = check_membership_matrix(S, None, "S"), check_membership_matrix(R, None, "R")
    if S.shape[1] != R.shape[0] or S.shape[1] < 1:
        raise ValueError(f"cannot compose relations of shapes {S.shape} and {R.shape}; "
                         "need (p, q) and (q, r) with q >= 1")
    return S, R


def maxmin_composition(S: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Max-min composition of two fuzzy relations.

    ``T[i, k] = max_j min(S[i, j], R[j, k])``.

    Parameters
    ----------
    S : numpy.ndarray, shape (p, q)
    R : numpy.ndarray, shape (q, r)

    Returns
    -------
    numpy.ndarray, shape (p, r)
    """
    S, R = _relations(S, R)
    return np.minimum(S[:, :, None], R[None, :, :]).max(axis=1)


def maxprod_composition(S: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Max-product composition of two fuzzy relations.

    ``T[i, k] = max_j S[i, j] * R[j, k]``.

    Parameters
    ----------
    S : numpy.ndarray, shape (p, q)
    R : numpy.ndarray, shape (q, r)

    Returns
    -------
    numpy.ndarray, shape (p, r)
    """
    S, R = _relations(S, R)
    return (S[:, :, None] * R[None, :, :]).max(axis=1)


def compose(S: np.ndarray, R: np.ndarray, composition: str = "maxmin") -> np.ndarray:
    """Compose two fuzzy relations with ``composition`` in :data:`COMPOSITIONS`.

    Returns
    -------
    numpy.ndarray, shape (p, r)
    """
    if composition == "maxmin":
        return maxmin_composition(S, R)
    if composition == "maxprod":
        return maxprod_composition(S, R)
    raise ValueError(f"composition must be one of {COMPOSITIONS}, got {composition!r}")


def as_float_array(x: object, name: str) -> np.ndarray:
    """``x`` as a float64 array; ``TypeError`` naming ``name`` if it is not numeric (str, object)."""
    try:
        arr = np.asarray(x)
    except ValueError as exc:  # a ragged nested sequence
        raise ValueError(f"{name} must be a rectangular array of numbers: {exc}") from None
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be an array of numbers, got dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)


def _unit_values(x: np.ndarray) -> np.ndarray:
    """``x`` as float64, refusing entries that are NaN or outside [0, 1] (never clipped)."""
    arr = as_float_array(x, "x")
    if arr.size and not (arr.min() >= 0.0 and arr.max() <= 1.0):  # NaN fails both tests
        raise ValueError(f"x must be finite numbers in [0, 1], got min {arr.min():.6g}, "
                         f"max {arr.max():.6g}")
    return arr


def triangular_level_memberships(x: np.ndarray, n_levels: int = 3) -> np.ndarray:
    """Memberships of ``x`` in ``n_levels`` uniform triangular fuzzy sets on [0, 1].

    Level ``l`` (``l = 0 .. L-1``, L = ``n_levels``) has peak ``c_l = l / (L-1)``
    and feet ``c_l -/+ 1/(L-1)`` (the outer two are shoulders clipped at 0 and 1),
    i.e. the skfuzzy sets ``trimf(x, [c_l - d, c_l, c_l + d])`` with
    ``d = 1/(L-1)``: ``mu_l(x) = max(0, 1 - |x - c_l| / d)``.  For L = 3 these
    are "low" ``[0, 0, .5]``, "medium" ``[0, .5, 1]`` and "high" ``[.5, 1, 1]``.
    ``L = 1`` is a single set with membership 1 everywhere.

    Parameters
    ----------
    x : numpy.ndarray, shape (n,)
        Values in [0, 1].
    n_levels : int
        Number of fuzzy levels ``L >= 1``.

    Returns
    -------
    numpy.ndarray, shape (n, L)
    """
    if isinstance(n_levels, bool) or not isinstance(n_levels, (int, np.integer)) or n_levels < 1:
        raise ValueError(f"n_levels must be a positive integer, got {n_levels!r}")
    x = _unit_values(x)
    if n_levels == 1:
        return np.ones(x.shape + (1,))
    d = 1.0 / (n_levels - 1)
    centres = np.arange(n_levels) * d
    return np.maximum(0.0, 1.0 - np.abs(x[..., None] - centres) / d)


def fuzzy_level(x: np.ndarray, n_levels: int = 3) -> np.ndarray:
    """Index of the triangular fuzzy set in which ``x`` has the largest membership.

    Equal to ``argmax_l mu_l(x)`` of :func:`triangular_level_memberships`, with
    ties (``x`` exactly half-way between two peaks) going to the lower level;
    computed in closed form as ``ceil(x (L - 1) - 1/2)`` (the nearest peak).

    Parameters
    ----------
    x : numpy.ndarray, shape (n,)
        Values in [0, 1].
    n_levels : int

    Returns
    -------
    numpy.ndarray, shape (n,), dtype int64
        Levels in ``0 .. n_levels - 1``.
    """
    if isinstance(n_levels, bool) or not isinstance(n_levels, (int, np.integer)) or n_levels < 1:
        raise ValueError(f"n_levels must be a positive integer, got {n_levels!r}")
    x = _unit_values(x)
    if n_levels == 1:
        return np.zeros(x.shape, dtype=np.int64)
    level = np.ceil(x * (n_levels - 1) - 0.5).astype(np.int64)
    return np.clip(level, 0, n_levels - 1, out=level)  # a no-op for x in [0, 1]


def closeness_membership(distance: np.ndarray, near: float, far: float) -> np.ndarray:
    """Membership of "close" for a measured distance (a decreasing ramp).

    ``mu(d) = 1`` for ``d <= near``, ``0`` for ``d >= far``, linear in between.
    Implemented with ``skfuzzy.interp_membership`` on the universe ``[near, far]``
    with the set ``[1, 0]`` (values outside the universe take the end value).
    Useful to build ``M_H`` / ``M_H'`` from positions (e.g. how close a
    teammate is to the ball, or an agent to the goal).

    Parameters
    ----------
    distance : numpy.ndarray, any shape
        Non-negative distances.
    near, far : float
        ``0 <= near < far``.

    Returns
    -------
    numpy.ndarray, same shape as ``distance``, values in [0, 1]
    """
    for name, v in (("near", near), ("far", far)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name} must be a number, got {type(v).__name__}")
    if not (np.isfinite(near) and np.isfinite(far) and 0.0 <= near < far):
        raise ValueError(f"need 0 <= near < far (finite), got near={near!r}, far={far!r}")
    d = as_float_array(distance, "distance")
    if not np.all(np.isfinite(d)) or (d.size and d.min() < 0.0):
        raise ValueError("distance must be finite and non-negative")
    flat = skfuzzy.interp_membership(np.array([near, far]), np.array([1.0, 0.0]),
                                     d.ravel(), zero_outside_x=False)
    return np.asarray(flat, dtype=np.float64).reshape(d.shape)


def pass_probabilities(pass_counts: np.ndarray) -> np.ndarray:
    """Interaction matrix of passing from counted passes (section 4.1, "Passing").

    ``H[h, j] = counts[h, j] / sum_j' counts[h, j']``: the relative frequency with
    which holder ``h`` passed to ``j``; a row with no passes is all zeros.  The
    diagonal of ``pass_counts`` must be zero (nobody passes to himself).

    Parameters
    ----------
    pass_counts : numpy.ndarray, shape (n, n)
        Non-negative counts.

    Returns
    -------
    numpy.ndarray, shape (n, n), rows summing to 1 or 0
    """
    c = as_float_array(pass_counts, "pass_counts")
    if c.ndim != 2 or c.shape[0] != c.shape[1]:
        raise ValueError(f"pass_counts must be square (n, n), got shape {c.shape}")
    if not np.all(np.isfinite(c)) or (c.size and c.min() < 0.0):
        raise ValueError("pass_counts must be finite and non-negative")
    if np.any(np.diag(c) != 0):
        raise ValueError("pass_counts must have a zero diagonal: a player does not pass to himself")
    with np.errstate(over="ignore"):
        totals = c.sum(axis=1, keepdims=True)
    if not np.all(np.isfinite(totals)):
        raise ValueError("pass_counts rows must have a finite sum (counts too large for float64)")
    return np.divide(c, totals, out=np.zeros_like(c), where=totals > 0)
