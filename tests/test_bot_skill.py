"""The ``bot_skill`` option of the skills action mode: the last skill plays the player as the bots do."""

from __future__ import annotations

import numpy as np
import pytest

import soccer2d
from soccer2d.config import GRF_PHYSICS

WORLDS = {"classic": {}, "grf": {"calibrated": True, **GRF_PHYSICS}}


def _run(env, actions_of, steps):
    env.reset()
    out = []
    for t in range(steps):
        env.step(actions_of(t))
        out.append((env.state.pos.copy(), env.state.ball_pos.copy(), env.state.score.copy()))
    return out


@pytest.mark.parametrize("world", sorted(WORLDS))
@pytest.mark.parametrize("drill", ["academy_2_vs_1", "academy_3_vs_1"])
def test_the_bot_skill_everywhere_is_the_bots_everywhere(drill, world):
    B = 12
    bots = soccer2d.make_vec(drill, B, seed=7, controlled=(), obs="raw", **WORLDS[world])
    mine = soccer2d.make_vec(drill, B, seed=7, action_mode="skills", bot_skill=True, obs="raw",
                             **WORLDS[world])
    assert mine.n_actions.tolist() == [n + 1 for n in soccer2d.make_vec(
        drill, 1, action_mode="skills", **WORLDS[world]).n_actions.tolist()]
    none = np.zeros((B, 0), dtype=np.int64)
    last = np.broadcast_to(mine.n_actions - 1, (B, mine.n_agents)).copy()
    a, b = _run(bots, lambda t: none, 250), _run(mine, lambda t: last, 250)
    moved = False
    for (pa, ba, sa), (pb, bb, sb) in zip(a, b):
        np.testing.assert_array_equal(pa, pb)
        np.testing.assert_array_equal(ba, bb)
        np.testing.assert_array_equal(sa, sb)
        moved |= not np.allclose(pa, a[0][0])
    assert moved


def test_the_bot_skill_takes_only_the_pairs_that_chose_it():
    """Agent 1 dribbles in even envs and is a bot in odd ones; agents 0 and 2 are bots: the
    same as controlling only player 1 in the even envs and nobody in the odd ones."""
    B, drill = 8, "academy_3_vs_1"
    mixed = soccer2d.make_vec(drill, B, seed=3, action_mode="skills", bot_skill=True, obs="raw")
    bot = int(mixed.n_actions[0]) - 1
    acts = np.full((B, 3), bot, dtype=np.int64)
    acts[::2, 1] = 3                                   # dribble_0
    only1 = soccer2d.make_vec(drill, B, seed=3, action_mode="skills", controlled=(1,), obs="raw")
    nobody = soccer2d.make_vec(drill, B, seed=3, controlled=(), obs="raw")
    got = _run(mixed, lambda t: acts, 120)
    want1 = _run(only1, lambda t: np.full((B, 1), 3, dtype=np.int64), 120)
    want0 = _run(nobody, lambda t: np.zeros((B, 0), dtype=np.int64), 120)
    for (p, ball, _), (p1, b1, _), (p0, b0, _) in zip(got, want1, want0):
        np.testing.assert_array_equal(p[::2], p1[::2])
        np.testing.assert_array_equal(ball[::2], b1[::2])
        np.testing.assert_array_equal(p[1::2], p0[1::2])
    assert not np.array_equal(want1[-1][0][::2], want0[-1][0][::2])   # the dribble mattered


def test_bot_skill_refuses_what_it_does_not_take():
    with pytest.raises(ValueError, match="action_mode='skills'"):
        soccer2d.make_vec("academy_3_vs_1", 2, bot_skill=True)
    with pytest.raises(TypeError, match="bot_skill must be a bool"):
        soccer2d.make_vec("academy_3_vs_1", 2, action_mode="skills", bot_skill=1)
    env = soccer2d.make_vec("academy_3_vs_1", 2, action_mode="skills", bot_skill=True)
    env.reset()
    with pytest.raises(ValueError, match=r"skill actions must be in \[0, n\)"):
        env.step(np.broadcast_to(env.n_actions, (2, 3)).copy())
