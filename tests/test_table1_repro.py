"""Table 1 reproduction (paper_repro/table1*.py): layout, statistics, ablation switches, determinism."""

from __future__ import annotations

import numpy as np
import pytest

import soccer2d
from hila.weights import relevance
from paper_repro import table1
from paper_repro.table1_match import play_batch
from paper_repro.table1_stats import (
    PAPER_ROW,
    bootstrap_ci,
    nested_bootstrap_ci,
    seed_verdict,
    describe_games,
    ten_game_table,
)
from paper_repro.table1_team import (
    N_TEAM,
    PASS,
    SHOOT,
    TeamB,
    TeamKnowledge,
    TeamParams,
    batched_relevance,
)
from soccer2d import kicking, skills
from soccer2d.bots import bot_controls


def _env(n=2, side=1):
    env = soccer2d.make_vec("full_match", n, seed=3, length_steps=200, action_mode="controls",
                            controlled=tuple(range(11 * side, 11 * side + 11)), obs="raw")
    env.reset()
    return env


def _team(variant, env, side=1, learn=True):
    k = TeamKnowledge(variant, TeamParams(), np.random.default_rng(0))
    return k, TeamB(k, env.geo, side, env.num_envs, learn)


# ----------------------------------------------------------------------------- layout and stats

def test_ten_game_table_has_the_papers_layout():
    ours = [(0, 1)] * 9 + [(2, 3)]
    lines = ten_game_table(ours).splitlines()
    assert lines[0] == "| times score | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9 | 10 |"
    assert lines[1] == "|---" * 11 + "|"
    assert lines[2] == ("| paper A:B | 3:11 | 4:12 | 5:13 | 4:12 | 3:14 | 3:12 | 2:14 | 3:13 "
                        "| 4:13 | 3:15 |")
    assert lines[3] == "| ours A:B | " + " | ".join(["0:1"] * 9 + ["2:3"]) + " |"
    with pytest.raises(ValueError, match="10 games"):
        ten_game_table(ours[:9])


def test_bootstrap_ci_of_equal_margins_has_zero_width():
    lo, hi = bootstrap_ci(np.full(50, 3.0), np.random.default_rng(1))
    assert lo == hi == 3.0


def test_bootstrap_ci_brackets_the_mean_of_a_hand_made_sample():
    x = np.array([0.0] * 50 + [2.0] * 50)     # mean 1, standard error 1 / sqrt(100) = 0.1
    lo, hi = bootstrap_ci(x, np.random.default_rng(2), n_resamples=4000)
    assert lo < 1.0 < hi
    assert 0.7 < lo < 0.9 and 1.1 < hi < 1.3     # about 1 -+ 1.96 * 0.1
    with pytest.raises(ValueError):
        bootstrap_ci(np.array([]), np.random.default_rng(0))
    with pytest.raises(TypeError):
        bootstrap_ci(x, 0)


def test_nested_bootstrap_over_seeds_by_hand():
    # two seeds whose games all scored 1 and 3: a resample draws two seeds, so its mean is
    # 1 (p 1/4), 2 (1/2) or 3 (1/4); the 2.5 % and 97.5 % quantiles are 1 and 3
    lo, hi = nested_bootstrap_ci([np.full(3, 1.0), np.full(3, 3.0)], np.random.default_rng(0),
                                 n_resamples=20000)
    assert (lo, hi) == (1.0, 3.0)
    # one seed: only its games vary; equal games give a zero-width interval
    assert nested_bootstrap_ci([np.full(5, 2.0)], np.random.default_rng(0)) == (2.0, 2.0)
    # the seed level matters: ten seeds of wholly different means give a wide interval
    # where the games-only bootstrap of the pooled games (the same 100 numbers) is far narrower
    groups = [np.full(10, float(k)) for k in range(10)]
    lo_s, hi_s = nested_bootstrap_ci(groups, np.random.default_rng(3), n_resamples=4000)
    lo_g, hi_g = bootstrap_ci(np.concatenate(groups), np.random.default_rng(3), n_resamples=4000)
    assert lo_s < 4.5 < hi_s and (hi_s - lo_s) > 2.5 * (hi_g - lo_g)
    with pytest.raises(ValueError, match="groups"):
        nested_bootstrap_ci([np.array([1.0]), np.array([])], np.random.default_rng(0))
    with pytest.raises(TypeError, match="Generator"):
        nested_bootstrap_ci([np.array([1.0])], 0)


def test_seed_verdicts():
    assert seed_verdict((-0.5, -0.1)) == "hurts"
    assert seed_verdict((0.1, 0.4)) == "helps"
    assert seed_verdict((-0.2, 0.3)) == seed_verdict((0.0, 0.3)) == "cannot be told apart"


