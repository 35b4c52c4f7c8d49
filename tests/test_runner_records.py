"""The runner trusts nothing it did not verify (issue 15, item 12).

A record on disk is reused only if it satisfies its experiment's result schema and was
computed by this code version (or the user accepts other versions); anything else is
computed again with a warning that names the file. Two runners on one out folder never
compute the same run twice (a lock file per run). Uses ``tests/_trust_experiment.py``
(a tiny experiment with a schema) and synthetic goalie records; no simulation runs.
"""

from __future__ import annotations

import contextlib
import json
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import _trust_experiment as trust
from _goalie_records import GOALIE_CONFIG, GOALIE_PROFILE, goalie_results
from hostile_strategies import corrupted_json, fast, slow
from paper_repro import goalie
from paper_repro.report import render_report
from paper_repro.runner import (
    Run,
    RunError,
    code_version,
    lock_path,
    record_provenance,
    result_path,
    run_sweep,
    split_finished,
    version_label,
)

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def log(tmp_path):
    d = tmp_path / "calls"
    d.mkdir()
    return d


def _sweep(runs, out, **kw):
    return run_sweep(trust.run_one, runs, out, backend="serial", progress=False,
                     schema=trust.RESULT_SCHEMA, **kw)


def _edit(path: Path, change) -> None:
    record = json.loads(path.read_text())
    change(record)
    path.write_text(json.dumps(record))


# --- the result schema -----------------------------------------------------------------------

@pytest.mark.parametrize("change, words", [
    (lambda r: r["result"].update(mean=1e9), "mean = 1000000000.0 is not the mean"),
    (lambda r: r["result"]["draws"].append(0.5), "draws must have 3 items"),
    (lambda r: r["result"]["draws"].__setitem__(1, "x"), r"draws\[1\] must be a finite number"),
    (lambda r: r["result"].pop("mean"), "mean is missing"),
    (lambda r: r.update(seconds=-1), "seconds"),
    (lambda r: r.update(versions=None), "versions"),
])
def test_an_edited_record_is_recomputed_with_a_warning_naming_the_file(change, words, tmp_path,
                                                                       log):
    runs = trust.make_runs(4, call_log=str(log))
    first = _sweep(runs, tmp_path)
    path = result_path(runs[2], tmp_path)
    _edit(path, change)
    with pytest.warns(RuntimeWarning, match=words) as caught:
        again = _sweep(runs, tmp_path)
    assert str(path) in str(caught[0].message)
    assert again == first
    assert trust.calls(log) == ["0", "1", "2", "2", "3"]  # only the edited one again
    assert json.loads(path.read_text())["result"] == first[2]


def test_a_fresh_result_that_fails_the_schema_raises_and_writes_nothing(tmp_path):
    run = Run("trust", {"n": 4}, 0)  # run_one draws 4 numbers, the schema wants n = 3 ...
    bad_schema = type(trust.RESULT_SCHEMA)({"draws": trust.RESULT_SCHEMA.fields["draws"],
                                            "median": trust.RESULT_SCHEMA.fields["mean"]})
    with pytest.raises(RunError, match="median is missing"):
        run_sweep(trust.run_one, [run], tmp_path, backend="serial", progress=False,
                  schema=bad_schema)
    assert not result_path(run, tmp_path).exists()
    assert not lock_path(run, tmp_path).exists()


def _write_goalie_records(out: Path, results: list[dict]) -> list[Run]:
    runs = []
    for r in results:
        run = Run("goalie", {**GOALIE_CONFIG, "policy": r["policy"]}, r["seed"])
        record = {"experiment": "goalie", "config": run.config, "seed": run.seed, "result": r,
                  "seconds": 1.0, "versions": code_version()}
        path = result_path(run, out)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(record))
        runs.append(run)
    return runs


def test_goalie_records_with_impossible_or_missing_values_are_not_reused(tmp_path):
    """The issue's cases: saves above the block size (which changed the CSV), a missing
    field (a raw KeyError in summarize)."""
    results = goalie_results()
    runs = _write_goalie_records(tmp_path, results)
    finished, todo = split_finished(runs, tmp_path, schema=goalie.RESULT_SCHEMA)
    assert todo == [] and len(finished) == len(runs)  # the valid records are reused
    _edit(result_path(runs[1], tmp_path), lambda r: r["result"]["saves"].__setitem__(2, 140))
    _edit(result_path(runs[4], tmp_path), lambda r: r["result"].pop("goals"))
    _edit(result_path(runs[5], tmp_path), lambda r: r["result"].update(
        saves=[90] + r["result"]["saves"][1:], goals=[20] + r["result"]["goals"][1:]))
    with pytest.warns(RuntimeWarning) as caught:
        finished, todo = split_finished(runs, tmp_path, warn=True, schema=goalie.RESULT_SCHEMA)
    assert todo == [1, 4, 5]
    text = "\n".join(str(w.message) for w in caught)
    assert "saves[2] = 140 is above 100" in text and "goals is missing" in text
    assert "saves[0] + goals[0] = 110 exceeds the block of 100" in text
    for i in (1, 4, 5):
        assert str(result_path(runs[i], tmp_path)) in text


