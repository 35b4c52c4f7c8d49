"""Individual and group behaviours (sections 3.1 and 4 of the HILA paper).

Source: "A Hybrid Intelligent Learning Algorithm in MAS", section 3.1: "whether a
behavior of an agent belongs to a group behavior doesn't depend on external
description of the behavior itself but on whether it involves and affects other
agents.  Otherwise, the behaviors that only involve but don't take any effect on
other agents belong to individual behaviors ... According to their different
objects, group behaviors can also divide into cooperative behaviors and
adversarial behaviors."  Section 4: "individual behaviors mainly include
positioning, dribbling, kicking etc.  Collaborative behaviors (group behaviors in
the same team) include passing and interception.  Adversarial behaviors include
shooting, goaltending, defending and so on."

Taxonomy::

    Behaviour -> INDIVIDUAL
              -> GROUP -> COOPERATIVE   (the other agents are teammates)
                       -> ADVERSARIAL   (the other agents are opponents)
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

__all__ = [
    "BehaviourKind",
    "Behaviour",
    "classify_behaviour",
    "SOCCER_BEHAVIOURS",
    "behaviour",
    "layer_of",
    "LAYER_LEARNING",
]


class BehaviourKind(enum.Enum):
    """Kinds of behaviour: individual, or group (cooperative / adversarial)."""

    INDIVIDUAL = "individual"
    COOPERATIVE = "cooperative"
    ADVERSARIAL = "adversarial"

    @property
    def is_group(self) -> bool:
        """True for cooperative and adversarial (group) behaviours."""
        return self is not BehaviourKind.INDIVIDUAL


def classify_behaviour(involves_others: bool, affects_others: bool,
                       opponents: bool) -> BehaviourKind:
    """The paper's criterion: a group behaviour involves AND affects other agents.

    Parameters
    ----------
    involves_others : bool
        The behaviour's belief and objective relate to other agents.
    affects_others : bool
        The behaviour takes effect on those agents.
    opponents : bool
        The agents involved are opponents (only used for group behaviours).

    Returns
    -------
    BehaviourKind
        INDIVIDUAL unless both ``involves_others`` and ``affects_others``; then
        ADVERSARIAL if ``opponents`` else COOPERATIVE.
    """
    for name, value in (("involves_others", involves_others),
                        ("affects_others", affects_others), ("opponents", opponents)):
        if not isinstance(value, bool):
            raise TypeError(f"{name} must be a bool, got {type(value).__name__}")
    if not (involves_others and affects_others):
        return BehaviourKind.INDIVIDUAL
    return BehaviourKind.ADVERSARIAL if opponents else BehaviourKind.COOPERATIVE


@dataclass(frozen=True)
class Behaviour:
    """A named behaviour with the facts that classify it.

    Attributes
    ----------
    name : str
    involves_others, affects_others, opponents : bool
        Inputs of :func:`classify_behaviour`.
    """

    name: str
    involves_others: bool
    affects_others: bool
    opponents: bool

    @property
    def kind(self) -> BehaviourKind:
        """:func:`classify_behaviour` of this behaviour's facts."""
        return classify_behaviour(self.involves_others, self.affects_others, self.opponents)


def _b(name: str, involves: bool, affects: bool, opponents: bool) -> tuple[str, Behaviour]:
    return name, Behaviour(name, involves, affects, opponents)


SOCCER_BEHAVIOURS: Mapping[str, Behaviour] = MappingProxyType(dict([
    # individual: may involve others (positioning looks at them) but takes no effect on them
    _b("positioning", True, False, False),
    _b("dribbling", False, False, False),
    _b("kicking", False, False, False),
    # cooperative: teammates involved and affected
    _b("passing", True, True, False),
    _b("interception", True, True, False),
    # adversarial: opponents involved and affected
    _b("shooting", True, True, True),
    _b("goaltending", True, True, True),
    _b("defending", True, True, True),
]))
"""The paper's soccer behaviours (section 4), classified by their facts.

Interception is listed by the paper as a collaborative behaviour (section 4);
it is kept cooperative here: teammates coordinate who intercepts."""

LAYER_LEARNING: Mapping[int, str] = MappingProxyType({1: "rl", 2: "hila", 3: "hila"})
"""Learning method per layer: layer 1 plain RL, layers 2-3 HILA (section 3.2 and Fig. 2)."""


def behaviour(name: str) -> Behaviour:
    """The soccer behaviour called ``name`` (KeyError listing the known names)."""
    try:
        return SOCCER_BEHAVIOURS[name]
    except KeyError:
        raise KeyError(f"unknown behaviour {name!r}; known: {sorted(SOCCER_BEHAVIOURS)}") \
            from None


def layer_of(b: Behaviour | BehaviourKind | str) -> int:
    """Learning layer of a behaviour (section 4, Fig. 2).

    Layer 1: individual behaviours, learned with plain RL from the world model;
    layer 2: cooperative group behaviours, layer 3: adversarial group behaviours,
    both learned with HILA on top of the skills of layer 1.

    Parameters
    ----------
    b : Behaviour, BehaviourKind, or the name of a soccer behaviour

    Returns
    -------
    int in {1, 2, 3}
    """
    if isinstance(b, str):
        b = behaviour(b)
    kind = b.kind if isinstance(b, Behaviour) else b
    if not isinstance(kind, BehaviourKind):
        raise TypeError(f"expected a Behaviour, BehaviourKind or behaviour name, got "
                        f"{type(b).__name__}")
    return {BehaviourKind.INDIVIDUAL: 1, BehaviourKind.COOPERATIVE: 2,
            BehaviourKind.ADVERSARIAL: 3}[kind]
