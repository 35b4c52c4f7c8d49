"""hila.habits.ShotHabits: the goalie's statistics of the forwards' shooting habits."""

import numpy as np
import pytest

from hila.habits import ShotHabits


def test_bins_are_the_thirds_of_the_mouth():
    h = ShotHabits(1, 3.0)                 # edges -3, -1, 1, 3
    np.testing.assert_allclose(h.edges, [-3.0, -1.0, 1.0, 3.0])
    np.testing.assert_allclose(h.centres, [-2.0, 0.0, 2.0])
    np.testing.assert_array_equal(h.bin_of([-3.0, -1.01, -1.0, 0.99, 1.0, 3.0]), [0, 0, 1, 1, 2, 2])


def test_hand_made_shots():
    h = ShotHabits(2, 3.0, prior=1.0)
    h.observe([0, 0, 0], [-2.5, -1.5, 0.5])
    np.testing.assert_array_equal(h.counts, [[2, 1, 0], [0, 0, 0]])
    np.testing.assert_allclose(h.sums[0], [-4.0, 0.5, 0.0])
    # tendency of shooter 0: (2+1, 1+1, 0+1) / (3 + 3) ; shooter 1 never seen: uniform.
    np.testing.assert_allclose(h.tendency(), [[3 / 6, 2 / 6, 1 / 6], [1 / 3, 1 / 3, 1 / 3]])
    # shooter 0: most frequent bin 0, y_hat = (-4.0 + 1 * -2.0) / (2 + 1) = -2.0;
    # shooter 1: all bins tie at the prior -> the centre bin, y_hat = (0 + 1 * 0) / 1 = 0.
    np.testing.assert_allclose(h.predict(), [-2.0, 0.0])
    np.testing.assert_allclose(h.predict(np.array([1, 0, 0])), [0.0, -2.0, -2.0])


def test_one_shot_with_the_prior():
    h = ShotHabits(1, 3.0, prior=1.0)
    h.observe(0, 2.8)
    # right bin 1 + 1 = 2 beats 1, 1; y_hat = (2.8 + 1 * 2.0) / (1 + 1) = 2.4
    assert h.most_frequent_bin().tolist() == [2]
    np.testing.assert_allclose(h.predict(0), 2.4)


def test_ties_go_to_the_centre_then_to_lower_y():
    h = ShotHabits(2, 3.0, prior=1.0)
    h.observe([0, 0, 1, 1], [-2.0, 2.0, -2.0, 0.0])
    # shooter 0: counts 2, 1, 2 -> left and right tie, equally far from the centre -> left (lower y)
    # shooter 1: counts 2, 2, 1 -> left and centre tie -> centre
    assert h.most_frequent_bin().tolist() == [0, 1]


def test_more_shots_override_the_prior():
    rng = np.random.default_rng(0)
    h = ShotHabits(3, 3.66, prior=2.0)
    sides = np.array([-1.0, 0.0, 1.0])
    shooter = rng.integers(0, 3, size=300)
    y = np.clip(sides[shooter] * 2.6 + rng.normal(0.0, 0.3, 300), -3.66, 3.66)
    h.observe(shooter, y)
    assert h.most_frequent_bin().tolist() == [0, 1, 2]
    assert h.predict()[0] < -1.22 and abs(h.predict()[1]) < 1.22 and h.predict()[2] > 1.22
    p = h.tendency()
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    assert (p > 0).all()


def test_prior_zero_without_data():
    h = ShotHabits(1, 3.0, prior=0.0)
    np.testing.assert_allclose(h.tendency(), [[1 / 3, 1 / 3, 1 / 3]])
    np.testing.assert_allclose(h.predict(), [0.0])
    h.observe(0, -2.5)
    np.testing.assert_allclose(h.predict(), [-2.5])


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="n_shooters"):
        ShotHabits(0, 3.0)
    with pytest.raises(ValueError, match="half_goal"):
        ShotHabits(1, -1.0)
    with pytest.raises(ValueError, match="prior"):
        ShotHabits(1, 3.0, prior=-1.0)
    h = ShotHabits(2, 3.0)
    with pytest.raises(ValueError, match="crossing y"):
        h.observe(0, 3.5)
    with pytest.raises(ValueError, match="crossing y"):
        h.observe(0, np.nan)
    with pytest.raises(ValueError, match="shooter must be in"):
        h.observe(2, 0.0)
    with pytest.raises(TypeError, match="integer"):
        h.observe(0.0, 0.0)
    with pytest.raises(ValueError, match="same shape"):
        h.observe([0, 1], [0.0])
    assert h.counts.sum() == 0                # nothing recorded by the refused calls