# --- code versions ---------------------------------------------------------------------------

def test_a_record_of_another_code_version_is_recomputed_unless_accepted(tmp_path, log):
    runs = trust.make_runs(3, call_log=str(log))
    first = _sweep(runs, tmp_path)
    path = result_path(runs[0], tmp_path)
    _edit(path, lambda r: r["versions"].update({"git_commit": "0" * 40}))
    label = version_label(json.loads(path.read_text())["versions"])
    current = version_label(json.loads(result_path(runs[1], tmp_path).read_text())["versions"])
    assert label.startswith("commit 000000000000") and label != current
    counts = record_provenance(runs, tmp_path)
    assert counts == {label: 1, current: 2}
    accepted = _sweep(runs, tmp_path, accept_other_versions=True)
    assert accepted == first and len(trust.calls(log)) == 3  # reused as it is
    report = render_report(_header(counts, current), [])
    assert label in report and "another version" in report
    with pytest.warns(RuntimeWarning, match="another code version"):
        again = _sweep(runs, tmp_path)
    assert again == first and trust.calls(log) == ["0", "0", "1", "2"]
    assert record_provenance(runs, tmp_path) == {current: 3}
    report = render_report(_header(record_provenance(runs, tmp_path), current), [])
    assert "All run records were computed by this code" in report


def test_records_of_uncommitted_changes_are_reused_only_on_the_same_changes(tmp_path, log):
    """Issue 12 item 5: one commit with different edits is a different code version."""
    runs = trust.make_runs(3, call_log=str(log))
    first = _sweep(runs, tmp_path)
    here = code_version()
    commit = here["git_commit"]
    other = "cd" * 8
    paths = [result_path(r, tmp_path) for r in runs]
    # run 0: another edit of this commit; run 1: dirty, diff never recorded; run 2: as here
    _edit(paths[0], lambda r: r["versions"].update(git_commit=commit, git_dirty=True, git_diff=other))
    _edit(paths[1], lambda r: (r["versions"].update(git_commit=commit, git_dirty=True),
                               r["versions"].pop("git_diff", None)))
    assert code_version(json.loads(paths[0].read_text())["versions"])["git_diff"] == other
    assert code_version(json.loads(paths[1].read_text())["versions"])["git_diff"] == "unknown"
    label0 = version_label(json.loads(paths[0].read_text())["versions"])
    assert label0.endswith(f"(with uncommitted changes {other[:8]}), hila-soccer2d "
                           f"{here['hila-soccer2d'] or 'unknown'}")
    with pytest.warns(RuntimeWarning, match="another code version"):
        again = _sweep(runs, tmp_path)
    assert again == first and trust.calls(log) == ["0", "0", "1", "1", "2"]
    # a record of this very tree (its diff, or clean) is reused
    assert code_version(json.loads(paths[2].read_text())["versions"]) == here


def _header(counts, current):
    return {"command": "python -m paper_repro trust", "date": "today",
            "machine": {"node": "n", "platform": "p", "cpus": 2, "python": "3"},
            "git": {"commit": code_version()["git_commit"], "dirty": False}, "profile": "quick",
            "backend": "serial", "jobs": 1, "total_seconds": 1.0, "experiments": [],
            "code_version": current, "record_versions": {"trust": counts}}


# --- lock files: two runners, one out folder -------------------------------------------------

_RUNNER = """
import sys
sys.path[:0] = [{tests!r}, {root!r}]
import _trust_experiment as trust
from paper_repro.runner import run_sweep
res = run_sweep(trust.run_one, trust.make_runs({n}, call_log={log!r}, sleep={sleep}), {out!r},
                backend="serial", progress=False, schema=trust.RESULT_SCHEMA)
print(sum(r["mean"] for r in res))
"""


def _runner(out, log, n=6, sleep=0.3) -> subprocess.Popen:
    code = _RUNNER.format(tests=str(ROOT / "tests"), root=str(ROOT), n=n, log=str(log),
                          sleep=sleep, out=str(out))
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_two_runners_on_one_out_folder_compute_each_run_once(tmp_path, log):
    a, b = _runner(tmp_path, log), _runner(tmp_path, log)
    out_a, err_a = a.communicate(timeout=120)
    out_b, err_b = b.communicate(timeout=120)
    assert a.returncode == 0 and b.returncode == 0, err_a + err_b
    assert trust.calls(log) == ["0", "1", "2", "3", "4", "5"]  # six runs, six calls
    assert out_a == out_b  # both got every result
    assert not list((tmp_path / "runs" / "trust").glob("*.lock"))


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_a_stale_lock_of_a_dead_runner_is_taken_over(tmp_path, log):
    runs = trust.make_runs(2, call_log=str(log))
    lock = lock_path(runs[1], tmp_path)
    lock.parent.mkdir(parents=True)
    lock.write_text(json.dumps({"pid": _dead_pid(), "host": socket.gethostname(), "since": 0}))
    _sweep(runs, tmp_path)
    assert trust.calls(log) == ["0", "1"]
    assert not lock.exists()


