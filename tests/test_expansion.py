"""Tests for kernel expansions in the vector-valued RKHS of a separable kernel."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sb3_rkhs.expansion import KernelExpansion, unique_rows
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel

D, M = 2, 3
BANDWIDTH = np.array([0.7, 1.3])
# a fixed non-identity PSD action-correlation matrix
_A = np.array([[1.0, 0.4, -0.2], [0.0, 0.8, 0.5], [0.3, 0.0, 0.6]])
B = _A @ _A.T
KERNEL = SeparableKernel(ScalarKernel("rbf", BANDWIDTH), B)


def _expansions(n_max=6):
    return st.integers(0, n_max).flatmap(
        lambda n: st.builds(
            lambda c, a: KernelExpansion(KERNEL, c, a),
            arrays(np.float64, (n, D), elements=st.floats(-3, 3)),
            arrays(np.float64, (n, M), elements=st.floats(-5, 5)),
        )
    )


_points = arrays(np.float64, st.tuples(st.integers(1, 5), st.just(D)), elements=st.floats(-4, 4))
_scalars = st.floats(-10, 10)
SETTINGS = settings(max_examples=50, deadline=None)


def _scale(*fs):
    """A tolerance scale for identities between expansions: Σ|α| (kernel values are at most 1, ‖B‖ is O(1))."""
    return 1.0 + sum(float(np.abs(f.coefs).sum()) for f in fs)


def test_evaluate_matches_brute_force_sum():
    rng = np.random.default_rng(0)
    centres, coefs = rng.normal(size=(5, D)), rng.normal(size=(5, M))
    X = rng.normal(size=(4, D))
    f = KernelExpansion(KERNEL, centres, coefs)
    expected = np.zeros((4, M))
    for n, x in enumerate(X):
        for c, a in zip(centres, coefs, strict=True):
            kappa = math.exp(-0.5 * sum(((x[k] - c[k]) / BANDWIDTH[k]) ** 2 for k in range(D)))
            expected[n] += kappa * (B @ a)
    np.testing.assert_allclose(f(X), expected, rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(f.evaluate(X), f(X))


def test_zero_expansion_and_shapes():
    f = KernelExpansion.zeros(KERNEL, D)
    assert (f.n_centres, f.n_features, f.action_dim) == (0, D, M)
    np.testing.assert_array_equal(f(np.ones((3, D))), np.zeros((3, M)))
    assert f.norm() == 0.0
    with pytest.raises(ValueError, match=r"X must have shape \(N, 2\), got shape \(3, 3\)"):
        f(np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"X must have shape \(N, 2\), got shape \(2,\)"):
        f(np.ones(2))


def test_constructor_validation():
    with pytest.raises(ValueError, match="centres has 2 rows but coefs has 3"):
        KernelExpansion(KERNEL, np.zeros((2, D)), np.zeros((3, M)))
    with pytest.raises(ValueError, match="coefs has 2 columns, expected action_dim=3"):
        KernelExpansion(KERNEL, np.zeros((2, D)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"centres must be a 2-D array of shape \(n, d\)"):
        KernelExpansion(KERNEL, np.zeros(2), np.zeros((1, M)))
    with pytest.raises(ValueError, match="centres have 3 features but the kernel bandwidth expects 2"):
        KernelExpansion(KERNEL, np.zeros((1, 3)), np.zeros((1, M)))
    with pytest.raises(ValueError, match="only finite values"):
        KernelExpansion(KERNEL, np.zeros((1, D)), np.full((1, M), np.nan))
    with pytest.raises(TypeError, match="SeparableKernel"):
        KernelExpansion(ScalarKernel(), np.zeros((1, D)), np.zeros((1, M)))


def test_arrays_are_copied_and_read_only():
    centres, coefs = np.zeros((1, D)), np.ones((1, M))
    f = KernelExpansion(KERNEL, centres, coefs)
    coefs[0, 0] = 5.0
    assert f.coefs[0, 0] == 1.0
    with pytest.raises(ValueError):
        f.coefs[0, 0] = 2.0
    with pytest.raises(ValueError):
        f.centres[0, 0] = 2.0


@SETTINGS
@given(f=_expansions(), g=_expansions(), X=_points, c=_scalars)
def test_vector_space_laws(f, g, X, c):
    tol = 1e-10 * _scale(f, g) * (1 + abs(c))
    np.testing.assert_allclose((f + g)(X), f(X) + g(X), atol=tol, rtol=0)
    np.testing.assert_allclose((f - g)(X), f(X) - g(X), atol=tol, rtol=0)
    np.testing.assert_allclose((c * f)(X), c * f(X), atol=tol, rtol=0)
    np.testing.assert_allclose((f * c)(X), c * f(X), atol=tol, rtol=0)
    np.testing.assert_allclose((np.float64(c) * f)(X), c * f(X), atol=tol, rtol=0)
    np.testing.assert_allclose((-f)(X), -f(X), atol=tol, rtol=0)
    assert (f + g).n_centres == f.n_centres + g.n_centres


@SETTINGS
@given(f=_expansions(), g=_expansions(), h=_expansions(), a=_scalars)
def test_inner_product_is_symmetric_bilinear_and_psd(f, g, h, a):
    tol = 1e-9 * _scale(f, g, h) ** 2 * (1 + abs(a))
    assert f.inner(g) == pytest.approx(g.inner(f), abs=tol)
    assert (a * f + g).inner(h) == pytest.approx(a * f.inner(h) + g.inner(h), abs=tol)
    assert f.inner(f) >= -tol


@SETTINGS
@given(f=_expansions(), g=_expansions(), c=_scalars)
def test_norm_homogeneity_and_triangle_inequality(f, g, c):
    tol = 1e-6 * _scale(f, g) * (1 + abs(c))
    assert (c * f).norm() == pytest.approx(abs(c) * f.norm(), abs=tol)
    assert (f + g).norm() <= f.norm() + g.norm() + tol
    assert f.norm() == pytest.approx(math.sqrt(max(f.inner(f), 0.0)), abs=tol)


@SETTINGS
@given(f=_expansions(), x=arrays(np.float64, (D,), elements=st.floats(-4, 4)), k=st.integers(0, M - 1))
def test_reproducing_property(f, x, k):
    # <f, K(x, .) e_k> = f(x)_k, where K(x, .) e_k is the expansion with one centre x and coefficient e_k
    e_k = np.eye(M)[[k]]
    tol = 1e-10 * _scale(f)
    for kernel in (KERNEL, SeparableKernel(KERNEL.scalar, action_dim=M)):  # general B and B = I
        f_kernel = KernelExpansion(kernel, f.centres, f.coefs)
        probe = KernelExpansion(kernel, x[None, :], e_k)
        assert f_kernel.inner(probe) == pytest.approx(f_kernel(x[None, :])[0, k], abs=tol)


def test_incompatible_kernels_are_rejected():
    f = KernelExpansion(KERNEL, np.zeros((1, D)), np.ones((1, M)))
    # an equal but distinct kernel object is compatible
    same = SeparableKernel(ScalarKernel("rbf", BANDWIDTH.copy()), B.copy())
    g_same = KernelExpansion(same, np.ones((1, D)), np.ones((1, M)))
    x = np.zeros((1, D))
    np.testing.assert_allclose((f + g_same)(x), f(x) + g_same(x), rtol=1e-12)
    other = SeparableKernel(ScalarKernel("laplacian", BANDWIDTH), B)
    g = KernelExpansion(other, np.zeros((1, D)), np.ones((1, M)))
    with pytest.raises(ValueError, match="expansions use different kernels"):
        f + g
    with pytest.raises(ValueError, match="expansions use different kernels"):
        f.inner(g)
    isotropic = SeparableKernel(ScalarKernel("rbf", 1.0), action_dim=M)
    with pytest.raises(ValueError, match="different input dimensions: 2 and 3"):
        KernelExpansion(isotropic, np.zeros((1, 2)), np.ones((1, M))) + KernelExpansion(
            isotropic, np.zeros((1, 3)), np.ones((1, M))
        )
    with pytest.raises(TypeError):
        f * np.ones(3)


def test_unique_rows_keeps_first_occurrence_order():
    X = np.array([[2.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    first, inverse = unique_rows(X)
    np.testing.assert_array_equal(first, [0, 1, 3])
    np.testing.assert_array_equal(X[first][inverse], X)
