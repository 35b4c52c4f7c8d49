"""Schedules: immutable callables ``f(step) -> float`` of the step number.

A schedule holds no state: the learner that uses it passes its own step
counter, so one schedule object can be shared by any number of agents without
one agent's progress changing another's exploration. (A stateful schedule
object used as a default argument, shared by every agent, is the bug this
design rules out.)

``step`` is a non-negative integer; what counts as a step is decided by the
caller (the learners here count ``update`` calls).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

__all__ = [
    "Schedule",
    "Constant",
    "Linear",
    "Exponential",
    "constant",
    "linear",
    "exponential",
    "as_schedule",
]

Schedule = Callable[[int], float]
"""Anything called as ``f(step) -> float``."""


def _real(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def _step(step: object) -> int:
    if isinstance(step, bool) or not isinstance(step, (int, np.integer)):
        raise TypeError(f"step must be an integer >= 0, got {type(step).__name__}")
    if step < 0:
        raise ValueError(f"step must be >= 0, got {step}")
    return int(step)


@dataclass(frozen=True)
class Constant:
    """``f(step) = value`` for every step."""

    value: float

    def __call__(self, step: int) -> float:
        _step(step)
        return self.value


@dataclass(frozen=True)
class Linear:
    """``f(step) = start + (end - start) * min(step / steps, 1)``.

    Moves linearly from ``start`` (step 0) to ``end`` (step ``steps``) and stays
    at ``end`` afterwards.
    """

    start: float
    end: float
    steps: int

    def __call__(self, step: int) -> float:
        step = _step(step)
        if step >= self.steps:
            return self.end
        return self.start + (self.end - self.start) * (step / self.steps)


@dataclass(frozen=True)
class Exponential:
    """``f(step) = end + (start - end) * decay ** step``.

    Starts at ``start`` and approaches ``end`` geometrically; ``decay`` in
    ``(0, 1]`` is the fraction of the remaining distance kept per step
    (``decay = 1`` is constant at ``start``).
    """

    start: float
    end: float
    decay: float

    def __call__(self, step: int) -> float:
        step = _step(step)
        return self.end + (self.start - self.end) * self.decay**step


def constant(value: float) -> Constant:
    """Schedule that always returns ``value``.

    Parameters
    ----------
    value : float
        Finite real number.

    Returns
    -------
    Constant
        Frozen callable ``f(step) -> float``.
    """
    return Constant(_real("value", value))


def linear(start: float, end: float, steps: int) -> Linear:
    """Schedule interpolating linearly from ``start`` to ``end`` over ``steps`` steps.

    Parameters
    ----------
    start, end : float
        Values at step 0 and at steps ``>= steps``.
    steps : int
        Length of the ramp, ``>= 1``.

    Returns
    -------
    Linear
        Frozen callable ``f(step) -> float``.
    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)):
        raise TypeError(f"steps must be an integer >= 1, got {type(steps).__name__}")
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    return Linear(_real("start", start), _real("end", end), int(steps))


def exponential(start: float, end: float, decay: float) -> Exponential:
    """Schedule decaying geometrically from ``start`` towards ``end``.

    Parameters
    ----------
    start, end : float
        Value at step 0 and the limit as ``step -> inf``.
    decay : float
        Per-step factor in ``(0, 1]``.

    Returns
    -------
    Exponential
        Frozen callable ``f(step) = end + (start - end) * decay ** step``.
    """
    decay = _real("decay", decay)
    if not 0.0 < decay <= 1.0:
        raise ValueError(f"decay must be in (0, 1], got {decay}")
    return Exponential(_real("start", start), _real("end", end), decay)


def as_schedule(value: Union[float, Schedule], name: str = "value") -> Schedule:
    """Return ``value`` if it is callable, else ``constant(value)``.

    Parameters
    ----------
    value : float or callable
        A number or a schedule ``f(step) -> float``.
    name : str
        Name used in the error message.

    Returns
    -------
    callable
        A schedule.
    """
    if callable(value):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(
            f"{name} must be a number or a schedule f(step) -> float, got {type(value).__name__}"
        )
    return constant(value)
