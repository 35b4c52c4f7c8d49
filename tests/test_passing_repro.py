"""The passing reproduction (HILA section 4.1): adapter, negotiation, weights, end to end."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from hila.cycle import HilaCycle, step7_update_fuzzy_matrices
from hila.fuzzy import initial_H, initial_H_prime
from hila.mas import Agent
from hila.negotiation import NegotiationState, Negotiator, negotiate_pass
from hila.weights import weights
from paper_repro import passing
from paper_repro.passing_env import (
    N_HOLDER_STATES,
    N_LOCAL_STATES,
    MatchPassingTeam,
    PassingDrillTeam,
    local_states,
    pass_terms,
    target_memberships,
)

SPOTS = np.array([[-10.0, 0.0], [0.0, 10.0], [10.0, 0.0], [0.0, -10.0]])


def raw_vector(attackers, defenders, ball):
    """A raw observation (28,) with zero velocities."""
    pos = np.concatenate([np.asarray(attackers, float), np.asarray(defenders, float)])
    return np.concatenate([pos.ravel(), np.zeros(12), np.asarray(ball, float), np.zeros(2)])


def place(env: PassingDrillTeam, attackers, defenders, holder: int) -> None:
    """Put a hand-made start into the adapter's env (velocities zero, ball at the holder)."""
    s = env.vec.state
    s.pos[0, :4] = attackers
    s.pos[0, 4:6] = defenders
    s.vel[0] = 0.0
    s.ball_vel[0] = 0.0
    s.ball_owner[0] = holder
    s.last_touch[0] = holder
    s.facing[0] = [1.0, 0.0]
    s.ball_pos[0] = np.asarray(attackers, float)[holder] + [0.5, 0.0]


class Scripted:
    """A decision function that plays a fixed list of joint decisions, one per call."""

    def __init__(self, plays):
        self.plays, self.k = list(plays), 0

    def act(self, state):
        a = self.plays[min(self.k, len(self.plays) - 1)]
        self.k += 1
        return a

    def update(self, state, action, reward):
        pass


class HandMadeStart(PassingDrillTeam):
    """The adapter, but every drill starts at one hand-made placement."""

    def __init__(self, attackers, defenders, holder, **kw):
        super().__init__(noise=False, **kw)
        self.start = (np.asarray(attackers, float), np.asarray(defenders, float), holder)

    def reset(self, rng):
        restart = self._restart
        super().reset(rng)
        if restart:
            place(self, *self.start)


# ----------------------------------------------------------------------------- local states

def test_local_states_by_hand():
    # Holder 0 at (-10, 0), ball at (-9.5, 0). Defender 4 at (-7, 0): 3 m from the holder
    # (pressure band 1: [3, 6)). Defender 5 at (10, 1.5): 1.5 m from attacker 2 (marked).
    raw = raw_vector(SPOTS, [[-7.0, 0.0], [10.0, 1.5]], [-9.5, 0.0])
    s = local_states(raw, 0)
    # Holder: teammates 1, 2, 3. 1 at (0, 10): free (dist to (-7, 0) = 12.2), lane from
    # (-9.5, 0) to (0, 10) passes (-7, 0) at distance 2.5 * 10 / 13.8 = 1.81 < 2 -> blocked.
    # 2 marked (1.5 m). 3 at (0, -10): free, lane distance 1.81 too -> blocked. Bits 0.
    assert s[0] == 1 * 8 + 0
    # Attacker 1: open 12.2 (band 2), lane blocked (0), distance to the ball 13.8 (band 1).
    assert s[1] == N_HOLDER_STATES + (2 * 2 + 0) * 3 + 1
    # Attacker 2: open 1.5 (band 0); lane (-9.5, 0) -> (10, 0): defender 4 on it (0 m) -> 0;
    # distance 19.5 (band 2).
    assert s[2] == N_HOLDER_STATES + (0 * 2 + 0) * 3 + 2
    assert s.max() < N_LOCAL_STATES
    # Defender 4 behind the holder, 4 m away (band 1): the lanes to 1 and 3 open, 2 still
    # marked -> bits 2^0 + 2^2.
    raw2 = raw_vector(SPOTS, [[-14.0, 0.0], [10.0, 1.5]], [-9.5, 0.0])
    assert local_states(raw2, 0)[0] == 1 * 8 + 1 + 4
    with pytest.raises(ValueError, match="holder"):
        local_states(raw, 4)


