"""Run a sweep of (configuration x seed) runs in parallel, resumable, one JSON file a run.

Each experiment of ``paper_repro`` lists its runs (:class:`Run`) and gives a pure function
``run_one(config, seed) -> dict``. :func:`run_sweep` computes the runs that have no result
yet and writes each one, the moment it finishes, to ::

    OUT/runs/<experiment>/<Run.key>.json
    {"experiment": ..., "config": {...}, "seed": 3, "result": {...},
     "seconds": 1.25, "versions": {"python": ..., "numpy": ..., "git_commit": ..., ...}}

written atomically (:func:`soccer2d.atomic.atomic_write`: a temporary file in the same
folder, flushed and fsync'ed, then ``os.replace``), so an interrupted sweep leaves only
whole files and the next call skips them (resume). Results come back in the order of
``runs``.

What a record must pass to be reused
------------------------------------
A record is read back only if all of this holds; otherwise the run is computed again,
with a warning naming the file:

* it parses, has every field of :data:`RECORD_FIELDS`, and its experiment, config and
  seed are the run's;
* ``seconds`` is a finite number >= 0 and ``versions`` an object;
* its ``result`` satisfies the experiment's result schema (``schema=``, the
  experiment's ``RESULT_SCHEMA``, :mod:`paper_repro.record_schema`): every field the
  summary reads is there, with its type and bounds (a goalie's saves per block at most
  the block size);
* it was computed by this code version (:func:`code_version`: the git commit and the
  ``hila-soccer2d`` package version), unless ``accept_other_versions=True``
  (``--accept-other-versions``); :func:`record_provenance` counts the records of each
  version, for the report.

A freshly computed result that fails its schema raises :class:`RunError` (the
experiment and its schema disagree; nothing is written).

Two runners, one out folder
---------------------------
Before computing a run, a runner takes its lock file ``<key>.lock`` next to the record
(created with ``O_CREAT | O_EXCL``, holding the runner's pid and host) and removes it
once the record is written. A run whose lock is held by a live process is left to that
runner: this one waits for its record (and computes it after all if the other runner
stops without writing it). A lock left by a dead process of this host (a killed
runner) is stale and taken over; a lock of another host cannot be checked and is
waited for (delete it by hand if that runner is gone).

Backends
--------
``"joblib"``
    ``joblib.Parallel(n_jobs, backend="loky")``, one run a task. The workers are started
    with the parent's ``SOCCER2D_NO_JIT`` / ``NUMBA_*`` state (a change of that state
    between two sweeps starts fresh workers), and numba's on-disk cache (``cache=True``,
    next to the source or in ``NUMBA_CACHE_DIR``) is shared by all of them.
``"dask"``
    a ``dask.distributed.Client`` on ``scheduler`` (an address such as
    ``tcp://10.0.0.5:8786``) or, without one, on a ``LocalCluster(n_workers=n_jobs,
    threads_per_worker=1, processes=True)`` started for the sweep. Results are written by
    this process, so remote workers need no shared disk, but they must be able to import
    ``paper_repro`` and the experiment module.
``"serial"``
    in this process, one run after another (debugging, tests).

Same ``(config, seed)``, same ``result``: ``run_one`` draws its randomness only from
``numpy.random.default_rng(seed)``; every backend returns the same numbers.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
import math
import numbers
import os
import platform
import socket
import subprocess
import sys
import threading
import time
import traceback
import uuid
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from paper_repro.record_schema import Schema
from soccer2d.atomic import atomic_write

__all__ = [
    "BACKENDS",
    "Run",
    "RunError",
    "atomic_write_text",
    "canonical_json",
    "code_version",
    "git_commit",
    "record_provenance",
    "result_path",
    "run_sweep",
    "split_finished",
]

#: The backends :func:`run_sweep` accepts.
BACKENDS = ("joblib", "dask", "serial")

#: Fields of a result file, in the order they are written.
RECORD_FIELDS = ("experiment", "config", "seed", "result", "seconds", "versions")

#: Environment variables read at import time by soccer2d / numba; workers must share them.
#: Each maps to the module whose import freezes it.
WORKER_ENV_VARS = {
    "SOCCER2D_NO_JIT": "soccer2d._jit",
    "NUMBA_DISABLE_JIT": "numba",
    "NUMBA_CACHE_DIR": "numba",
}

_REPO = Path(__file__).resolve().parent.parent


class RunError(RuntimeError):
    """A run's ``run_one`` raised, or returned something that is not JSON-able."""


