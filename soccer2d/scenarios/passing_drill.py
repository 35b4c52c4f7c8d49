"""A passing drill for the HILA paper's passing application (section 4.1).

Four attackers (team 0, the agents) keep the ball against two pressing
defenders (team 1, bots) around the centre circle. R(t) = 1.0 for each
completed pass (a teammate of the passer wins the ball after his kick), as
the paper assigns; 0 otherwise. The episode ends when the defenders win the
ball, when it goes out, or at the time limit (30 s).
"""

from __future__ import annotations

from ..state import DEFENDER, MIDFIELDER
from .base import PlayerSpec, Scenario


def passing_drill() -> Scenario:
    attack = (PlayerSpec(0, MIDFIELDER, -10.0, 0.0, "P1"), PlayerSpec(0, MIDFIELDER, 0.0, 10.0, "P2"),
              PlayerSpec(0, MIDFIELDER, 10.0, 0.0, "P3"), PlayerSpec(0, MIDFIELDER, 0.0, -10.0, "P4"))
    defence = (PlayerSpec(1, DEFENDER, 3.0, 3.0, "D1"), PlayerSpec(1, DEFENDER, 3.0, -3.0, "D2"))
    return Scenario("passing_drill", attack + defence, controlled=(0, 1, 2, 3), ball_owner=0,
                    time_limit=300, end_on_possession_change=True, reward="passing")
