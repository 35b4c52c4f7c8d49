"""The coordination paper's attacking drills: 1, 2 or 3 midfielders against a centre-back and a keeper.

Laid out as that paper's Figure 1: the attackers (team 0) start at the centre
of the pitch with the ball; a centre-back and a goalkeeper (team 1, bots)
defend the right-hand goal. An episode ends on a goal, when the ball goes out,
or at the time limit (400 steps = 40 s), so the scoring return is in
{-1, 0, 1}. ``academy_rule=True`` adds GRF's academy rule: a change of
possession also ends the episode.

Positions (m, origin at the centre spot, attacking +x; "left" is +y):

* 1 v 1: CM on the ball at (0, 0);
* 2 v 1: LM at (-1.5, 6) and RM at (-1.5, -6), the ball free on the centre spot;
* 3 v 1: CM on the ball at (0, 0), LM at (-2, 15), RM at (-2, -15);
* CB at (27.5, 0) (25 m from goal), GK at (51.5, 0) (1 m off his line).
"""

from __future__ import annotations

from ..state import DEFENDER, GOALKEEPER, MIDFIELDER
from .base import PlayerSpec, Scenario

_DEFENCE = (PlayerSpec(1, DEFENDER, 27.5, 0.0, "CB"), PlayerSpec(1, GOALKEEPER, 51.5, 0.0, "GK"))


def academy_1_vs_1() -> Scenario:
    return Scenario("academy_1_vs_1", (PlayerSpec(0, MIDFIELDER, 0.0, 0.0, "CM"),) + _DEFENCE,
                    controlled=(0,), ball_owner=0)


def academy_2_vs_1() -> Scenario:
    attack = (PlayerSpec(0, MIDFIELDER, -1.5, 6.0, "LM"), PlayerSpec(0, MIDFIELDER, -1.5, -6.0, "RM"))
    return Scenario("academy_2_vs_1", attack + _DEFENCE, controlled=(0, 1), ball=(0.0, 0.0))


def academy_3_vs_1() -> Scenario:
    attack = (PlayerSpec(0, MIDFIELDER, -2.0, 15.0, "LM"), PlayerSpec(0, MIDFIELDER, 0.0, 0.0, "CM"),
              PlayerSpec(0, MIDFIELDER, -2.0, -15.0, "RM"))
    return Scenario("academy_3_vs_1", attack + _DEFENCE, controlled=(0, 1, 2), ball_owner=1)
