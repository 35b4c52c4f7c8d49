"""Smoke tests of the benchmark scripts: they run with tiny budgets and print valid JSON.

No timing is asserted (speed is measured by the scripts themselves, never by tests).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"
RECORD_KEYS = {"peer", "workload", "steps", "seconds", "steps_per_s", "peak_rss_mib", "version"}

sys.path.insert(0, str(BENCH))


def _run(args: list[str], timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def _last_json(stdout: str) -> dict:
    lines = [ln for ln in stdout.strip().splitlines() if ln.startswith("{")]
    assert lines, f"no JSON line in {stdout!r}"
    return json.loads(lines[-1])


@pytest.mark.parametrize("workload", ["single_3v1", "batch_b64", "gym_3v1", "pz_3v1",
                                      "obs_tabular", "grid_qlearning", "hila_cycle_11"])
def test_ours_prints_one_record(workload):
    proc = _run([str(BENCH / "ours.py"), "--workload", workload, "--seconds", "0.05", "--seed", "3"])
    assert proc.returncode == 0, proc.stderr
    rec = _last_json(proc.stdout)
    assert RECORD_KEYS <= rec.keys()
    assert rec["peer"] == "soccer2d" and rec["workload"] == workload and rec["seed"] == 3
    assert rec["steps"] > 0 and rec["seconds"] >= 0.05
    assert rec["steps_per_s"] == pytest.approx(rec["steps"] / rec["seconds"], rel=1e-3)
    assert rec["peak_rss_mib"] > 0


def test_ours_batch_counts_env_steps_and_memory():
    proc = _run([str(BENCH / "ours.py"), "--workload", "batch_b64", "--seconds", "0.05"])
    rec = _last_json(proc.stdout)
    assert rec["num_envs"] == 64 and rec["steps"] % 64 == 0
    assert 0 < rec["rss_before_env_mib"] <= rec["peak_rss_mib"]
    assert rec["state_mib"] > 0


def test_ours_rejects_unknown_workload_and_lists_known():
    proc = _run([str(BENCH / "ours.py"), "--workload", "no_such", "--seconds", "0.1"])
    assert proc.returncode == 2 and "single_3v1" in proc.stderr
    listed = _run([str(BENCH / "ours.py"), "--list"]).stdout.split()
    import ours
    assert listed == list(ours.WORKLOADS)


def test_grid_qlearning_script_learns_and_reports():
    import grid_qlearning
    run = grid_qlearning.make_runner(num_envs=1, seed=0)
    run(300)
    qa, qb = run.learners
    assert qa.n_updates == 300 and qb.n_updates == 300
    assert (qa.Q != 0).any()                        # goals happened and were learned from
    batched = grid_qlearning.make_runner(num_envs=8, seed=0)
    batched(50)
    assert batched.learners[0].n_updates == 50
    proc = _run([str(BENCH / "grid_qlearning.py"), "--num-envs", "4", "--seconds", "0.05"])
    rec = _last_json(proc.stdout)
    assert RECORD_KEYS <= rec.keys() and rec["num_envs"] == 4 and rec["steps"] % 4 == 0
    assert rec["updates_per_s"] == pytest.approx(2 * rec["steps_per_s"], rel=1e-2)


def test_compare_runs_rows_and_writes_markdown(tmp_path):
    md, js = tmp_path / "README.md", tmp_path / "out.json"
    proc = _run([str(BENCH / "compare.py"), "--only", "obs_raw", "grid_random", "--runs", "2",
                 "--seconds", "0.05", "--markdown", str(md), "--json", str(js)], timeout=600)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(js.read_text())
    rows = {r["ours"]: r for r in result["rows"]}
    assert set(rows) == {"obs_raw", "grid_random"}
    assert rows["obs_raw"]["peer"] is None and rows["obs_raw"]["ours_stats"]["n"] == 2
    grid = rows["grid_random"]
    assert grid["peer"] == "openspiel"
    if grid.get("peer_skipped"):                    # no OpenSpiel venv here: a clear reason
        assert grid["peer_runs"] == [] and grid["peer_skipped"]
    else:                                           # alternated runs and a ratio
        assert len(grid["peer_runs"]) == 2 and grid["ratio"] > 0
    text = md.read_text()
    assert "| workload |" in text and "`obs_raw`" in text and "Command:" in text
    assert "numba" in text and "cores" in text
    assert {g["workload"] for g in result["goals"]} >= {"single_3v1", "batch_b4096"}


def test_compare_rejects_unknown_only_names():
    proc = _run([str(BENCH / "compare.py"), "--only", "nonsense", "--runs", "1"])
    assert proc.returncode == 2 and "allowed" in proc.stderr


def test_compare_skips_a_peer_without_venv(tmp_path, monkeypatch):
    import compare
    monkeypatch.setattr(compare, "PEERS_DIR", tmp_path)      # no venvs, no available.py here
    monkeypatch.setattr(sys, "path", [p for p in sys.path if not p.endswith("peers")])
    sys.modules.pop("available", None)
    status = compare.peer_status({"grf"})
    assert status["grf"]["ok"] is False and status["grf"]["why"]
    row = compare.Row("obs_tabular", "tabular", "grf", "academy_3_vs_1_with_keeper")
    res = compare.run_row(row, 1, 0.05, status, lambda _msg: None)
    assert res["peer_skipped"] == status["grf"]["why"] and res["peer_runs"] == []
    assert res["ours_stats"]["n"] == 1 and "ratio" not in res
    assert "skipped" in compare.markdown_table([res])


def test_ppo_behaviour_reports_what_the_greedy_team_does(tmp_path):
    gif = tmp_path / "film.gif"
    proc = _run([str(BENCH / "ppo_behaviour.py"), "--drill", "academy_1_vs_1", "--world", "grf",
                 "--timesteps", "4096", "--episodes", "6", "--gif", str(gif)])
    assert proc.returncode == 0, proc.stderr
    rec = _last_json(proc.stdout)
    assert rec["episodes"] == 6 and 0 <= rec["goal_for"] + rec["goal_against"] <= 1
    assert 1 <= rec["mean_length"] <= 400
    assert sum(rec["ball_owned_share"].values()) == pytest.approx(1.0, abs=0.01)
    assert set(rec["ball_owned_share"]) <= {"free", "CM", "CB", "GK", "AGK"}
    assert rec["attacker_actions"] and gif.stat().st_size > 0 and rec["gif"]["steps"] >= 1


def test_calibration_trace_follows_the_counted_episode():
    import calibration_trace
    rec = calibration_trace.trace("1_vs_1", "academy", "scripted", env_index=2, episodes=8, every=3)
    stats = __import__("calibration").run_soccer2d("1_vs_1", "academy", "scripted", 8, 0)
    assert rec["roster"]["team"] == [0, 1, 1, 0]
    assert [s["t"] for s in rec["steps"]] == list(range(0, rec["length"], 3))
    assert 1 <= rec["length"] <= 400 and stats["n"] == 8
    assert all(len(s["pos"]) == 4 and s["owner"] in (-1, 0, 1, 2, 3) for s in rec["steps"])
    with pytest.raises(ValueError, match="env_index"):
        calibration_trace.trace("1_vs_1", "academy", "scripted", env_index=8, episodes=8)


def test_drill_baselines_prints_bots_and_random_on_the_same_episodes():
    proc = _run([str(BENCH / "drill_baselines.py"), "--world", "grf", "--episodes", "20",
                 "--drills", "academy_1_vs_1"])
    assert proc.returncode == 0, proc.stderr
    rec = _last_json(proc.stdout)["drills"]["academy_1_vs_1"]
    for base in ("bots", "random"):
        r = rec[base]
        assert r["goal_for"] + r["goal_against"] <= 1.0
        assert r["mean"] == pytest.approx(r["goal_for"] - r["goal_against"], abs=1e-3)


def test_ppo_ablation_undoes_one_deviation_and_pairs_the_difference_by_seed():
    import numpy as np
    import ppo_ablation as ab

    base = ab.scoring_config("academy_1_vs_1")
    assert base["frame_skip"] == 4 and base["world"] == "grf"
    nf = ab.variant_config(base, "no_frame_skip")
    assert nf["frame_skip"] == 1 and nf["ppo_kwargs"]["gamma"] == 0.993
    assert nf["ppo_kwargs"]["learning_rate"] == base["ppo_kwargs"]["learning_rate"]  # merged, not replaced
    assert ab.variant_config(base, "paper_lr")["ppo_kwargs"]["learning_rate"] == 8e-5
    results = [{"drill": "d", "variant": "scoring", "seed": s, "returns": [1.0, 1.0]} for s in (0, 1)]
    results += [{"drill": "d", "variant": "paper_lr", "seed": s, "returns": r}
                for s, r in ((0, [0.0, 0.0]), (1, [1.0, 0.0]))]
    out = ab.summarize(results, np.random.default_rng(0))["d"]
    assert out["scoring"]["mean"] == 1.0 and "minus_scoring" not in out["scoring"]
    assert out["paper_lr"]["mean"] == 0.25 and out["paper_lr"]["minus_scoring"] == -0.75
    lo, hi = out["paper_lr"]["minus_scoring_ci"]
    assert -1.0 <= lo <= hi <= 0.0
    assert out["paper_lr"]["seed_means"] == [0.0, 0.5]
