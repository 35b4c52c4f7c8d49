"""paper_repro.goalie: HILA's goaltending learning (section 4.1 steps (1)-(5), Fig. 3)."""

import csv

import numpy as np
import pytest


import soccer2d
from paper_repro import goalie
from paper_repro.goalie_trial import (
    SHOT_MARGIN,
    apply_habits,
    curriculum_schedule,
    goalie_reward,
    habit_targets,
    observed_shots,
    run_stream,
)
from paper_repro.runner import run_sweep
from soccer2d import goalkeeping as gk
from soccer2d.controls import Controls

W = 7.32 / 2          # half goal width
GX = 105.0 / 2        # the goalie's goal line


def _drill(B, n_forwards=1, **kw):
    env = soccer2d.make_vec("goalie_drill", B, seed=0, n_forwards=n_forwards,
                            action_mode="controls", obs="raw",
                            controlled=tuple(range(n_forwards + 1)), **kw)
    env.reset()
    return env


# ----------------------------------------------------------------------------- step (4)

def test_reward_of_each_outcome():
    # catch -> +1, goal -> -1, neither (a miss, ball out, time limit) -> 0
    np.testing.assert_array_equal(goalie_reward([True, False, False], [-1, 0, -1]), [1.0, -1.0, 0.0])


def test_reward_matches_the_drill_reward_every_step():
    env = soccer2d.make_vec("goalie_drill", 32, seed=3, action_mode="controls", obs="raw")
    env.reset()
    keeper = env.controlled
    seen = set()
    for _ in range(300):
        c = gk.strategy_controls(env.state, env.geo, keeper, np.full((32, 1), gk.BISECTOR), react=True)
        _, r, _, _, info = env.step(c)
        R = goalie_reward(info["caught"], info["goal"])
        np.testing.assert_array_equal(R, r[:, 0])
        seen |= set(R.tolist())
    assert {1.0, -1.0} <= seen                  # both outcomes occurred, so the check bites


# ----------------------------------------------------------------------------- curriculum

def test_curriculum_schedule():
    assert curriculum_schedule(1000, [1, 2]) == [(1, 500), (2, 500)]
    assert curriculum_schedule(1001, [1, 2]) == [(1, 500), (2, 501)]
    assert curriculum_schedule(7, [1, 2, 3]) == [(1, 2), (2, 2), (3, 3)]
    assert curriculum_schedule(5, [2]) == [(2, 5)]
    for bad in ([], [0, 1], [1, 6], [1.0]):
        with pytest.raises(ValueError, match="curriculum"):
            curriculum_schedule(10, bad)
    with pytest.raises(ValueError, match="n_cycles"):
        curriculum_schedule(1, [1, 2])


def _cfg(**kw):
    p = goalie.PROFILES["quick"]
    cfg = {k: p[k] for k in goalie._RUN_KEYS}
    cfg.update(n_cycles=200, policy="learned")
    cfg.update(kw)
    return cfg


def test_stream_follows_the_curriculum_and_is_deterministic():
    cfg = _cfg(n_cycles=300, curriculum=[1, 2, 3])
    a = run_stream(cfg, 7)
    assert a["n_forwards"] == [1] * 100 + [2] * 100 + [3] * 100
    assert len(a["R"]) == len(a["strategy"]) == 300
    assert set(a["R"]) <= {-1, 0, 1}
    assert set(a["strategy"]) <= {0, 1, 2, 3}
    p = np.array(a["probs"])
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    assert not np.allclose(p, 0.25)             # the automaton was updated
    assert run_stream(cfg, 7) == a              # same seed, same bytes
    assert run_stream(cfg, 8) != a


def test_fixed_and_random_policies_choose_as_told():
    fixed = run_stream(_cfg(policy="narrow"), 0)
    assert set(fixed["strategy"]) == {gk.NARROW} and fixed["probs"] is None
    rnd = np.bincount(run_stream(_cfg(policy="random"), 0)["strategy"], minlength=4)
    assert (rnd > 25).all()                     # about 50 each of 200


# ----------------------------------------------------------------------------- strategies

def test_each_strategy_reaches_its_target():
    # Hand-made position: the forward stands still on the ball at (35.5, 8); one env per strategy.
    env = _drill(4)
    s = env.state
    s.pos[:, 0], s.vel[:, 0] = (35.0, 8.0), 0.0
    s.ball_pos[:], s.ball_vel[:] = (35.5, 8.0), 0.0
    strategy = np.arange(4)[:, None]
    py = np.full((4, 1), -2.0)                   # PREDICT: the shooter is expected to aim at y = -2
    for _ in range(60):
        c = Controls.idle(4, 2)
        c.overwrite(slice(1, 2), gk.strategy_controls(s, env.geo, np.array([1]), strategy, py))
        _, _, _, _, info = env.step(c)
        assert not info["done"].any()
    np.testing.assert_allclose(s.ball_pos, [[35.5, 8.0]] * 4)
    b = np.array([35.5, 8.0])
    # LINE: (goal line - 0.25, clip(ball y, -w, w)) = (52.25, 3.66)
    line = np.array([GX - 0.25, W])
    # BISECTOR: q on the goal line with q_y = w (d1 - d2) / (d1 + d2), d1, d2 to the posts;
    # 1.5 m from q towards the ball.
    d1, d2 = np.hypot(*(b - (GX, -W))), np.hypot(*(b - (GX, W)))
    q = np.array([GX, W * (d1 - d2) / (d1 + d2)])
    u = (b - q) / np.hypot(*(b - q))
    bis = q + 1.5 * u
    # NARROW: the same bisector, r = 1.5 + 4.5 (35 - |b q|) / 25 for |b q| in [10, 35].
    narrow = q + (1.5 + 4.5 * (35.0 - np.hypot(*(b - q))) / 25.0) * u
    # PREDICT: 1.5 m from (goal line, -2) towards the ball.
    c0 = np.array([GX, -2.0])
    pred = c0 + 1.5 * (b - c0) / np.hypot(*(b - c0))
    expect = np.array([line, bis, narrow, pred])
    np.testing.assert_allclose(gk.strategy_targets(s, env.geo, np.array([1]), strategy, py)[:, 0],
                               expect, atol=1e-9)
    np.testing.assert_allclose(s.pos[:, 1], expect, atol=0.05)
    assert np.hypot(*(expect[2] - expect[1])) > 2.5      # the four are different places


