"""paper_repro.runner: resume, atomic writes, order, backends agree, same seed same numbers.

Uses ``tests/fake_experiment.py`` (a tiny contract-following experiment), never the real
reproductions.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest


import fake_experiment as fake

from paper_repro.runner import (
    RECORD_FIELDS,
    Run,
    RunError,
    atomic_write_text,
    result_path,
    run_sweep,
    split_finished,
)

QUICK = fake.PROFILES["quick"]  # 2 scales x 4 seeds = 8 runs


def _calls(log: Path) -> int:
    return len(list(log.iterdir()))


def _expected(runs):
    return [fake.run_one(r.config, r.seed) for r in runs]


@pytest.fixture
def log(tmp_path):
    d = tmp_path / "calls"
    d.mkdir()
    return d


def test_run_key_is_stable_and_names_what_was_run():
    a = Run("fake", {"n": 3, "scale": 1.0, "nested": {"b": 1, "a": [1, 2]}}, 5)
    b = Run("fake", {"nested": {"a": (1, 2), "b": 1}, "scale": 1.0, "n": 3}, 5)
    assert a.key == b.key and a == b and len(a.key) == 16
    assert b.config["nested"]["a"] == [1, 2]  # stored as its JSON round trip
    assert Run("fake", a.config, 6).key != a.key
    assert Run("fake2", a.config, 5).key != a.key
    assert Run("fake", {**a.config, "n": 4}, 5).key != a.key
    assert {a, b} == {a}  # hashable despite the dict field


@pytest.mark.parametrize("kwargs, error, words", [
    ({"seed": -1}, ValueError, ">= 0"),
    ({"seed": 1.5}, TypeError, "int"),
    ({"seed": True}, TypeError, "int"),
    ({"config": [1]}, TypeError, "dict"),
    ({"config": {1: 2}}, TypeError, "keys must be str"),
    ({"config": {"x": math.nan}}, ValueError, "NaN"),
    ({"config": {"x": object()}}, TypeError, "JSON"),
    ({"experiment": ""}, ValueError, "identifier"),
])
def test_run_rejects_bad_input(kwargs, error, words):
    args = {"experiment": "fake", "config": {}, "seed": 0, **kwargs}
    with pytest.raises(error, match=words):
        Run(**args)


def test_sweep_rejects_bad_arguments(tmp_path):
    runs = fake.runs(QUICK)
    with pytest.raises(ValueError, match="repeats runs"):
        run_sweep(fake.run_one, runs + runs[:1], tmp_path, backend="serial")
    with pytest.raises(ValueError, match="joblib"):
        run_sweep(fake.run_one, runs, tmp_path, backend="threads")
    with pytest.raises(ValueError, match="positive int or -1"):
        run_sweep(fake.run_one, runs, tmp_path, n_jobs=0)
    with pytest.raises(ValueError, match="only used by backend='dask'"):
        run_sweep(fake.run_one, runs, tmp_path, backend="joblib", scheduler="tcp://x:1")
    with pytest.raises(TypeError, match="Run"):
        run_sweep(fake.run_one, [("fake", {}, 0)], tmp_path, backend="serial")
    assert not (tmp_path / "runs").exists()


def test_resume_skips_finished_runs(tmp_path, log):
    runs = fake.runs(QUICK, call_log=str(log))
    first = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    assert _calls(log) == len(runs) == 8
    again = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    assert _calls(log) == 8  # nothing recomputed
    assert again == first == _expected(runs)


def test_interrupted_sweep_computes_only_the_rest(tmp_path, log):
    runs = fake.runs(QUICK, call_log=str(log))
    run_sweep(fake.run_one, runs[:3], tmp_path, backend="serial", progress=False)
    assert _calls(log) == 3
    finished, todo = split_finished(runs, tmp_path)
    assert sorted(finished) == [0, 1, 2] and todo == list(range(3, 8))
    results = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    assert _calls(log) == 8  # 3 + the 5 missing ones
    assert results == _expected(runs)


def test_truncated_or_foreign_result_file_is_recomputed_with_a_warning(tmp_path, log):
    runs = fake.runs(QUICK, call_log=str(log))
    first = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    p4 = result_path(runs[4], tmp_path)
    p4.write_text(p4.read_text()[:40])  # a write cut short
    p6 = result_path(runs[6], tmp_path)
    p6.write_text(result_path(runs[5], tmp_path).read_text())  # another run's record
    with pytest.warns(RuntimeWarning) as caught:
        again = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    messages = " | ".join(str(w.message) for w in caught)
    assert "cannot be read" in messages and "belongs to another run" in messages
    assert _calls(log) == 8 + 2
    assert again == first
    assert json.loads(p4.read_text())["seed"] == runs[4].seed
    assert json.loads(p6.read_text())["result"] == first[6]


def test_failed_run_keeps_earlier_results_and_the_sweep_resumes(tmp_path, log):
    flag = tmp_path / "fail"
    flag.touch()
    runs = fake.runs({**QUICK, "scales": [1.0]}, call_log=str(log), fail_flag=str(flag))
    with pytest.raises(RunError, match="seed 2"):
        run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    assert [result_path(r, tmp_path).exists() for r in runs] == [True, True, False, False]
    flag.unlink()
    results = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    assert _calls(log) == 3 + 2  # seeds 0, 1, 2 (failed), then 2, 3
    assert results == _expected(runs)


def test_result_files_are_whole_records_and_no_temp_files_remain(tmp_path):
    runs = fake.runs(QUICK)
    results = run_sweep(fake.run_one, runs, tmp_path, backend="serial", progress=False)
    folder = tmp_path / "runs" / "fake"
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{r.key}.json" for r in runs)
    for run, result in zip(runs, results):
        record = json.loads(result_path(run, tmp_path).read_text())
        assert tuple(record) == RECORD_FIELDS
        assert (record["experiment"], record["config"], record["seed"]) == (
            "fake", run.config, run.seed)
        assert record["result"] == result and record["seconds"] >= 0
        versions = record["versions"]
        assert {"python", "numpy", "hila-soccer2d", "git_commit", "git_dirty"} <= set(versions)


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "a" / "r.json"
    atomic_write_text(path, '{"old": 1}')
    with pytest.raises(TypeError):
        atomic_write_text(path, 123)  # fails inside the write
    assert path.read_text() == '{"old": 1}'
    assert [p.name for p in path.parent.iterdir()] == ["r.json"]


def test_run_one_must_return_a_json_able_dict(tmp_path):
    run = Run("fake", {}, 0)
    with pytest.raises(RunError, match="must return a dict"):
        run_sweep(_returns_list, [run], tmp_path, backend="serial", progress=False)
    with pytest.raises(RunError, match="not JSON-able"):
        run_sweep(_returns_nan, [run], tmp_path, backend="serial", progress=False)
    assert not result_path(run, tmp_path).exists()


def _returns_list(config, seed):
    return [seed]


def _returns_nan(config, seed):
    return {"x": math.nan}


def test_same_seed_same_numbers(tmp_path):
    runs = fake.runs(QUICK)
    a = run_sweep(fake.run_one, runs, tmp_path / "a", backend="serial", progress=False)
    b = run_sweep(fake.run_one, runs, tmp_path / "b", backend="serial", progress=False)
    for run in runs:
        ra = json.loads(result_path(run, tmp_path / "a").read_text())["result"]
        rb = json.loads(result_path(run, tmp_path / "b").read_text())["result"]
        assert json.dumps(ra) == json.dumps(rb)
    assert a == b
    means = [r["mean"] for r in a]
    assert len(set(means)) == len(means)  # different seeds / scales, different numbers


def test_joblib_two_jobs_equals_serial_in_runs_order(tmp_path, log):
    # seed 0 sleeps, so under 2 workers later runs finish first: order must still hold.
    runs = fake.runs(QUICK, call_log=str(log), sleep_seed0=0.3)
    serial = run_sweep(fake.run_one, runs, tmp_path / "s", backend="serial", progress=False)
    par = run_sweep(fake.run_one, runs, tmp_path / "j", backend="joblib", n_jobs=2,
                    progress=False)
    assert _calls(log) == 16
    assert par == serial == _expected(runs)
    assert sorted(p.name for p in (tmp_path / "j" / "runs" / "fake").iterdir()) == sorted(
        f"{r.key}.json" for r in runs)


def test_joblib_workers_follow_the_parents_soccer2d_no_jit(tmp_path, monkeypatch):
    monkeypatch.setenv("SOCCER2D_NO_JIT", "1")
    runs = fake.runs({**QUICK, "seeds": 2}, report_jit=True)
    res = run_sweep(fake.run_one, runs, tmp_path, backend="joblib", n_jobs=2, progress=False)
    assert [(r["SOCCER2D_NO_JIT"], r["compiled"]) for r in res] == [("1", False)] * 4
    versions = json.loads(result_path(runs[0], tmp_path).read_text())["versions"]
    assert versions["SOCCER2D_NO_JIT"] == "1" and versions["soccer2d_compiled"] is False
    # A changed state gets fresh workers (the reused ones imported soccer2d interpreted).
    monkeypatch.delenv("SOCCER2D_NO_JIT")
    runs = fake.runs({**QUICK, "seeds": 2}, report_jit=True, again=True)
    res = run_sweep(fake.run_one, runs, tmp_path, backend="joblib", n_jobs=2, progress=False)
    assert [(r["SOCCER2D_NO_JIT"], r["compiled"]) for r in res] == [(None, True)] * 4


def test_dask_local_cluster_equals_serial(tmp_path):
    runs = fake.runs(QUICK, sleep_seed0=0.2)
    serial = run_sweep(fake.run_one, runs, tmp_path / "s", backend="serial", progress=False)
    dask = run_sweep(fake.run_one, runs, tmp_path / "d", backend="dask", n_jobs=2,
                     progress=False)
    assert dask == serial
    assert all(result_path(r, tmp_path / "d").exists() for r in runs)


def test_dask_backend_connects_to_a_running_scheduler(tmp_path):
    from dask.distributed import LocalCluster

    runs = fake.runs({**QUICK, "seeds": 2})
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        res = run_sweep(fake.run_one, runs, tmp_path, backend="dask",
                        scheduler=cluster.scheduler_address, progress=False)
    assert res == _expected(runs)
