"""Rules of soccer2d.grid: layout, encoding, and hand-worked moves.

Every move case runs through both implementations of the rules, the array one
(`apply_moves`, which drives the engine) and the single-board reference
(`resolve_moves`, which the exact transitions use), and checks both against
the board worked out by hand. Boards are drawn as `render_text` draws them:
rows north to south, `a`/`b` a player of team A/B, upper case holds the ball.
Team A attacks east, team B west; goal mouths are rows 1 and 2 of a 4 x 5 board.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soccer2d.grid import (
    LITTMAN_1994,
    NO_TEAM,
    TEAM_A,
    TEAM_B,
    E,
    GridSoccerRules,
    N,
    S,
    STAND,
    W,
    apply_moves,
    parse_text,
    render_text,
    resolve_moves,
)

A_FIRST, B_FIRST = (0, 1), (1, 0)


def play(board: str, actions, order, rules: GridSoccerRules = LITTMAN_1994):
    """Run one step in a fixed order with both rule implementations.

    Returns the board after the moves, or the scoring team (0 A, 1 B).
    """
    state = parse_text(board, rules)
    pos, holder = rules.decode(np.int64(state))
    p_ref, h_ref, team_ref = resolve_moves(rules, pos.tolist(), int(holder), list(actions), list(order))
    squares = (pos[:, 0] * rules.width + pos[:, 1])[None, :]
    sq, h_vec, team_vec = apply_moves(
        rules, squares, np.array([holder]), np.array([actions]), np.array([order])
    )
    assert team_ref == team_vec[0]
    if team_ref != NO_TEAM:
        return team_ref
    ref_state = int(rules.encode(np.array(p_ref), np.int64(h_ref)))
    vec_state = int(rules.encode(np.stack(np.divmod(sq[0], rules.width), axis=-1), h_vec[0]))
    assert ref_state == vec_state
    return render_text(ref_state, rules)


def board(text: str) -> str:
    return "\n".join(line.strip() for line in text.strip().splitlines())


# -- layout -------------------------------------------------------------------------


def test_littman_default_sizes_and_openspiel_layout():
    # 20 squares, 2 players on distinct squares, 2 possible holders: 2 * 20 * 19.
    assert LITTMAN_1994.n_states == 760
    assert LITTMAN_1994.n_actions == 5
    assert LITTMAN_1994.n_joint_actions == 25
    assert LITTMAN_1994.goal_rows == (1, 2)
    # OpenSpiel markov_soccer default grid: B at (1, 3), A at (2, 1).
    assert LITTMAN_1994.start_positions.tolist() == [[2, 1], [1, 3]]
    assert render_text(LITTMAN_1994.start_states[0]) == board(
        """
        .....
        ...b.
        .A...
        .....
        """
    )
    assert render_text(LITTMAN_1994.start_states[1]) == board(
        """
        .....
        ...B.
        .a...
        .....
        """
    )


def test_state_formula_from_docstring():
    # 1 v 1: state = h*N*(N-1) + qA*(N-1) + qB - (qB > qA); qA = 2*5+1 = 11, qB = 1*5+3 = 8.
    # A holds: 0*380 + 11*19 + 8 - 0 = 217; B holds: 380 + 217 = 597.
    assert LITTMAN_1994.start_states.tolist() == [217, 597]
    # A on square 0, B on square 19, B holds: 380 + 0 + 19 - 1 = 398.
    assert int(LITTMAN_1994.encode(np.array([[0, 0], [3, 4]]), np.int64(1))) == 398


@pytest.mark.parametrize(
    "height, rows",
    [(1, (0,)), (2, (0, 1)), (3, (1,)), (4, (1, 2)), (5, (2,)), (6, (2, 3)), (7, (3,))],
)
def test_goal_rows_are_the_middle_rows(height, rows):
    assert GridSoccerRules(height, 5).goal_rows == rows


def test_start_positions_two_v_two():
    # Team A: column 1, rows nearest H//2 = 2 first (2, then 1); team B turned by 180 degrees.
    rules = GridSoccerRules(4, 5, 2)
    assert rules.start_positions.tolist() == [[2, 1], [1, 1], [1, 3], [2, 3]]
    assert render_text(rules.start_states[0], rules) == board(
        """
        .. .. .. .. ..
        .. a1 .. b0 ..
        .. A0 .. b1 ..
        .. .. .. .. ..
        """
    )


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(2, 9), st.data())
def test_start_positions_distinct_in_own_half_and_symmetric(height, width, data):
    k = data.draw(st.integers(1, height * (width // 2)))
    rules = GridSoccerRules(height, width, k)
    pos = rules.start_positions
    squares = pos[:, 0] * width + pos[:, 1]
    assert len(set(squares.tolist())) == 2 * k
    assert np.all(pos[:k, 1] < width // 2) and np.all(pos[k:, 1] >= width - width // 2)
    assert np.array_equal(pos[k:], np.stack([height - 1 - pos[:k, 0], width - 1 - pos[:k, 1]], axis=1))


@pytest.mark.parametrize(
    "kwargs, error",
    [
        (dict(height=0), ValueError),
        (dict(width=1), ValueError),
        (dict(team_size=0), ValueError),
        (dict(height=2, width=3, team_size=3), ValueError),  # room for 2 per half
        (dict(height=4.0), TypeError),
        (dict(team_size=True), TypeError),
    ],
)
def test_bad_rules_raise(kwargs, error):
    with pytest.raises(error):
        GridSoccerRules(**kwargs)


# -- encoding -----------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(4, 5, 1), (2, 3, 2), (3, 3, 1)])
def test_decode_is_a_bijection_onto_legal_boards(shape):
    rules = GridSoccerRules(*shape)
    states = np.arange(rules.n_states)
    pos, holder = rules.decode(states)
    squares = pos[..., 0] * rules.width + pos[..., 1]
    # All squares distinct within a state, holder a player, and no board twice.
    assert np.all(np.diff(np.sort(squares, axis=1), axis=1) > 0)
    assert np.all((holder >= 0) & (holder < rules.n_players))
    keys = squares @ (rules.n_squares ** np.arange(rules.n_players)) * rules.n_players + holder
    assert len(np.unique(keys)) == rules.n_states
    assert np.array_equal(rules.encode(pos, holder), states)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 6), st.integers(2, 7), st.data())
def test_encode_decode_round_trip(height, width, data):
    k = data.draw(st.integers(1, min(3, height * (width // 2))))
    rules = GridSoccerRules(height, width, k)
    squares = data.draw(st.permutations(range(rules.n_squares)))[: 2 * k]
    pos = np.stack(np.divmod(np.array(squares), width), axis=-1)
    holder = np.int64(data.draw(st.integers(0, 2 * k - 1)))
    state = rules.encode(pos, holder)
    assert 0 <= state < rules.n_states
    pos2, holder2 = rules.decode(state)
    assert np.array_equal(pos2, pos) and holder2 == holder


def test_encode_rejects_bad_boards():
    with pytest.raises(ValueError, match="distinct"):
        LITTMAN_1994.encode(np.array([[1, 1], [1, 1]]), np.int64(0))
    with pytest.raises(ValueError, match="rows must be in"):
        LITTMAN_1994.encode(np.array([[4, 1], [1, 1]]), np.int64(0))
    with pytest.raises(ValueError, match="holder"):
        LITTMAN_1994.encode(np.array([[0, 1], [1, 1]]), np.int64(2))
    with pytest.raises(ValueError, match="states must be in"):
        LITTMAN_1994.decode(760)


def test_parse_text_round_trips_and_rejects():
    for state in range(0, 760, 37):
        assert parse_text(render_text(state)) == state
    with pytest.raises(ValueError, match="hold the ball"):
        parse_text(".....\n.a.b.\n.....\n.....")
    with pytest.raises(ValueError, match="unknown cell"):
        parse_text(".....\n.A.x.\n.....\n.....")


# -- moves, worked by hand ------------------------------------------------------------


@pytest.mark.parametrize("order", [A_FIRST, B_FIRST])
def test_bump_passes_the_ball_to_the_stationary_player(order):
    # A (ball) at (1,1) moves E into B standing at (1,2): the move does not take
    # place and the ball goes to B, whichever order (B's stand changes nothing).
    start = board(
        """
        .....
        .Ab..
        .....
        .....
        """
    )
    assert play(start, (E, STAND), order) == board(
        """
        .....
        .aB..
        .....
        .....
        """
    )


def test_random_order_matters():
    # A (ball) at (1,1) moves E, B at (1,3) moves W: both want (1,2).
    start = board(
        """
        .....
        .A.b.
        .....
        .....
        """
    )
    # A first: A steps to (1,2); B then bumps into A and, without the ball, stays.
    assert play(start, (E, W), A_FIRST) == board(
        """
        .....
        ..Ab.
        .....
        .....
        """
    )
    # B first: B steps to (1,2); A then bumps into the stationary B and loses the ball.
    assert play(start, (E, W), B_FIRST) == board(
        """
        .....
        .aB..
        .....
        .....
        """
    )


def test_moving_into_a_square_vacated_earlier_in_the_step():
    # a at (1,2) moves E, B (ball) at (1,3) moves E.
    start = board(
        """
        .....
        ..aB.
        .....
        .....
        """
    )
    # B first: B goes to (1,4), then a to the square B left.
    assert play(start, (E, E), B_FIRST) == board(
        """
        .....
        ...aB
        .....
        .....
        """
    )
    # A first: a bumps into B (a has no ball: nothing), then B goes to (1,4).
    assert play(start, (E, E), A_FIRST) == board(
        """
        .....
        ..a.B
        .....
        .....
        """
    )


@pytest.mark.parametrize("order", [A_FIRST, B_FIRST])
def test_goal_by_a_through_the_east_goal_mouth(order):
    # A (ball) on (2,4), row 2 is a goal row: moving E leaves the board through the goal.
    # B's move N from row 0 is off the board and does nothing, in either order.
    start = board(
        """
        b....
        .....
        ....A
        .....
        """
    )
    assert play(start, (E, N), order) == TEAM_A


@pytest.mark.parametrize("order", [A_FIRST, B_FIRST])
def test_goal_by_b_through_the_west_goal_mouth(order):
    start = board(
        """
        .....
        B....
        .....
        ...a.
        """
    )
    assert play(start, (STAND, W), order) == TEAM_B


@pytest.mark.parametrize("row", [0, 3])
def test_moving_off_the_board_outside_the_goal_rows_does_nothing(row):
    # A (ball) in the east column but in row 0 or 3 (not a goal row): the move E does not happen.
    grid = [list(".....") for _ in range(4)]
    grid[row][4] = "A"
    grid[3 - row][0] = "b"
    start = "\n".join("".join(r) for r in grid)
    assert play(start, (E, STAND), A_FIRST) == start


def test_no_own_goals_and_no_goal_without_the_ball():
    # A (ball) at (1,0) moves W through its own goal mouth: nothing happens.
    start = board(
        """
        .....
        A....
        .....
        ....b
        """
    )
    assert play(start, (W, STAND), A_FIRST) == start
    # a (no ball) at (2,4) moves E through the goal mouth it attacks: nothing happens.
    start = board(
        """
        .....
        B....
        ....a
        .....
        """
    )
    assert play(start, (E, STAND), A_FIRST) == start


def test_off_the_board_north_and_south_does_nothing():
    start = board(
        """
        ..A..
        .....
        .....
        ..b..
        """
    )
    assert play(start, (N, S), A_FIRST) == start


@pytest.mark.parametrize("order", [A_FIRST, B_FIRST])
def test_bump_without_the_ball_changes_nothing(order):
    # a (no ball) at (1,1) moves E into B (ball), who stands: no move, B keeps the ball.
    start = board(
        """
        .....
        .aB..
        .....
        .....
        """
    )
    assert play(start, (E, STAND), order) == start


def test_two_v_two_bumping_into_a_team_mate_is_a_pass():
    rules = GridSoccerRules(4, 5, 2)
    # A0 (ball) at (1,1) moves E into A1 at (1,2); everyone else stands. Order: A0 first.
    start = board(
        """
        .. .. .. .. ..
        .. A0 a1 .. b0
        .. .. .. .. b1
        .. .. .. .. ..
        """
    )
    assert play(start, (E, STAND, STAND, STAND), (0, 1, 2, 3), rules) == board(
        """
        .. .. .. .. ..
        .. a0 A1 .. b0
        .. .. .. .. b1
        .. .. .. .. ..
        """
    )


def test_two_v_two_steal_and_the_goal_ends_the_step():
    rules = GridSoccerRules(4, 5, 2)
    # Order b1, a0, b0, a1. B1 (ball) at (2,2) moves W into a0 at (2,1): no move,
    # a0 gets the ball. A0 then moves S to (3,1). b0 at (2,3) moves W into b1 (who
    # did not move): no ball, so nothing. a1 at (0,0) moves S to (1,0).
    start = board(
        """
        a1 .. .. .. ..
        .. .. .. .. ..
        .. a0 B1 b0 ..
        .. .. .. .. ..
        """
    )
    assert play(start, (S, S, W, W), (3, 0, 2, 1), rules) == board(
        """
        .. .. .. .. ..
        a1 .. .. .. ..
        .. .. b1 b0 ..
        .. A0 .. .. ..
        """
    )
    # A0 (ball) at (1,4) scores first; a1's later move into the goal column is not
    # executed (the board is reset), so the outcome is just the goal.
    start = board(
        """
        .. .. .. .. ..
        .. .. .. a1 A0
        b0 .. .. .. ..
        b1 .. .. .. ..
        """
    )
    assert play(start, (E, E, STAND, STAND), (0, 1, 2, 3), rules) == TEAM_A