# ----------------------------------------------------------------------------- negotiation

def test_negotiation_refuses_a_marked_receiver_and_accepts_a_free_one():
    # Defender 4 marks attacker 2 from behind, 2.5 m away: not free, but the lane (which
    # ends at 2) stays 2.5 m from him, open.
    raw = raw_vector(SPOTS, [[12.5, 0.0], [20.0, -20.0]], [-9.5, 0.0])
    marked = pass_terms(raw, 2)
    free = pass_terms(raw, 1)                   # (0, 10): nearest defender 14.9 m, lane clear
    assert marked == {"receiver_free": False, "lane_open": True}
    assert free == {"receiver_free": True, "lane_open": True}
    h, r = Negotiator(), Negotiator()
    res = negotiate_pass(h, r, marked)
    assert not res.accepted and res.failed_terms == ("receiver_free",)
    assert h.state is r.state is NegotiationState.REFUSAL
    h2, r2 = Negotiator(), Negotiator()
    assert negotiate_pass(h2, r2, free).accepted
    assert h2.state is r2.state is NegotiationState.OPERATION


def test_adapter_refused_request_keeps_the_ball():
    env = PassingDrillTeam(noise=False)
    env.reset(np.random.default_rng(0))
    place(env, SPOTS, [[10.5, 1.0], [-20.0, -20.0]], 0)
    R, done, info = env.step(np.array([2, 0, 0, 0]))   # holder 0 asks teammate 2 (marked)
    assert info["negotiation"] == "refused" and "receiver_free" in info["failed_terms"]
    assert not info["kicked"] and R == 0.0 and not done
    assert env.holder() == 0
    assert env.interaction_memberships() is None         # no pass: H unchanged


# ----------------------------------------------------------------------------- R and memberships

def test_completed_pass_reward_and_memberships():
    env = PassingDrillTeam(noise=False)
    env.reset(np.random.default_rng(0))
    place(env, SPOTS, [[25.0, 25.0], [25.0, -25.0]], 0)   # defenders far away
    R, done, info = env.step(np.array([1, 0, 0, 0]))      # pass to teammate 0 = player 1
    assert info["negotiation"] == "accepted" and info["kicked"]
    assert info["outcome"] == "completed" and info["receiver"] == 1
    assert R == 1.0 and done
    M = env.interaction_memberships()
    assert isinstance(M, np.ma.MaskedArray)
    observed = ~np.ma.getmaskarray(M)
    assert observed[0].tolist() == [False, True, True, True]     # the passer's row, no diagonal
    assert not observed[1:].any()
    assert M.filled(-1)[0].tolist() == [-1, 1.0, 0.0, 0.0]
    Mp = env.target_memberships()
    assert Mp.shape == (4, 1) and Mp[1, 0] == 1.0                  # the receiver is on the ball
    assert np.all((Mp >= 0) & (Mp <= 1))
    assert env.negotiators[0].state is NegotiationState.WAITING    # task finished


def test_failed_pass_observes_a_zero_row():
    env = PassingDrillTeam(noise=False, negotiation=False)
    env.reset(np.random.default_rng(0))
    # A defender stands on the line to player 2; without negotiation the pass is played.
    place(env, SPOTS, [[0.0, 0.0], [25.0, -25.0]], 0)
    R, done, info = env.step(np.array([2, 0, 0, 0]))
    assert info["kicked"] and info["outcome"] == "failed" and R == 0.0 and done
    M = env.interaction_memberships()
    assert M.filled(-1)[0].tolist() == [-1, 0.0, 0.0, 0.0]
    assert env._restart                                    # the next cycle restarts the drill


