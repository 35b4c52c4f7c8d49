"""``python -m paper_repro coordination --profile paper``: the paper's budgets, modes, seeds and PPO setup.

Nothing here trains to the budgets (that is the lead's run); the profile's definition is
checked against the paper's numbers, and its runs' configurations against what
:func:`hila.coordination.ppo.train_ppo` builds from them.
"""

from __future__ import annotations

import numpy as np
import pytest

import torch
from hila.coordination import MODES
from hila.coordination.ppo_config import FAST_NUM_ENVS, FAST_PPO, PAPER_CONSTANTS
from hila.coordination.ppo_net import Ppo2MlpExtractor
from hila.coordination.ppo_team import build_ppo_team
from paper_repro import coordination
from paper_repro import __main__ as cli
from paper_repro.coordination_paper import PAPER_TRAINING_TIMESTEPS

PAPER = coordination.PROFILES["paper"]


def _ppo_runs():
    return [r for r in coordination.runs(PAPER) if r.config["learner"] == "ppo"]


def test_the_budgets_are_the_papers():
    budgets = PAPER["ppo"]["timesteps"]
    # 2 v 1 and 3 v 1: the Appendix captions (Figs. 3-6: 2M; Figs. 7-11: 250K)
    assert budgets["academy_2_vs_1"] == PAPER_TRAINING_TIMESTEPS["academy_2_vs_1"] == 2_000_000
    assert budgets["academy_3_vs_1"] == PAPER_TRAINING_TIMESTEPS["academy_3_vs_1"] == 250_000
    # 1 v 1: the 250k, which covers the 200K of the paper's Fig. 2 caption
    assert budgets["academy_1_vs_1"] == 250_000 >= PAPER_TRAINING_TIMESTEPS["academy_1_vs_1"]
    for run in _ppo_runs():
        assert run.config["timesteps"] == budgets[run.config["drill"]]


def test_five_seeds_every_mode_200_evaluation_episodes():
    runs = _ppo_runs()
    cells = {(r.config["drill"], r.config["mode"]) for r in runs}
    # 1 v 1: one attacker, every mode is the same single agent; 2 v 1 and 3 v 1: all four
    assert cells == {("academy_1_vs_1", "concurrent")} | {(d, m) for d in ("academy_2_vs_1", "academy_3_vs_1")
                                                          for m in MODES}
    for cell in cells:
        assert sorted(r.seed for r in runs if (r.config["drill"], r.config["mode"]) == cell) == [0, 1, 2, 3, 4]
    assert len(runs) == 5 * 9
    assert {r.config["eval_episodes"] for r in runs} == {200}
    assert {r.config["obs"] for r in runs} == {"simple"}
    assert all(r.config["partial"] for r in runs)          # Tables 3, 4 for the 3 v 1 independents
    # no tabular runs, but both baselines on every drill
    others = [r.config for r in coordination.runs(PAPER) if r.config["learner"] != "ppo"]
    assert {(c["drill"], c["learner"]) for c in others} == {(d, b) for d in coordination.DRILLS
                                                            for b in ("random", "bots")}