def canonical_json(obj: Any) -> str:
    """The canonical JSON text of ``obj``: sorted keys, no spaces, no NaN / infinity.

    Parameters
    ----------
    obj : JSON-able
        Nested dicts (string keys only), lists, tuples, str, int, float, bool, None.

    Returns
    -------
    str
        The same text for equal objects, whatever the order their dicts were built in.

    Raises
    ------
    TypeError
        For a value JSON cannot hold or a dict key that is not a string.
    ValueError
        For NaN or infinity.
    """
    _check_keys(obj, "config")
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _check_keys(obj: Any, where: str) -> None:
    if isinstance(obj, dict):
        for k, v in obj.items():
            if not isinstance(k, str):
                shown = repr(k) if len(repr(k)) <= 60 else repr(k)[:57] + "..."
                raise TypeError(f"{where}: dict keys must be str (JSON would turn {shown} "
                                f"into a string), got {type(k).__name__}")
            _check_keys(v, f"{where}[{k!r}]")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_keys(v, f"{where}[{i}]")
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"{where}: NaN and infinity are not allowed in JSON, got {obj!r}")


@dataclass(frozen=True, eq=True)
class Run:
    """One run of a sweep: an experiment, a JSON-able configuration and a seed.

    Parameters
    ----------
    experiment : str
        The experiment's ``NAME`` (``"goalie"``); also the folder of its result files.
    config : dict
        JSON-able configuration (string keys). It is stored as its JSON round trip, so
        ``run_one`` receives exactly the configuration logged next to its result
        (tuples become lists).
    seed : int
        Non-negative seed for ``numpy.random.default_rng``.

    Attributes
    ----------
    key : str
        Stable hash (16 hex digits of SHA-256) of experiment, canonical JSON of config
        and seed: the result's file name.
    """

    experiment: str
    config: dict
    seed: int

    def __post_init__(self) -> None:
        if not isinstance(self.experiment, str) or not self.experiment.isidentifier():
            raise ValueError("Run.experiment must be a non-empty identifier such as "
                             f"'goalie', got {self.experiment!r}")
        if not isinstance(self.config, dict):
            raise TypeError(f"Run.config must be a dict, got {type(self.config).__name__}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral):
            raise TypeError(f"Run.seed must be an int, got {type(self.seed).__name__}")
        if self.seed < 0:
            raise ValueError(f"Run.seed must be >= 0 (numpy.random.default_rng), got {self.seed}")
        try:
            text = canonical_json(self.config)
        except TypeError as e:
            raise TypeError(f"Run.config of {self.experiment!r} is not JSON-able: {e}") from None
        object.__setattr__(self, "config", json.loads(text))
        object.__setattr__(self, "seed", int(self.seed))
        digest = hashlib.sha256(f"{self.experiment}\n{text}\n{self.seed}".encode()).hexdigest()
        object.__setattr__(self, "_key", digest[:16])

    @property
    def key(self) -> str:
        """16 hex digits identifying (experiment, config, seed)."""
        return self._key  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(self.key)


def result_path(run: Run, out_dir: str | os.PathLike) -> Path:
    """``out_dir/runs/<experiment>/<key>.json``, the result file of ``run``."""
    return Path(out_dir) / "runs" / run.experiment / f"{run.key}.json"


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the whole new one.

    :func:`soccer2d.atomic.atomic_write` (the one writer of every output): a temporary
    file in the same folder is written, flushed and fsync'ed, then renamed over ``path``
    with ``os.replace``; the folder is fsync'ed too where the OS allows. The new file
    keeps the mode of the one it replaces (a new one: ``0o666`` minus the umask). On any
    error the temporary file is removed and ``path`` is unchanged.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    atomic_write(path, text)


@functools.lru_cache(maxsize=1)
def git_commit() -> dict:
    """``{"commit": sha or None, "dirty": bool or None, "diff": hex or None}`` of this repository.

    ``diff`` names the uncommitted changes to tracked files: the first 16 hex digits of
    the SHA-256 of ``git diff HEAD --binary``, ``None`` on a clean tree. Two trees at one
    commit with different edits thus have different code versions (:func:`code_version`).
    Uses read-only git commands (``GIT_OPTIONAL_LOCKS=0``, so ``git status`` never writes
    the index); all ``None`` when git or the repository is not there.
    """
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}

    def git(*args: str, text: bool = True):
        return subprocess.run(["git", *args], cwd=_REPO, env=env, text=text, capture_output=True,
                              timeout=30, check=True).stdout
    try:
        sha = git("rev-parse", "HEAD").strip()
        dirty = bool(git("status", "--porcelain", "--untracked-files=no").strip())
        diff = hashlib.sha256(git("diff", "HEAD", "--binary", text=False)).hexdigest()[:16] \
            if dirty else None
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None, "diff": None}
    return {"commit": sha or None, "dirty": dirty, "diff": diff}


