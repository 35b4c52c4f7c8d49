"""Batches of full 11 v 11 matches between team A (the bots) and team B (:mod:`table1_team`).

Env ``e`` of a batch is the soccer2d ``full_match`` seeded ``seed + e`` (so a
game is reproducible on its own); team A is played by the env's bots (keeper
BISECTOR), team B by :class:`paper_repro.table1_team.TeamB` through
``action_mode="controls"``.  Per game and per side we count, from the state
before and after each step: goals, shots (a kick whose straight line crosses
the opponents' goal line between the posts + 1 m, from within 35 m), saves
(a keeper's catch), completed passes (a teammate is the next to touch the ball
after a kick) and turnovers (the next touch is an opponent's, restarts excluded).
"""

from __future__ import annotations

import numpy as np

import soccer2d
from paper_repro.table1_team import TeamB, TeamKnowledge

STATS = ("goals", "shots", "saves", "passes", "turnovers")
SHOT_RANGE = 35.0


def _shots(prev_owner: np.ndarray, state, geo) -> np.ndarray:
    """Team (0/1) of the shot kicked this step per env, -1 if none."""
    o = prev_owner
    kicked = (o >= 0) & (state.ball_owner < 0) & (state.last_touch == o)
    t = geo.team[np.maximum(o, 0)]
    gx = np.where(t == 0, geo.pitch.half_length, -geo.pitch.half_length)
    bx, by = state.ball_pos[:, 0], state.ball_pos[:, 1]
    vx, vy = state.ball_vel[:, 0], state.ball_vel[:, 1]
    toward = (gx - bx) * vx > 0
    tcross = (gx - bx) / np.where(np.abs(vx) > 1e-9, vx, 1e-9)
    ycross = by + vy * tcross
    near = np.hypot(gx - bx, by) <= SHOT_RANGE
    on = kicked & toward & near & (np.abs(ycross) <= geo.pitch.goal_width / 2 + 1.0)
    return np.where(on, t, -1)


def play_batch(knowledge: TeamKnowledge, n_games: int, seed: int, side: int, length_steps: int,
               learn: bool) -> dict:
    """Play ``n_games`` matches at once; team B on ``side``.

    Parameters
    ----------
    knowledge : TeamKnowledge
        Team B's learned tables (updated in place when ``learn``).
    n_games : int
        Batch size.
    seed : int
        Env ``e`` is seeded ``seed + e``.
    side : 0 or 1
        Team B's side (0 = left, kicks off).
    length_steps : int
        Steps per match (3000 = 5 min).
    learn : bool
        Training (explore and learn) or evaluation (frozen greedy policy).

    Returns
    -------
    dict with ``score_A``, ``score_B`` (n_games,) and, per stat of :data:`STATS`,
    ``<stat>_A`` / ``<stat>_B`` (n_games,), plus B's decision counts
    ``decisions`` (n_games, 4), ``negotiated`` and ``refused`` (n_games,).
    """
    env = soccer2d.make_vec("full_match", n_games, seed=seed, length_steps=length_steps,
                            controlled=tuple(range(11 * side, 11 * side + 11)),
                            action_mode="controls", obs="raw")
    env.reset()
    team = TeamB(knowledge, env.geo, side, n_games, learn)
    geo = env.geo
    tally = np.zeros((len(STATS), n_games, 2), dtype=np.int64)
    rows = np.arange(n_games)
    final = None
    for _ in range(length_steps):
        s = env.state
        prev_touch, prev_owner = s.last_touch.copy(), s.ball_owner.copy()
        c = team.act(s)
        _, _, _, _, info = env.step(c)
        g = info["goal"]
        tally[0, rows[g >= 0], g[g >= 0]] += 1
        if info["done"].any():                   # the final whistle (the state is reset now)
            final = info["final_score"]
            break
        s = env.state
        sh = _shots(prev_owner, s, geo)
        tally[1, rows[sh >= 0], sh[sh >= 0]] += 1
        keeper_team = geo.team[np.maximum(s.last_touch, 0)]
        cu = info["caught"]
        tally[2, rows[cu], keeper_team[cu]] += 1
        restart = (info["out"] != 0) | (g >= 0)
        changed = (s.last_touch != prev_touch) & (prev_touch >= 0) & (s.last_touch >= 0) & ~restart
        tp, tn = geo.team[np.maximum(prev_touch, 0)], geo.team[np.maximum(s.last_touch, 0)]
        kicked = changed & (prev_owner < 0)           # the ball was travelling: a kick's outcome
        comp = kicked & (tp == tn)
        tally[3, rows[comp], tp[comp]] += 1
        lost = changed & (tp != tn)
        tally[4, rows[lost], tp[lost]] += 1
        team.observe(prev_touch, s, info)
    team.end_match()
    if final is None:
        raise RuntimeError("the match did not end after length_steps steps")
    out = {"score_A": final[:, 1 - side].astype(int), "score_B": final[:, side].astype(int)}
    for i, name in enumerate(STATS):
        out[f"{name}_A"] = tally[i, :, 1 - side]
        out[f"{name}_B"] = tally[i, :, side]
    out["decisions"] = team.counts["decisions"]
    out["negotiated"] = team.counts["negotiated"]
    out["refused"] = team.counts["refused"]
    return out
