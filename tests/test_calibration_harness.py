"""benchmarks/calibration.py: its intervals, and that each episode is credited to its own env.

``info["final_score"]`` is (B, 2), every env's score before the reset; an earlier harness
indexed it by the position among the finished envs, so an episode got the score of another
env. The accounting test counts the same episodes independently, from the scoring rewards.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "benchmarks" / "peers"))

import calibration  # noqa: E402
import calibration_policies as pol  # noqa: E402
import soccer2d  # noqa: E402
from soccer2d.config import GRF_PHYSICS  # noqa: E402


def test_wilson_interval_by_hand():
    # k = 0: the upper end is z^2 / (n + z^2) = 3.8415 / 13.8415 for n = 10
    lo, hi = calibration.wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(3.841459 / 13.841459, rel=1e-5)
    # k = n / 2: symmetric about 1/2
    lo, hi = calibration.wilson(50, 100)
    assert lo + hi == pytest.approx(1.0) and hi - 0.5 == pytest.approx(0.0960, abs=1e-3)
    with pytest.raises(ValueError, match="n must be"):
        calibration.wilson(0, 0)


def _independent_count(drill: str, rules: str, episodes: int, seed: int):
    """The first episode of each env, told by the sign of the scoring reward at its end."""
    env = soccer2d.make_vec(f"academy_{drill}", num_envs=episodes, seed=seed, obs="simple",
                            calibrated=True, rules=rules, **GRF_PHYSICS)
    env.reset()
    rng = np.random.default_rng(seed)
    n_att = calibration.N_ATTACKERS[drill]
    outcome = np.zeros(episodes, dtype=np.int64)
    length = np.zeros(episodes, dtype=np.int64)
    finished = np.zeros(episodes, dtype=bool)
    t = 0
    while not finished.all():
        actions = pol.random_actions(rng, episodes * n_att).reshape(episodes, n_att)
        _, rewards, _, _, info = env.step(actions)
        t += 1
        new = info["done"] & ~finished
        outcome[new] = np.sign(rewards[new, 0]).astype(np.int64)
        length[new] = t
        finished |= new
        assert t <= 1000, "episodes must end"
    return outcome, length


@pytest.mark.parametrize("drill,rules", [("2_vs_1", "paper"), ("1_vs_1", "academy")])
def test_every_episode_is_credited_to_its_own_env(drill, rules):
    # random play ends at different steps in different envs, which is what exposed the bug;
    # lengths are compared as means, the outcomes as counts of the same episodes
    episodes, seed = 48, 5
    outcome, length = _independent_count(drill, rules, episodes, seed)
    stats = calibration.run_soccer2d(drill, rules, "random", episodes, seed)
    assert stats["n"] == episodes
    assert stats["goal_for"] == pytest.approx((outcome == 1).mean(), abs=1e-4)  # rounded to 4
    assert stats["goal_against"] == pytest.approx((outcome == -1).mean(), abs=1e-4)
    assert stats["mean_len"] == round(float(length.mean()), 1)     # the harness rounds to 0.1
    if drill == "2_vs_1":
        assert (outcome == -1).any(), "the case must contain goals against to test anything"


def test_total_gap_sums_the_rate_differences_and_the_length_error():
    # cell 1: ours 0.30 / 0.10 / 0.60 over 100 steps against GRF 0.20 / 0.20 / 0.60 over 80:
    # |0.10| + |-0.10| + |100/80 - 1| = 0.45; cell 2 without GRF does not count
    ours = calibration.cell_stats(30, 10, 100, 100.0)
    grf = calibration.cell_stats(20, 20, 100, 80.0)
    cells = [{"verdict": calibration.verdict(ours, grf, 0.1, 0.25)}, {"verdict": None}]
    assert calibration.total_gap(cells) == pytest.approx(0.45)
    assert calibration.total_gap([{"verdict": None}]) is None
