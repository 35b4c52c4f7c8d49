"""Tests of hila.fuzzy: validation, compositions (against scikit-fuzzy), memberships."""

import numpy as np
import pytest
import skfuzzy
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from skfuzzy.fuzzymath import maxmin_composition as sk_maxmin
from skfuzzy.fuzzymath import maxprod_composition as sk_maxprod

from hila.fuzzy import (
    check_H,
    check_H_prime,
    check_membership_matrix,
    closeness_membership,
    compose,
    fuzzy_level,
    initial_H,
    initial_H_prime,
    maxmin_composition,
    maxprod_composition,
    pass_probabilities,
    triangular_level_memberships,
)


def test_maxmin_by_hand():
    S = np.array([[0.2, 0.9], [1.0, 0.4]])
    R = np.array([[0.5], [0.7]])
    # row 0: max(min(.2,.5), min(.9,.7)) = max(.2, .7) = .7
    # row 1: max(min(1,.5), min(.4,.7)) = max(.5, .4) = .5
    np.testing.assert_allclose(maxmin_composition(S, R), [[0.7], [0.5]])
    # max-product: row 0: max(.1, .63) = .63; row 1: max(.5, .28) = .5
    np.testing.assert_allclose(maxprod_composition(S, R), [[0.63], [0.5]])


@pytest.mark.parametrize("shape", [(3, 4, 2), (11, 11, 1), (5, 2, 6), (1, 1, 1)])
def test_compositions_match_skfuzzy(shape):
    rng = np.random.default_rng(7)
    p, q, r = shape
    for _ in range(20):
        S, R = rng.random((p, q)), rng.random((q, r))
        np.testing.assert_allclose(maxmin_composition(S, R), sk_maxmin(S, R))
        np.testing.assert_allclose(maxprod_composition(S, R), sk_maxprod(S, R))
        np.testing.assert_allclose(compose(S, R, "maxprod"), sk_maxprod(S, R))


def test_composition_errors():
    with pytest.raises(ValueError, match="cannot compose"):
        maxmin_composition(np.zeros((2, 3)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="composition must be one of"):
        compose(np.zeros((2, 2)), np.zeros((2, 1)), "sum")


@pytest.mark.parametrize("bad", [1.5, -0.1, np.nan, np.inf, -np.inf])
def test_invalid_entries_raise(bad):
    H = np.zeros((3, 3))
    H[1, 2] = bad
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        check_H(H)
    Hp = np.full((3, 1), 0.5)
    Hp[0, 0] = bad
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        check_H_prime(Hp)


def test_shape_and_type_errors():
    with pytest.raises(ValueError, match="square"):
        check_H(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"\(n, 1\)"):
        check_H_prime(np.zeros(3))
    with pytest.raises(ValueError, match="4 rows"):
        check_H_prime(np.zeros((3, 1)), n_agents=4)
    with pytest.raises(TypeError, match="numeric"):
        check_membership_matrix(np.array([["a"]]))
    with pytest.raises(ValueError, match="positive integer"):
        initial_H(0)


def test_initial_matrices():
    H = initial_H(3, 0.2)
    assert H.shape == (3, 3) and np.all(np.diag(H) == 0) and H[0, 1] == 0.2
    assert initial_H_prime(4, 2).shape == (4, 2)


@given(arrays(np.float64, st.integers(1, 40), elements=st.floats(0, 1)),
       st.integers(2, 6))
@settings(max_examples=100, deadline=None)
def test_triangular_levels_match_skfuzzy_trimf(x, L):
    d = 1.0 / (L - 1)
    mu = triangular_level_memberships(x, L)
    for level in range(L):
        c = level * d
        np.testing.assert_allclose(mu[:, level], skfuzzy.trimf(x, [c - d, c, c + d]), atol=1e-12)
    # closed-form level == first argmax of the memberships (unless two levels tie
    # to rounding error, where either answer is a maximum)
    lev = fuzzy_level(x, L)
    best = mu.max(axis=1)
    assert np.all(mu[np.arange(x.size), lev] >= best - 1e-9)


def test_levels_by_hand():
    # L = 3: low [0,0,.5], medium [0,.5,1], high [.5,1,1]
    # x=.25: low .5, medium .5 -> tie -> low (0); x=.3: low .4, medium .6 -> 1
    # x=.75: medium .5, high .5 -> tie -> medium (1); x=.8 -> high (2)
    np.testing.assert_array_equal(fuzzy_level(np.array([0.0, 0.25, 0.3, 0.75, 0.8, 1.0]), 3),
                                  [0, 0, 1, 1, 2, 2])
    np.testing.assert_array_equal(fuzzy_level(np.array([0.0, 0.7, 1.0]), 1), [0, 0, 0])


def test_closeness_membership():
    d = np.array([0.0, 1.0, 2.0, 3.0, 10.0])
    # near=1, far=3: 1 up to 1, then linear: d=2 -> 0.5, 0 from 3 on
    np.testing.assert_allclose(closeness_membership(d, 1.0, 3.0), [1, 1, 0.5, 0, 0])
    with pytest.raises(ValueError, match="near < far"):
        closeness_membership(d, 3.0, 1.0)
    with pytest.raises(ValueError, match="non-negative"):
        closeness_membership(np.array([-1.0]), 0.0, 1.0)


def test_pass_probabilities():
    counts = np.array([[0, 3, 1], [0, 0, 0], [2, 2, 0]])
    # row 0: 3/4, 1/4; row 1: no passes -> zeros; row 2: 1/2, 1/2
    np.testing.assert_allclose(pass_probabilities(counts),
                               [[0, 0.75, 0.25], [0, 0, 0], [0.5, 0.5, 0]])
    with pytest.raises(ValueError, match="zero diagonal"):
        pass_probabilities(np.eye(2))
