"""Multi-agent negotiation: the state machine of section 3.1 (2) and a passing protocol.

Source: "A Hybrid Intelligent Learning Algorithm in MAS", section 3.1 (2): "At
first, the agent is in the state of waiting for operation.  When the operating
conditions are satisfied or it receives other agents' requests, it will
negotiate with them according to certain rules and go to negotiation state.
There're two kinds of results of negotiation.  One, terms or rules can't be met
with so the agent will refuse to take the action negotiated and go to refusal
state.  Then after a certain time it'll return to the original state.  The
other, with all the terms and rules satisfied the agent will take according
action and go to operation state.  During the operating process, if the agent
comes across an exception it will restore to operation.  If failing to
restore, it'll go back to the original state; otherwise, it'll continue to
operate until the task is finished."

Transitions (event names in brackets)::

    WAITING     --[conditions_satisfied | request_received]--> NEGOTIATION
    NEGOTIATION --[terms_not_met]--> REFUSAL
    NEGOTIATION --[terms_met]------> OPERATION
    REFUSAL     --[refusal_timeout]--> WAITING   (fired by tick() after refusal_time)
    OPERATION   --[exception]------> RESTORING
    OPERATION   --[task_finished]--> WAITING
    RESTORING   --[restored]-------> OPERATION   ("continue to operate")
    RESTORING   --[restore_failed]-> WAITING     ("back to the original state")
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping

__all__ = [
    "NegotiationState",
    "NegotiationEvent",
    "TRANSITIONS",
    "IllegalTransitionError",
    "TransitionRecord",
    "Negotiator",
    "PassNegotiation",
    "negotiate_pass",
]


class NegotiationState(enum.Enum):
    """The five states of an agent in negotiation (section 3.1 (2))."""

    WAITING = "waiting"
    NEGOTIATION = "negotiation"
    REFUSAL = "refusal"
    OPERATION = "operation"
    RESTORING = "restoring"


class NegotiationEvent(enum.Enum):
    """Events that move the negotiation state machine."""

    CONDITIONS_SATISFIED = "conditions_satisfied"
    REQUEST_RECEIVED = "request_received"
    TERMS_MET = "terms_met"
    TERMS_NOT_MET = "terms_not_met"
    REFUSAL_TIMEOUT = "refusal_timeout"
    EXCEPTION = "exception"
    RESTORED = "restored"
    RESTORE_FAILED = "restore_failed"
    TASK_FINISHED = "task_finished"


_S, _E = NegotiationState, NegotiationEvent

TRANSITIONS: Mapping[tuple[NegotiationState, NegotiationEvent], NegotiationState] = {
    (_S.WAITING, _E.CONDITIONS_SATISFIED): _S.NEGOTIATION,
    (_S.WAITING, _E.REQUEST_RECEIVED): _S.NEGOTIATION,
    (_S.NEGOTIATION, _E.TERMS_NOT_MET): _S.REFUSAL,
    (_S.NEGOTIATION, _E.TERMS_MET): _S.OPERATION,
    (_S.REFUSAL, _E.REFUSAL_TIMEOUT): _S.WAITING,
    (_S.OPERATION, _E.EXCEPTION): _S.RESTORING,
    (_S.OPERATION, _E.TASK_FINISHED): _S.WAITING,
    (_S.RESTORING, _E.RESTORED): _S.OPERATION,
    (_S.RESTORING, _E.RESTORE_FAILED): _S.WAITING,
}
"""The complete transition table: (state, event) -> next state."""


class IllegalTransitionError(ValueError):
    """An event that is not allowed in the current negotiation state."""

    def __init__(self, state: NegotiationState, event: object) -> None:
        allowed = sorted(e.value for (s, e) in TRANSITIONS if s is state)
        self.state, self.event, self.allowed = state, event, tuple(allowed)
        name = event.value if isinstance(event, NegotiationEvent) else repr(event)
        super().__init__(f"event {name} is not allowed in state {state.name}; "
                         f"allowed events: {', '.join(allowed)}")


@dataclass(frozen=True)
class TransitionRecord:
    """One logged transition: at time ``t``, ``source --event--> target``."""

    t: float
    source: NegotiationState
    event: NegotiationEvent
    target: NegotiationState


class Negotiator:
    """One agent's negotiation state machine.

    Parameters
    ----------
    refusal_time : float
        Time spent in REFUSAL before :meth:`tick` returns the agent to WAITING
        ("after a certain time it'll return to the original state"); >= 0.
    on_transition : callable, optional
        Called with every :class:`TransitionRecord`.
    keep_log : bool
        Append every record to :attr:`log`.

    Attributes
    ----------
    state : NegotiationState
    log : list of TransitionRecord
    """

    def __init__(self, refusal_time: float = 1.0, *,
                 on_transition: Callable[[TransitionRecord], None] | None = None,
                 keep_log: bool = True) -> None:
        if not (isinstance(refusal_time, (int, float)) and refusal_time >= 0.0):
            raise ValueError(f"refusal_time must be a number >= 0, got {refusal_time!r}")
        if on_transition is not None and not callable(on_transition):
            raise TypeError("on_transition must be callable or None")
        self.refusal_time = float(refusal_time)
        self.on_transition = on_transition
        self.keep_log = keep_log
        self.state = NegotiationState.WAITING
        self.log: list[TransitionRecord] = []
        self._refused_at: float | None = None

    def allowed_events(self) -> tuple[NegotiationEvent, ...]:
        """Events legal in the current state."""
        return tuple(e for (s, e) in TRANSITIONS if s is self.state)

    def fire(self, event: NegotiationEvent | str, t: float = 0.0) -> NegotiationState:
        """Apply ``event`` at time ``t``; return the new state.

        Raises
        ------
        IllegalTransitionError
            (a ``ValueError``) if ``event`` is not allowed in the current state.
        """
        if isinstance(event, str):
            try:
                event = NegotiationEvent(event)
            except ValueError:
                raise IllegalTransitionError(self.state, event) from None
        if not isinstance(event, NegotiationEvent):
            raise IllegalTransitionError(self.state, event)
        target = TRANSITIONS.get((self.state, event))
        if target is None:
            raise IllegalTransitionError(self.state, event)
        record = TransitionRecord(float(t), self.state, event, target)
        self.state = target
        self._refused_at = float(t) if target is NegotiationState.REFUSAL else None
        if self.keep_log:
            self.log.append(record)
        if self.on_transition is not None:
            self.on_transition(record)
        return target

    def tick(self, t: float) -> NegotiationState:
        """Advance the clock: leave REFUSAL once ``refusal_time`` has passed."""
        if (self.state is NegotiationState.REFUSAL and self._refused_at is not None
                and t - self._refused_at >= self.refusal_time):
            self.fire(NegotiationEvent.REFUSAL_TIMEOUT, t)
        return self.state

    def negotiate(self, terms: Iterable[bool | Callable[[], bool]], t: float = 0.0,
                  *, request: bool = True) -> bool:
        """From WAITING: enter NEGOTIATION, check every term, go to OPERATION or REFUSAL.

        Parameters
        ----------
        terms : iterable of bool or zero-argument callables returning bool
            The terms and rules; all must hold.
        t : float
        request : bool
            True: a request was received; False: the operating conditions are
            satisfied (the two ways into NEGOTIATION).

        Returns
        -------
        bool
            True if all terms were met (now in OPERATION).
        """
        self.fire(NegotiationEvent.REQUEST_RECEIVED if request
                  else NegotiationEvent.CONDITIONS_SATISFIED, t)
        met = all(bool(term()) if callable(term) else bool(term) for term in terms)
        self.fire(NegotiationEvent.TERMS_MET if met else NegotiationEvent.TERMS_NOT_MET, t)
        return met


@dataclass(frozen=True)
class PassNegotiation:
    """Result of :func:`negotiate_pass`.

    Attributes
    ----------
    accepted : bool
    failed_terms : tuple of str
        Names of the terms that did not hold (empty when accepted).
    """

    accepted: bool
    failed_terms: tuple[str, ...]


def negotiate_pass(holder: Negotiator, receiver: Negotiator,
                   terms: Mapping[str, bool | Callable[[], bool]],
                   t: float = 0.0) -> PassNegotiation:
    """The ball holder requests a pass; the receiver negotiates it with rules.

    The holder's operating conditions are satisfied (he has the ball and wants
    to pass): WAITING -> NEGOTIATION.  The receiver gets the request:
    WAITING -> NEGOTIATION, and checks the terms (e.g. ``"receiver_free":
    nearest opponent farther than a marking distance``, ``"lane_open": no
    opponent near the passing line``).  All terms met: both go to OPERATION (the
    pass is played; call ``fire("task_finished")`` when the ball arrives or
    ``fire("exception")`` on an interception).  Otherwise both go to REFUSAL.

    Parameters
    ----------
    holder, receiver : Negotiator
        Both must be in WAITING.
    terms : mapping of name -> bool or zero-argument callable returning bool
    t : float

    Returns
    -------
    PassNegotiation
    """
    for who, ag in (("holder", holder), ("receiver", receiver)):
        if ag.state is not NegotiationState.WAITING:
            raise IllegalTransitionError(ag.state, NegotiationEvent.REQUEST_RECEIVED) \
                if who == "receiver" else IllegalTransitionError(
                    ag.state, NegotiationEvent.CONDITIONS_SATISFIED)
    holder.fire(NegotiationEvent.CONDITIONS_SATISFIED, t)
    receiver.fire(NegotiationEvent.REQUEST_RECEIVED, t)
    failed = tuple(name for name, term in terms.items()
                   if not (bool(term()) if callable(term) else bool(term)))
    event = NegotiationEvent.TERMS_NOT_MET if failed else NegotiationEvent.TERMS_MET
    receiver.fire(event, t)
    holder.fire(event, t)
    return PassNegotiation(not failed, failed)
