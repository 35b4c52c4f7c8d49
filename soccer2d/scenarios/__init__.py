"""Scenarios, one small file each, and the registry :data:`SCENARIOS`."""

from __future__ import annotations

from typing import Any, Callable

from .academy import academy_1_vs_1, academy_2_vs_1, academy_3_vs_1
from .base import PlayerSpec, Scenario, place
from .full_match import full_match
from .goalie_drill import goalie_drill
from .passing_drill import passing_drill
from .skill_drills import dribbling_drill, kicking_drill, positioning_drill

SCENARIOS: dict[str, Callable[..., Scenario]] = {
    "academy_1_vs_1": academy_1_vs_1,
    "academy_2_vs_1": academy_2_vs_1,
    "academy_3_vs_1": academy_3_vs_1,
    "goalie_drill": goalie_drill,
    "passing_drill": passing_drill,
    "kicking_drill": kicking_drill,
    "dribbling_drill": dribbling_drill,
    "positioning_drill": positioning_drill,
    "full_match": full_match,
}


def get_scenario(name: str, **kwargs: Any) -> Scenario:
    """Build a scenario by name; unknown names raise ``KeyError`` listing the allowed ones."""
    if not isinstance(name, str):
        raise TypeError(f"scenario must be a name (str) or a Scenario, got {type(name).__name__}")
    if name not in SCENARIOS:
        raise KeyError(f"unknown scenario {name!r}; allowed: {sorted(SCENARIOS)}")
    return SCENARIOS[name](**kwargs)


__all__ = ["SCENARIOS", "Scenario", "PlayerSpec", "get_scenario", "place"]
