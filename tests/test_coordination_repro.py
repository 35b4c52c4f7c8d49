"""``paper_repro coordination``: run records, metrics on hand-made curves, verdicts, end to end.

The full quick profile runs in ``tests/test_repro_all_quick.py`` (slow); here a tiny
profile goes through ``runs -> run_sweep -> summarize -> report_section``.
"""

from __future__ import annotations

import copy
import importlib.util
import json

import numpy as np
import pytest

from paper_repro import coordination
from paper_repro.coordination_metrics import (
    curve_metrics,
    eval_table,
    last_window,
    peak,
    smooth,
    stabilization_time,
    time_to,
)
from paper_repro.coordination_report import verdicts
from paper_repro.coordination_trial import (
    RECORD_KEYS,
    check_record,
    run_trial,
    window_curve,
)
from paper_repro.runner import run_sweep

TINY = {"obs": "tabular", "learner": "q", "timesteps": 1600, "n_envs": 16, "curve_points": 4,
        "eval_episodes": 20, "eval_seed": 1_000_000, "rewards": "scoring,checkpoints", "alpha": 0.3,
        "gamma": 0.993, "epsilon_start": 0.5, "epsilon_end": 0.01, "epsilon_fraction": 0.6,
        "initial_value": -1.0, "partial": True}


# --- records -------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["centralized", "concurrent", "parameter_sharing", "independent_with_bots"])
def test_record_has_the_shared_shape(mode):
    r = run_trial({**TINY, "drill": "academy_2_vs_1", "mode": mode}, 3)
    assert set(RECORD_KEYS) <= set(r)
    json.dumps(r, allow_nan=False)  # JSON-able
    assert r["timesteps"] == 1600 and r["obs"] == "tabular" and r["learner"] == "q"
    assert r["curve_t"] == [400, 800, 1200, 1600] and len(r["curve_reward"]) == 4
    assert len(r["eval_returns"]) == 20 and set(r["eval_returns"]) <= {-1.0, 0.0, 1.0}
    assert r["train_seconds"] > 0 and r["timesteps_per_s"] > 0
    if mode == "independent_with_bots":
        assert sorted(r["player_curves"]) == ["0", "1"] and r["simulated_timesteps"] == 2 * 1600
        for i, vals in enumerate(zip(*r["player_curves"].values())):  # the team curve is their mean
            want = None if None in vals else float(np.mean(vals))
            assert r["curve_reward"][i] == pytest.approx(want) if want is not None else r["curve_reward"][i] is None
    else:
        assert r["player_curves"] == {} and r["simulated_timesteps"] == 1600


def test_independent_3v1_also_evaluates_the_papers_pairs():
    r = run_trial({**TINY, "drill": "academy_3_vs_1", "mode": "independent_with_bots"}, 0)
    assert sorted(r["player_curves"]) == ["0", "1", "2"]
    assert sorted(r["partial_evals"]) == ["left_middle", "wings"]
    assert all(len(v) == 20 for v in r["partial_evals"].values())


def test_same_seed_same_record_other_seed_other_record():
    config = {**TINY, "drill": "academy_2_vs_1", "mode": "concurrent", "timesteps": 3200}
    a, b, c = run_trial(config, 7), run_trial(config, 7), run_trial(config, 8)
    for r in (a, b, c):
        del r["train_seconds"], r["timesteps_per_s"]
    assert a == b
    assert a != c


def test_bad_config_names_what_is_allowed():
    with pytest.raises(ValueError, match="drill.*academy_1_vs_1"):
        run_trial({**TINY, "drill": "academy_4_vs_1", "mode": "concurrent"}, 0)
    with pytest.raises(ValueError, match="mode.*concurrent"):
        run_trial({**TINY, "drill": "academy_2_vs_1", "mode": "joint"}, 0)
    with pytest.raises(ValueError, match="obs='tabular'"):
        run_trial({**TINY, "drill": "academy_2_vs_1", "mode": "concurrent", "obs": "simple"}, 0)
    with pytest.raises(ValueError, match="lacks"):
        check_record({"curve_t": []})


def test_window_curve_counts_each_episode_in_the_window_it_ended():
    t, r = window_curve(np.array([10, 20, 60, 100]), np.array([1.0, -1.0, 0.0, 1.0]), 100, 4)
    # windows (0, 25], (25, 50], (50, 75], (75, 100]
    assert t == [25, 50, 75, 100] and r == [0.0, None, 0.0, 1.0]
    with pytest.raises(ValueError, match="curve_points"):
        window_curve(np.array([1]), np.array([1.0]), 10, 0)


