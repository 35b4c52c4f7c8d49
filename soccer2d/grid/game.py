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

import itertools
import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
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


def apply_moves(
    rules: GridSoccerRules,
    squares: np.ndarray,
    holder: np.ndarray,
    actions: np.ndarray,
    orders: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Execute every player's move, one after the other, in the given orders.

    Parameters
    ----------
    rules : GridSoccerRules
    squares : int64 (M, 2k)
        Square ``r * W + c`` of each player (not modified).
    holder : int64 (M,)
        Ball holder (not modified).
    actions : int (M, 2k)
        Each player's action in ``0..4``.
    orders : int (M, 2k)
        Row ``m`` is a permutation of the players: the order their moves run.

    Returns
    -------
    squares : int64 (M, 2k)
    holder : int64 (M,)
    scorer : int64 (M,)
        Team that scored (``TEAM_A`` = 0, ``TEAM_B`` = 1) or ``NO_TEAM`` = -1.
        After a goal the later moves are not executed.
    """
    h, w, k = rules.height, rules.width, rules.team_size
    squares = squares.copy()
    holder = holder.copy()
    scorer = np.full(holder.shape, NO_TEAM, dtype=np.int64)
    rows = np.arange(squares.shape[0])
    goal_row = rules.goal_row_mask
    for slot in range(squares.shape[1]):
        mover = orders[:, slot]
        act = actions[rows, mover]
        here = squares[rows, mover]
        r, c = np.divmod(here, w)
        nr, nc = r + DROW[act], c + DCOL[act]
        live = scorer == NO_TEAM
        has_ball = holder == mover
        team = (mover >= k).astype(np.int64)
        # Carrying the ball off the board through the attacked goal mouth:
        # team A leaves east (col W), team B west (col -1), from a goal row.
        goal = live & has_ball & goal_row[r] & (nc == np.where(team == TEAM_A, w, -1))
        scorer[goal] = team[goal]
        moving = live & (act != STAND) & (nr >= 0) & (nr < h) & (nc >= 0) & (nc < w)
        target = nr * w + nc
        occupied = squares == target[:, None]
        blocked = moving & occupied.any(axis=1)
        # Bumping: the move does not take place; the ball goes to the stationary player.
        passes = blocked & has_ball
        holder[passes] = occupied[passes].argmax(axis=1)
        free = moving & ~blocked
        squares[rows[free], mover[free]] = target[free]
    return squares, holder, scorer


@lru_cache(maxsize=8)
def _orders(n_players: int) -> np.ndarray:
    out = np.array(list(itertools.permutations(range(n_players))), dtype=np.int64)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=4)
def step_table(rules: GridSoccerRules) -> tuple[np.ndarray, np.ndarray]:
    """Every outcome of one step, precomputed with :func:`apply_moves`.

    Index ``((state * J + joint) * O + order) * C + holder_after_reset`` with
    ``J = 5**(2k)`` joint actions (player 0's action most significant),
    ``O = (2k)!`` orders (``itertools.permutations`` order) and ``C = 2k``
    possible holders after a goal.

    Returns
    -------
    next_states : int64 (S * J * O * C,)
    reward_a : int8 (S * J * O * C,)
        Team A's reward, +1 / -1 / 0.
    """
    n_s, n_j, n_p = rules.n_states, rules.n_joint_actions, rules.n_players
    orders = _orders(n_p)
    n_o = orders.shape[0]
    state = np.repeat(np.arange(n_s, dtype=np.int64), n_j * n_o)
    joint = np.tile(np.repeat(np.arange(n_j, dtype=np.int64), n_o), n_s)
    powers = N_ACTIONS ** np.arange(n_p - 1, -1, -1, dtype=np.int64)
    actions = (joint[:, None] // powers) % N_ACTIONS
    order = np.tile(orders, (n_s * n_j, 1))
    squares, holder = decode_squares(state, rules)
    squares, holder, scorer = apply_moves(rules, squares, holder, actions, order)
    moved = encode_squares(squares, holder, rules)
    goal = scorer != NO_TEAM
    next_states = np.where(goal[:, None], rules.start_states[None, :], moved[:, None])
    reward = np.where(scorer == TEAM_A, 1, np.where(scorer == TEAM_B, -1, 0)).astype(np.int8)
    next_states = next_states.reshape(-1)
    reward = np.repeat(reward, n_p)
    next_states.setflags(write=False)
    reward.setflags(write=False)
    return next_states, reward


def table_size(rules: GridSoccerRules) -> int:
    """Entries of :func:`step_table`: ``n_states * 5**(2k) * (2k)! * 2k``."""
    return rules.n_states * rules.n_joint_actions * rules.n_orders * rules.n_players


# -- the engine -----------------------------------------------------------------


class GridSoccer:
    """A batch of ``num_envs`` grid soccer games stepped together (see the module docstring).

    Parameters
    ----------
    num_envs : int
        Games in the batch (1 for a single game).
    height, width, team_size : int
        Board and team size; defaults are Littman's 4 x 5, 1 v 1.
    draw_probability : float
        Each step that does not score ends the game in a draw (reward 0,
        reset) with this probability. Littman trained with 0.1; default 0.
    max_steps : int or None
        Truncate (and reset) a game after this many steps without an end.
    use_table : bool or None
        Step by looking up a precomputed table of all outcomes
        (:func:`step_table`; fast, fixed memory of ``table_size`` entries) or
        by running :func:`apply_moves` on the batch. None: the table when it
        fits, ``table_size(rules) <= TABLE_LIMIT`` (Littman's game: 76 000
        entries; every 2 v 2 game is too large).
        The two draw different random numbers, so the same seed gives
        different (equally distributed) games in the two modes.

    Examples
    --------
    >>> env = GridSoccer(num_envs=2)
    >>> states, info = env.reset(seed=0)
    >>> states, rewards, terminated, truncated, info = env.step(np.array([[E, STAND], [N, W]]))
    >>> rewards.shape, terminated.shape
    ((2, 2), (2,))
    """

    def __init__(
        self,
        num_envs: int = 1,
        height: int = 4,
        width: int = 5,
        team_size: int = 1,
        *,
        draw_probability: float = 0.0,
        max_steps: int | None = None,
        use_table: bool | None = None,
    ) -> None:
        self.num_envs = _check_int("num_envs", num_envs, 1)
        self.rules = GridSoccerRules(height, width, team_size)
        if isinstance(draw_probability, bool) or not isinstance(draw_probability, (int, float, np.floating)):
            raise TypeError(f"draw_probability must be a float in [0, 1), got {type(draw_probability).__name__}")
        if not 0.0 <= draw_probability < 1.0:
            raise ValueError(f"draw_probability must be in [0, 1), got {draw_probability}")
        self.draw_probability = float(draw_probability)
        self.max_steps = None if max_steps is None else _check_int("max_steps", max_steps, 1)
        if use_table is None:
            use_table = table_size(self.rules) <= TABLE_LIMIT
        if not isinstance(use_table, bool):
            raise TypeError(f"use_table must be True, False or None, got {use_table!r}")
        if use_table and table_size(self.rules) > TABLE_LIMIT:
            raise ValueError(
                f"use_table=True needs table_size <= TABLE_LIMIT = {TABLE_LIMIT}, this game has "
                f"{table_size(self.rules)} entries; use use_table=False or None"
            )
        self.use_table = use_table
        r = self.rules
        self._n_players = r.n_players
        self._random_size = r.n_orders * r.n_players  # table chance outcomes (order, holder)
        # Table mode with draws doubles the chance outcomes: (draw?, order, holder).
        self._chance_size = self._random_size * (2 if use_table and self.draw_probability > 0 else 1)
        self._state_stride = r.n_joint_actions * self._chance_size
        self._action_weights = (
            N_ACTIONS ** np.arange(r.n_players - 1, -1, -1, dtype=np.int64)
        ) * self._chance_size
        self._sign = np.repeat([1.0, -1.0], r.team_size)
        self._start_squares = r.start_positions[:, 0] * r.width + r.start_positions[:, 1]
        if use_table:
            self._table = _engine_table(r, self.draw_probability > 0)
        self._rng: np.random.Generator | None = None
        self._base: np.ndarray | None = None  # table mode: states * state_stride
        self._states: np.ndarray | None = None  # array mode
        self._squares: np.ndarray | None = None
        self._holder: np.ndarray | None = None
        self._now = 0  # steps since reset
        self._deadline = np.zeros(self.num_envs, dtype=np.int64)  # step at which each game is truncated
        self._chance: _Chance | None = None  # random numbers for the next steps
        self._cursor = 0

    @property
    def n_states(self) -> int:
        return self.rules.n_states

    @property
    def n_actions(self) -> int:
        return N_ACTIONS

    @property
    def n_players(self) -> int:
        return self._n_players

    @property
    def states(self) -> np.ndarray:
        """Current states ``(num_envs,)`` (a copy)."""
        if self._rng is None:
            raise RuntimeError("call reset() before reading states")
        if self.use_table:
            return self._base // self._state_stride
        return self._states.copy()

    def reset(self, seed: int | None = None, *, states: Any = None) -> tuple[np.ndarray, dict]:
        """Start new games.

        Parameters
        ----------
        seed : int or None
            Makes a new ``np.random.Generator``; None keeps the current one (or,
            on the first reset, seeds from the OS).
        states : int array_like (num_envs,) or None
            Start from these states instead of the start configuration.

        Returns
        -------
        states : int64 (num_envs,)
        info : dict (empty)
        """
        if states is not None:
            new = np.asarray(states)
            if new.shape != (self.num_envs,) or new.dtype.kind not in "iu":
                raise ValueError(
                    f"states must be an integer array of shape ({self.num_envs},), got {new.shape} {new.dtype}"
                )
            if np.any((new < 0) | (new >= self.n_states)):
                raise ValueError(f"states must be in 0..{self.n_states - 1}")
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        if states is None:
            coin = self._rng.integers(0, self._n_players, size=self.num_envs)
            new = self.rules.start_states[coin]
        new = new.astype(np.int64)
        self._set(new)
        self._now = 0
        self._deadline = np.full(self.num_envs, self.max_steps or 0, dtype=np.int64)
        self._chance, self._cursor = None, 0
        return new, {}

    def _set(self, states: np.ndarray) -> None:
        if self.use_table:
            self._base = states * self._state_stride
        else:
            self._states = states.copy()
            self._squares, self._holder = decode_squares(states, self.rules)

    def _check_actions(self, actions: Any) -> np.ndarray:
        a = np.asarray(actions)
        if a.shape != (self.num_envs, self._n_players):
            raise ValueError(
                f"actions must have shape (num_envs, 2 * team_size) = "
                f"({self.num_envs}, {self._n_players}), got {a.shape}"
            )
        if a.dtype.kind not in "iu":
            raise ValueError(f"actions must be integers in 0..4 (N, S, W, E, stand), got dtype {a.dtype}")
        # One reduction: seen as unsigned, negative values become huge.
        if a.view(_UNSIGNED[a.itemsize]).max() > STAND:
            raise ValueError(f"actions must be in 0..4 (N, S, W, E, stand), got values {np.unique(a).tolist()}")
        return a if a.dtype == np.int64 else a.astype(np.int64)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Play one step in every env.

        Parameters
        ----------
        actions : int array (num_envs, 2k)
            Team A's players first; values in ``0..4`` (N, S, W, E, stand).

        Returns
        -------
        states : int64 (num_envs,)
            After auto-reset.
        rewards : float64 (num_envs, 2k)
            Zero-sum: +1 each for the scoring team, -1 each for the other.
        terminated : bool (num_envs,)
            Goal or draw.
        truncated : bool (num_envs,)
            ``max_steps`` reached.
        info : dict
            ``"goal"``, ``"draw"`` (bool, (num_envs,)), ``"final_states"`` (int64,
            (num_envs,), -1 after a goal); see the module docstring.
        """
        if self._rng is None:
            raise RuntimeError("call reset() before step()")
        a = self._check_actions(actions)
        if self.use_table:
            return self._step_table(a)
        return self._step_arrays(a)

    def _next_chance(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """This step's (pick, draw, reset state) per env, from :class:`_Chance`."""
        if self._chance is None or self._cursor == self._chance.steps:
            self._chance = _Chance.draw(self._rng, self)
            self._cursor = 0
        c, t = self._chance, self._cursor
        self._cursor += 1
        return c.picks[t], c.draws[t], c.resets[t]

    def _step_table(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        t = self._table
        pick, _, reset_states = self._next_chance()
        index = self._base + a @ self._action_weights + pick
        states = t.next_states.take(index)
        terminated = t.terminated.take(index)
        info = {"goal": t.goal.take(index), "draw": t.draw.take(index), "final_states": t.final_states.take(index)}
        if self.max_steps is not None:
            truncated = self._count_steps(terminated)
            if truncated.any():
                states[truncated] = reset_states[truncated]
                self._deadline[truncated] = self._now + self.max_steps
            self._base = states * self._state_stride
        else:
            truncated = np.zeros(self.num_envs, dtype=bool)
            self._base = t.next_base.take(index)
        return states, t.rewards.take(index, axis=0), terminated, truncated, info

    def _step_arrays(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        _, draw_u, reset_states = self._next_chance()
        orders = self._rng.random((self.num_envs, self._n_players)).argsort(axis=1)
        squares, holder, scorer = apply_moves(self.rules, self._squares, self._holder, a, orders)
        goal = scorer != NO_TEAM
        reward_a = np.where(scorer == TEAM_A, 1.0, np.where(scorer == TEAM_B, -1.0, 0.0))
        final = encode_squares(squares, holder, self.rules)
        final[goal] = -1
        states = final.copy()
        draw = draw_u & ~goal  # a scoring step is a goal, never a draw
        terminated = goal | draw
        if self.max_steps is not None:
            truncated = self._count_steps(terminated)
        else:
            truncated = np.zeros(self.num_envs, dtype=bool)
        reset = terminated | truncated
        if truncated.any():
            self._deadline[truncated] = self._now + self.max_steps
        if reset.any():
            states[reset] = reset_states[reset]
            squares[reset] = self._start_squares
            holder[reset] = reset_states[reset] // self.rules.n_placements
        self._states, self._squares, self._holder = states.copy(), squares, holder
        info = {"goal": goal, "draw": draw, "final_states": final}
        return states, reward_a[:, None] * self._sign, terminated, truncated, info

    def _count_steps(self, terminated: np.ndarray) -> np.ndarray:
        """Advance the clock; return ``truncated`` (bool (B,)), the games at their deadline.

        A game that ends (or is truncated) at step ``t`` is followed by one
        whose deadline is ``t + max_steps``; the caller moves the deadline of
        the truncated ones.
        """
        self._now += 1
        self._deadline = np.where(terminated, self._now + self.max_steps, self._deadline)
        return self._deadline == self._now


@dataclass(frozen=True)
class _Chance:
    """The random numbers of the next ``steps`` steps of a :class:`GridSoccer`.

    Drawn together, one generator call each per ~65 000 env-steps instead of
    several calls per step (the per-call cost dominates a step of one env).

    * ``picks`` int64 (steps, B): table mode's chance outcome, the move order
      and the holder after a goal: ``floor(u * O * C)`` with ``u`` uniform is
      uniform on ``range(O * C)`` (to within ``O * C * 2**-53``); plus
      ``O * C`` if the step is declared a draw.
    * ``draws`` bool (steps, B): the step is declared a draw (if not a goal;
      array mode).
    * ``resets`` int64 (steps, B): the start state (random holder) to reset to
      after a draw, a truncation, or (array mode) a goal.
    """

    steps: int
    picks: np.ndarray
    draws: np.ndarray
    resets: np.ndarray

    @staticmethod
    def draw(rng: np.random.Generator, env: GridSoccer) -> _Chance:
        b = env.num_envs
        steps = max(1, (1 << 16) // b)
        if env.draw_probability > 0.0:
            draws = rng.random((steps, b)) < env.draw_probability
        else:
            draws = np.zeros((steps, b), dtype=bool)
        if env.use_table:
            picks = (rng.random((steps, b)) * env._random_size).astype(np.int64)
            if env.draw_probability > 0.0:
                picks += draws * env._random_size
        else:
            picks = np.zeros((steps, b), dtype=np.int64)
        resets = env.rules.start_states[rng.integers(0, env.n_players, size=(steps, b))]
        return _Chance(steps, picks, draws, resets)


@dataclass(frozen=True)
class _EngineTable:
    """:func:`step_table` laid out for :meth:`GridSoccer.step`: one lookup per output, all (T,)."""

    next_states: np.ndarray  # int64, after auto-reset
    next_base: np.ndarray  # int64, next_states * state_stride
    final_states: np.ndarray  # int64, before any reset; -1 after a goal
    goal: np.ndarray  # bool
    draw: np.ndarray  # bool
    terminated: np.ndarray  # bool, goal | draw
    rewards: np.ndarray  # float64 (T, 2k)


@lru_cache(maxsize=4)
def _engine_table(rules: GridSoccerRules, with_draws: bool) -> _EngineTable:
    """With draws, each (state, joint action) gets a second block of chance
    outcomes, "declared a draw": a goal stays a goal, anything else resets to
    the start board with the holder a goal would have had (reward 0)."""
    next_states, reward_a = step_table(rules)
    n_oc = rules.n_orders * rules.n_players
    goal = reward_a != 0
    final = np.where(goal, -1, next_states)
    draw = np.zeros_like(goal)
    if with_draws:
        shape = (rules.n_states * rules.n_joint_actions, 1, n_oc)
        holder_after = np.tile(np.arange(rules.n_players), rules.n_orders)
        drawn_next = np.where(goal, next_states, np.tile(rules.start_states[holder_after], len(goal) // n_oc))

        def stack(plain: np.ndarray, drawn: np.ndarray) -> np.ndarray:
            return np.concatenate([plain.reshape(shape), drawn.reshape(shape)], axis=1).reshape(-1)

        next_states, final = stack(next_states, drawn_next), stack(final, final)
        draw, goal, reward_a = stack(draw, ~goal), stack(goal, goal), stack(reward_a, reward_a)
    stride = rules.n_joint_actions * n_oc * (2 if with_draws else 1)
    sign = np.repeat([1.0, -1.0], rules.team_size)
    parts = [next_states, next_states * stride, final, goal, draw, goal | draw, reward_a[:, None] * sign]
    for part in parts:
        part.setflags(write=False)
    return _EngineTable(*parts)
