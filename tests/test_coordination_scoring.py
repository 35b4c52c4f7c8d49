"""``coordination --profile scoring``: its runs, the world and frame skip reaching the envs, the floor table."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from paper_repro import coordination
from paper_repro.coordination_floor import render_floor, summarize_floor
from paper_repro.coordination_trial import WORLDS, run_trial


def test_scoring_profile_runs_ppo_and_baselines_in_the_grf_world_with_frame_skip():
    runs = coordination.runs(coordination.PROFILES["scoring"])
    ppo = [r.config for r in runs if r.config["learner"] == "ppo"]
    base = [r.config for r in runs if r.config["mode"] == "baseline"]
    assert ppo and base and len(ppo) + len(base) == len(runs)        # nothing tabular
    assert all(c["world"] == "grf" and c["frame_skip"] == 4 for c in ppo)
    assert all(c["world"] == "grf" and "frame_skip" not in c for c in base)
    assert {c["ppo_kwargs"]["gamma"] for c in ppo} == {0.993 ** 4}
    assert {c["timesteps"] for c in ppo} == {2_000_000}
    assert {(c["drill"], c["mode"]) for c in ppo} >= {("academy_3_vs_1", m) for m in coordination.MODES}


@pytest.mark.parametrize("name", ["quick", "default", "paper"])
def test_other_profiles_name_no_world_or_frame_skip_in_their_ppo_and_baseline_runs(name):
    # their run configs, and so their stored records, are what they were before the keys existed
    for r in coordination.runs(coordination.PROFILES[name]):
        if r.config["learner"] == "ppo" or r.config["mode"] == "baseline":
            assert "world" not in r.config and "frame_skip" not in r.config


def test_a_baselines_world_reaches_its_env(monkeypatch):
    import soccer2d
    calls = []
    real = soccer2d.make_vec

    def spy(*args, **kwargs):
        calls.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(soccer2d, "make_vec", spy)
    cfg = {"drill": "academy_1_vs_1", "mode": "baseline", "learner": "bots", "obs": "tabular",
           "eval_episodes": 5, "eval_seed": 0}
    run_trial({**cfg, "world": "grf"}, 0)
    assert calls and all(all(c.get(k) == v for k, v in WORLDS["grf"].items()) for c in calls)
    calls.clear()
    run_trial(cfg, 0)
    assert calls and not any(c.get("calibrated") for c in calls)
    with pytest.raises(ValueError, match="world"):
        run_trial({**cfg, "world": "mars"}, 0)


def test_the_ppo_team_plays_frame_skip_frames_a_decision():
    from hila.coordination.ppo_team import build_ppo_team
    team = build_ppo_team("concurrent", "academy_2_vs_1", seed=np.random.SeedSequence(0), n_envs=4,
                          ppo_kwargs={"n_steps": 8}, env_kwargs={"frame_skip": 3})
    assert team.train_envs[0].frame_skip == 3
    assert team.rollouts(100) == 2 and team.frames_per_learner(100) == 2 * 8 * 4 * 3
    assert team.eval_env(2, 0).frame_skip == 3


def _pairs(ppo_returns, random_returns, bots_returns, world="grf"):
    pairs = [({"drill": "d", "mode": "baseline", "learner": "random", "world": world}, {"eval_returns": r})
             for r in random_returns]
    pairs.append(({"drill": "d", "mode": "baseline", "learner": "bots", "world": world},
                  {"eval_returns": bots_returns}))
    pairs += [({"drill": "d", "mode": "concurrent", "learner": "ppo", "world": world}, {"eval_returns": r})
              for r in ppo_returns]
    return pairs


def test_floor_rows_by_hand(tmp_path):
    # seeds with constant returns: the nested bootstrap can only draw seed means 1.0 and 0.0
    pairs = _pairs([[1.0, 1.0], [0.0, 0.0]], [[-1.0, 0.0], [0.0, 0.0]], [0.0, 1.0, 0.0, 0.0])
    (row,) = summarize_floor(pairs, tmp_path)
    assert row["random_mean"] == -0.25 and row["bots_mean"] == 0.25 and row["mean"] == 0.5
    assert row["over_random"] == 0.75 and row["over_bots"] == 0.25
    lo, hi = row["over_random_ci"]
    assert 0.25 <= lo <= hi <= 1.25
    assert row["holds"] is False                                     # the CI reaches below 0.5
    assert row["seed_min"] == 0.0 and row["seed_max"] == 1.0 and row["goals"] == 0.5
    with open(tmp_path / "coordination_floor.csv") as f:
        (line,) = list(csv.DictReader(f))
    assert line["floor_holds"] == "False" and line["over_random"] == "0.7500"
    assert "**fails**" in render_floor([row], ["frame skip 4"]) and "- frame skip 4" in render_floor([row], ["frame skip 4"])


def test_floor_holds_when_every_seed_clears_both_bars(tmp_path):
    pairs = _pairs([[1.0, 1.0, 0.0], [1.0, 0.0, 1.0]], [[-1.0, 0.0]], [0.0, 0.0])
    (row,) = summarize_floor(pairs, tmp_path)
    # every resampled mean is one of 0, 1/3, 2/3, 1 plus 0.5 over random: the floor needs all >= 0.5
    assert row["over_random_ci"][0] >= 0.5 or row["holds"] is False
    pairs = _pairs([[1.0, 1.0], [1.0, 1.0]], [[-1.0, 0.0]], [0.0, 0.0])
    (row,) = summarize_floor(pairs, tmp_path)
    assert row["over_random_ci"] == [1.5, 1.5] and row["over_bots_ci"] == [1.0, 1.0] and row["holds"] is True
    assert "| holds |" in render_floor([row])


def test_floor_needs_both_baselines_of_the_same_world(tmp_path):
    pairs = _pairs([[1.0]], [[0.0]], [0.0], world="classic")
    pairs.append(({"drill": "d", "mode": "concurrent", "learner": "ppo", "world": "grf"}, {"eval_returns": [1.0]}))
    with pytest.raises(ValueError, match="baselines of the same drill and world"):
        summarize_floor(pairs, tmp_path)
    assert summarize_floor([], tmp_path) == [] and not (tmp_path / "coordination_floor.csv").exists()