def test_a_run_locked_by_a_live_runner_is_waited_for_not_computed(tmp_path, log):
    runs = trust.make_runs(3, call_log=str(log))
    elsewhere = tmp_path / "elsewhere"
    expected = run_sweep(trust.run_one, runs, elsewhere, backend="serial", progress=False)
    out = tmp_path / "out"
    lock = lock_path(runs[1], out)
    lock.parent.mkdir(parents=True)
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock.write_text(json.dumps({"pid": holder.pid, "host": socket.gethostname(), "since": 0}))
        got = {}

        def sweep():
            with pytest.warns(RuntimeWarning, match="another runner"):
                got["results"] = _sweep(runs, out)

        t = threading.Thread(target=sweep)
        t.start()
        deadline = time.time() + 60
        while len(trust.calls(log)) < 5 and time.time() < deadline:  # 3 elsewhere + 0 and 2
            time.sleep(0.05)
        assert t.is_alive()  # waiting for run 1
        # the other runner finishes run 1: its record appears, its lock goes
        result_path(runs[1], out).write_text(result_path(runs[1], elsewhere).read_text())
        lock.unlink()
        t.join(timeout=60)
    finally:
        holder.kill()
        holder.wait()
    assert got["results"] == expected
    assert trust.calls(log) == ["0", "0", "1", "2", "2"]  # run 1 only elsewhere


def test_a_run_whose_runner_stops_without_a_record_is_computed_after_all(tmp_path, log):
    runs = trust.make_runs(2, call_log=str(log))
    lock = lock_path(runs[0], tmp_path)
    lock.parent.mkdir(parents=True)
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1.0)"])
    lock.write_text(json.dumps({"pid": holder.pid, "host": socket.gethostname(), "since": 0}))
    with pytest.warns(RuntimeWarning, match="another runner"):
        results = _sweep(runs, tmp_path)  # waits until the holder is gone, then computes it
    holder.wait()
    assert trust.calls(log) == ["0", "1"]
    assert results == [trust.run_one(r.config, r.seed) for r in runs]
    assert not lock.exists()


# --- value-level corruption of records (hypothesis) ------------------------------------------

def _record_property(data, tmp_path_factory) -> None:
    """Any value of a goalie record changed: the runner reuses the record only if
    ``summarize`` then works and writes saves within [0, block] (the CSV the issue saw
    change); otherwise it warns, naming the file."""
    out = tmp_path_factory.mktemp("records")
    results = goalie_results(seeds=2)
    runs = _write_goalie_records(out, results)
    k = data.draw(st.integers(0, len(runs) - 1), label="record")
    path = result_path(runs[k], out)
    record = json.loads(path.read_text())
    edited, where, _ = data.draw(corrupted_json(record, ("result",)), label="edit")
    path.write_text(json.dumps(edited))  # NaN / infinity written as json does
    with _collect_warnings() as caught:
        finished, todo = split_finished(runs, out, warn=True, schema=goalie.RESULT_SCHEMA)
    if todo:
        assert todo == [k] and any(str(path) in str(w.message) for w in caught)
        return
    summary_dir = out / "summary"
    goalie.summarize([finished[i]["result"] for i in range(len(runs))], GOALIE_PROFILE,
                     summary_dir)
    rows = (summary_dir / "goalie_saves.csv").read_text().splitlines()[1:]
    for row in rows:
        median, q25, q75, mean = map(float, row.split(",")[5:9])
        assert 0 <= q25 <= median <= q75 <= GOALIE_PROFILE["block"] and 0 <= mean <= 100, row


@contextlib.contextmanager
def _collect_warnings():
    """The warnings raised in the block (none is required)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield caught


@fast(25)
@given(data=st.data())
def test_value_corruption_of_goalie_records(data, tmp_path_factory):
    _record_property(data, tmp_path_factory)


@pytest.mark.slow
@slow(25)
@given(data=st.data())
def test_value_corruption_of_goalie_records_slow(data, tmp_path_factory):
    _record_property(data, tmp_path_factory)


def test_every_experiment_declares_a_result_schema():
    from paper_repro.__main__ import EXPERIMENTS, load_experiment
    from paper_repro.record_schema import Schema

    for name in EXPERIMENTS:
        assert isinstance(load_experiment(name).RESULT_SCHEMA, Schema), name