def test_describe_games_on_the_papers_row():
    a = np.array([p[0] for p in PAPER_ROW])
    b = np.array([p[1] for p in PAPER_ROW])
    d = describe_games(a, b, np.random.default_rng(0))
    assert d["mean_A"] == pytest.approx(3.4) and d["mean_B"] == pytest.approx(12.9)
    assert d["mean_margin"] == pytest.approx(9.5) and d["wins_B"] == 10
    assert d["ci_low"] <= 9.5 <= d["ci_high"]


# ----------------------------------------------------------------------------- HILA pieces

def test_batched_relevance_equals_hila_relevance_env_by_env():
    rng = np.random.default_rng(4)
    H = rng.random((N_TEAM, N_TEAM))
    np.fill_diagonal(H, 0.0)
    Hp = rng.random((5, N_TEAM))
    rho = batched_relevance(H, Hp)
    for b in range(5):
        np.testing.assert_allclose(rho[b], relevance(H, Hp[b][:, None]))


def test_uniform_W_gives_one_over_n_and_hila_does_not():
    Hp = np.linspace(0.1, 1.0, N_TEAM)
    k_u = TeamKnowledge("uniform_W", TeamParams(), np.random.default_rng(0))
    k_h = TeamKnowledge("hila", TeamParams(), np.random.default_rng(0))
    np.testing.assert_allclose(k_u.weights(Hp), np.full(N_TEAM, 1.0 / N_TEAM))
    W = k_h.weights(Hp)
    assert W.sum() == pytest.approx(1.0)
    assert W.argmax() == N_TEAM - 1 and W.max() > 1.5 / N_TEAM


def test_H_prime_moves_with_hila_and_stays_without_it():
    env = _env()
    moved = {}
    for variant in ("hila", "no_H_prime"):
        env.reset(seed=3)
        _, team = _team(variant, env)
        for _ in range(20):
            prev = env.state.last_touch.copy()
            _, _, _, _, info = env.step(team.act(env.state))
            team.observe(prev, env.state, info)
        moved[variant] = np.abs(team.H_prime - 0.5).max()
    assert moved["hila"] > 0.05
    assert moved["no_H_prime"] == 0.0


def test_completed_learned_pass_raises_H_by_eta():
    env = _env(1)
    k, team = _team("hila", env)
    s = env.state
    team.pass_from[:], team.pass_to[:] = 3, 9          # local indices: player 14 -> 20
    prev = np.array([11 + 3])
    s.last_touch[:] = 11 + 9
    info = {"goal": np.array([-1]), "caught": np.array([False]), "out": np.array([0])}
    team.observe(prev, s, info)
    # H[3, 9] = (1 - eta) * 0 + eta * 1 = 0.2; nothing else changed.
    assert k.H[3, 9] == pytest.approx(0.2)
    assert np.count_nonzero(k.H) == 1
    assert team.pass_from[0] == -1


def test_keeper_save_rewards_the_strategy_he_played():
    env = _env(1)
    k, team = _team("hila", env)
    team.defending[:] = True
    team.strategy[:] = 2                                 # NARROW
    s = env.state
    s.last_touch[:] = 11                                 # B's keeper (team 1's player 11)
    info = {"goal": np.array([-1]), "caught": np.array([True]), "out": np.array([0])}
    team.observe(np.array([5]), s, info)
    p = k.keeper.probs[0]
    # L_R-P reward with c = 0.05: p_2 = 1/3 + 0.05 (1 - 1/3) = 0.3667; the others shrink.
    assert p[2] == pytest.approx(1 / 3 + 0.05 * (2 / 3))
    assert p[0] == pytest.approx(p[1]) and p[0] < 1 / 3


def _marked_receiver_setup(variant):
    env = _env(1)
    _, team = _team(variant, env, learn=False)
    s = env.state
    # B's player 20 (local 9) has the ball, local 5 (player 16) is 10 m away, an A player on him.
    s.pos[0, 20] = [0.0, 0.0]
    s.pos[0, 16] = [-10.0, 0.0]
    s.pos[0, 3] = [-10.5, 0.0]
    s.ball_owner[:], s.last_touch[:] = 20, 20
    s.ball_pos[0] = [-0.5, 0.0]
    return env, team


def test_negotiation_refuses_a_marked_receiver_and_the_ablation_does_not():
    for variant, expected in (("hila", False), ("no_negotiation", True)):
        env, team = _marked_receiver_setup(variant)
        played = team._negotiate(env.state, np.array([0]), np.array([9]), np.array([5]),
                                 np.array([True]))
        assert bool(played[0]) is expected, variant


