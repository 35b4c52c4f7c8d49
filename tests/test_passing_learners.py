"""Passing with learners whose step depends on the reward's size (issue 12, item 4).

The new learner options of :mod:`paper_repro.passing` (``automaton_lrp``: L_R-P,
``softmax_pg``: softmax REINFORCE) end to end on tiny configs; the effective reward
``r_i = W_i R`` reaching each learner's step; bad names; determinism; and the bootstrap
comparison HILA - equal on hand-made numbers. No test here asserts a learning result.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from hila.cycle import HilaCycle
from hila.learners import LearningAutomaton, SoftmaxPolicyGradient
from hila.selection import softmax
from paper_repro import __main__ as cli
from paper_repro import passing
from paper_repro.passing_env import PassingDrillTeam

NEW = ("automaton_lrp", "softmax_pg")


def tiny(learner: str, method: str = "hila", **over) -> dict:
    """A run config of the ``learners`` profile, 20 cycles in blocks of 10."""
    p = passing.PROFILES["learners"]
    return {k: p[k] for k in passing._RUN_KEYS if k != "method"} | {
        "method": method, "learner": learner, "n_cycles": 20, "block": 10} | over


@pytest.mark.parametrize("learner", NEW)
def test_each_new_learner_runs_a_tiny_config_end_to_end(learner):
    config = tiny(learner)
    result = json.loads(json.dumps(passing.run_one(config, 0)))            # as on disk
    assert passing.RESULT_SCHEMA.problem(result, config) is None
    assert (result["learner"], result["method"], result["seed"]) == (learner, "hila", 0)
    assert sum(sum(v) for v in result["outcomes"].values()) == 20      # one outcome a cycle
    env = PassingDrillTeam()
    agents = passing._agents(env, config, np.random.default_rng(0))
    for ag in agents:
        if learner == "softmax_pg":
            assert isinstance(ag.f, SoftmaxPolicyGradient) and ag.f.baseline_rate is None
            assert ag.f.alpha == config["pg_alpha"]
        else:
            assert isinstance(ag.f, LearningAutomaton) and ag.f.scheme == "L_R-P"
            assert (ag.f.alpha, ag.f.penalty_rate) == (config["reward_rate"],
                                                       config["penalty_rate"])


@pytest.mark.parametrize("learner", ("automaton", "automaton_lrp", "softmax_pg"))
def test_the_step_of_each_learner_is_its_rule_on_r_i_equal_W_i_R(learner):
    """Every learning step of a short run, checked against the rule written out by hand.

    Before a decision agent i's row is ``p`` (automata) or ``theta`` (PG); after it, with
    ``r = W_i R`` (R = +1, failure_reward = -1 or 0) and ``a`` the action taken:
    L_R-I / L_R-P reward (r > 0): ``p'_a = p_a + reward_rate r (1 - p_a)``; L_R-P penalty
    (r < 0): ``p'_a = (1 - penalty_rate |r|) p_a``; L_R-I penalty: unchanged; PG:
    ``theta' = theta + pg_alpha r (e_a - softmax(theta))``; r = 0: unchanged.
    """
    config = tiny(learner, n_cycles=30)
    env = PassingDrillTeam(failure_reward=config["failure_reward"])
    rng = np.random.default_rng(1)
    agents = passing._agents(env, config, rng)
    tables = [ag.f.theta if learner == "softmax_pg" else ag.f.probs for ag in agents]
    before, seen = [], {"pos": 0, "neg": 0}

    def watch(step, name, payload):
        if name == "choose_actions":
            before[:] = [t.copy() for t in tables]
        elif name == "learn":
            for i, (s, a, r) in enumerate(zip(payload["S"], payload["actions"], payload["r"])):
                old, new = before[i][s], tables[i][s]
                key = "pos" if r > 0 else "neg" if r < 0 else "zero"
                seen[key] = seen.get(key, 0) + 1
                if learner == "softmax_pg":
                    grad = -softmax(old)
                    grad[a] += 1.0
                    want = old + config["pg_alpha"] * r * grad
                    np.testing.assert_allclose(new, want, rtol=0, atol=1e-12)
                elif r > 0:
                    want = old[a] + config["reward_rate"] * r * (1.0 - old[a])
                    assert abs(new[a] - want) < 1e-12
                elif r < 0 and learner == "automaton_lrp":
                    assert abs(new[a] - (1.0 - config["penalty_rate"] * -r) * old[a]) < 1e-12
                else:
                    np.testing.assert_allclose(new, old, rtol=0, atol=1e-15)

    driver = HilaCycle(env, agents, eta=config["eta"], eta_prime=config["eta_prime"],
                       n_levels=config["n_levels"], weighting="hila", gamma=config["gamma"],
                       max_steps=config["max_decisions"], observer=watch)
    W_at_R = []
    for _ in range(config["n_cycles"]):
        rec = driver.run_cycle(rng)
        W_at_R += [(W, R, r) for W, R, r in zip(rec.W, rec.R, rec.r) if R != 0.0]
    assert seen["pos"] and seen["neg"]          # this seed's 30 cycles hold both signs
    for W, R, r in W_at_R:
        assert R in (1.0, config["failure_reward"])
        np.testing.assert_array_equal(r, W * R)                           # r_i = W_i R


def test_lri_has_no_penalty_step_so_the_failure_reward_changes_nothing():
    """L_R-I leaves p unchanged for r <= 0, and nothing else of a run reads R."""
    a = passing.run_one(tiny("automaton", failure_reward=-1.0), 2)
    b = passing.run_one(tiny("automaton", failure_reward=0.0), 2)
    assert a == b


@pytest.mark.parametrize("learner", NEW)
def test_same_seed_same_result(learner):
    for method in ("hila", "equal"):
        config = tiny(learner, method)
        a, b = passing.run_one(config, 4), passing.run_one(config, 4)
        assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_bad_learner_names_raise_value_error_naming_the_allowed_ones():
    allowed = r"\('automaton', 'automaton_lrp', 'softmax_pg', 'q'\)"
    with pytest.raises(ValueError, match=f"learner must be one of {allowed}, got 'lrp'"):
        passing.run_one(tiny("lrp"), 0)
    with pytest.raises(ValueError, match=allowed):
        passing.run_one(tiny(None, method="bots"), 0)
    prof = passing.PROFILES["learners"]
    with pytest.raises(ValueError, match=f"{allowed}, got 'reinforce'"):
        passing.runs({**prof, "learners": ["automaton", "reinforce"]})
    for bad in ("automaton", [], None):                    # a string, empty, not a list
        with pytest.raises(ValueError, match="learners must be a non-empty list"):
            passing.profile_learners({"learners": bad} if bad is not None
                                     else {"learners": 3})
    with pytest.raises(ValueError, match="must not repeat"):
        passing.profile_learners({"learners": ["softmax_pg", "softmax_pg"]})
    # L_R-P without a penalty step would silently be L_R-I
    with pytest.raises(ValueError, match="failure_reward < 0"):
        passing.run_one(tiny("automaton_lrp", failure_reward=0.0), 0)
    with pytest.raises(ValueError, match=r"penalty_rate in \(0, 1\]"):
        passing.runs({**prof, "penalty_rate": 0.0})
    for bad in (0.5, -1.5, float("nan"), True, "-1"):
        with pytest.raises(ValueError, match=r"failure_reward must be a number in \[-1, 0\]"):
            PassingDrillTeam(failure_reward=bad)


def test_the_learners_profile_runs_hila_and_equal_per_family_with_ten_seeds():
    prof = passing.PROFILES["learners"]
    rs = passing.runs(prof)
    cells = {}
    for r in rs:
        cells.setdefault((r.config["learner"], r.config["method"]), []).append(r.seed)
    assert set(cells) == {(lr, m) for lr in ("automaton", "automaton_lrp", "softmax_pg")
                          for m in ("hila", "equal")}
    assert all(sorted(s) == list(range(prof["seeds"])) for s in cells.values())
    assert prof["seeds"] >= 10 and prof["failure_reward"] < 0
    # the bots learn nothing: one line for all learners
    both = passing.runs({**prof, "methods": ["hila", "bots"], "seeds": 1})
    assert [(r.config["learner"], r.config["method"]) for r in both] == [
        ("automaton", "hila"), ("automaton", "bots"), ("automaton_lrp", "hila"),
        ("softmax_pg", "hila")]


# --- the comparison: a percentile bootstrap over seeds --------------------------------------

def test_compare_to_equal_on_constant_seeds_is_exact():
    """Every resample of n equal numbers has that mean: each CI is the point itself."""
    rng = np.random.default_rng(0)
    c = passing.compare_to_equal([0.5] * 4, [0.25] * 4, rng, n_resamples=200)
    assert c["n_seeds"] == 4
    assert c["hila"] == {"mean": 0.5, "ci": [0.5, 0.5]}
    assert c["equal"] == {"mean": 0.25, "ci": [0.25, 0.25]}
    assert c["diff"] == {"mean": 0.25, "ci": [0.25, 0.25]}
    assert c["verdict"] == "HILA better"
    assert passing.compare_to_equal([0.2] * 3, [0.3] * 3, rng)["verdict"] == "equal better"


def test_compare_to_equal_on_two_seeds_by_hand():
    """Differences (0, 1): a resample's mean is 0, 0.5 or 1 with probability 1/4, 1/2, 1/4.

    So the 2.5% quantile of 10000 resample means is 0 (a quarter of them are 0) and the
    97.5% quantile is 1: CI [0, 1], which covers 0, and the mean is 0.5.
    """
    c = passing.compare_to_equal([0.6, 0.9], [0.6, -0.1], np.random.default_rng(3))
    assert c["diff"] == {"mean": 0.5, "ci": [0.0, 1.0]}
    assert c["verdict"] == "cannot be told apart"
    assert c["equal"]["ci"] == [-0.1, 0.6] and c["hila"]["ci"] == [0.6, 0.9]


def test_verdict_bounds_and_bad_input():
    assert passing.verdict((0.0, 0.2)) == "cannot be told apart"      # 0 is covered
    assert passing.verdict((-0.2, 0.0)) == "cannot be told apart"
    assert passing.verdict((1e-9, 0.2)) == "HILA better"
    assert passing.verdict((-0.2, -1e-9)) == "equal better"
    with pytest.raises(ValueError, match="low <= high"):
        passing.verdict((0.2, 0.1))
    with pytest.raises(ValueError, match="same length"):
        passing.compare_to_equal([0.1, 0.2], [0.1], np.random.default_rng(0))
    with pytest.raises(ValueError, match="finite"):
        passing.compare_to_equal([0.1, np.nan], [0.1, 0.2], np.random.default_rng(0))
    with pytest.raises(TypeError, match="Generator"):
        passing.compare_to_equal([0.1], [0.2], 0)


def test_families_pair_the_lines_by_seed_and_resample_seeds_only():
    """Hand-made results: seeds out of order, one seed run by hila only (left out)."""
    def res(method, seed, final):
        return {"method": method, "learner": "softmax_pg", "seed": seed,
                "success": [0.0, 0.3, final]}

    results = [res("hila", 1, 0.7), res("hila", 0, 0.5), res("hila", 2, 0.9),
               res("equal", 0, 0.5), res("equal", 1, 0.6)]
    fam = passing._families(results)
    assert list(fam) == ["softmax_pg"]
    f = fam["softmax_pg"]
    assert f["seeds"] == [0, 1] and f["n_seeds"] == 2
    # final blocks: hila (0.5, 0.7), equal (0.5, 0.6); differences (0.0, 0.1)
    assert f["hila"]["mean"] == pytest.approx(0.6) and f["equal"]["mean"] == pytest.approx(0.55)
    assert f["diff"]["mean"] == pytest.approx(0.05)
    assert f["diff"]["ci"] == pytest.approx([0.0, 0.1])   # as the two-seed case by hand
    assert f["verdict"] == "cannot be told apart"


def test_the_entry_point_runs_a_profile_and_the_report_shows_the_table(tmp_path, monkeypatch,
                                                                       capsys):
    small = {**passing.PROFILES["learners"], "n_cycles": 10, "block": 5, "seeds": 2,
             "learners": ["automaton_lrp", "softmax_pg"]}
    monkeypatch.setitem(passing.PROFILES, "learners", small)
    code = cli.main(["passing", "--profile", "learners", "--out", str(tmp_path), "--backend",
                     "serial", "--no-progress"])
    assert code == 0
    text = (tmp_path / "report-passing-learners.md").read_text()
    assert "python -m paper_repro passing --profile learners" in text
    assert "| L_R-P (`automaton_lrp`) | 2 |" in text and "| softmax PG (`softmax_pg`) | 2 |" in text
    summary = json.loads((tmp_path / "summary-passing-learners.json").read_text())
    fams = summary["summaries"]["passing"]["summary"]["families"]
    assert set(fams) == {"automaton_lrp", "softmax_pg"}
    assert all(f["verdict"] in passing.VERDICTS for f in fams.values())
    assert (tmp_path / "passing_learners.csv").read_text().count("\n") == 3
    assert len(list((tmp_path / "runs" / "passing").glob("*.json"))) == 8
    with pytest.raises(SystemExit) as e:
        cli.main(["passing", "--profile", "nope"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--profile must be one of" in err and "learners" in err
    with pytest.raises(SystemExit):          # an experiment's own profile needs that experiment
        cli.main(["all", "--profile", "learners"])
