"""Littman's (1994) grid soccer, H x W, k v k: the rules and a batched engine.

Description
-----------
The default is the soccer game of Littman (1994), "Markov games as a framework
for multi-agent reinforcement learning", Sec. 5: a 4 x 5 grid, players A and
B, five actions (N, S, W, E, stand). Both players choose simultaneously; the
moves are then executed one after the other in a random order (each order
with probability 1/2). The player holding the ball scores (+1 to the scorer,
-1 to the other: zero-sum) by carrying the ball off the board through the
opponent's goal: the two middle rows of the end column it attacks. Moving off
the board anywhere else (including through one's own goal, or through a goal
mouth without the ball) does not happen. "When a player executes an action
that would take it to the square occupied by the other player, possession of
the ball goes to the stationary player and the move does not take place."
After a goal the board is reset to the start configuration and possession is
given to one of the players at random.

Layout (``render_text`` of the start state with A holding the ball; upper case
holds the ball; rows top to bottom are north to south)::

    .....
    ...b.        B starts at (row 1, col 3) and attacks west (col -1)
    .A...        A starts at (row 2, col 1) and attacks east (col 5)
    .....        goal mouths: rows 1 and 2 at both ends

This is OpenSpiel's ``markov_soccer`` default layout (same start squares, same
goal rows, same action order N=0, S=1, W=2, E=3, stand=4). Littman's text says
A scores in the *left* goal, and reimplementations of his Fig. 1 put A at
(1, 3) and B at (2, 1): the board above turned by 180 degrees. The turn maps
one game onto the other (and N<->S, W<->E), so every value and policy carries
over; we keep OpenSpiel's orientation so that benchmarks compare like with
like. OpenSpiel's ``horizon`` (default 1000) is our ``max_steps``.
Differences from OpenSpiel, where we follow Littman: possession at the start
and after a goal goes to A or B with probability 1/2 each (OpenSpiel puts a
free ball on (1, 2) or (2, 2) that a player picks up by stepping onto it);
a goal does not end the game, the board is reset and play continues
(OpenSpiel ends the episode; we report ``terminated``, see Episode End).
Where Littman is silent we keep OpenSpiel's rules: no own goals, and a player
without the ball that walks into another player simply does not move.

Generalisation (H x W, k v k)
-----------------------------
* Players ``0 .. k-1`` form team A (attacks east), ``k .. 2k-1`` team B
  (attacks west). Actions and rewards are ordered the same way.
* Each step all ``2k`` moves are executed in a uniformly random order (each of
  the ``(2k)!`` orders equally likely). A move into a square occupied by *any*
  player (team-mate or opponent, whether that player has already moved this
  step or not) does not take place; if the mover had the ball, the ball passes
  to the player in that square (so bumping into a team-mate is a pass).
* A goal ends the step at once: the moves later in the order are not executed.
* Goal rows are the middle rows, the rows ``r`` with ``|r - (H-1)/2| < 1``:
  rows ``H/2 - 1`` and ``H/2`` for even ``H`` (two rows, as Littman's 4 x 5),
  the single row ``(H-1)/2`` for odd ``H``.
* Start squares: team A fills the columns of the west half (``c < W // 2``,
  the middle column of an odd width belongs to no one) in the order column 1,
  column 0, column 2, column 3, ...; within a column the rows nearest
  ``H // 2`` come first (``H//2, H//2 - 1, H//2 + 1, H//2 - 2, ...``). Team B's
  start squares are team A's turned by 180 degrees, ``(H-1-r, W-1-c)``. For
  4 x 5, k = 1 this is A (2, 1), B (1, 3) as above.
* After a goal (or a draw, or a truncation) possession goes to one of the
  ``2k`` players uniformly at random (probability 1/2 per team).

State encoding
--------------
A state is the squares ``q_i = r_i * W + c_i`` of the ``2k`` players (all
distinct) and the ball holder ``h``. With ``N = H * W`` squares and
``n = 2k`` players the ordered placements are ranked by their Lehmer code::

    d_i  = q_i - #{j < i : q_j < q_i}                (0 <= d_i < N - i)
    rank = (...((d_0 (N-1) + d_1)(N-2) + d_2)...)(N-n+1) + d_{n-1}
    state = h * N!/(N-n)! + rank

so every integer in ``range(n_states)``, ``n_states = n * N!/(N-n)!``, is a
legal state (760 for Littman's game). For 1 v 1: ``state = h*N*(N-1) +
q_A*(N-1) + q_B - (q_B > q_A)``. Example: the start state with A holding the
ball is ``0*380 + 11*19 + 8 - 0 = 217``; with B holding it ``380 + 217 = 597``.

Action Space
------------
Per player ``{0: N, 1: S, 2: W, 3: E, 4: stand}``; ``step`` takes an integer
array ``(num_envs, 2k)``.

Observation Space
-----------------
The encoded state, an int64 array ``(num_envs,)`` with values in
``range(n_states)``.

Starting State
--------------
The start squares above, possession to a uniformly random player.

Reward
------
``(num_envs, 2k)`` float64: ``+1`` for each player of the scoring team and
``-1`` for each player of the other team on the step a goal is scored, else 0.

Episode End
-----------
``terminated[i]`` is True when env ``i`` scored a goal or (with
``draw_probability > 0``) the game was declared a draw this step.
``truncated[i]`` is True when the game reached ``max_steps`` steps without
ending. In all three cases the env is reset at once (auto-reset): the
returned state is already a start state with random possession, as in
Littman's game, which simply continues. ``info`` holds, each ``(num_envs,)``:

* ``"goal"``: bool, a goal was scored (the sign of ``rewards[:, 0]`` says by
  whom);
* ``"draw"``: bool, the game was declared a draw (never on a scoring step);
* ``"final_states"``: int64, the state the moves led to before any reset
  (equal to ``states`` where nothing was reset; ``-1`` after a goal, since the
  scorer has left the board). Bootstrap from it after a truncation.

Littman's game is one continuing, discounted game: the successor of a scoring
step is the reset board, which is what ``states`` and
:func:`soccer2d.grid.transitions.transition_outcomes` give; an episodic
learner stops bootstrapping where ``terminated``.

Arguments
---------
``num_envs``, ``height``, ``width``, ``team_size``, ``draw_probability``
(Littman trained with each step ending the game in a draw with probability
0.1; default 0, off), ``max_steps`` (None: never truncate), ``use_table``
(see :class:`GridSoccer`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

N, S, W, E, STAND = 0, 1, 2, 3, 4
ACTION_NAMES: tuple[str, ...] = ("N", "S", "W", "E", "stand")
N_ACTIONS = 5
#: Row and column change of each action (rows grow southwards).
DROW = np.array([-1, 1, 0, 0, 0], dtype=np.int64)
DCOL = np.array([0, 0, -1, 1, 0], dtype=np.int64)
DROW.setflags(write=False)
DCOL.setflags(write=False)

TEAM_A, TEAM_B, NO_TEAM = 0, 1, -1
_UNSIGNED = {size: np.dtype(f"u{size}") for size in (1, 2, 4, 8)}

#: Largest step table (states x joint actions x orders x possessions) the
#: engine precomputes; larger games use the array rules each step.
TABLE_LIMIT = 1 << 21


def _check_int(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int >= {minimum}, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value}")
    return int(value)


@dataclass(frozen=True)
class GridSoccerRules:
    """The board of one grid soccer game: its size and team size.

    Parameters
    ----------
    height, width : int
        Board rows (>= 1) and columns (>= 2). Littman: 4 x 5.
    team_size : int
        Players per team, k >= 1; at most ``height * (width // 2)`` so that
        each team's start squares fit in its half.
    """

    height: int = 4
    width: int = 5
    team_size: int = 1

    def __post_init__(self) -> None:
        _check_int("height", self.height, 1)
        _check_int("width", self.width, 2)
        _check_int("team_size", self.team_size, 1)
        room = self.height * (self.width // 2)
        if self.team_size > room:
            raise ValueError(
                f"team_size must be <= height * (width // 2) = {room} on a "
                f"{self.height} x {self.width} board, got {self.team_size}"
            )

    @property
    def n_players(self) -> int:
        """``2k``: team A is players ``0..k-1``, team B ``k..2k-1``."""
        return 2 * self.team_size

    @property
    def n_squares(self) -> int:
        return self.height * self.width

    @property
    def n_actions(self) -> int:
        """Actions per player (N, S, W, E, stand)."""
        return N_ACTIONS

    @property
    def n_joint_actions(self) -> int:
        return N_ACTIONS**self.n_players

    @property
    def n_placements(self) -> int:
        """Ordered placements of the players on distinct squares, ``N!/(N-2k)!``."""
        return math.perm(self.n_squares, self.n_players)

    @property
    def n_states(self) -> int:
        """``2k * N!/(N-2k)!`` (760 for Littman's game)."""
        return self.n_players * self.n_placements

    @property
    def n_orders(self) -> int:
        """Move orders per step, ``(2k)!``."""
        return math.factorial(self.n_players)

    @cached_property
    def goal_rows(self) -> tuple[int, ...]:
        """Rows of both goal mouths: ``r`` with ``|r - (H-1)/2| < 1``."""
        return tuple(r for r in range(self.height) if abs(2 * r - (self.height - 1)) < 2)

    @cached_property
    def goal_row_mask(self) -> np.ndarray:
        """Bool ``(height,)``, True on the goal rows (read-only)."""
        mask = np.zeros(self.height, dtype=bool)
        mask[list(self.goal_rows)] = True
        mask.setflags(write=False)
        return mask

    @cached_property
    def start_positions(self) -> np.ndarray:
        """Start squares ``(2k, 2)`` as (row, col), team A then team B (read-only)."""
        h, w, k = self.height, self.width, self.team_size
        cols = [c for c in [1, 0, *range(2, w)] if c < w // 2]
        rows = sorted(range(h), key=lambda r: (abs(r - h // 2), r))
        team_a = [(r, c) for c in cols for r in rows][:k]
        team_b = [(h - 1 - r, w - 1 - c) for r, c in team_a]
        out = np.array(team_a + team_b, dtype=np.int64)
        out.setflags(write=False)
        return out

    @cached_property
    def start_states(self) -> np.ndarray:
        """``(2k,)`` int64: entry ``i`` is the start configuration with player ``i`` holding the ball."""
        pos = np.broadcast_to(self.start_positions, (self.n_players, self.n_players, 2))
        out = self.encode(pos, np.arange(self.n_players))
        out.setflags(write=False)
        return out

    # -- encoding -------------------------------------------------------------

    def encode(self, positions: Any, holder: Any) -> np.ndarray:
        """Encode board configurations as state integers.

        Parameters
        ----------
        positions : int array_like (..., 2k, 2)
            (row, col) of each player, team A first; squares must be distinct.
        holder : int array_like (...)
            Index of the player holding the ball.

        Returns
        -------
        np.ndarray of int64, shape (...)
        """
        pos = np.asarray(positions)
        hold = np.asarray(holder)
        n = self.n_players
        if pos.dtype.kind not in "iu" or hold.dtype.kind not in "iu":
            raise ValueError("positions and holder must be integer arrays")
        if pos.shape[-2:] != (n, 2):
            raise ValueError(f"positions must have shape (..., {n}, 2), got {pos.shape}")
        if hold.shape != pos.shape[:-2]:
            raise ValueError(f"holder must have shape {pos.shape[:-2]}, got {hold.shape}")
        rows, cols = pos[..., 0], pos[..., 1]
        if np.any((rows < 0) | (rows >= self.height) | (cols < 0) | (cols >= self.width)):
            raise ValueError(f"rows must be in 0..{self.height - 1} and cols in 0..{self.width - 1}")
        if np.any((hold < 0) | (hold >= n)):
            raise ValueError(f"holder must be a player index in 0..{n - 1}")
        squares = (rows * self.width + cols).reshape(-1, n).astype(np.int64)
        if n > 1 and np.any(np.diff(np.sort(squares, axis=1), axis=1) == 0):
            raise ValueError("players must stand on distinct squares")
        return encode_squares(squares, hold.reshape(-1).astype(np.int64), self).reshape(hold.shape)

    def decode(self, states: Any) -> tuple[np.ndarray, np.ndarray]:
        """Decode state integers.

        Parameters
        ----------
        states : int array_like (...)
            Values in ``range(n_states)``.

        Returns
        -------
        positions : np.ndarray of int64, shape (..., 2k, 2)
            (row, col) of each player.
        holder : np.ndarray of int64, shape (...)
        """
        st = np.asarray(states)
        if st.dtype.kind not in "iu":
            raise ValueError(f"states must be integers, got dtype {st.dtype}")
        if np.any((st < 0) | (st >= self.n_states)):
            raise ValueError(f"states must be in 0..{self.n_states - 1}")
        squares, holder = decode_squares(st.reshape(-1).astype(np.int64), self)
        pos = np.stack(np.divmod(squares, self.width), axis=-1)
        return pos.reshape(*st.shape, self.n_players, 2), holder.reshape(st.shape)


#: Littman's (1994) game: 4 x 5, 1 v 1.
LITTMAN_1994 = GridSoccerRules()


def encode_squares(squares: np.ndarray, holder: np.ndarray, rules: GridSoccerRules) -> np.ndarray:
    """Lehmer-rank ``squares`` (M, 2k) int64 (distinct per row) with ``holder`` (M,); no checks."""
    n_sq = rules.n_squares
    rank = np.zeros(squares.shape[0], dtype=np.int64)
    for i in range(squares.shape[1]):
        digit = squares[:, i].copy()
        for j in range(i):
            digit -= squares[:, j] < squares[:, i]
        rank = rank * (n_sq - i) + digit
    return holder * rules.n_placements + rank


def decode_squares(states: np.ndarray, rules: GridSoccerRules) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`encode_squares`: ``states`` (M,) -> squares (M, 2k), holder (M,); no checks."""
    n, n_sq = rules.n_players, rules.n_squares
    holder, rank = np.divmod(states, rules.n_placements)
    digits = np.empty((states.shape[0], n), dtype=np.int64)
    for i in range(n - 1, -1, -1):
        rank, digits[:, i] = np.divmod(rank, n_sq - i)
    squares = np.empty_like(digits)
    for i in range(n):
        # The d_i-th free square: step over the squares taken, smallest first.
        value = digits[:, i].copy()
        for taken in np.sort(squares[:, :i], axis=1).T:
            value += taken <= value
        squares[:, i] = value
    return squares, holder


# -- text ---------------------------------------------------------------------


def render_text(state: int, rules: GridSoccerRules = LITTMAN_1994) -> str:
    """Draw one state, rows north to south, as in OpenSpiel's ``markov_soccer``.

    ``.`` is an empty square, ``a``/``b`` a player of team A/B, upper case the
    ball holder. For ``team_size > 1`` a cell is two characters, the team
    letter and the player's index within its team (``A0``, ``b1``, ``..``),
    cells separated by spaces.

    >>> render_text(217).splitlines()
    ['.....', '...b.', '.A...', '.....']
    """
    positions, holder = rules.decode(np.int64(state))
    k = rules.team_size
    blank = "." if k == 1 else ".."
    grid = [[blank] * rules.width for _ in range(rules.height)]
    for i, (r, c) in enumerate(positions.tolist()):
        letter = "ab"[i // k]
        if i == holder:
            letter = letter.upper()
        grid[r][c] = letter if k == 1 else f"{letter}{i % k}"
    sep = "" if k == 1 else " "
    return "\n".join(sep.join(row) for row in grid)


def parse_text(text: str, rules: GridSoccerRules = LITTMAN_1994) -> int:
    """Inverse of :func:`render_text`: the state drawn in ``text``.

    Leading/trailing blank lines and indentation common to all rows are ignored.
    """
    lines = [ln.strip() for ln in text.strip("\n").splitlines() if ln.strip()]
    k = rules.team_size
    if len(lines) != rules.height:
        raise ValueError(f"expected {rules.height} rows, got {len(lines)}")
    positions = np.full((rules.n_players, 2), -1, dtype=np.int64)
    holders = []
    for r, line in enumerate(lines):
        cells = list(line) if k == 1 else line.split()
        if len(cells) != rules.width:
            raise ValueError(f"row {r} must have {rules.width} cells, got {len(cells)}: {line!r}")
        for c, cell in enumerate(cells):
            if cell.strip(".") == "":
                continue
            team = "ab".find(cell[0].lower())
            index = 0 if k == 1 else int(cell[1:]) if cell[1:].isdigit() else -1
            if team < 0 or not 0 <= index < k or (k == 1 and len(cell) != 1):
                raise ValueError(
                    f"unknown cell {cell!r} at ({r}, {c}); allowed: '.', a, A, b, B (+ index if k > 1)"
                )
            player = team * k + index
            if positions[player, 0] >= 0:
                raise ValueError(f"player {cell!r} drawn twice")
            positions[player] = (r, c)
            if cell[0].isupper():
                holders.append(player)
    if np.any(positions < 0):
        raise ValueError("every player must be drawn exactly once")
    if len(holders) != 1:
        raise ValueError(f"exactly one player must hold the ball (upper case), got {len(holders)}")
    return int(rules.encode(positions, np.int64(holders[0])))


# -- the rules on arrays --------------------------------------------------------
