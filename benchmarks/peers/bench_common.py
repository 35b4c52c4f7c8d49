"""The command line and the timing loop shared by the ``bench_<peer>.py`` scripts.

Every peer benchmark is run by its own venv's python and follows one contract::

    benchmarks/peers/<peer>/venv/bin/python benchmarks/peers/bench_<peer>.py \\
        --workload NAME --seconds S --seed K

and prints one JSON line with the keys of :data:`RESULT_KEYS`. This module uses
the standard library only, so it imports in every peer venv (and in ours, for
the tests).

Counting: one env step is one call advancing one env; a call advancing a batch
of ``B`` envs counts ``B``. Resets are done inside the timed loop, so their cost
is in the figure. A warm-up (not timed) runs first.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from collections.abc import Callable, Sequence

RESULT_KEYS = ("peer", "workload", "steps", "seconds", "steps_per_s", "peak_rss_mib", "version")

#: Warm-up length: this fraction of ``--seconds``, capped at :data:`WARMUP_MAX_S`.
WARMUP_FRACTION = 0.2
WARMUP_MAX_S = 1.0


class WorkloadError(ValueError):
    """An unknown workload name; the message lists the allowed ones."""


def check_workload(name: str, allowed: Sequence[str], peer: str) -> str:
    """Return ``name`` if it is one of ``allowed``.

    Raises
    ------
    WorkloadError
        If it is not; the message names the peer and every allowed workload.
    """
    if name not in allowed:
        raise WorkloadError(
            f"unknown workload {name!r} for peer {peer!r}; allowed: {', '.join(allowed)}"
        )
    return name


def parse_args(peer: str, workloads: Sequence[str], argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse ``--workload NAME --seconds S --seed K``.

    Exits with status 2 and a message on stderr when an argument is missing or
    bad: an unknown workload (the message lists the allowed ones), a
    non-positive or non-finite ``--seconds``, a negative ``--seed``.
    """
    parser = argparse.ArgumentParser(
        prog=f"bench_{peer}.py",
        description=f"Throughput of {peer} under uniform random actions; prints one JSON line.",
    )
    parser.add_argument("--workload", required=True, help="one of: " + ", ".join(workloads))
    parser.add_argument("--seconds", required=True, type=float, help="length of the timed run (> 0)")
    parser.add_argument("--seed", required=True, type=int, help="seed of the action generator and env (>= 0)")
    args = parser.parse_args(argv)
    try:
        check_workload(args.workload, workloads, peer)
    except WorkloadError as err:
        parser.exit(2, f"{parser.prog}: error: {err}\n")
    if not (args.seconds > 0 and args.seconds < float("inf")):
        parser.exit(2, f"{parser.prog}: error: --seconds must be a finite number > 0, got {args.seconds}\n")
    if args.seed < 0:
        parser.exit(2, f"{parser.prog}: error: --seed must be >= 0, got {args.seed}\n")
    return args


def warmup_seconds(seconds: float) -> float:
    """Length of the untimed warm-up before a timed run of ``seconds``."""
    return min(WARMUP_MAX_S, WARMUP_FRACTION * seconds)


def run_for(step: Callable[[], int], seconds: float) -> tuple[int, float]:
    """Call ``step`` until at least ``seconds`` have passed.

    Parameters
    ----------
    step
        Advances the workload by one call and returns how many env steps that
        call made (1 for one env, ``B`` for a batch of ``B``), resets included.
    seconds
        Minimum wall time of the run.

    Returns
    -------
    steps, elapsed
        Env steps made and the wall time they took, in seconds.
    """
    steps = 0
    clock = time.perf_counter
    t0 = clock()
    deadline = t0 + seconds
    while True:
        steps += step()
        now = clock()
        if now >= deadline:
            return steps, now - t0


def peak_rss_mib() -> float:
    """Peak resident set size of this process in MiB (``ru_maxrss`` is in KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def result(peer: str, workload: str, steps: int, seconds: float, version: str) -> dict:
    """The contract's result record."""
    return {
        "peer": peer,
        "workload": workload,
        "steps": int(steps),
        "seconds": float(seconds),
        "steps_per_s": steps / seconds if seconds > 0 else 0.0,
        "peak_rss_mib": peak_rss_mib(),
        "version": version,
    }


def bench(peer: str, workload: str, seconds: float, make_step: Callable[[], Callable[[], int]],
          version: str) -> dict:
    """Build a workload, warm it up, time it, and return the result record.

    ``make_step()`` builds the env(s) and returns the step callable; building is
    neither warmed up nor timed.
    """
    step = make_step()
    run_for(step, warmup_seconds(seconds))
    steps, elapsed = run_for(step, seconds)
    return result(peer, workload, steps, elapsed, version)


def emit(record: dict) -> None:
    """Print ``record`` as one JSON line on stdout."""
    sys.stdout.write(json.dumps(record) + "\n")
    sys.stdout.flush()