def test_the_profile_trains_with_the_papers_constants_and_the_fast_setup():
    """The models a paper-profile run builds carry Table 1, GRF's 4 epochs and clip norm, and
    the throughput setup: 128 envs, rollouts of 32 steps, 2 minibatches, ppo2's shared mlp."""
    torch.set_num_threads(1)
    config = next(r.config for r in _ppo_runs() if r.config["drill"] == "academy_2_vs_1"
                  and r.config["mode"] == "concurrent")
    assert config["n_envs"] == FAST_NUM_ENVS == 128 and config["ppo_kwargs"] == FAST_PPO
    team = build_ppo_team("concurrent", "academy_2_vs_1", seed=np.random.SeedSequence(0),
                          n_envs=config["n_envs"], ppo_kwargs=config["ppo_kwargs"])
    assert PAPER_CONSTANTS == {"learning_rate": 8e-5, "ent_coef": 0.01, "gamma": 0.993, "clip_range": 0.27}
    for m in team.models:
        assert (m.learning_rate, m.ent_coef, m.gamma, m.clip_range(1.0)) == (8e-5, 0.01, 0.993, 0.27)
        assert (m.n_epochs, m.max_grad_norm, m.gae_lambda, m.vf_coef, m.clip_range_vf(1.0)) == (4, 0.5, 0.95, 0.5, 0.27)
        assert (m.n_envs, m.n_steps, m.batch_size) == (128, 32, 128 * 32 // 2)
        assert isinstance(m.policy.features_extractor, Ppo2MlpExtractor)


def test_the_cli_takes_the_paper_profile_and_other_experiments_fall_back_to_default():
    assert cli.parse_options(["coordination", "--profile", "paper"]).profile == "paper"
    for name in ("goalie", "passing", "table1"):
        assert "paper" not in cli.load_experiment(name).PROFILES     # they run their default
    with pytest.raises(SystemExit):
        cli.parse_options(["coordination", "--quick", "--profile", "paper"])


def test_quick_and_default_profiles_keep_no_ppo_runs():
    """The paper's budgets stay out of the time-bounded profiles (<= 2 and <= 15 minutes)."""
    for name in ("quick", "default"):
        prof = coordination.PROFILES[name]
        assert prof["ppo"] is None
        assert all(r.config["learner"] != "ppo" for r in coordination.runs(prof))


def _bench():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "benchmarks" / "ppo_throughput.py"
    spec = importlib.util.spec_from_file_location("ppo_throughput", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_wall_time_estimate_by_hand():
    """At 10,000 timesteps/s for every cell and 2 workers, the profile takes 50.5 minutes.

    Frames: 1v1 250k x 5 = 1.25M; 2v1 concurrent, centralized, sharing 3 x 2M x 5 = 30M,
    independent 2 agents x 2M x 5 = 20M; 3v1 3 x 250k x 5 = 3.75M, independent
    3 x 250k x 5 = 3.75M; total 58.75M -> 5875 s; 45 runs x 4 s of evaluation = 180 s;
    (5875 + 180) / 2 / 60 = 50.46 min. The paper's three modes drop parameter sharing:
    58.75M - 10M - 1.25M = 47.5M -> (4750 + 35 x 4) / 120 = 40.75 min.
    """
    bench = _bench()
    cells = ["academy_1_vs_1/concurrent"] + [f"{d}/{m}" for d in ("academy_2_vs_1", "academy_3_vs_1")
                                             for m in MODES]
    rates = {c: {"timesteps_per_s": 10_000.0, "timesteps_per_cpu_s": 10_000.0} for c in cells}
    est = bench.paper_profile_estimate(rates, eval_s=4.0)
    assert est["profile_modes"]["frames"] == 58_750_000 and est["profile_modes"]["runs"] == 45
    assert est["profile_modes"]["minutes_at_cpu_rate"] == 50.5
    assert est["paper_modes"]["frames"] == 47_500_000 and est["paper_modes"]["runs"] == 35
    assert est["paper_modes"]["minutes_at_wall_rate"] == 40.8
    # a rate twice as high halves the training part only
    fast = {c: {k: 2 * v for k, v in r.items()} for c, r in rates.items()}
    assert bench.paper_profile_estimate(fast, eval_s=4.0)["profile_modes"]["minutes_at_cpu_rate"] == \
        round((5875 / 2 + 180) / 120, 1)
    missing = bench.paper_profile_estimate({}, eval_s=0.0)["profile_modes"]
    assert missing["frames"] == 0 and len(missing["missing_rates"]) == 9


def test_the_scoring_setup_times_what_the_scoring_profile_trains():
    from paper_repro.coordination import PROFILES, SCORING_FRAME_SKIP, SCORING_PPO
    bench = _bench()
    desc = bench.describe_setups()["scoring"]
    ppo = PROFILES["scoring"]["ppo"]
    assert desc["env_kwargs"]["frame_skip"] == SCORING_FRAME_SKIP == ppo["frame_skip"]
    assert desc["env_kwargs"]["calibrated"] is True and desc["ppo_kwargs"] == SCORING_PPO
    assert desc["n_envs"] == ppo["n_envs"]
    # whole rollouts: 16 of them, each SCORING_FRAME_SKIP frames a decision
    assert bench.TIMESTEPS["scoring"] == SCORING_FRAME_SKIP * bench.TIMESTEPS["fast"]
