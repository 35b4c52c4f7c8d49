"""A full 11 v 11 match in a 4-4-2 formation, with kick-offs and restarts.

Team 0 kicks off. Out of play restarts play (see :mod:`soccer2d.restarts`):
a throw-in, a goal kick or a corner; after a goal the conceding team kicks
off with everyone back in formation. The match lasts ``length_steps`` steps
(default 3000 = 5 minutes of play). By default team 0's eleven players are the
agents; pass ``controlled=`` to :func:`soccer2d.make_vec` to plug in others
(``controlled=()`` lets the bots play both teams).
"""

from __future__ import annotations

import numpy as np

from ..state import DEFENDER, FORWARD, GOALKEEPER, MIDFIELDER
from .base import PlayerSpec, Scenario

# (role, x, y, label) for the left team, in its own half.
FORMATION_442 = (
    (GOALKEEPER, -50.0, 0.0, "GK"),
    (DEFENDER, -35.0, 20.0, "LB"), (DEFENDER, -37.0, 7.0, "CB"), (DEFENDER, -37.0, -7.0, "CB"),
    (DEFENDER, -35.0, -20.0, "RB"),
    (MIDFIELDER, -18.0, 22.0, "LM"), (MIDFIELDER, -20.0, 7.0, "CM"), (MIDFIELDER, -20.0, -7.0, "CM"),
    (MIDFIELDER, -18.0, -22.0, "RM"),
    (FORWARD, -1.0, 0.5, "CF"), (FORWARD, -6.0, -8.0, "CF"),
)


def full_match(length_steps: int = 3000) -> Scenario:
    if not isinstance(length_steps, (int, np.integer)) or isinstance(length_steps, bool) \
            or not 1 <= length_steps <= 2**62:
        raise ValueError(f"length_steps must be an integer in [1, 2**62], got {length_steps!r}")
    left = tuple(PlayerSpec(0, r, x, y, n) for r, x, y, n in FORMATION_442)
    # The right team mirrors the left; its forwards wait outside the centre circle.
    right = tuple(PlayerSpec(1, r, 10.0 if r == FORWARD else -x, -y, n)
                  for r, x, y, n in FORMATION_442)
    return Scenario("full_match", left + right, controlled=tuple(range(11)), ball_owner=9,
                    time_limit=int(length_steps), end_on_goal=False, end_on_out=False, restarts=True)
