"""Shared pieces of the benchmark scripts: the timed loop, peak memory, the JSON record.

Every workload script (``ours.py`` and the peers' ``bench_<peer>.py``) prints
one JSON line with the same keys (:data:`RECORD_KEYS`), so
``compare.py`` can put them side by side.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import time
from typing import Callable

#: The keys of one workload's JSON record.
RECORD_KEYS = ("peer", "workload", "steps", "seconds", "steps_per_s", "peak_rss_mib", "version")


def peak_rss_mib() -> float:
    """Peak resident set size of this process so far (MiB, ``getrusage`` ``ru_maxrss``)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def current_rss_mib() -> float:
    """Resident set size of this process now (MiB, ``/proc/self/statm``; 0 where unavailable)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
    except OSError:
        return 0.0
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def timed_loop(chunk: Callable[[], int], seconds: float, warmup_chunks: int = 2) -> tuple[int, float]:
    """Call ``chunk()`` (which returns the steps it ran) until ``seconds`` have passed.

    ``warmup_chunks`` calls run first, untimed (compilation, caches). The clock
    (``time.perf_counter``) is read only between chunks, so a chunk should
    last a few milliseconds at least.

    Returns
    -------
    steps : int
        Steps run in the timed part.
    elapsed : float
        Its wall time in seconds.
    """
    if seconds <= 0:
        raise ValueError(f"seconds must be > 0, got {seconds}")
    for _ in range(warmup_chunks):
        chunk()
    steps = 0
    start = time.perf_counter()
    while True:
        steps += chunk()
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps, elapsed


def record(peer: str, workload: str, steps: int, elapsed: float, version: str, **extra) -> dict:
    """The JSON record of one run (keys :data:`RECORD_KEYS`, then ``extra``)."""
    out = {"peer": peer, "workload": workload, "steps": int(steps), "seconds": round(elapsed, 4),
           "steps_per_s": round(steps / elapsed, 1), "peak_rss_mib": round(peak_rss_mib(), 2),
           "version": version}
    out.update(extra)
    return out


def emit(rec: dict) -> None:
    """Print ``rec`` as one JSON line and flush."""
    print(json.dumps(rec), flush=True)


def machine() -> dict:
    """The machine and the library versions, for the README."""
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    info = {"nproc": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "platform": platform.platform()}
    for mod in ("numpy", "numba"):
        try:
            info[mod] = __import__(mod).__version__
        except ImportError:
            info[mod] = None
    try:
        load = os.getloadavg()
        info["loadavg_1m"] = round(load[0], 2)
    except OSError:
        pass
    return info


def run_json(cmd: list[str], timeout: float, cwd: str | None = None,
             env: dict | None = None) -> tuple[dict | None, str]:
    """Run ``cmd``; return (the last JSON object line it printed or None, an error message)."""
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=cwd, env=env)
    except subprocess.TimeoutExpired:
        return None, f"timed out after {timeout:.0f} s"
    except OSError as exc:
        return None, f"could not start: {exc}"
    for line in reversed(proc.stdout.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line), ""
            except json.JSONDecodeError:
                continue
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
    return None, f"exit code {proc.returncode}, no JSON line; " + " | ".join(tail)


PYTHON = sys.executable
