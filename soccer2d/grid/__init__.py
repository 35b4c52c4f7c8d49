"""Littman's (1994) grid soccer, H x W, k v k: rules, exact transitions, a batched engine.

See :mod:`soccer2d.grid.rules` for the rules and their generalisation,
:mod:`soccer2d.grid.game` for the batched engine and
:mod:`soccer2d.grid.transitions` for the exact transition probabilities.
"""

from .game import GridSoccer, apply_moves, step_table, table_size
from .rules import (
    ACTION_NAMES,
    E,
    LITTMAN_1994,
    N,
    N_ACTIONS,
    NO_TEAM,
    S,
    STAND,
    TEAM_A,
    TEAM_B,
    W,
    GridSoccerRules,
    parse_text,
    render_text,
)
from .transitions import dense_transition_model, resolve_moves, transition_outcomes, transition_table

__all__ = [
    "ACTION_NAMES",
    "E",
    "LITTMAN_1994",
    "N",
    "N_ACTIONS",
    "NO_TEAM",
    "S",
    "STAND",
    "TEAM_A",
    "TEAM_B",
    "W",
    "GridSoccer",
    "GridSoccerRules",
    "apply_moves",
    "dense_transition_model",
    "parse_text",
    "render_text",
    "resolve_moves",
    "step_table",
    "table_size",
    "transition_outcomes",
    "transition_table",
]
