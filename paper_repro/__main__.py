"""``python -m paper_repro {goalie,passing,table1,coordination,all}``: run the reproductions, write ``OUT/``.

    python -m paper_repro all --quick                   # <= 2 minutes on 2 cores
    python -m paper_repro all                           # default profile, <= 15 minutes
    python -m paper_repro passing --backend dask --scheduler tcp://HOST:8786

``all`` runs goalie, passing and table1 in that order, then writes ``OUT/report.md`` (how
it was run, then each paper number beside ours) and ``OUT/summary.json``. One experiment
alone writes ``OUT/report-<name>.md`` and ``OUT/summary-<name>.json`` instead, so it
never overwrites the full report. Figures and CSVs go to ``OUT/``; each run's record
(seed, configuration, result, seconds, versions) to ``OUT/runs/<name>/<key>.json``.
A second call with the same ``OUT`` resumes: finished runs are read back, not recomputed,
if their records pass the experiment's ``RESULT_SCHEMA`` and were computed by this code
version (``--accept-other-versions`` reuses the records of another git commit or package
version too; the report lists which records came from which version).

Errors of the output folder (``--out`` is a file, cannot be created, is not writable) and
of the disk (full, over a quota or a file-size limit) end with a one-line message and exit
code 1; every file is written atomically, so the results already written are intact.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import json
import os
import shlex
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from types import ModuleType

#: The experiments, in the order ``all`` runs them; ``paper_repro.<name>`` each.
EXPERIMENTS = ("goalie", "passing", "table1", "coordination")

#: What every experiment module must expose (see ``paper_repro/__init__.py``).
REQUIRED = ("NAME", "PROFILES", "runs", "run_one", "summarize", "report_section")
PROFILE_NAMES = ("quick", "default")
#: ``--profile`` choices every experiment takes; an experiment without a ``"full"`` (or
#: ``"paper"``) profile runs its ``"default"``. One experiment run alone also takes any other
#: key of its own ``PROFILES`` (e.g. ``passing --profile learners``); its report and summary
#: are then ``OUT/report-<name>-<profile>.md`` and ``OUT/summary-<name>-<profile>.json``.
CLI_PROFILES = ("quick", "default", "full", "paper")


class ExperimentError(RuntimeError):
    """An experiment module is missing or does not follow the contract."""


class OutputError(RuntimeError):
    """The output folder cannot be used (``--out`` is a file, cannot be created, ...)."""


#: errno values of a full disk, a quota or a file-size limit (``ulimit -f``).
_NO_SPACE = tuple(getattr(errno, n) for n in ("ENOSPC", "EDQUOT", "EFBIG") if hasattr(errno, n))


def prepare_out(out: Path) -> Path:
    """Create the output folder ``out`` (and its parents) and check it can be written.

    Raises
    ------
    OutputError
        ``out`` is a file, cannot be created (a parent is a file, no permission, a
        read-only file system), or is not writable; the message says which.
    """
    if out.exists() and not out.is_dir():
        raise OutputError(f"--out {out} is a file, not a folder: give a folder (it is "
                          "created if needed)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot create the output folder --out {out}: "
                          f"{e.strerror or e} ({e.filename or out})") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise OutputError(f"the output folder --out {out} is not writable: choose another "
                          "folder or change its permissions")
    return out


def _os_error_message(e: OSError) -> str:
    where = f" while writing {e.filename}" if e.filename else ""
    if e.errno in _NO_SPACE:
        return (f"no space left for the outputs{where} ({e.strerror}: a full disk, a quota or "
                "a file-size limit). The results already written are intact: every file is "
                "written to a temporary file and renamed over the old one only when complete, "
                "so no record, CSV, figure or report was cut short. Free some space and run "
                "the same command again: finished runs are resumed, not recomputed.")
    return (f"{e.strerror or e}{where}. Files already written are intact (every file is "
            "replaced only when complete).")


@dataclass(frozen=True)
class Options:
    """What the command line asked for.

    Attributes
    ----------
    experiment : str
        One of :data:`EXPERIMENTS`, or ``"all"``.
    profile : str
        ``"quick"`` (``--quick``), ``"default"``, ``"full"``, ``"paper"`` or one experiment's
        own profile (``--profile``): the key into each ``PROFILES`` (``"full"`` and
        ``"paper"`` fall back to ``"default"`` where there is none).
    out : str
        Output folder ``OUT`` (``--out``, default ``results``).
    backend : str
        ``joblib`` (default), ``dask`` or ``serial`` (``--backend``).
    jobs : int
        Worker processes (``--jobs``, default 2; -1 = all cores).
    progress : bool
        Show progress bars (``--no-progress`` turns them off).
    scheduler : str or None
        Address of a running dask scheduler (``--scheduler``; dask only).
    accept_other_versions : bool
        Reuse run records computed by another code version (``--accept-other-versions``).
    """

    experiment: str
    profile: str
    out: str
    backend: str
    jobs: int
    progress: bool
    scheduler: str | None
    accept_other_versions: bool = False


def load_experiment(name: str) -> ModuleType:
    """Import ``paper_repro.<name>`` and check it has the contract's names.

    Raises
    ------
    ExperimentError
        When the module does not exist or lacks a name, with what is expected.
    """
    module_name = f"{__package__ or 'paper_repro'}.{name}"
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as e:
        if e.name != module_name:
            raise  # the module exists but one of its imports is missing: show that
        raise ExperimentError(
            f"experiment {name!r}: module {module_name} does not exist; expected "
            f"paper_repro/{name}.py exposing {', '.join(REQUIRED)}") from None
    missing = [attr for attr in REQUIRED if not hasattr(module, attr)]
    if missing:
        raise ExperimentError(f"experiment {name!r}: module {module_name} lacks "
                              f"{', '.join(missing)} (the contract needs {', '.join(REQUIRED)})")
    if module.NAME != name:
        raise ExperimentError(f"experiment {name!r}: {module_name}.NAME is {module.NAME!r}, "
                              f"expected {name!r}")
    for attr in REQUIRED[2:]:
        if not callable(getattr(module, attr)):
            raise ExperimentError(f"experiment {name!r}: {module_name}.{attr} is not callable")
    profiles = module.PROFILES
    if not isinstance(profiles, dict) or any(
            not isinstance(profiles.get(p), dict) for p in PROFILE_NAMES):
        raise ExperimentError(f"experiment {name!r}: {module_name}.PROFILES must be a dict "
                              f"with dict values for {PROFILE_NAMES}, got "
                              f"{sorted(profiles) if isinstance(profiles, dict) else profiles!r}")
    return module


def build_parser(experiments: tuple[str, ...] = EXPERIMENTS) -> argparse.ArgumentParser:
    """The argument parser (choices from ``experiments``, plus ``all``)."""
    parser = argparse.ArgumentParser(
        prog="python -m paper_repro",
        description="Reproduce the papers' figures and tables; writes figures, CSVs, "
                    "report.md and summary.json to OUT, one JSON file per run to "
                    "OUT/runs/ (a second call resumes).")
    parser.add_argument("experiment", choices=(*experiments, "all"),
                        help="which reproduction to run; 'all' runs "
                             f"{', '.join(experiments)} in that order")
    parser.add_argument("--quick", action="store_true",
                        help="the short profile (<= 2 minutes on 2 cores); the tests run it")
    parser.add_argument("--profile", default=None, metavar="NAME",
                        help="quick, default (the default), full (default plus the slow "
                             "runs, e.g. coordination's PPO) or paper (coordination: PPO at the "
                             "paper's budgets, <= 60 minutes on 2 cores); experiments without "
                             "one run default. One experiment alone also takes its own "
                             "profiles (passing: learners)")
    parser.add_argument("--out", default="results", metavar="DIR",
                        help="output folder (default: results)")
    parser.add_argument("--backend", choices=("joblib", "dask", "serial"), default="joblib",
                        help="joblib: local processes (default); dask: a dask.distributed "
                             "cluster; serial: one process (debugging)")
    parser.add_argument("--jobs", type=int, default=2, metavar="N",
                        help="worker processes (default 2; -1 = all cores)")
    parser.add_argument("--no-progress", dest="progress", action="store_false",
                        help="no progress bars")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="dask scheduler to connect to (e.g. tcp://10.0.0.5:8786); "
                             "without it --backend dask starts a local cluster")
    parser.add_argument("--accept-other-versions", action="store_true",
                        help="reuse run records computed by another git commit or package "
                             "version (default: compute them again); the report lists the "
                             "versions of the records")
    return parser


def parse_options(argv: list[str] | None = None) -> Options:
    """Parse the command line (exits 2 with a usage message on bad input)."""
    parser = build_parser(EXPERIMENTS)
    args = parser.parse_args(argv)
    if args.jobs < 1 and args.jobs != -1:
        parser.error(f"--jobs must be a positive number or -1 (all cores), got {args.jobs}")
    if args.scheduler is not None and args.backend != "dask":
        parser.error("--scheduler needs --backend dask")
    if args.quick and args.profile not in (None, "quick"):
        parser.error(f"--quick contradicts --profile {args.profile}")
    if args.profile is not None and args.profile not in CLI_PROFILES:
        own = () if args.experiment == "all" else tuple(
            k for k in load_experiment(args.experiment).PROFILES if k not in CLI_PROFILES)
        if args.profile not in own:
            where = "" if args.experiment == "all" else f", or {args.experiment}'s own: {own}"
            parser.error(f"--profile must be one of {CLI_PROFILES}{where}; got {args.profile!r}")
    profile = "quick" if args.quick else (args.profile or "default")
    return Options(experiment=args.experiment, profile=profile,
                   out=args.out, backend=args.backend, jobs=args.jobs,
                   progress=args.progress, scheduler=args.scheduler,
                   accept_other_versions=args.accept_other_versions)


def _json_text(obj, what: str) -> str:
    try:
        return json.dumps(obj, indent=1, allow_nan=False) + "\n"
    except (TypeError, ValueError) as e:
        raise ExperimentError(f"{what} is not JSON-able (no NaN / infinity): {e}") from None


def run_experiment(module: ModuleType, options: Options) -> dict:
    """Run one experiment's sweep and summary; return its entry for ``summary.json``.

    Returns
    -------
    dict
        ``name``, ``profile`` (the config dict), ``runs``, ``computed``, ``resumed``,
        ``seconds`` (wall time of sweep + summary) and ``summary``.
    """
    from paper_repro.record_schema import Schema
    from paper_repro.runner import Run, record_provenance, run_sweep, split_finished

    name, out = module.NAME, Path(options.out)
    t0 = time.perf_counter()
    key = options.profile if options.profile in module.PROFILES else "default"  # no "full": default
    profile = module.PROFILES[key]
    runs = module.runs(profile)
    if not isinstance(runs, list) or not all(isinstance(r, Run) for r in runs):
        raise ExperimentError(f"{name}.runs(profile) must return a list of "
                              "paper_repro.runner.Run")
    wrong = sorted({r.experiment for r in runs} - {name})
    if wrong:
        raise ExperimentError(f"{name}.runs(profile) returned runs of {wrong}; every "
                              f"Run.experiment must be {name!r}")
    schema = getattr(module, "RESULT_SCHEMA", None)
    if schema is not None and not isinstance(schema, Schema):
        raise ExperimentError(f"{name}.RESULT_SCHEMA must be a "
                              "paper_repro.record_schema.Schema")
    checks = {"schema": schema, "accept_other_versions": options.accept_other_versions}
    finished, todo = split_finished(runs, out, **checks)
    print(f"[{name}] {len(runs)} runs, profile {options.profile!r}: {len(todo)} to compute, "
          f"{len(finished)} already finished in {out / 'runs' / name}", flush=True)
    results = run_sweep(module.run_one, runs, out, backend=options.backend,
                        n_jobs=options.jobs, progress=options.progress,
                        scheduler=options.scheduler, **checks)
    provenance = record_provenance(runs, out)
    summary = module.summarize(results, profile, out)
    _json_text(summary, f"{name}.summarize(...)'s summary")
    seconds = time.perf_counter() - t0
    print(f"[{name}] done in {seconds:.1f} s", flush=True)
    return {"name": name, "profile": profile, "runs": len(runs), "computed": len(todo),
            "resumed": len(finished), "seconds": seconds, "summary": summary,
            "record_versions": provenance}


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m paper_repro``; returns the exit code."""
    from paper_repro.report import now_utc
    from paper_repro.runner import RunError

    argv = sys.argv[1:] if argv is None else list(argv)
    options = parse_options(argv)
    names = EXPERIMENTS if options.experiment == "all" else (options.experiment,)
    start_wall, t0 = time.time(), time.perf_counter()
    date = now_utc()
    try:
        return _main(argv, options, names, start_wall, t0, date)
    except (ExperimentError, RunError, OutputError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        if e.errno is None:
            raise
        print(f"error: {_os_error_message(e)}", file=sys.stderr)
        return 1


def _main(argv: list[str], options: Options, names: tuple[str, ...], start_wall: float,
          t0: float, date: str) -> int:
    from paper_repro.report import machine_info, render_report
    from paper_repro.runner import atomic_write_text, code_version, git_commit, version_label

    modules = [load_experiment(n) for n in names]  # all checked before any runs
    out = prepare_out(Path(options.out))
    entries = [run_experiment(m, options) for m in modules]
    sections = []
    for m, e in zip(modules, entries):
        text = m.report_section(e["summary"])
        if not isinstance(text, str):
            raise ExperimentError(f"{e['name']}.report_section(summary) must return a "
                                  f"str, got {type(text).__name__}")
        sections.append((e["name"], text))
    header = {
        "command": "python -m paper_repro " + shlex.join(argv),
        "date": date,
        "machine": machine_info(),
        "git": git_commit(),
        "profile": options.profile,
        "backend": options.backend,
        "jobs": options.jobs,
        "total_seconds": time.perf_counter() - t0,
        "experiments": [{k: e[k] for k in ("name", "seconds", "runs", "computed", "resumed")}
                        for e in entries],
        "code_version": version_label({**code_version(), "git_dirty": git_commit()["dirty"]}),
        "record_versions": {e["name"]: e["record_versions"] for e in entries},
        "accept_other_versions": options.accept_other_versions,
    }
    suffix = "" if options.experiment == "all" else f"-{options.experiment}"
    if options.profile not in CLI_PROFILES:       # an experiment's own profile
        suffix += f"-{options.profile}"
    report_path, summary_path = out / f"report{suffix}.md", out / f"summary{suffix}.json"
    atomic_write_text(report_path, render_report(header, sections))
    atomic_write_text(summary_path, _json_text(
        {**header, "options": asdict(options),
         "summaries": {e["name"]: {"profile": e["profile"], "summary": e["summary"]}
                       for e in entries}}, "summary.json"))
    written = sorted(str(p) for p in out.iterdir()
                     if p.is_file() and not p.name.startswith(".")
                     and p.stat().st_mtime >= start_wall - 1)
    for e in entries:
        print(f"{e['name']:>10}: {e['seconds']:8.1f} s  ({e['computed']} runs computed, "
              f"{e['resumed']} resumed)")
    print(f"{'total':>10}: {header['total_seconds']:8.1f} s")
    print(f"report: {report_path}\nsummary: {summary_path}\nrun records: {out / 'runs'}")
    print("files written in " + str(out) + ": " + ", ".join(Path(p).name for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