def test_no_layers_kicks_at_the_receivers_current_position_without_lead():
    env, _ = _marked_receiver_setup("hila")
    s = env.state
    s.vel[0, 16] = [0.0, 4.0]                            # the receiver runs: a skill leads him
    kcs = {}
    for variant in ("hila", "no_layers"):
        _, team = _team(variant, env, learn=False)
        c = bot_controls(s, env.geo, team.players)
        team.dec_agent[:], team.exec_action[:], team.receiver[:] = 9, PASS, 5
        team._play_macros(s, np.array([9]), c)
        assert c.kick[0, 9]
        kcs[variant] = c.kick_vel[0, 9].copy()
    raw = kicking.ground_kick(s.ball_pos[0], s.pos[0, 16], env.geo.physics)
    np.testing.assert_allclose(kcs["no_layers"], raw)
    lead = skills.pass_to(s, env.geo, np.array([20]), np.array([[16]])).kick_vel[0, 0]
    np.testing.assert_allclose(kcs["hila"], lead)
    assert np.abs(kcs["hila"] - kcs["no_layers"]).max() > 0.5


def test_shoot_macro_kicks_at_the_goal():
    env, _ = _marked_receiver_setup("hila")
    _, team = _team("hila", env, learn=False)
    c = bot_controls(env.state, env.geo, team.players)
    team.dec_agent[:], team.exec_action[:] = 9, SHOOT
    team._play_macros(env.state, np.array([9]), c)
    assert c.kick[0, 9] and c.kick_vel[0, 9, 0] < -10.0  # team 1 attacks -x, a hard kick


def test_bots_variant_plays_exactly_the_bots():
    env = _env()
    _, team = _team("bots", env)
    c = team.act(env.state)
    ref = bot_controls(env.state, env.geo, team.players)
    for name in ("move", "kick", "kick_vel", "catch"):
        np.testing.assert_array_equal(getattr(c, name), getattr(ref, name))


# ----------------------------------------------------------------------------- runs

TINY = {"length_steps": 150, "train_batches": 1, "train_games": 2, "eval_games": 10,
        "params": {}}


def test_same_seed_same_scores_and_variants_share_evaluation_games():
    cfg = {"variant": "hila", **TINY}
    a, b = table1.run_one(cfg, 5), table1.run_one(cfg, 5)
    assert a == b
    c = table1.run_one(cfg, 6)
    assert [g["score_A"] for g in c["games"]] != [] and c["seed"] == 6
    bots = table1.run_one({**cfg, "variant": "bots"}, 5)
    assert [g["side"] for g in bots["games"]] == [g["side"] for g in a["games"]] == [1, 0] * 5


def test_bad_config_raises():
    with pytest.raises(ValueError, match="variant"):
        table1.run_one({"variant": "magic", **TINY}, 0)
    with pytest.raises(ValueError, match="even"):
        table1.run_one({"variant": "hila", **TINY, "eval_games": 3}, 0)


def test_quick_end_to_end_writes_the_files(tmp_path, capsys):
    profile = {**table1.PROFILES["quick"], "seeds": [0], **TINY,
               "variants": ["hila", "uniform_W", "bots"]}
    runs = table1.runs(profile)
    assert [r.config["variant"] for r in runs] == profile["variants"]
    results = [table1.run_one(r.config, r.seed) for r in runs]
    summary = table1.summarize(results, profile, tmp_path)
    for f in ("table1.csv", "table1.md", "table1_margins.png"):
        assert (tmp_path / f).stat().st_size > 0
    lines = (tmp_path / "table1.csv").read_text().splitlines()
    assert len(lines) == 1 + 3 * 10
    assert summary["ten_games"] == [[g["score_A"], g["score_B"]] for g in results[0]["games"]] \
        or summary["ten_games"] == [(g["score_A"], g["score_B"]) for g in results[0]["games"]]
    out = capsys.readouterr().out
    assert "| paper A:B | 3:11" in out
    text = table1.report_section(summary)
    assert "B with uniform W" in text and "| ours A:B |" in text


def test_play_batch_scores_match_the_goal_tally():
    k = TeamKnowledge("hila", TeamParams(), np.random.default_rng(0))
    r = play_batch(k, 3, 11, 0, 300, learn=True)
    np.testing.assert_array_equal(r["goals_A"], r["score_A"])
    np.testing.assert_array_equal(r["goals_B"], r["score_B"])
    assert r["decisions"].sum() > 0


def test_act_does_not_learn_and_observe_does():
    env = _env(4)
    k, team = _team("hila", env)
    changed = False
    for _ in range(150):
        q = k.Q.copy()
        c = team.act(env.state)
        np.testing.assert_array_equal(k.Q, q)           # acting leaves the tables alone
        prev = env.state.last_touch.copy()
        _, _, _, _, info = env.step(c)
        team.observe(prev, env.state, info)
        changed |= not np.array_equal(k.Q, q)
    assert changed and k.visits.sum() > 0