def test_quick_1v1_run_learns_to_beat_a_random_team():
    config = {**TINY, "drill": "academy_1_vs_1", "mode": "concurrent", "timesteps": 100_000,
              "n_envs": 64, "curve_points": 10, "eval_episodes": 200}
    learned = np.mean(run_trial(config, 0)["eval_returns"])
    random = np.mean(run_trial({**config, "learner": "random", "mode": "baseline"}, 0)["eval_returns"])
    # the same 200 evaluation episodes; a random team loses almost all of them
    assert learned > random + 0.05, (learned, random)


# --- metrics on hand-made curves -----------------------------------------------------------------


def test_time_to_threshold_depends_on_the_smoothing():
    t = [10, 20, 30, 40, 50, 60]
    v = [0.0, 0.2, 0.4, 0.6, 0.8, 0.9]
    assert time_to(t, v, 0.5, k=1) == 40  # raw curve crosses at 0.6
    assert time_to(t, v, 0.5, k=3) == 50  # trailing means: ..., (0.2+0.4+0.6)/3 = 0.4, 0.6
    assert time_to(t, v, 0.95, k=1) is None
    np.testing.assert_allclose(smooth([1.0, None, 3.0], 2), [1.0, 1.0, 3.0])


def test_peak_is_smoothed_so_one_spike_is_not_the_peak():
    t = list(range(1, 9))
    v = [0.0, 1.0, 0.0, 0.0, 0.5, 0.6, 0.7, 0.6]
    assert peak(t, v, k=1) == (1.0, 2)
    p, p_t = peak(t, v, k=3)
    assert p_t == 8 and p == pytest.approx((0.6 + 0.7 + 0.6) / 3)  # the spike smooths to 1/2


def test_last_window_and_stabilization():
    t = list(range(1, 11))
    flat = [0.0, 0.2, 0.4, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8]
    assert last_window(t, flat, 0.2) == (pytest.approx(0.8), pytest.approx(0.0))
    assert stabilization_time(t, flat, k=1, tol=0.05) == 4
    wobbly = [0.0, 0.2, 0.4, 0.8, 0.8, 0.8, 0.8, 0.8, 0.4, 1.0]
    level, std = last_window(t, wobbly, 0.2)
    assert level == pytest.approx(0.7) and std == pytest.approx(0.3)
    assert stabilization_time(t, wobbly, k=1, tol=0.05) is None  # 1.0 is 0.3 above 0.7: not stable
    m = curve_metrics(t, flat, k=1, start=5)  # points before t = 5 ignored
    assert m["peak_t"] == 5 and m["stabilization_t"] == 5


def test_eval_table_uses_the_population_std_of_the_papers_tables():
    # Table 2: mean 0.655 over 200 episodes; 0/1 returns with 131 goals give std 0.4754
    r = [1.0] * 131 + [0.0] * 69
    e = eval_table(r)
    assert e["mean"] == pytest.approx(0.655) and e["std"] == pytest.approx(np.std(r))
    assert (e["max"], e["min"], e["episodes"]) == (1.0, 0.0, 200)
    with pytest.raises(ValueError):
        eval_table([])


# --- verdicts --------------------------------------------------------------------------------


def _group(mode, last_std, stab_t, eval_std, drill="academy_2_vs_1", final=0.5, eval_mean=0.4):
    return {"learner": "q", "obs": "tabular", "drill": drill, "mode": mode, "last_std_seed_mean": last_std,
            "metrics": {"stabilization_t": stab_t, "final": final},
            "eval": {"std_seed_mean": eval_std, "mean": eval_mean}}


def _claims(groups):
    return {v["claim"]: v["holds"] for v in verdicts(groups)}


def test_verdicts_follow_the_numbers():
    groups = [_group("concurrent", 0.05, 100, 0.3), _group("independent_with_bots", 0.2, 200, 0.5, eval_mean=-0.5),
              _group("centralized", 0.1, None, 0.4), _group("parameter_sharing", 0.01, 50, 0.9, eval_mean=-1.0)]
    # parameter sharing is shown but not compared (the paper did not run it)
    assert _claims(groups) == {"most_stable": True, "slowest_to_stabilize": True, "most_variable_eval": True,
                               "largest_drop": True}
    flipped = copy.deepcopy(groups)
    flipped[0]["last_std_seed_mean"] = 0.15   # concurrent no longer the most stable
    flipped[2]["metrics"]["stabilization_t"] = 150  # centralized stabilizes before independent
    flipped[1]["eval"]["std_seed_mean"] = 0.35  # centralized now the most variable
    flipped[1]["eval"]["mean"] = 0.45  # independent: a drop of 0.05, the others 0.1
    assert _claims(flipped) == {"most_stable": False, "slowest_to_stabilize": False,
                                "most_variable_eval": False, "largest_drop": False}
    never = copy.deepcopy(groups)
    for g in never:
        g["metrics"]["stabilization_t"] = None
    assert _claims(never)["slowest_to_stabilize"] is None  # nobody stabilized: undetermined
    one_v_one = [_group(m, 0.1, 10, 0.1, drill="academy_1_vs_1") for m in ("concurrent", "centralized")]
    assert verdicts(one_v_one) == []  # one attacker: the modes coincide, nothing to compare


