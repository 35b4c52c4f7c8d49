"""How each coordination mode turns the players' tabular observations into learner states.

The tabular observation of soccer2d gives every controlled player one integer
in ``[0, S)`` (``S = soccer2d.observations.TABULAR_SIZE = 3600``), the
mixed-radix number of (x-zone, y-zone, possession, pressure, ball direction).
These are pure functions of that ``(B, N)`` array.

* Centralized ("a single controller ... takes in observations for all agents",
  coordination paper, "Coordination for RL agents"): the product of the N
  players' states (``S ** N``) cannot be tabulated, so the central state is the
  *focus* player's observation plus who the focus player is::

      focus     = the controlled player in possession of the ball, else column 0
      state     = focus * S + obs[:, focus]                 in [0, N * S)

  (``"focus"``), or, smaller, the first controlled player's observation alone
  (``"first"``, ``S`` states). With N = 1 both are the player's own state, as
  the paper notes all modes coincide for one attacker.
* Parameter sharing: each player acts on its own observation
  (``"Though they have the same parameters, the agents make different decisions
  because each agent has different observations"``); optionally the player's
  column index is appended, ``state = i * S + obs[:, i]``, so that one table
  can still tell the players apart.
"""

from __future__ import annotations

import numpy as np
from soccer2d.observations import N_BALL_DIR, N_POSSESSION, N_PRESSURE, TABULAR_SIZE

__all__ = [
    "CENTRAL_STATES",
    "possession_feature",
    "focus_player",
    "central_state",
    "central_state_count",
    "shared_state",
    "check_obs",
]

CENTRAL_STATES = ("focus", "first")
_POSSESSION_STRIDE = N_PRESSURE * N_BALL_DIR
#: Value of the possession feature when the observing player holds the ball.
POSSESSION_SELF = 0


def check_obs(obs: object, n_players: int, n_states: int = TABULAR_SIZE, name: str = "obs") -> np.ndarray:
    """Validate tabular observations: int array (B, n_players) in [0, n_states) -> int64."""
    arr = np.asarray(obs)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name} must hold integer tabular states (obs='tabular'), got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != n_players:
        raise ValueError(f"{name} must have shape (B, {n_players}) (one column per controlled player), "
                         f"got {arr.shape}")
    if arr.size and (arr.min() < 0 or arr.max() >= n_states):
        raise ValueError(f"{name} out of range: allowed 0 <= state < {n_states}")
    return arr.astype(np.int64, copy=False)


def possession_feature(obs: np.ndarray) -> np.ndarray:
    """The possession digit of tabular states (0 self, 1 teammate, 2 opponent, 3 nobody).

    Parameters
    ----------
    obs : int array, any shape
        Tabular states in ``[0, TABULAR_SIZE)``.

    Returns
    -------
    numpy.ndarray of int64, same shape
    """
    return (np.asarray(obs, dtype=np.int64) // _POSSESSION_STRIDE) % N_POSSESSION


def focus_player(obs: np.ndarray) -> np.ndarray:
    """Column of the controlled player holding the ball, else 0; shape (B,) from obs (B, N)."""
    holds = possession_feature(obs) == POSSESSION_SELF
    return np.where(holds.any(axis=1), holds.argmax(axis=1), 0).astype(np.int64)


def central_state_count(n_players: int, kind: str = "focus", n_states: int = TABULAR_SIZE) -> int:
    """Number of centralized states: ``N * S`` for ``"focus"``, ``S`` for ``"first"``."""
    if kind not in CENTRAL_STATES:
        raise ValueError(f"centralized state must be one of {CENTRAL_STATES}, got {kind!r}")
    return n_players * n_states if kind == "focus" else n_states


def central_state(obs: np.ndarray, kind: str = "focus", n_states: int = TABULAR_SIZE) -> np.ndarray:
    """The centralized learner's state of each env (see the module docstring).

    Parameters
    ----------
    obs : int array, shape (B, N)
        The controlled players' tabular states.
    kind : {"focus", "first"}
    n_states : int
        Per-player state count ``S``.

    Returns
    -------
    numpy.ndarray of int64, shape (B,)
        In ``[0, central_state_count(N, kind, S))``.
    """
    if kind not in CENTRAL_STATES:
        raise ValueError(f"centralized state must be one of {CENTRAL_STATES}, got {kind!r}")
    obs = np.asarray(obs, dtype=np.int64)
    if kind == "first":
        return obs[:, 0].copy()
    focus = focus_player(obs)
    return focus * n_states + obs[np.arange(obs.shape[0]), focus]


def shared_state(obs: np.ndarray, append_agent_index: bool, n_states: int = TABULAR_SIZE) -> np.ndarray:
    """Parameter-sharing states, shape (B, N): ``obs``, or ``i * S + obs[:, i]`` with the index."""
    obs = np.asarray(obs, dtype=np.int64)
    if not append_agent_index:
        return obs.copy()
    return np.arange(obs.shape[1], dtype=np.int64)[None, :] * n_states + obs
