"""soccer2d.sb3 frame skip: one SB3 step = k engine frames with the same actions."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from soccer2d.sb3 import make_sb3_vec

B = 3


def _pair(k, **kw):
    skip = make_sb3_vec("academy_3_vs_1", B, layout="agents", seed=7, frame_skip=k, **kw)
    ref = make_sb3_vec("academy_3_vs_1", B, layout="agents", seed=7, **kw)
    return skip, ref, skip.reset(), ref.reset()


def test_a_skipped_step_is_k_frames_of_the_same_actions_with_the_rewards_summed():
    skip, ref, o1, o2 = _pair(3, rewards="scoring,checkpoints")
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(0)
    for _ in range(12):
        a = rng.integers(0, 19, B * 3)
        obs, r, done, _ = skip.step(a)
        total = np.zeros(B * 3, dtype=np.float32)
        for _ in range(3):
            ref_obs, ref_r, ref_done, _ = ref.step(a)
            total += ref_r
            assert not ref_done.any()
        assert not done.any()
        np.testing.assert_array_equal(obs, ref_obs)
        np.testing.assert_array_equal(r, total)
    assert skip.frames == ref.frames == 12 * 3 * B


def _shoot_into_goal(vec, env):
    s = vec.state
    s.ball_owner[env] = -1
    s.ball_pos[env] = (vec.pitch.half_length - 0.3, -3.0)
    s.ball_vel[env] = (20.0, 0.0)


def test_an_env_whose_episode_ends_inside_a_step_waits_at_its_next_start():
    skip, ref, _, _ = _pair(4)
    a = np.full(B * 3, 5, dtype=np.int64)
    for env in (skip, ref):
        _shoot_into_goal(env.vec, 1)
    obs, r, done, infos = skip.step(a)
    ref_obs, ref_r, ref_done, ref_infos = ref.step(a)          # frame 1: env 1 scores and restarts
    np.testing.assert_array_equal(done, ref_done)
    np.testing.assert_array_equal(done, np.repeat([False, True, False], 3))
    start = ref.vec.state.take(np.array([1]))                    # env 1's next episode, first state
    for k in range(3):
        np.testing.assert_array_equal(infos[3 + k]["terminal_observation"],
                                      ref_infos[3 + k]["terminal_observation"])
        assert infos[3 + k]["episode"]["l"] == 1 and infos[3 + k]["episode"]["scoring"] == 1.0
    np.testing.assert_array_equal(r[3:6], ref_r[3:6])
    first_obs = ref_obs[3:6].copy()
    for _ in range(3):                                           # frames 2-4 for envs 0 and 2
        ref_obs, _, _, _ = ref.step(a)
    np.testing.assert_array_equal(obs[[0, 1, 2, 6, 7, 8]], ref_obs[[0, 1, 2, 6, 7, 8]])
    np.testing.assert_array_equal(obs[3:6], first_obs)
    held = skip.vec.state.take(np.array([1]))
    for f in fields(held):
        np.testing.assert_array_equal(getattr(held, f.name), getattr(start, f.name), err_msg=f.name)
    assert skip.frames == 4 + 1 + 4                              # env 1 played one frame
    assert skip.episode_log()["length"].tolist() == [1]


def test_time_limit_inside_a_step_is_a_truncation_at_the_limit():
    skip = make_sb3_vec("academy_1_vs_1", 2, layout="single", seed=1, frame_skip=4, time_limit=6)
    skip.reset()
    a = np.zeros(2, dtype=np.int64)
    _, _, done, _ = skip.step(a)
    assert not done.any()
    _, _, done, infos = skip.step(a)
    assert done.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert [i["episode"]["l"] for i in infos] == [6, 6]
    assert skip.frames == 12


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "4"])
def test_frame_skip_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="frame_skip must be an integer >= 1"):
        make_sb3_vec("academy_1_vs_1", 2, layout="single", frame_skip=bad)