def test_target_memberships_by_hand():
    # Holder 0; attacker 1 free with an open lane 14.1 m from the ball; 2 marked (1 m).
    raw = raw_vector(SPOTS, [[10.0, 1.0], [30.0, -30.0]], [-10.0, 0.0])
    m = target_memberships(raw, 0)[:, 0]
    assert m[0] == 1.0
    # 1: near_ball = 1 - (14.14 - 5) / 30 = 0.695; free and lane memberships 1.
    assert m[1] == pytest.approx(1 - (math.hypot(10, 10) - 5) / 30, abs=1e-9)
    # 2: free = 1 - closeness(1.0, 0, 6) = 1/6.
    assert m[2] == pytest.approx(1 / 6, abs=1e-9)
    assert m[3] == pytest.approx(m[1])       # 3 mirrors 1: free, open lane, same distance


# ----------------------------------------------------------------------------- weights

def test_holder_and_receiver_have_the_largest_weights_at_and_after_a_pass():
    # Attacker 1 free, 2 and 3 marked. First decision: the holder keeps (H' becomes the
    # present state); second: he passes to player 1.
    attackers = SPOTS
    defenders = [[10.0, 1.0], [0.0, -11.0]]
    env = HandMadeStart(attackers, defenders, 0)
    plays = [(0, 1), (0, 0), (0, 0), (0, 0)]     # per agent: (first decision, second)
    agents = [Agent(env.n_local_states[i] * 3, 4, Scripted(list(p)), n_planning=0)
              for i, p in enumerate(plays)]
    driver = HilaCycle(env, agents, eta=0.1, eta_prime=1.0, weighting="hila", max_steps=10)
    rec = driver.run_cycle(np.random.default_rng(0))
    assert rec.infos[-1]["outcome"] == "completed" and rec.infos[-1]["receiver"] == 1
    assert rec.R.tolist() == [0.0, 1.0]
    W = rec.W[-1]                                # the weights of the pass's R (step 5)
    assert set(np.argsort(W)[-2:].tolist()) == {0, 1}
    assert rec.r[-1].sum() == pytest.approx(1.0)
    assert rec.r[-1][[0, 1]].min() > rec.r[-1][[2, 3]].max()
    # After the pass (step 7 applied): H[0, 1] rose, and the passer and the receiver still
    # weigh most.
    assert driver.H[0, 1] == pytest.approx(0.1) and driver.H[0, 2] == 0.0
    W_after = driver.weights()
    assert set(np.argsort(W_after)[-2:].tolist()) == {0, 1}


def test_weights_after_a_pass_from_hand_made_memberships():
    # Post-pass state: player 1 on the ball at (0, 10); passer 0 at (-10, 0) free; 2 and 3
    # marked. From H(0) = 0, H'(0) = 0.5 with eta = 0.1, eta' = 1.
    raw = raw_vector(SPOTS, [[10.0, 1.0], [0.0, -11.0]], [0.5, 10.0])
    M_H = np.ma.MaskedArray(np.array([[0, 1.0, 0, 0]] + [[0.0] * 4] * 3),
                            mask=[[True, False, False, False]] + [[True] * 4] * 3)
    H, Hp = step7_update_fuzzy_matrices(initial_H(4), initial_H_prime(4), M_H,
                                        target_memberships(raw, 1), 0.1, 1.0)
    W = weights(H, Hp)
    assert set(np.argsort(W)[-2:].tolist()) == {0, 1}
    assert W.sum() == pytest.approx(1.0)


# ----------------------------------------------------------------------------- end to end

# ----------------------------------------------------------------------------- the 11 v 11 match

