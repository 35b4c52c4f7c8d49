"""The layered option team (hila.coordination.options) and its report rows (paper_repro.coordination_layered)."""

from __future__ import annotations

import numpy as np
import pytest

import soccer2d
from hila.coordination.options import (
    N_HOLDER_STATES,
    collect,
    evaluate_options,
    holder_state,
    improve_policy,
    option_skills,
    train_option_team,
)
from paper_repro import coordination
from paper_repro.coordination_layered import render_layered, summarize_layered
from paper_repro.coordination_trial import evaluate_bots, run_trial
from soccer2d.observations import N_BALL_DIR, N_POSSESSION, N_PRESSURE, N_X, N_Y, TABULAR_SIZE
from soccer2d.skills import skill_action_names


# --- the rule ---------------------------------------------------------------------------------

def test_improve_policy_by_hand():
    """State 0: option 1 scores 40 of 100 (Q 0.4, sd sqrt(0.4 - 0.16) = 0.490, LCB at z = 3
    0.4 - 3 * 0.049 = 0.253) against the bots' 20 of 100 (0.2): switch. State 1: option 2
    scores 30 of 100 (LCB 0.3 - 3 * 0.0458 = 0.163 < 0.2): keep. State 2: option 1 won all
    10 of its tries, but 10 < min_count: keep."""
    count = np.array([[100, 100, 0], [100, 0, 100], [100, 10, 0]], dtype=float)
    total = np.array([[20, 40, 0], [20, 0, 30], [20, 10, 0]], dtype=float)
    total_sq = total.copy()                 # returns in {0, 1}
    new = improve_policy(total, total_sq, count, np.zeros(3, dtype=np.int64), z=3.0, min_count=50)
    assert new.tolist() == [1, 0, 0]
    # a narrower bound lets state 1 switch too: 0.3 - 2 * 0.0458 = 0.208 > 0.2
    assert improve_policy(total, total_sq, count, np.zeros(3, dtype=np.int64), z=2.0).tolist() == [1, 2, 0]
    # an option that loses (returns -1) never replaces the current one
    lose = improve_policy(np.array([[0.0, -100.0]]), np.array([[0.0, 100.0]]),
                          np.array([[100.0, 100.0]]), np.array([0]))
    assert lose.tolist() == [0]


def test_improve_policy_changes_a_state_only_when_its_bound_beats_the_current_mean():
    rng = np.random.default_rng(5)
    for _ in range(50):
        S, O = 20, 4
        count = rng.integers(0, 200, (S, O)).astype(float)
        p = rng.random((S, O))
        total = rng.binomial(count.astype(int), p).astype(float)
        policy = rng.integers(0, O, S)
        new = improve_policy(total, total, count, policy, z=2.5, min_count=30)
        n = np.maximum(count, 1)
        q = total / n
        lcb = q - 2.5 * np.sqrt(np.maximum(q - q * q, 0) / n)
        for s in np.flatnonzero(new != policy):
            assert count[s, new[s]] >= 30
            assert lcb[s, new[s]] > q[s, policy[s]]
            assert lcb[s, new[s]] == max(lcb[s, o] for o in range(O) if count[s, o] >= 30)


def test_improve_policy_refuses_bad_input():
    z = np.zeros((2, 3))
    with pytest.raises(ValueError, match="one shape"):
        improve_policy(z, np.zeros((2, 2)), z, np.zeros(2, dtype=np.int64))
    with pytest.raises(ValueError, match="policy must be an int array"):
        improve_policy(z, z, z, np.array([0, 3]))
    with pytest.raises(ValueError, match="count must be >= 0"):
        improve_policy(z, z, -np.ones((2, 3)), np.zeros(2, dtype=np.int64))
    with pytest.raises(ValueError, match="z must be"):
        improve_policy(z, z, z, np.zeros(2, dtype=np.int64), z=0)
    with pytest.raises(ValueError, match="min_count"):
        improve_policy(z, z, z, np.zeros(2, dtype=np.int64), min_count=1)


# --- states and options -----------------------------------------------------------------------

def test_holder_state_is_x_y_and_pressure_of_the_tabular_state():
    t = np.arange(TABULAR_SIZE)
    x, y, _poss, press, _bdir = np.unravel_index(t, (N_X, N_Y, N_POSSESSION, N_PRESSURE, N_BALL_DIR))
    np.testing.assert_array_equal(holder_state(t), (x * N_Y + y) * N_PRESSURE + press)
    assert holder_state(t).max() == N_HOLDER_STATES - 1


def test_options_name_the_skills_they_play():
    env = soccer2d.make_vec("academy_3_vs_1", 1, action_mode="skills")
    names, skills = option_skills(2)
    real = skill_action_names(env.roster, 0)
    assert names[0] == "bot" and skills[0] == -1
    for name, k in zip(names[1:], skills[1:]):
        assert real[k] == name or (name.startswith("pass_") and real[k].startswith("pass"))
    assert len(set(skills.tolist())) == len(skills)


# --- playing ----------------------------------------------------------------------------------

def test_the_all_bot_policy_plays_the_bots_episodes():
    policy = np.zeros(N_HOLDER_STATES, dtype=np.int64)
    for drill in ("academy_2_vs_1", "academy_3_vs_1"):
        mine = evaluate_options(drill, policy, episodes=40, seed=123, decision_steps=8)
        np.testing.assert_array_equal(mine, evaluate_bots(drill, 40, 123))