# ----------------------------------------------------------------------------- habits

def test_habits_reaim_only_shots():
    env = _drill(3)
    s = env.state
    s.pos[:, 0] = (35.0, 0.0)
    s.ball_pos[:] = (35.5, 0.0)
    s.ball_owner[:] = 0
    c = Controls.idle(3, 2)
    c.kick[0, 0], c.kick_vel[0, 0] = True, (30.0, 0.0)      # a shot at the goal centre
    c.kick[1, 0], c.kick_vel[1, 0] = True, (0.0, 20.0)      # a kick sideways: no shot
    target = habit_targets(np.array([1]), W)                # right side: y = w - 1 = 2.66
    np.testing.assert_allclose(target, [W - 1.0])
    rng = np.random.default_rng(0)
    before = c.kick_vel.copy()
    assert apply_habits(c, s, np.array([0]), GX, W, target, 0.0, rng).tolist() == [False] * 3
    np.testing.assert_array_equal(c.kick_vel, before)
    assert apply_habits(c, s, np.array([0]), GX, W, target, 1.0, rng).tolist() == [True, False, False]
    d = np.array([GX - 35.5, W - 1.0])
    np.testing.assert_allclose(c.kick_vel[0, 0], 30.0 * d / np.hypot(*d))   # same speed, new aim
    np.testing.assert_array_equal(c.kick_vel[1:], before[1:])


def test_goalie_observes_shots_that_left_a_forward():
    env = _drill(4)
    s = env.state
    s.ball_owner[:], s.last_touch[:] = -1, 0
    s.ball_pos[:] = (40.0, 0.0)
    s.ball_vel[:] = [(25.0, 2.0), (25.0, 10.0), (25.0, 2.0), (25.0, 8.0)]
    prev_owner = np.array([0, 0, -1, 0])
    rows, shooter, y = observed_shots(s, prev_owner, 1, GX, W, np.zeros(4, dtype=bool))
    # env 0: crossing 0 + 2 * 12.5 / 25 = 1.0; env 1: 5.0 is wide (> w + 1); env 2: nobody
    # shot; env 3: 4.0 is within the margin and counts at the post (3.66).
    assert 4.0 <= W + SHOT_MARGIN
    assert rows.tolist() == [0, 3] and shooter.tolist() == [0, 0]
    np.testing.assert_allclose(y, [1.0, W])
    rows, _, _ = observed_shots(s, prev_owner, 1, GX, W, np.array([True, False, False, True]))
    assert rows.size == 0


def test_goalie_learns_each_forwards_habit():
    r = run_stream(_cfg(policy="predict", habit_strength=1.0, n_cycles=200), 2)
    counts = np.array(r["habit_counts"])           # (2 forwards, 3 thirds)
    sides = np.array(r["habit_sides"])
    assert counts[0].sum() > 50 and counts[1].sum() > 20
    np.testing.assert_array_equal(counts.argmax(axis=1), np.where(sides > 0, 2, 0))


# ----------------------------------------------------------------------------- the sweep

def test_runs_cover_policies_times_seeds():
    p = goalie.PROFILES["quick"]
    rs = goalie.runs(p)
    assert len(rs) == len(p["policies"]) * p["seeds"] and p["seeds"] >= 10
    assert len({r.key for r in rs}) == len(rs)
    assert [r.config["policy"] for r in rs[:: p["seeds"]]] == p["policies"]
    assert set(p["policies"]) == {"learned", "random", "line", "bisector", "narrow", "predict"}


def test_end_to_end_figure_and_learned_beats_random(tmp_path):
    profile = dict(goalie.PROFILES["quick"], seeds=8, n_cycles=600, final_blocks=2,
                   policies=["learned", "random", "line"])
    rs = goalie.runs(profile)
    results = run_sweep(goalie.run_one, rs, tmp_path, backend="serial", progress=False)
    summary = goalie.summarize(results, profile, tmp_path)
    png = (tmp_path / "goalie_saves.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    with open(tmp_path / "goalie_saves.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * 6
    assert {r["policy"] for r in rows} == {"learned", "random", "line"}
    assert [r["n_forwards"] for r in rows[:6]] == ["1"] * 3 + ["2"] * 3
    learned = [float(r["median"]) for r in rows if r["policy"] == "learned"]
    assert learned == [float(v) for v in np.median([r["saves"] for r in results[:8]], axis=0)]
    rates = summary["rates"]
    assert rates["learned"]["final_save_rate_median"] > rates["random"]["final_save_rate_median"]
    assert rates["random"]["final_save_rate_median"] > rates["line"]["final_save_rate_median"]
    assert summary["learned_vs_random"]["seeds_learned_better"] >= 6
    assert summary["curriculum_switch_cycles"] == [300]
    tau = summary["trend"]["learned"]
    assert -1.0 <= tau["kendall_tau"] <= 1.0 and 0.0 <= tau["p_value"] <= 1.0
    text = goalie.report_section(summary)
    assert "Kendall tau" in text and "increasing with the learning time" in text