def place_match(env: MatchPassingTeam, holder: int, team0: dict, far_x: float = 45.0) -> None:
    """A hand-made match state: the listed team-0 players at their spots, ``holder`` on the
    ball, team-0's other outfield players at x = -40 and team 1 at x = ``far_x``; then a
    new cycle (the agents are picked from this state)."""
    s = env.vec.state
    ys = np.linspace(-30.0, 30.0, 11)
    s.pos[0, 1:11] = np.stack([np.full(10, -40.0), ys[:10]], axis=1)
    s.pos[0, 11:22] = np.stack([np.full(11, far_x), ys], axis=1)
    for p, xy in team0.items():
        s.pos[0, p] = xy
    s.vel[0] = 0.0
    s.ball_vel[0] = 0.0
    s.ball_owner[0] = holder
    s.last_touch[0] = holder
    s.facing[0] = [1.0, 0.0]
    s.ball_pos[0] = s.pos[0, holder] + [0.5, 0.0]
    env.reset(np.random.default_rng(1))


def test_state_functions_generalise_to_the_22_player_state():
    # The drill's hand-made position embedded in a 22-player state: agents = players 5-8,
    # two defenders = players 11-12, everyone else 60 m or more away.
    att, dfn, ball = SPOTS, np.array([[-7.0, 0.0], [10.0, 1.5]]), np.array([-9.5, 0.0])
    pos = np.stack([np.full(22, 80.0), np.linspace(-60.0, 60.0, 22)], axis=1)
    pos[5:9], pos[11:13] = att, dfn
    raw22 = np.concatenate([pos.ravel(), np.zeros(44), ball, np.zeros(2)])
    raw6 = raw_vector(att, dfn, ball)
    kw = {"agents": np.arange(5, 9), "defenders": np.arange(11, 22)}
    assert local_states(raw22, 0, **kw).tolist() == local_states(raw6, 0).tolist()
    for k in range(4):
        assert pass_terms(raw22, k, **kw) == pass_terms(raw6, k)
    np.testing.assert_allclose(target_memberships(raw22, 0, **kw), target_memberships(raw6, 0))
    with pytest.raises(ValueError, match="agents"):
        local_states(raw22, 0, agents=np.arange(5, 8), defenders=np.arange(11, 22))


def test_match_state_has_22_players_and_agents_are_holder_and_nearest_mates():
    env = MatchPassingTeam(noise=False)
    rng = np.random.default_rng(0)
    for _ in range(3):
        env.reset(rng)
        raw = env.raw()
        assert raw.shape == (4 * 22 + 4,)
        s = env.vec.state
        owner = int(s.ball_owner[0])
        assert env.agents[0] == owner and 1 <= owner <= 10       # a team-0 outfield player
        assert env.holder() == 0
        mates = [p for p in range(1, 11) if p != owner]
        d = np.linalg.norm(s.pos[0, mates] - s.pos[0, owner], axis=1)
        assert sorted(env.agents[1:].tolist()) == sorted(np.array(mates)[np.argsort(d)[:3]])
        assert np.all(np.diff(np.linalg.norm(s.pos[0, env.agents[1:]] - s.pos[0, owner],
                                             axis=1)) >= 0)      # nearest first
        st = env.observe()
        assert st.shape == (4,) and st[0] < N_HOLDER_STATES
        assert np.all((st[1:] >= N_HOLDER_STATES) & (st[1:] < N_LOCAL_STATES))
        env.step(np.array([0, 0, 0, 0]))
    with pytest.raises(TypeError, match="bots"):
        MatchPassingTeam(bots=True)


def test_match_completed_pass_reward_and_memberships():
    env = MatchPassingTeam(noise=False)
    env.reset(np.random.default_rng(0))
    place_match(env, 5, {5: (-10.0, 0.0), 6: (0.0, 10.0), 7: (10.0, 0.0), 8: (0.0, -10.0)})
    assert env.agents.tolist() == [5, 6, 8, 7]          # 6 and 8 at 14.1 m, 7 at 20 m
    R, done, info = env.step(np.array([1, 0, 0, 0]))    # pass to agent 1 = player 6
    assert info["negotiation"] == "accepted" and info["kicked"]
    assert info["outcome"] == "completed" and info["receiver"] == 1
    assert info["receiver_player"] == 6 and R == 1.0 and done
    assert env.interaction_memberships().filled(-1)[0].tolist() == [-1, 1.0, 0.0, 0.0]
    Mp = env.target_memberships()
    assert Mp.shape == (4, 1) and Mp[1, 0] == 1.0 and np.all((Mp >= 0) & (Mp <= 1))
    # The next cycle goes on from the receiver: he is the new holder, agent 0.
    env.reset(np.random.default_rng(2))
    assert env.agents[0] == 6 and env.holder() == 0


