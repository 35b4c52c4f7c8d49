"""Tests of hila.behaviours: the individual / group criterion and layer routing."""

import itertools

import pytest

from hila.behaviours import (
    LAYER_LEARNING,
    SOCCER_BEHAVIOURS,
    Behaviour,
    BehaviourKind,
    behaviour,
    classify_behaviour,
    layer_of,
)


@pytest.mark.parametrize("involves,affects,opponents", list(itertools.product([False, True], repeat=3)))
def test_group_only_when_involves_and_affects(involves, affects, opponents):
    kind = classify_behaviour(involves, affects, opponents)
    if involves and affects:
        assert kind is (BehaviourKind.ADVERSARIAL if opponents else BehaviourKind.COOPERATIVE)
        assert kind.is_group
    else:
        # "behaviors that only involve but don't take any effect on other agents"
        assert kind is BehaviourKind.INDIVIDUAL and not kind.is_group


def test_papers_list_of_soccer_behaviours():
    kinds = {name: b.kind for name, b in SOCCER_BEHAVIOURS.items()}
    assert kinds == {
        "positioning": BehaviourKind.INDIVIDUAL, "dribbling": BehaviourKind.INDIVIDUAL,
        "kicking": BehaviourKind.INDIVIDUAL,
        "passing": BehaviourKind.COOPERATIVE, "interception": BehaviourKind.COOPERATIVE,
        "shooting": BehaviourKind.ADVERSARIAL, "goaltending": BehaviourKind.ADVERSARIAL,
        "defending": BehaviourKind.ADVERSARIAL,
    }


def test_layer_routing():
    assert [layer_of(n) for n in ("kicking", "passing", "goaltending")] == [1, 2, 3]
    assert layer_of(BehaviourKind.COOPERATIVE) == 2
    assert layer_of(Behaviour("tackle", True, True, True)) == 3
    assert [LAYER_LEARNING[layer] for layer in (1, 2, 3)] == ["rl", "hila", "hila"]


def test_errors():
    with pytest.raises(KeyError, match="known"):
        behaviour("juggling")
    with pytest.raises(TypeError, match="bool"):
        classify_behaviour(1, True, False)
    with pytest.raises(TypeError, match="Behaviour"):
        layer_of(3)
