"""Tests for the scalar kernels, the median heuristic and the separable kernel."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sb3_rkhs.kernels import (
    KERNELS,
    ScalarKernel,
    SeparableKernel,
    laplacian_kernel,
    matern32_kernel,
    median_bandwidth,
    rbf_kernel,
    validate_bandwidth,
)


def _brute_force(X, Y, bandwidth, kind):
    """Double loop over pairs with the textbook formula of each kernel."""
    K = np.empty((len(X), len(Y)))
    for i, x in enumerate(X):
        for j, y in enumerate(Y):
            z = [(x[k] - y[k]) / bandwidth[k] for k in range(len(x))]
            if kind == "rbf":
                K[i, j] = math.exp(-0.5 * sum(v * v for v in z))
            elif kind == "laplacian":
                K[i, j] = math.exp(-sum(abs(v) for v in z))
            else:
                r = math.sqrt(sum(v * v for v in z))
                K[i, j] = (1 + math.sqrt(3) * r) * math.exp(-math.sqrt(3) * r)
    return K


@pytest.mark.parametrize(
    "kind, func", [("rbf", rbf_kernel), ("laplacian", laplacian_kernel), ("matern32", matern32_kernel)]
)
def test_gram_matches_brute_force(kind, func):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(5, 3))
    Y = rng.normal(size=(4, 3))
    bandwidth = np.array([0.5, 1.0, 2.5])
    close = dict(rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(func(X, Y, bandwidth), _brute_force(X, Y, bandwidth, kind), **close)
    np.testing.assert_allclose(func(X, bandwidth=bandwidth), _brute_force(X, X, bandwidth, kind), **close)
    # a scalar bandwidth is shared by every dimension
    np.testing.assert_allclose(func(X, Y, 0.7), _brute_force(X, Y, [0.7] * 3, kind), **close)


def test_gaussian_is_an_alias_of_rbf():
    X = np.random.default_rng(1).normal(size=(6, 2))
    np.testing.assert_array_equal(ScalarKernel("gaussian", 0.8)(X), ScalarKernel("rbf", 0.8)(X))
    assert set(KERNELS) == {"rbf", "gaussian", "laplacian", "matern32"}


_states = st.integers(1, 4).flatmap(
    lambda d: st.tuples(
        arrays(np.float64, st.tuples(st.integers(1, 8), st.just(d)), elements=st.floats(-10, 10)),
        arrays(np.float64, (d,), elements=st.floats(-6, 3).map(lambda e: 10.0**e)),
    )
)


@settings(max_examples=50, deadline=None)
@given(data=_states, name=st.sampled_from(["rbf", "laplacian", "matern32"]))
def test_gram_is_symmetric_psd_bounded_with_unit_diagonal(data, name):
    X, bandwidth = data
    K = ScalarKernel(name, bandwidth)(X)
    n = X.shape[0]
    np.testing.assert_array_equal(K, K.T)
    assert np.all((K >= 0) & (K <= 1))
    np.testing.assert_array_equal(np.diag(K), np.ones(n))
    assert np.linalg.eigvalsh(K)[0] >= -1e-8 * n


@settings(max_examples=50, deadline=None)
@given(data=_states, name=st.sampled_from(["rbf", "laplacian", "matern32"]))
def test_cross_gram_is_consistent_with_the_square_gram(data, name):
    X, bandwidth = data
    kernel = ScalarKernel(name, bandwidth)
    np.testing.assert_allclose(kernel(X, X), kernel(X), rtol=1e-12, atol=0)


def test_median_bandwidth_known_answer_and_fallbacks():
    X = np.array(
        [
            [0.0, 0.0, 5.0, 0.0],
            [1.0, 10.0, 5.0, 0.0],
            [3.0, 10.0, 5.0, 0.0],
            [3.0, 10.0, 5.0, 0.0],
            [3.0, 10.0, 5.0, 1.0],
        ]
    )
    # dim 0: pairwise |differences| 1,3,3,3,2,2,2,0,0,0 -> median 2
    # dim 1: four 10s and six 0s among the 10 pairs -> median 0 -> std of [0,10,10,10,10] = 4
    # dim 2: constant -> median 0 and std 0 -> 1.0
    # dim 3: six 0s and four 1s -> median 0 -> std of [0,0,0,0,1] = 0.4
    np.testing.assert_allclose(median_bandwidth(X), [2.0, 4.0, 1.0, 0.4], rtol=1e-12)
    np.testing.assert_array_equal(median_bandwidth(np.ones((1, 3))), np.ones(3))


def test_median_bandwidth_subsamples_evenly_spaced_rows():
    X = np.random.default_rng(3).normal(size=(2500, 2))
    rows = X[np.linspace(0, 2499, 1000).round().astype(int)]
    expected = [np.median(np.abs(rows[:, k, None] - rows[None, :, k])[np.triu_indices(1000, 1)]) for k in range(2)]
    np.testing.assert_allclose(median_bandwidth(X), expected, rtol=1e-12)
    # the median |x - x'| of a standard normal is sqrt(2) * 0.6745
    np.testing.assert_allclose(median_bandwidth(X), np.sqrt(2) * 0.6745, rtol=0.1)


def test_validate_bandwidth():
    np.testing.assert_array_equal(validate_bandwidth(2.0, 3), [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(validate_bandwidth([1.0, 2.0], 2), [1.0, 2.0])
    for bad in (0.0, -1.0, np.nan, np.inf, [1.0, -2.0]):
        with pytest.raises(ValueError, match="bandwidth must be positive and finite"):
            validate_bandwidth(bad, 2)
    with pytest.raises(ValueError, match=r"bandwidth has shape \(3,\), expected a scalar or shape \(2,\)"):
        validate_bandwidth([1.0, 2.0, 3.0], 2)
    with pytest.raises(ValueError, match="bandwidth must be a positive float or an array"):
        validate_bandwidth("auto", 2)


def test_scalar_kernel_bandwidth_handling():
    rng = np.random.default_rng(4)
    isotropic = ScalarKernel("rbf", 0.5)
    assert isotropic.n_features is None
    for d in (1, 2, 5):
        X, Y = rng.normal(size=(3, d)), rng.normal(size=(4, d))
        np.testing.assert_allclose(isotropic(X, Y), _brute_force(X, Y, [0.5] * d, "rbf"), rtol=1e-12, atol=1e-15)
    per_dim = ScalarKernel("rbf", np.array([0.5, 2.0]))
    assert per_dim.n_features == 2
    assert per_dim(rng.normal(size=(3, 2))).shape == (3, 3)
    with pytest.raises(ValueError, match=r"expected a scalar or shape \(3,\)"):
        per_dim(rng.normal(size=(3, 3)))
    with pytest.raises(ValueError, match="bandwidth must be positive and finite"):
        ScalarKernel("rbf", -1.0)
    with pytest.raises(ValueError, match=r"scalar or a non-empty array of shape \(d,\)"):
        ScalarKernel("rbf", np.ones((2, 2)))
    valid = r"\['gaussian', 'laplacian', 'matern32', 'rbf'\]"
    with pytest.raises(ValueError, match=rf"unknown kernel 'poly'; expected one of {valid}"):
        ScalarKernel("poly")


def test_kernel_input_validation():
    with pytest.raises(ValueError, match=r"X must be a 2-D array of shape \(n_samples, n_features\)"):
        rbf_kernel(np.ones(3))
    with pytest.raises(ValueError, match="X has 2 features but Y has 3"):
        rbf_kernel(np.ones((2, 2)), np.ones((2, 3)))
    with pytest.raises(ValueError, match="only finite values"):
        rbf_kernel(np.array([[np.nan]]))


def test_separable_kernel_defaults_and_pinv():
    scalar = ScalarKernel("rbf", 1.0)
    kernel = SeparableKernel(scalar, action_dim=3)
    np.testing.assert_array_equal(kernel.B, np.eye(3))
    assert kernel.action_dim == 3
    X = np.random.default_rng(5).normal(size=(4, 2))
    np.testing.assert_array_equal(kernel(X), scalar(X))
    B = np.array([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 0.0]])  # singular PSD
    singular = SeparableKernel(scalar, B)
    np.testing.assert_allclose(singular.B_pinv, np.linalg.pinv(B), atol=1e-12)
    np.testing.assert_allclose(B @ singular.B_pinv @ B, B, atol=1e-12)


def test_separable_kernel_validation():
    scalar = ScalarKernel()
    with pytest.raises(ValueError, match="needs B or action_dim"):
        SeparableKernel(scalar)
    with pytest.raises(ValueError, match="positive semi-definite; its smallest eigenvalue is -1"):
        SeparableKernel(scalar, np.diag([1.0, -1.0]))
    with pytest.raises(ValueError, match=r"B must be symmetric; max \|B - B.T\| is 1"):
        SeparableKernel(scalar, np.array([[1.0, 1.0], [0.0, 1.0]]))
    with pytest.raises(ValueError, match=r"B must be a square \(m, m\) matrix with m >= 1, got shape \(2, 3\)"):
        SeparableKernel(scalar, np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"B has shape \(2, 2\) but action_dim is 3; expected \(3, 3\)"):
        SeparableKernel(scalar, np.eye(2), action_dim=3)
    with pytest.raises(ValueError, match="B must contain only finite values"):
        SeparableKernel(scalar, np.array([[np.inf]]))
    with pytest.raises(ValueError, match="action_dim must be an integer >= 1"):
        SeparableKernel(scalar, action_dim=0)
    # rounding-level asymmetry and negative eigenvalues are accepted (and B is symmetrised)
    B = np.array([[1.0, 0.5 + 1e-12], [0.5, 0.25]])
    kernel = SeparableKernel(scalar, B)
    np.testing.assert_array_equal(kernel.B, kernel.B.T)


def test_gemm_squared_distances_match_cdist():
    from scipy.spatial.distance import cdist

    from sb3_rkhs.kernels import gemm_sqeuclidean

    rng = np.random.default_rng(0)
    X, Y = rng.normal(size=(40, 7)), rng.normal(size=(30, 7))
    np.testing.assert_allclose(gemm_sqeuclidean(X, Y), cdist(X, Y, "sqeuclidean"), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(gemm_sqeuclidean(X, Y, np.sum(Y * Y, axis=1)), cdist(X, Y, "sqeuclidean"), atol=1e-12)
    assert np.all(gemm_sqeuclidean(X, X) >= 0) and np.allclose(np.diag(gemm_sqeuclidean(X, X)), 0, atol=1e-12)