# --- end to end on a tiny profile ----------------------------------------------------------------


def _tiny_profile():
    p = copy.deepcopy(coordination.PROFILES["quick"])
    p.update({"seeds": 2, "baseline_seeds": 1, "drills": ["academy_1_vs_1", "academy_2_vs_1"], "drill_modes": {},
              "n_envs": 16, "curve_points": 5, "eval_episodes": 20,
              "timesteps": {"academy_1_vs_1": 8000, "academy_2_vs_1": 8000}})
    p["layered"] = [{**p["layered"][0], "drills": ["academy_2_vs_1"], "seeds": 2, "rounds": 1, "frames": 4000,
                     "n_envs": 16, "eval_episodes": 20}]
    return p


def test_tiny_profile_end_to_end_writes_figures_tables_and_report(tmp_path):
    profile = _tiny_profile()
    runs = coordination.runs(profile)
    # drills x modes x seeds + (random, bots) per drill + the option team's seeds
    assert len(runs) == 2 * 4 * 2 + 2 * 2 + 2
    results = run_sweep(coordination.run_one, runs, tmp_path, backend="serial", progress=False)
    summary = coordination.summarize(results, profile, tmp_path)
    json.dumps(summary, allow_nan=False)
    for name in summary["figures"] + summary["csv"]:
        assert (tmp_path / name).stat().st_size > 0
    assert {(g["drill"], g["mode"]) for g in summary["groups"]} == {
        (d, m) for d in profile["drills"] for m in profile["modes"]}
    assert set(summary["baselines"]["academy_2_vs_1"]) == {"random", "bots"}
    assert {v["claim"] for v in summary["verdicts"]} == {"most_stable", "slowest_to_stabilize",
                                                         "most_variable_eval", "largest_drop"}
    text = coordination.report_section(summary)
    assert "0.655 ± 0.486" in text and "Learner `q`, observation `tabular`" in text
    assert text.count("**holds**") + text.count("**does not hold**") + text.count("**undetermined**") == 4
    assert "gave identical evaluation returns" in text  # 1v1: every mode the same single agent
    rows = (tmp_path / "coordination_metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 4
    assert [r["drill"] for r in summary["layered"]] == ["academy_2_vs_1"]
    assert summary["layered"][0]["seeds"] == 2 and "A layered tabular team against the bots" in text


def test_profiles_fit_the_contract():
    assert {"quick", "default", "full"} <= set(coordination.PROFILES)
    assert coordination.PROFILES["quick"]["ppo"] is None and coordination.PROFILES["default"]["ppo"] is None
    assert coordination.PROFILES["default"]["seeds"] >= 5
    learners = {r.config["learner"] for r in coordination.runs(coordination.PROFILES["full"])}
    assert "ppo" in learners and "ppo" not in {r.config["learner"]
                                               for r in coordination.runs(coordination.PROFILES["default"])}


@pytest.mark.skipif(importlib.util.find_spec("hila.coordination.ppo") is None
                    or importlib.util.find_spec("stable_baselines3") is None,
                    reason="the PPO learner needs hila.coordination.ppo and the [deep] extra")
@pytest.mark.slow
def test_ppo_run_returns_the_shared_record():
    r = run_trial({"drill": "academy_1_vs_1", "mode": "concurrent", "learner": "ppo", "obs": "simple",
                   "timesteps": 2048, "n_envs": 4, "curve_points": 4, "eval_episodes": 10,
                   "ppo_kwargs": {}}, 0)
    assert set(RECORD_KEYS) <= set(r) and len(r["eval_returns"]) == 10 and r["learner"] == "ppo"


# --- episode rules: the paper's and GRF's academy rule ------------------------------------------


def test_rules_are_checked():
    with pytest.raises(ValueError, match="must be one of"):
        run_trial({**TINY, "drill": "academy_1_vs_1", "mode": "concurrent", "rules": "grf"}, 0)


@pytest.mark.parametrize("rules", ["academy", "academy_soft"])
def test_the_rules_reach_every_env_of_a_run(monkeypatch, rules):
    import soccer2d
    from paper_repro.coordination_trial import RULES
    calls = []
    real = soccer2d.make_vec

    def spy(*args, **kwargs):
        calls.append({k: kwargs.get(k) for k in ("academy_rule", "tackle_prob", "sliding_prob", "catch_prob")})
        return real(*args, **kwargs)

    want = {"academy_rule": None, "tackle_prob": None, "sliding_prob": None, "catch_prob": None, **RULES[rules]}
    monkeypatch.setattr(soccer2d, "make_vec", spy)
    for mode in ("concurrent", "independent_with_bots"):
        calls.clear()
        r = run_trial({**TINY, "drill": "academy_3_vs_1", "mode": mode, "rules": rules}, 1)
        assert r["rules"] == rules
        # training env(s), the evaluation and, for independent agents, the partial evaluations
        assert len(calls) >= (1 + 3 + 2 if mode == "independent_with_bots" else 2)
        assert all(c == want for c in calls), calls
    calls.clear()
    run_trial({**TINY, "drill": "academy_1_vs_1", "mode": "concurrent"}, 1)
    assert calls and not any(c["academy_rule"] or c["tackle_prob"] for c in calls)  # paper's rules by default


def test_academy_rule_only_cuts_episodes_short():
    # Same env seeds, same bots: an episode plays out identically until its first change of
    # possession, where the academy rule ends it with 0; so each return is the paper's or 0.
    base = {"mode": "baseline", "learner": "bots", "obs": "tabular", "eval_episodes": 200,
            "eval_seed": 1_000_000, "drill": "academy_1_vs_1"}
    paper = np.array(run_trial(base, 0)["eval_returns"])
    academy = np.array(run_trial({**base, "rules": "academy"}, 0)["eval_returns"])
    assert np.all((academy == paper) | (academy == 0.0))
    assert (academy != paper).sum() > 0  # the rule did end some episodes early


def test_rules_table_pools_seeds_and_pairs_the_rules():
    from paper_repro.coordination_rules import render_rules, rules_table
    q = {"drill": "academy_2_vs_1", "mode": "concurrent", "learner": "q", "obs": "tabular"}
    rnd = {"drill": "academy_2_vs_1", "mode": "baseline", "learner": "random", "obs": "tabular"}
    pairs = [(q, {"eval_returns": [1.0, -1.0, 0.0, -1.0]}), (q, {"eval_returns": [-1.0, -1.0]}),
             ({**q, "rules": "academy"}, {"eval_returns": [0.0, 1.0]}),
             ({**q, "mode": "centralized"}, {"eval_returns": [1.0]}),      # mode not compared
             (rnd, {"eval_returns": [-1.0]})]                               # no academy twin
    rows = rules_table(pairs, ["concurrent"])
    assert [(x["team"], x["rules"]) for x in rows] == [("q concurrent", "paper"), ("q concurrent", "academy")]
    p, a = rows
    assert (p["seeds"], p["episodes"], p["won"], p["lost"]) == (2, 6, 1 / 6, 4 / 6)
    assert p["mean"] == pytest.approx(-3 / 6) and (a["mean"], a["won"], a["lost"]) == (0.5, 0.5, 0.0)
    text = render_rules(rows)
    assert text.count("| academy_2_vs_1 | q concurrent |") == 2 and "academy rule" in text
    assert render_rules([]) == ""


def test_tiny_profile_with_the_sensitivity_runs(tmp_path):
    profile = _tiny_profile()
    profile.update({"drills": ["academy_1_vs_1"],
                    "sensitivity": {"rules": ["academy", "academy_soft"], "modes": ["concurrent"]}})
    runs = coordination.runs(profile)
    for rules in ("academy", "academy_soft"):
        variant = [r for r in runs if r.config.get("rules") == rules]
        assert len(variant) == 2 + 1 + 1  # concurrent x 2 seeds, random x 1 seed, bots
    results = run_sweep(coordination.run_one, runs, tmp_path, backend="serial", progress=False)
    summary = coordination.summarize(results, profile, tmp_path)
    json.dumps(summary, allow_nan=False)
    # the main groups hold the paper's rules only; the rules table both
    assert all(g["n_seeds"] == 2 for g in summary["groups"])
    assert [(x["team"], x["rules"]) for x in summary["rules"]] == [
        (t, r) for t in ("q concurrent", "random", "bots") for r in ("paper", "academy", "academy_soft")]
    text = coordination.report_section(summary)
    assert "other episode rules (sensitivity)" in text and "softer contests" in text