def test_match_failed_pass_goes_on_until_team0_has_the_ball():
    env = MatchPassingTeam(noise=False, negotiation=False)
    env.reset(np.random.default_rng(0))
    place_match(env, 5, {5: (-10.0, 0.0), 6: (0.0, 10.0), 7: (10.0, 0.0), 8: (0.0, -10.0)})
    env.vec.state.pos[0, 12] = (-5.0, 5.0)              # a defender on the line to player 6
    step_before = int(env.vec.state.step[0])
    R, done, info = env.step(np.array([1, 0, 0, 0]))
    assert info["kicked"] and info["outcome"] == "failed" and R == 0.0 and done
    assert env.interaction_memberships().filled(-1)[0].tolist() == [-1, 0.0, 0.0, 0.0]
    assert not env._restart                               # the match is not restarted
    env.reset(np.random.default_rng(3))
    s = env.vec.state
    assert int(s.step[0]) > step_before                   # same match, later
    assert 1 <= int(s.ball_owner[0]) <= 10 and env.holder() == 0


TINY = {**passing.PROFILES["quick"], "n_cycles": 40, "block": 20, "seeds": 2,
        "match_n_cycles": 40, "match_seeds": 2}


def test_runs_lists_methods_times_seeds():
    rs = passing.runs(TINY)
    assert len(rs) == 5 * 2
    assert sorted({r.config["method"] for r in rs}) == sorted(passing.METHODS)
    assert {r.seed for r in rs} == {0, 1}
    with pytest.raises(ValueError, match="methods"):
        passing.runs({**TINY, "methods": ["hila", "nope"]})


def test_run_one_is_a_pure_function_of_config_and_seed():
    cfg = {k: TINY[k] for k in passing._RUN_KEYS if k != "method"} | {"method": "hila"}
    cfg["n_cycles"] = 20
    assert passing.run_one(cfg, 3) == passing.run_one(cfg, 3)
    match = passing.runs({**TINY, "methods": ["hila_match"], "match_n_cycles": 20,
                          "block": 10, "n_cycles": 20})[0]
    assert match.config["match_length_steps"] == TINY["match_length_steps"]
    assert passing.run_one(match.config, 1) == passing.run_one(match.config, 1)


def test_quick_end_to_end_writes_files_and_rates(tmp_path):
    results = [passing.run_one(r.config, r.seed) for r in passing.runs(TINY)]
    summary = passing.summarize(results, TINY, tmp_path)
    assert (tmp_path / "passing_success.png").stat().st_size > 1000
    with open(tmp_path / "passing_success.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 5 * 2                                   # 5 lines x 2 blocks
    for method in passing.METHODS:
        m = summary["methods"][method]
        for key in ("first_block", "final_block", "final_quarter"):
            assert math.isfinite(m[key]) and 0.0 <= m[key] <= 1.0
    for r in results:
        total = sum(sum(v) for v in r["outcomes"].values())
        assert total == TINY["n_cycles"]                       # every cycle has one outcome
    text = passing.report_section(summary)
    assert "| hila |" in text and "| bots |" in text
    assert "| hila_match |" in text and "| equal_match |" in text
    assert "22-player state" in text
    for r in results:
        if r["method"] in passing.MATCH_METHODS:
            assert np.all(np.isfinite(r["weights_at_pass"]))
            assert np.array(r["H"]).shape == (4, 4)
