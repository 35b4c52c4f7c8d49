"""Tests of hila.negotiation: the state machine of section 3.1 (2) and pass negotiation."""

import itertools

import pytest

from hila.negotiation import (
    TRANSITIONS,
    IllegalTransitionError,
    NegotiationEvent as E,
    NegotiationState as S,
    Negotiator,
    negotiate_pass,
)

# The paper's machine, written out independently of the module's table.
EXPECTED = {
    (S.WAITING, E.CONDITIONS_SATISFIED): S.NEGOTIATION,
    (S.WAITING, E.REQUEST_RECEIVED): S.NEGOTIATION,
    (S.NEGOTIATION, E.TERMS_NOT_MET): S.REFUSAL,
    (S.NEGOTIATION, E.TERMS_MET): S.OPERATION,
    (S.REFUSAL, E.REFUSAL_TIMEOUT): S.WAITING,
    (S.OPERATION, E.EXCEPTION): S.RESTORING,
    (S.OPERATION, E.TASK_FINISHED): S.WAITING,
    (S.RESTORING, E.RESTORED): S.OPERATION,
    (S.RESTORING, E.RESTORE_FAILED): S.WAITING,
}

# shortest event paths from WAITING to every state
PATH_TO = {
    S.WAITING: [],
    S.NEGOTIATION: [E.REQUEST_RECEIVED],
    S.REFUSAL: [E.REQUEST_RECEIVED, E.TERMS_NOT_MET],
    S.OPERATION: [E.REQUEST_RECEIVED, E.TERMS_MET],
    S.RESTORING: [E.REQUEST_RECEIVED, E.TERMS_MET, E.EXCEPTION],
}


def _machine_in(state):
    m = Negotiator(refusal_time=2.0)
    for ev in PATH_TO[state]:
        m.fire(ev)
    assert m.state is state
    return m


def test_table_is_the_papers_machine():
    assert dict(TRANSITIONS) == EXPECTED


@pytest.mark.parametrize("pair", sorted(EXPECTED, key=lambda p: (p[0].value, p[1].value)))
def test_every_legal_transition(pair):
    state, event = pair
    m = _machine_in(state)
    assert m.fire(event, t=5.0) is EXPECTED[pair]
    assert m.log[-1].source is state and m.log[-1].event is event
    assert m.log[-1].target is EXPECTED[pair] and m.log[-1].t == 5.0


ILLEGAL = [(s, e) for s, e in itertools.product(S, E) if (s, e) not in EXPECTED]


@pytest.mark.parametrize("pair", ILLEGAL, ids=lambda p: f"{p[0].name}-{p[1].name}")
def test_every_illegal_transition_raises_and_keeps_state(pair):
    state, event = pair
    m = _machine_in(state)
    n_log = len(m.log)
    with pytest.raises(IllegalTransitionError) as info:
        m.fire(event)
    assert isinstance(info.value, ValueError)
    msg = str(info.value)
    assert state.name in msg and event.value in msg
    for allowed in m.allowed_events():
        assert allowed.value in msg
    assert m.state is state and len(m.log) == n_log


def test_unknown_event_name_raises():
    with pytest.raises(IllegalTransitionError, match="allowed events: conditions_satisfied"):
        Negotiator().fire("dance")


def test_refusal_returns_to_waiting_after_refusal_time():
    m = Negotiator(refusal_time=2.0)
    assert not m.negotiate([True, lambda: False], t=1.0)
    assert m.state is S.REFUSAL
    assert m.tick(2.5) is S.REFUSAL     # 1.5 < 2 time units in refusal
    assert m.tick(3.0) is S.WAITING     # 2 time units: back to the original state
    assert m.log[-1].event is E.REFUSAL_TIMEOUT and m.log[-1].t == 3.0


def test_full_operation_with_restoring_and_callback():
    seen = []
    m = Negotiator(on_transition=seen.append, keep_log=False)
    assert m.negotiate([True, lambda: True], t=0.0, request=False)  # conditions satisfied
    m.fire("exception", 1.0)
    m.fire("restored", 2.0)          # restored: continue to operate
    m.fire("task_finished", 3.0)     # until the task is finished
    assert m.state is S.WAITING and m.log == []
    assert [r.target for r in seen] == [S.NEGOTIATION, S.OPERATION, S.RESTORING, S.OPERATION,
                                        S.WAITING]
    m.negotiate([True])
    m.fire(E.EXCEPTION)
    assert m.fire(E.RESTORE_FAILED) is S.WAITING   # failing to restore: original state


def test_pass_negotiation_accepted_and_refused():
    holder, receiver = Negotiator(), Negotiator()
    res = negotiate_pass(holder, receiver, {"receiver_free": True, "lane_open": lambda: True})
    assert res.accepted and res.failed_terms == ()
    assert holder.state is S.OPERATION and receiver.state is S.OPERATION
    holder.fire("task_finished")
    receiver.fire("task_finished")

    res = negotiate_pass(holder, receiver, {"receiver_free": True, "lane_open": lambda: False})
    assert not res.accepted and res.failed_terms == ("lane_open",)
    assert holder.state is S.REFUSAL and receiver.state is S.REFUSAL
    # a refused receiver cannot be asked again until its refusal time has passed
    with pytest.raises(IllegalTransitionError, match="REFUSAL"):
        negotiate_pass(Negotiator(), receiver, {})


def test_bad_refusal_time():
    with pytest.raises(ValueError, match="refusal_time"):
        Negotiator(refusal_time=-1)
