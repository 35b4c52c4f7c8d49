"""GridSoccer state in the env checkpoint: saved at any step, the game continues exactly."""

from __future__ import annotations

import numpy as np
import pytest

from hila.checkpoint import load_checkpoint, save_checkpoint
from soccer2d import checkpoint as ck
from soccer2d.env import VecEnv
from soccer2d.grid import GridSoccer

# one game on the table (Python-int path), a batch on the table, a batch on arrays;
# with draws and a step limit so every piece of state is used
CASES = [
    dict(num_envs=1, draw_probability=0.1, max_steps=7),
    dict(num_envs=1),
    dict(num_envs=16, draw_probability=0.1, max_steps=7),
    dict(num_envs=16, team_size=2, use_table=False, draw_probability=0.1, max_steps=7),
    dict(num_envs=3, team_size=2, use_table=False),
]


def _play(env, act_rng, n):
    out = []
    for _ in range(n):
        a = act_rng.integers(0, 5, size=(env.num_envs, env.n_players))
        states, r, term, trunc, info = env.step(a)
        out.append((states.tobytes(), r.tobytes(), term.tobytes(), trunc.tobytes(),
                    info["final_states"].tobytes()))
    return out


@pytest.mark.parametrize("kw", CASES)
@pytest.mark.parametrize("at", [0, 1, 13, 300])
def test_grid_saved_at_any_step_continues_exactly(kw, at, tmp_path):
    env = GridSoccer(**kw)
    env.reset(seed=5)
    act = np.random.default_rng(6)
    _play(env, act, at)
    ck.save_env(tmp_path / "g.npz", env)
    act_state = act.bit_generator.state
    reference = _play(env, act, 400)
    fresh = GridSoccer(**kw)  # never reset: everything comes from the file
    ck.load_env(tmp_path / "g.npz", fresh)
    act.bit_generator.state = act_state
    assert _play(fresh, act, 400) == reference
    ends = sum(np.frombuffer(t, bool).sum() + np.frombuffer(u, bool).sum() for _, _, t, u, _ in reference)
    assert ends > 0  # games really ended (and were reset) after the load


def test_a_game_never_reset_round_trips_and_still_needs_reset(tmp_path):
    ck.save_env(tmp_path / "g.npz", GridSoccer(2))
    env = GridSoccer(2)
    env.reset(seed=1)
    ck.load_env(tmp_path / "g.npz", env)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((2, 2), dtype=np.int64))


def test_grid_in_a_hila_checkpoint(tmp_path):
    env = GridSoccer(4, draw_probability=0.1)
    env.reset(seed=3)
    act = np.random.default_rng(0)
    _play(env, act, 50)
    save_checkpoint(tmp_path / "c.npz", {"env": env, "actions": act})
    reference = _play(env, act, 100)
    fresh, fresh_act = GridSoccer(4, draw_probability=0.1), np.random.default_rng(1)
    load_checkpoint(tmp_path / "c.npz", {"env": fresh, "actions": fresh_act})
    assert _play(fresh, fresh_act, 100) == reference


@pytest.mark.parametrize("other", [dict(num_envs=2), dict(num_envs=1, draw_probability=0.2),
                                   dict(num_envs=1, max_steps=8), dict(num_envs=1, team_size=2),
                                   dict(num_envs=1, use_table=False)])
def test_a_file_of_another_grid_game_is_refused(other, tmp_path):
    env = GridSoccer(1, draw_probability=0.1, max_steps=7)
    env.reset(seed=0)
    ck.save_env(tmp_path / "g.npz", env)
    with pytest.raises(ValueError, match="differs from this one"):
        ck.load_env(tmp_path / "g.npz", GridSoccer(**{"draw_probability": 0.1, "max_steps": 7, **other}))


def test_grid_and_vec_env_files_are_not_interchangeable(tmp_path):
    g = GridSoccer(1)
    g.reset(seed=0)
    ck.save_env(tmp_path / "g.npz", g)
    v = VecEnv("academy_1_vs_1", 1, seed=0)
    v.reset()
    ck.save_env(tmp_path / "v.npz", v)
    with pytest.raises(ValueError, match="saved env is a grid env"):
        ck.load_env(tmp_path / "g.npz", VecEnv("academy_1_vs_1", 1, seed=0))
    with pytest.raises(ValueError, match="this one a grid env"):
        ck.load_env(tmp_path / "v.npz", GridSoccer(1))


def _forged(tmp_path, change):
    env = GridSoccer(4, draw_probability=0.1, max_steps=7)
    env.reset(seed=0)
    _play(env, np.random.default_rng(0), 3)
    arrays, meta = ck.env_state(env)
    change(arrays, meta)
    ck.save(tmp_path / "f.npz", arrays, format=ck.ENV_FORMAT, version=ck.ENV_VERSION, meta=meta)
    return tmp_path / "f.npz"


@pytest.mark.parametrize("change, message", [
    (lambda a, m: a.__setitem__("grid.states", a["grid.states"] + 10**6), "grid.states must be in"),
    (lambda a, m: a.__setitem__("grid.deadline", a["grid.deadline"] + 100), "deadlines must be in"),
    (lambda a, m: a.__setitem__("grid.picks", -a["grid.picks"] - 1), "grid.picks must be in"),
    (lambda a, m: a.__setitem__("grid.resets", a["grid.resets"] * 0 + 1), "must be start states"),
    (lambda a, m: a.__setitem__("grid.states", a["grid.states"].astype(np.int32)), "must be int64"),
    (lambda a, m: a.pop("grid.draws"), "chance block needs all"),
    (lambda a, m: a.pop("grid.states"), "missing array 'grid.states'"),
    (lambda a, m: m.__setitem__("grid.cursor", 10**9), "grid.cursor must be an int in"),
    (lambda a, m: m.__setitem__("grid.now", -1), "grid.now must be an int in"),
    (lambda a, m: m.__setitem__("grid.rng", {"bit_generator": "MT19937"}), "generator"),
    (lambda a, m: m.__setitem__("started", "yes"), "started must be a bool"),
])
def test_forged_grid_files_are_refused_and_change_nothing(change, message, tmp_path):
    path = _forged(tmp_path, change)
    env = GridSoccer(4, draw_probability=0.1, max_steps=7)
    env.reset(seed=9)
    before = ck.env_state(env)
    with pytest.raises(ValueError, match=message):
        ck.load_env(path, env)
    after = ck.env_state(env)
    assert before[1] == after[1] and before[0].keys() == after[0].keys()
    assert all(np.array_equal(before[0][k], after[0][k]) for k in before[0])
