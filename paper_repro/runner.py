"""Run a sweep of (configuration x seed) runs in parallel, resumable, one JSON file a run.

Each experiment of ``paper_repro`` lists its runs (:class:`Run`) and gives a pure function
``run_one(config, seed) -> dict``. :func:`run_sweep` computes the runs that have no result
yet and writes each one, the moment it finishes, to ::

    OUT/runs/<experiment>/<Run.key>.json
    {"experiment": ..., "config": {...}, "seed": 3, "result": {...},
     "seconds": 1.25, "versions": {"python": ..., "numpy": ..., "git_commit": ..., ...}}

written atomically (a temporary file in the same folder, flushed and fsync'ed, then
``os.replace``), so an interrupted sweep leaves only whole files and the next call skips
them (resume). A file that does not parse, or that belongs to another run, is computed
again with a warning. Results come back in the order of ``runs``.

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
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "BACKENDS",
    "Run",
    "RunError",
    "atomic_write_text",
    "canonical_json",
    "git_commit",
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

    A temporary file in the same folder is written, flushed and fsync'ed, then renamed over
    ``path`` with ``os.replace`` (atomic on POSIX and Windows); the folder is fsync'ed too
    where the OS allows. On any error the temporary file is removed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    try:
        dir_fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. Windows
        return
    try:
        os.fsync(dir_fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(dir_fd)


@functools.lru_cache(maxsize=1)
def git_commit() -> dict:
    """``{"commit": sha or None, "dirty": bool or None}`` of the repository holding this file.

    Uses read-only git commands (``GIT_OPTIONAL_LOCKS=0``, so ``git status`` never writes
    the index); ``None`` when git or the repository is not there.
    """
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=_REPO, env=env, text=True,
                             capture_output=True, timeout=10, check=True).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                cwd=_REPO, env=env, text=True, capture_output=True,
                                timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": sha or None, "dirty": bool(status.strip())}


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


def _load_record(path: Path, run: Run, *, warn: bool) -> dict | None:
    """The record in ``path`` if it is a whole result of ``run``, else ``None``."""
    if not path.exists():
        return None
    problem = None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        problem = f"cannot be read ({e})"
    else:
        if not isinstance(record, dict) or not set(RECORD_FIELDS) <= set(record):
            problem = f"lacks fields (a result file has {', '.join(RECORD_FIELDS)})"
        elif (record["experiment"], record["config"], record["seed"]) != (
                run.experiment, run.config, run.seed):
            problem = "belongs to another run (experiment, config or seed differ)"
        elif not isinstance(record["result"], dict):
            problem = "has a result that is not a dict"
    if problem is None:
        return record
    if warn:
        warnings.warn(f"result file {path} {problem}; running seed {run.seed} of "
                      f"{run.experiment} again", RuntimeWarning, stacklevel=3)
    return None


def split_finished(runs: Sequence[Run], out_dir: str | os.PathLike, *,
                   warn: bool = False) -> tuple[dict[int, dict], list[int]]:
    """Which runs already have a whole result file under ``out_dir``.

    Parameters
    ----------
    runs : sequence of Run, length n
    out_dir : path
        The ``OUT`` folder (results are in ``OUT/runs/<experiment>/``).
    warn : bool
        Warn about files that exist but are corrupt or belong to another run.

    Returns
    -------
    finished : dict[int, dict]
        Index into ``runs`` -> its record (the parsed result file).
    todo : list[int]
        Indices of the runs still to compute, ascending.
    """
    finished, todo = {}, []
    for i, run in enumerate(runs):
        record = _load_record(result_path(run, out_dir), run, warn=warn)
        if record is None:
            todo.append(i)
        else:
            finished[i] = record
    return finished, todo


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
              progress: bool = True, scheduler: str | None = None) -> list[dict]:
    """Compute every run of a sweep that has no result yet; return all results in order.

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

    Returns
    -------
    list of dict, length n
        ``results[i]`` is ``run_one(runs[i].config, runs[i].seed)`` as stored in its file
        (the JSON round trip, so resumed and fresh results are the same objects).

    Raises
    ------
    RunError
        When a run raises or returns a non-JSON-able result (the runs finished before it
        are on disk, so the sweep resumes from there).
    """
    runs = _validate(fn, runs, backend, n_jobs, scheduler)
    finished, todo = split_finished(runs, out_dir, warn=True)
    records: dict[int, dict] = dict(finished)
    if todo:
        from tqdm.auto import tqdm

        names = ", ".join(dict.fromkeys(run.experiment for run in runs))
        parent = {"git_commit": git_commit()["commit"], "git_dirty": git_commit()["dirty"]}
        with tqdm(total=len(runs), initial=len(finished), desc=names, unit="run",
                  disable=not progress, dynamic_ncols=True) as bar:
            for i, record in _BACKEND_FUNCS[backend](fn, runs, todo, n_jobs, scheduler):
                record["versions"] = {**record["versions"], **parent}
                text = json.dumps(record, indent=1, allow_nan=False) + "\n"
                atomic_write_text(result_path(runs[i], out_dir), text)
                records[i] = json.loads(text)
                bar.update(1)
    return [records[i]["result"] for i in range(len(runs))]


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