def test_collect_credits_first_visits_of_ended_episodes_and_repeats_with_its_seed():
    def run(seed, explore):
        env = soccer2d.make_vec("academy_3_vs_1", 64, seed=0, obs="tabular", action_mode="skills",
                                bot_skill=True)
        return collect(env, np.zeros(N_HOLDER_STATES, dtype=np.int64), np.random.default_rng(seed),
                       explore=explore, decision_steps=8, steps=600)
    a, b = run(1, 0.3), run(1, 0.3)
    for k in ("total", "total_sq", "count", "returns"):
        np.testing.assert_array_equal(a[k], b[k])
    assert a["returns"].size > 64 and set(np.unique(a["returns"])) <= {-1.0, 0.0, 1.0}
    # each option's count is at most the number of ended episodes (once per episode)
    assert a["count"].max() <= a["returns"].size
    assert np.all(np.abs(a["total"]) <= a["count"]) and np.all(a["total_sq"] <= a["count"])
    assert (a["count"][:, 1:].sum()) > 0                       # explored
    greedy = run(1, 0.0)
    assert greedy["count"][:, 1:].sum() == 0 and greedy["count"][:, 0].sum() > 0


def test_train_option_team_makes_a_coordination_record():
    config = {"drill": "academy_3_vs_1", "mode": "layered", "learner": "options", "obs": "tabular",
              "rounds": 2, "frames": 40_000, "n_envs": 64, "decision_steps": 8, "explore": 0.2,
              "z": 3.0, "min_count": 50, "eval_episodes": 30, "eval_seed": 1_000_000}
    rec = run_trial(config, 3)
    assert coordination.RESULT_SCHEMA.problem(rec, config) is None
    np.testing.assert_array_equal(rec["bots_returns"], evaluate_bots("academy_3_vs_1", 30, 1_000_000))
    assert rec["curve_t"] == [40_000, 80_000] and len(rec["changed"]) == 2
    assert len(rec["policy"]) == N_HOLDER_STATES and rec["options"][0] == "bot"
    again = run_trial(config, 3)
    timing = ("train_seconds", "timesteps_per_s")
    assert {k: v for k, v in rec.items() if k not in timing} == {k: v for k, v in again.items() if k not in timing}
    with pytest.raises(ValueError, match="must be 'layered'"):
        run_trial({**config, "mode": "concurrent"}, 0)
    with pytest.raises(ValueError, match=r"config\['world'\] must be one of"):
        run_trial({**config, "world": "mars"}, 0)
    grf = run_trial({**config, "world": "grf", "rounds": 1}, 3)
    assert grf["world"] == "grf" and grf["bots_returns"] != rec["bots_returns"]
    with pytest.raises(ValueError, match="explore must be a probability"):
        train_option_team("academy_3_vs_1", seed=0, explore=1.5)


# --- the report rows --------------------------------------------------------------------------

def test_layered_summary_pairs_each_seed_with_the_bots(tmp_path):
    bots = np.array([1.0, 0.0, 0.0, 0.0])
    seeds = [np.array([1.0, 1.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0, 0.0])]   # +0.25, +0.5
    pairs = [({"drill": "academy_3_vs_1", "learner": "bots", "mode": "baseline"},
              {"eval_returns": [0.0] * 4})]                                    # not used
    for s, e in enumerate(seeds):
        pairs.append(({"drill": "academy_3_vs_1", "learner": "options", "mode": "layered", "rounds": 2},
                      {"eval_returns": e.tolist(), "bots_returns": bots.tolist(), "changed": [3, 1],
                       "train_seconds": 1.0, "timesteps": 1000}))
    rows = summarize_layered(pairs, tmp_path)
    assert len(rows) == 1
    r = rows[0]
    assert r["seeds"] == 2 and r["diff"] == pytest.approx(0.375)
    assert r["bots_goals"] == 0.25 and r["options_goals"] == pytest.approx(0.625)
    assert 0.0 <= r["ci"][0] <= 0.375 <= r["ci"][1] <= 0.75 and r["verdict"] in ("helps", "cannot be told apart")
    assert r["seed_diff_min"] == 0.25 and r["seed_diff_max"] == 0.5 and r["changed_states"] == 4
    assert (tmp_path / "coordination_layered.csv").read_text().count("\n") == 2
    text = render_layered(rows)
    assert "| default | academy_3_vs_1 | 2 |" in text and "+0.375" in text and r["world"] == "classic"
    with pytest.raises(ValueError, match="same episodes"):
        summarize_layered([pairs[1], ({**pairs[2][0]}, {**pairs[2][1], "bots_returns": [0.0] * 4})], tmp_path)
    assert summarize_layered(pairs[:1], tmp_path) == []


def test_profiles_run_the_option_team_with_its_seeds():
    runs = coordination.runs(coordination.PROFILES["default"])
    lay = [r for r in runs if r.config["learner"] == "options"]
    assert len(lay) == 40 and {r.seed for r in lay} == set(range(10))
    assert {r.config["eval_episodes"] for r in lay} == {1000}
    assert sorted({(r.config["world"], r.config["drill"]) for r in lay}) == [
        ("classic", "academy_1_vs_1"), ("classic", "academy_2_vs_1"), ("classic", "academy_3_vs_1"),
        ("grf", "academy_3_vs_1")]
    with pytest.raises(TypeError, match="list of run sets"):
        coordination.runs({**coordination.PROFILES["quick"], "layered": coordination.PROFILES["quick"]["layered"][0]})
    assert [r for r in coordination.runs(coordination.PROFILES["quick"]) if r.config["learner"] == "options"]
    assert not [r for r in coordination.runs(coordination.PROFILES["paper"]) if r.config["learner"] == "options"]