def _dist_version(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


@functools.lru_cache(maxsize=1)
def _static_versions() -> dict:
    import numpy

    return {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "hila-soccer2d": _dist_version("hila-soccer2d"),
        "numba": _dist_version("numba"),
        "platform": platform.platform(),
    }


def _worker_versions() -> dict:
    """Versions as seen by the process that ran the run (a worker, for joblib / dask)."""
    jit = sys.modules.get("soccer2d._jit")
    return {
        **_static_versions(),
        "SOCCER2D_NO_JIT": os.environ.get("SOCCER2D_NO_JIT"),
        "soccer2d_compiled": None if jit is None else bool(jit.COMPILED),
    }


def _env_state() -> tuple[tuple[str, str | None], ...]:
    """The parent's values of :data:`WORKER_ENV_VARS` (``None`` = unset), hashable."""
    return tuple((var, os.environ.get(var)) for var in WORKER_ENV_VARS)


def _apply_env(env_state: tuple[tuple[str, str | None], ...]) -> None:
    """Make this process's environment match the parent's for :data:`WORKER_ENV_VARS`.

    Runs in the worker before ``run_one`` (and as loky's worker initializer). A variable
    can still be changed while the module that reads it is not imported; if it is, and was
    imported under another value, the worker cannot honour the parent's state: raise.
    """
    for var, want in env_state:
        have = os.environ.get(var)
        if have == want:
            continue
        frozen_by = WORKER_ENV_VARS[var]
        if frozen_by in sys.modules:
            raise RuntimeError(
                f"this worker (pid {os.getpid()}) imported {frozen_by} with {var}={have!r}, "
                f"but the sweep was started with {var}={want!r}; start the workers again "
                "with the same environment (dask: restart the cluster)")
        if want is None:
            del os.environ[var]
        else:
            os.environ[var] = want


def _execute(fn: Callable[[dict, int], dict], run: Run,
             env_state: tuple[tuple[str, str | None], ...]) -> dict:
    """Worker side: call ``fn(run.config, run.seed)``, time it, return the record."""
    _apply_env(env_state)
    t0 = time.perf_counter()
    try:
        result = fn(run.config, run.seed)
    except Exception:  # noqa: BLE001 - any failure of a run is reported with its run
        raise RunError(f"{run.experiment} run {run.key} (seed {run.seed}, config "
                       f"{canonical_json(run.config)}) raised:\n{traceback.format_exc()}"
                       ) from None
    seconds = time.perf_counter() - t0
    if not isinstance(result, dict):
        raise RunError(f"{run.experiment}.run_one must return a dict, got "
                       f"{type(result).__name__} (seed {run.seed})")
    try:
        _check_keys(result, "result")
        json.dumps(result, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise RunError(f"{run.experiment}.run_one returned a result that is not JSON-able "
                       f"(seed {run.seed}): {e}") from None
    return {"experiment": run.experiment, "config": run.config, "seed": run.seed,
            "result": result, "seconds": seconds, "versions": _worker_versions()}


def _init_worker(env_state: tuple[tuple[str, str | None], ...]) -> None:
    _apply_env(env_state)


#: The ``versions`` entries that make a record's code version (see :func:`code_version`).
CODE_VERSION_KEYS = ("git_commit", "git_diff", "hila-soccer2d")
#: ``git_diff`` of a record made on a dirty tree before the diff was recorded: matches nothing.
UNKNOWN_DIFF = "unknown"


def code_version(versions: Any = None) -> dict:
    """``{"git_commit": sha or None, "git_diff": hex or None, "hila-soccer2d": version or None}``.

    ``git_diff`` is :func:`git_commit`'s ``diff``: None on a clean tree, so a record made
    with uncommitted changes is this code's only if this tree has the same changes.

    Parameters
    ----------
    versions : dict, optional
        A record's ``versions``; without it, this code's own version. A record marked
        ``git_dirty`` without a ``git_diff`` gets :data:`UNKNOWN_DIFF`.
    """
    if versions is None:
        g = git_commit()
        return {"git_commit": g["commit"], "git_diff": g["diff"],
                "hila-soccer2d": _dist_version("hila-soccer2d")}
    if not isinstance(versions, dict):
        return {k: None for k in CODE_VERSION_KEYS}
    out = {k: versions.get(k) for k in CODE_VERSION_KEYS}
    if versions.get("git_dirty") and not out["git_diff"]:
        out["git_diff"] = UNKNOWN_DIFF
    return out


def version_label(versions: Any) -> str:
    """A short label of a record's code version: ``"commit 1a2b3c4d5e6f, hila-soccer2d 0.1.0"``,
    with ``" (with uncommitted changes 0123abcd)"`` after the commit for a dirty tree."""
    v = code_version(versions)
    commit = v["git_commit"]
    label = f"commit {commit[:12]}" if isinstance(commit, str) else "unknown commit"
    if isinstance(versions, dict) and (versions.get("git_dirty") or v["git_diff"]):
        diff = v["git_diff"]
        label += f" (with uncommitted changes {diff[:8]})" if isinstance(diff, str) else \
            " (with uncommitted changes)"
    return f"{label}, hila-soccer2d {v['hila-soccer2d'] or 'unknown'}"


def _record_problem(record: Any, run: Run, schema: Schema | None,
                    accept_other_versions: bool) -> str | None:
    """Why ``record`` cannot be reused as the result of ``run`` (None: it can)."""
    if not isinstance(record, dict) or not set(RECORD_FIELDS) <= set(record):
        return f"lacks fields (a result file has {', '.join(RECORD_FIELDS)})"
    if (record["experiment"], record["config"], record["seed"]) != (
            run.experiment, run.config, run.seed):
        return "belongs to another run (experiment, config or seed differ)"
    if not isinstance(record["result"], dict):
        return "has a result that is not a dict"
    sec = record["seconds"]
    if isinstance(sec, bool) or not isinstance(sec, (int, float)) or not math.isfinite(sec) \
            or sec < 0:
        return f"has seconds = {sec!r}, not a finite number >= 0"
    if not isinstance(record["versions"], dict):
        return "has versions that are not an object"
    if schema is not None:
        problem = schema.problem(record["result"], run.config)
        if problem:
            return f"does not match the {run.experiment} result schema: {problem}"
    if not accept_other_versions and code_version(record["versions"]) != code_version():
        return (f"was computed by another code version ({version_label(record['versions'])}; "
                f"this code: {version_label(code_version())}); "
                "pass accept_other_versions=True (--accept-other-versions) to reuse it")
    return None


def _load_record(path: Path, run: Run, *, warn: bool, schema: Schema | None = None,
                 accept_other_versions: bool = False) -> dict | None:
    """The record in ``path`` if it is a whole, valid result of ``run``, else ``None``."""
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        problem = f"cannot be read ({e})"
    else:
        problem = _record_problem(record, run, schema, accept_other_versions)
    if problem is None:
        return record
    if warn:
        warnings.warn(f"result file {path} {problem}; running seed {run.seed} of "
                      f"{run.experiment} again", RuntimeWarning, stacklevel=3)
    return None


def split_finished(runs: Sequence[Run], out_dir: str | os.PathLike, *,
                   warn: bool = False, schema: Schema | None = None,
                   accept_other_versions: bool = False) -> tuple[dict[int, dict], list[int]]:
    """Which runs already have a whole, valid result file under ``out_dir``.

    Parameters
    ----------
    runs : sequence of Run, length n
    out_dir : path
        The ``OUT`` folder (results are in ``OUT/runs/<experiment>/``).
    warn : bool
        Warn about files that exist but cannot be reused (see the module docstring).
    schema : Schema, optional
        The experiment's result schema (``RESULT_SCHEMA``).
    accept_other_versions : bool
        Reuse records of another code version too.

    Returns
    -------
    finished : dict[int, dict]
        Index into ``runs`` -> its record (the parsed result file).
    todo : list[int]
        Indices of the runs still to compute, ascending.
    """
    finished, todo = {}, []
    for i, run in enumerate(runs):
        record = _load_record(result_path(run, out_dir), run, warn=warn, schema=schema,
                              accept_other_versions=accept_other_versions)
        if record is None:
            todo.append(i)
        else:
            finished[i] = record
    return finished, todo


def record_provenance(runs: Sequence[Run], out_dir: str | os.PathLike) -> dict[str, int]:
    """How many of the records of ``runs`` under ``out_dir`` each code version computed.

    Returns
    -------
    dict label -> count
        :func:`version_label` of each record's versions; runs without a readable record
        are not counted.
    """
    counts: dict[str, int] = {}
    for run in runs:
        try:
            record = json.loads(result_path(run, out_dir).read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            continue
        if isinstance(record, dict):
            label = version_label(record.get("versions"))
            counts[label] = counts.get(label, 0) + 1
    return counts


# --- lock files: one runner computes a run -----------------------------------------------

#: A lock file that cannot be read (its writer died between creating and filling it)
#: counts as stale once it is this old (seconds).
UNREADABLE_LOCK_AGE = 60.0
#: Seconds between two looks at a run another runner is computing.
POLL_SECONDS = 0.5

_HELD: set[str] = set()          # lock files held by sweeps of this process
_HELD_GUARD = threading.Lock()


def lock_path(run: Run, out_dir: str | os.PathLike) -> Path:
    """``OUT/runs/<experiment>/<key>.lock``: held by the runner computing ``run``."""
    return result_path(run, out_dir).with_suffix(".lock")


def _read_lock(path: Path) -> dict | None:
    """The lock's JSON; None if there is no lock; ``{}`` if it cannot be read."""
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return {}
    return info if isinstance(info, dict) else {}


def _pid_alive(pid: int) -> bool:
    if os.name == "nt":  # pragma: no cover - os.kill(pid, 0) would terminate it
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: alive, another user's
        return True
    try:  # Linux: a zombie (exited, not yet reaped by its parent) is gone too
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            return f.read().rsplit(")", 1)[-1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def _lock_is_live(path: Path, info: dict) -> bool:
    """Whether the runner that holds ``path`` (its JSON ``info``) may still be running."""
    pid, host = info.get("pid"), info.get("host")
    if isinstance(pid, bool) or not isinstance(pid, int):
        try:
            return time.time() - path.stat().st_mtime < UNREADABLE_LOCK_AGE
        except FileNotFoundError:
            return False
    if host != socket.gethostname():
        return True  # another machine's process: cannot be checked
    if pid == os.getpid():
        with _HELD_GUARD:
            return str(path) in _HELD  # another sweep of this process holds it
    return _pid_alive(pid)


def _break_stale(path: Path, info: dict) -> None:
    """Remove a stale lock, unless it was replaced by a fresh one meanwhile."""
    aside = path.with_name(f"{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.stale")
    try:
        os.rename(path, aside)  # atomic: of two runners breaking it, one gets the file
    except FileNotFoundError:
        return
    if _read_lock(aside) != info:  # we moved a fresh lock, taken since we read it: put it back
        try:
            os.link(aside, path)
        except OSError:
            pass
    try:
        os.unlink(aside)
    except FileNotFoundError:
        pass


def _try_lock(path: Path) -> bool:
    """Take the lock file ``path`` (True), or find it held by a live runner (False)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(5):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666)
        except FileExistsError:
            info = _read_lock(path)
            if info is None:
                continue  # released meanwhile: try again
            if _lock_is_live(path, info):
                return False
            _break_stale(path, info)
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as f:  # a lock, not an output
            f.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                "since": time.time()}))
        with _HELD_GUARD:
            _HELD.add(str(path))
        return True
    return False


def _unlock(path: Path) -> None:
    with _HELD_GUARD:
        _HELD.discard(str(path))
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass


def _validate(fn, runs, backend, n_jobs, scheduler) -> list[Run]:
    if not callable(fn):
        raise TypeError(f"fn must be callable as fn(config, seed), got {type(fn).__name__}")
    if isinstance(runs, (str, bytes)) or not isinstance(runs, Sequence):
        raise TypeError(f"runs must be a list of Run, got {type(runs).__name__}")
    runs = list(runs)
    seen: dict[str, int] = {}
    for i, run in enumerate(runs):
        if not isinstance(run, Run):
            raise TypeError(f"runs[{i}] must be a paper_repro.runner.Run, got "
                            f"{type(run).__name__}")
        if run.key in seen:
            raise ValueError(f"runs[{i}] repeats runs[{seen[run.key]}] ({run.experiment}, "
                             f"seed {run.seed}, same config): every run must be distinct")
        seen[run.key] = i
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or (n_jobs < 1 and n_jobs != -1):
        raise ValueError(f"n_jobs must be a positive int or -1 (all cores), got {n_jobs!r}")
    if scheduler is not None and backend != "dask":
        raise ValueError(f"scheduler is only used by backend='dask', got backend={backend!r}")
    return runs


def run_sweep(fn: Callable[[dict, int], dict], runs: Sequence[Run],
              out_dir: str | os.PathLike, *, backend: str = "joblib", n_jobs: int = 2,
              progress: bool = True, scheduler: str | None = None,
              schema: Schema | None = None,
              accept_other_versions: bool = False) -> list[dict]:
    """Compute every run of a sweep that has no valid result yet; return all results in order.

    Parameters
    ----------
    fn : callable ``fn(config: dict, seed: int) -> dict``
        The experiment's ``run_one``: a pure function of ``(config, seed)`` returning a
        JSON-able dict. For ``joblib`` / ``dask`` it must be importable by name
        (a module-level function).
    runs : sequence of Run, length n
        Distinct runs (their keys differ).
    out_dir : path
        ``OUT``; run ``r``'s record goes to ``OUT/runs/<r.experiment>/<r.key>.json``.
    backend : {"joblib", "dask", "serial"}
    n_jobs : int
        Worker processes (``joblib``, local dask cluster); ``-1`` for all cores.
    progress : bool
        Show a tqdm bar (finished runs count as done from the start).
    scheduler : str, optional
        Address of a running dask scheduler (``backend="dask"`` only).
    schema : Schema, optional
        The experiment's ``RESULT_SCHEMA``: records on disk must satisfy it to be reused,
        fresh results to be written.
    accept_other_versions : bool
        Reuse records computed by another code version (see the module docstring).

    Returns
    -------
    list of dict, length n
        ``results[i]`` is ``run_one(runs[i].config, runs[i].seed)`` as stored in its file
        (the JSON round trip, so resumed and fresh results are the same objects).

    Raises
    ------
    RunError
        When a run raises, returns a non-JSON-able result, or one that fails ``schema``
        (the runs finished before it are on disk, so the sweep resumes from there).
    """
    runs = _validate(fn, runs, backend, n_jobs, scheduler)
    if schema is not None and not isinstance(schema, Schema):
        raise TypeError(f"schema must be a paper_repro.record_schema.Schema, got "
                        f"{type(schema).__name__}")
    load = functools.partial(_load_record, schema=schema,
                             accept_other_versions=accept_other_versions)
    finished, todo = split_finished(runs, out_dir, warn=True, schema=schema,
                                    accept_other_versions=accept_other_versions)
    records: dict[int, dict] = dict(finished)
    if not todo:
        return [records[i]["result"] for i in range(len(runs))]
    from tqdm.auto import tqdm

    names = ", ".join(dict.fromkeys(run.experiment for run in runs))
    g = git_commit()
    parent = {"git_commit": g["commit"], "git_dirty": g["dirty"], "git_diff": g["diff"]}
    held: set[int] = set()
    pending = list(todo)
    told_waiting = False
    with tqdm(total=len(runs), initial=len(finished), desc=names, unit="run",
              disable=not progress, dynamic_ncols=True) as bar:
        try:
            while pending:
                others: list[int] = []
                found: dict[int, dict] = {}

                def claim(indices):
                    # Lazily, as the backend asks for work: another runner may take a run
                    # meanwhile (joblib may call this from its dispatch thread).
                    for i in indices:
                        if not _try_lock(lock_path(runs[i], out_dir)):
                            others.append(i)
                            continue
                        held.add(i)
                        again = load(result_path(runs[i], out_dir), runs[i], warn=False)
                        if again is not None:  # finished by another runner since we looked
                            found[i] = again
                            held.discard(i)
                            _unlock(lock_path(runs[i], out_dir))
                            continue
                        yield i

                for i, record in _BACKEND_FUNCS[backend](fn, runs, claim(pending), n_jobs,
                                                         scheduler):
                    record["versions"] = {**record["versions"], **parent}
                    if schema is not None:
                        problem = schema.problem(record["result"], runs[i].config)
                        if problem:
                            raise RunError(
                                f"{runs[i].experiment} run {runs[i].key} (seed {runs[i].seed}) "
                                f"returned a result that fails the experiment's RESULT_SCHEMA: "
                                f"{problem}; fix run_one or the schema (nothing was written)")
                    text = json.dumps(record, indent=1, allow_nan=False) + "\n"
                    atomic_write_text(result_path(runs[i], out_dir), text)
                    records[i] = json.loads(text)
                    held.discard(i)
                    _unlock(lock_path(runs[i], out_dir))
                    bar.update(1)
                records.update(found)
                bar.update(len(found))
                pending = [i for i in others if i not in records]
                if pending and not told_waiting:
                    told_waiting = True
                    lock = lock_path(runs[pending[0]], out_dir)
                    info = _read_lock(lock) or {}
                    warnings.warn(
                        f"{len(pending)} run(s) of {names} are being computed by another runner "
                        f"on {out_dir} (e.g. pid {info.get('pid')} on {info.get('host')}, lock "
                        f"file {lock}); waiting for their records (delete a lock file whose "
                        "runner is gone)", RuntimeWarning, stacklevel=2)
                pending = _wait_for_others(runs, pending, out_dir, load, records, bar)
        finally:
            for i in list(held):
                _unlock(lock_path(runs[i], out_dir))
    return [records[i]["result"] for i in range(len(runs))]


def _wait_for_others(runs: list[Run], pending: list[int], out_dir, load, records: dict,
                     bar) -> list[int]:
    """Poll the runs other runners hold until each has a record (taken into ``records``) or
    its lock is gone or stale; return the latter (to claim and compute)."""
    while pending:
        free = []
        for i in pending:
            record = load(result_path(runs[i], out_dir), runs[i], warn=False)
            if record is not None:
                records[i] = record
                bar.update(1)
                continue
            lock = lock_path(runs[i], out_dir)
            info = _read_lock(lock)
            if info is None or not _lock_is_live(lock, info):
                free.append(i)
        pending = [i for i in pending if i not in records]
        if free or not pending:
            return pending
        time.sleep(POLL_SECONDS)
    return pending


def _serial(fn, runs, todo, n_jobs, scheduler):
    env_state = _env_state()
    for i in todo:
        yield i, _execute(fn, runs[i], env_state)


def _indexed(fn, run, env_state, i):
    return i, _execute(fn, run, env_state)


def _joblib(fn, runs, todo, n_jobs, scheduler):
    from joblib import Parallel, delayed

    env_state = _env_state()
    # initializer/initargs reach loky's reusable executor, which starts fresh workers
    # whenever they differ from the previous sweep's (a changed SOCCER2D_NO_JIT, say).
    parallel = Parallel(n_jobs=n_jobs, backend="loky", return_as="generator_unordered",
                        batch_size=1, initializer=_init_worker, initargs=(env_state,))
    yield from parallel(delayed(_indexed)(fn, runs[i], env_state, i) for i in todo)


def _dask(fn, runs, todo, n_jobs, scheduler):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as e:
        raise ModuleNotFoundError("backend='dask' needs dask.distributed: pip install "
                                  "'dask[distributed]' (or the package's [repro] extra)") from e
    env_state = _env_state()
    cluster = None
    if scheduler is None:
        n = (os.cpu_count() or 1) if n_jobs == -1 else n_jobs
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = {client.submit(_execute, fn, runs[i], env_state, pure=False): i
                   for i in todo}
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


_BACKEND_FUNCS = {"joblib": _joblib, "dask": _dask, "serial": _serial}
