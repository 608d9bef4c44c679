"""Tests for vector-valued kernel matching pursuit and fit_expansion."""

import numpy as np
import pytest

from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel
from sb3_rkhs.matching_pursuit import fit_expansion, matching_pursuit


def _assert_finite(result):
    for array in (result.coefs, result.residual_norms):
        assert np.all(np.isfinite(array))


def _residual(G, Y, indices):
    """Σ‖Y − G_S γ‖² for the least-squares γ on the columns ``indices``."""
    GS = G[:, indices]
    gamma = np.linalg.lstsq(GS, Y, rcond=None)[0]
    return float(np.sum((Y - GS @ gamma) ** 2))


def test_full_budget_reproduces_a_target_expansion_on_the_candidates():
    rng = np.random.default_rng(0)
    candidates = rng.uniform(-1, 1, size=(25, 2))
    X = np.vstack([candidates, rng.uniform(-1, 1, size=(35, 2))])
    kernel = SeparableKernel(ScalarKernel("rbf", 0.3), action_dim=2)
    target = KernelExpansion(kernel, candidates, rng.normal(size=(25, 2)))
    Y = target(X)
    result = matching_pursuit(kernel(X, candidates), Y, max_atoms=25)
    _assert_finite(result)
    fitted = kernel(X, candidates[result.indices]) @ result.coefs
    assert np.max(np.abs(fitted - Y)) < 1e-6 * np.max(np.abs(Y))
    f = fit_expansion(kernel, X, Y, candidates=candidates, max_centres=25)
    X_test = rng.uniform(-1, 1, size=(50, 2))
    assert np.max(np.abs(f(X) - Y)) < 1e-6 * np.max(np.abs(Y))
    assert np.max(np.abs(f(X_test) - target(X_test))) < 1e-5 * np.max(np.abs(Y))


def test_residual_never_increases():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(80, 3))
    G = ScalarKernel("laplacian", 1.0)(X)
    Y = np.column_stack([np.sin(X[:, 0]), X[:, 1] * X[:, 2]])
    result = matching_pursuit(G, Y, max_atoms=60)
    norms = result.residual_norms
    assert norms.shape == (result.indices.size + 1,)
    assert norms[0] == pytest.approx(np.sum(Y**2))
    assert np.all(np.diff(norms) <= 1e-12 * norms[0])
    assert norms[-1] < 0.05 * norms[0]


def test_first_pick_equals_brute_force_search():
    rng = np.random.default_rng(2)
    G = rng.normal(size=(30, 8)) * 10 ** rng.uniform(-1, 1, size=8)  # atoms of very different norms
    Y = rng.normal(size=(30, 3))
    result = matching_pursuit(G, Y, max_atoms=1)
    single_atom_residuals = [_residual(G, Y, [j]) for j in range(8)]
    best = int(np.argmin(single_atom_residuals))
    assert result.indices.tolist() == [best]
    # the normalisation by ‖g_j‖² matters here: the largest raw correlation is another atom
    assert int(np.argmax(np.sum((Y.T @ G) ** 2, axis=0))) != best
    assert result.residual_norms[1] == pytest.approx(min(single_atom_residuals), rel=1e-9)
    assert result.stopped == "budget"


def test_joint_selection_differs_from_per_output_selection():
    # Targets y1 = e1 and y2 = e2 (N = 4). Candidate 0 covers output 1 well (cos² = 0.8 with y1) and
    # is useless for output 2; candidate 1 is the mirror image. Candidate 2 = (e1 + e2)/√2 is only
    # moderately good for each output (cos² = 0.5), so each output alone picks its specialist
    # (a drop of 0.8 > 0.5). Jointly, one atom's drop in Σ‖R‖² is the sum over outputs: 0.8 + 0 for
    # a specialist but 0.5 + 0.5 = 1.0 for candidate 2, so the vector-valued pursuit picks the shared
    # atom, which neither per-output run picks first.
    e = np.eye(4)
    cos, sin = np.sqrt(0.8), np.sqrt(0.2)
    G = np.column_stack([cos * e[0] + sin * e[2], cos * e[1] + sin * e[3], (e[0] + e[1]) / np.sqrt(2)])
    Y = e[:, :2]
    first_0 = matching_pursuit(G, Y[:, [0]], max_atoms=1).indices[0]
    first_1 = matching_pursuit(G, Y[:, [1]], max_atoms=1).indices[0]
    joint = matching_pursuit(G, Y, max_atoms=1)
    assert (first_0, first_1) == (0, 1)
    assert joint.indices[0] == 2
    total = float(np.sum(Y**2))
    joint_drop = total - joint.residual_norms[1]
    assert joint_drop == pytest.approx(1.0)
    for pick in (first_0, first_1):
        assert joint_drop >= total - _residual(G, Y, [pick]) + 0.19  # a per-output pick drops only 0.8


@pytest.mark.parametrize("ridge", [0.0, 1e-10])
def test_incremental_cholesky_backfit_equals_fresh_lstsq(ridge):
    rng = np.random.default_rng(3)
    G = rng.normal(size=(50, 30))
    Y = rng.normal(size=(50, 3))
    result = matching_pursuit(G, Y, max_atoms=12, ridge=ridge)
    assert result.indices.size == 12 and len(set(result.indices.tolist())) == 12
    assert result.jitter == ridge
    GS = G[:, result.indices]
    np.testing.assert_allclose(result.coefs, np.linalg.lstsq(GS, Y, rcond=None)[0], atol=1e-8)
    assert result.residual_norms[-1] == pytest.approx(np.sum((Y - GS @ result.coefs) ** 2), rel=1e-10)


def test_ridge_backfit_solves_the_regularised_normal_equations():
    rng = np.random.default_rng(4)
    G = rng.normal(size=(40, 20))
    Y = rng.normal(size=(40, 2))
    result = matching_pursuit(G, Y, max_atoms=8, ridge=5.0)
    GS = G[:, result.indices]
    expected = np.linalg.solve(GS.T @ GS + 5.0 * np.eye(8), GS.T @ Y)
    np.testing.assert_allclose(result.coefs, expected, atol=1e-10)


def test_zero_target_selects_nothing():
    G = np.random.default_rng(5).normal(size=(10, 6))
    result = matching_pursuit(G, np.zeros((10, 2)), max_atoms=5)
    assert result.indices.size == 0 and result.coefs.shape == (0, 2)
    assert result.stopped == "tolerance"
    np.testing.assert_array_equal(result.residual_norms, [0.0])


def test_duplicate_and_zero_columns_are_never_selected_twice():
    rng = np.random.default_rng(6)
    base = rng.normal(size=(20, 4))
    G = np.column_stack([base, base[:, :2], np.zeros(20)])  # columns 4, 5 duplicate 0, 1; column 6 is zero
    Y = base @ rng.normal(size=(4, 2)) + 0.1 * rng.normal(size=(20, 2))
    result = matching_pursuit(G, Y, max_atoms=7, ridge=0.0)
    _assert_finite(result)
    assert result.stopped == "exhausted"
    assert sorted(j % 4 for j in result.indices.tolist()) == [0, 1, 2, 3]  # one of each duplicate pair, never 6
    assert result.dependent.size == 2


def test_ill_conditioned_candidates_stay_finite_and_within_budget():
    rng = np.random.default_rng(7)
    base = rng.uniform(-1, 1, size=(5, 2))
    candidates = np.repeat(base, 40, axis=0) + 1e-9 * rng.normal(size=(200, 2))  # near-identical clusters
    X = np.repeat(base, 3, axis=0)  # duplicate evaluation points too
    kernel = SeparableKernel(ScalarKernel("rbf", 0.5), action_dim=2)
    Y = np.column_stack([np.cos(3 * X[:, 0]), X[:, 1]])
    for ridge in (0.0, 1e-10):
        result = matching_pursuit(kernel(X, candidates), Y, max_atoms=50, ridge=ridge)
        _assert_finite(result)
        assert result.indices.size <= 50
        assert len(set(result.indices.tolist())) == result.indices.size
        assert result.residual_norms[-1] < 1e-8 * result.residual_norms[0]
    f = fit_expansion(kernel, X, Y, candidates=candidates, max_centres=50)
    assert f.n_centres <= 50
    assert np.all(np.isfinite(f.coefs))
    assert np.max(np.abs(f(X) - Y)) < 1e-3


def test_fit_expansion_dedupes_duplicate_points_and_candidates():
    rng = np.random.default_rng(8)
    X = np.repeat(rng.normal(size=(15, 2)), 4, axis=0)
    kernel = SeparableKernel(ScalarKernel("matern32", 1.0), action_dim=1)
    Y = np.sin(X[:, :1])
    f = fit_expansion(kernel, X, Y, max_centres=100)
    assert f.n_centres <= 15
    assert np.unique(f.centres, axis=0).shape[0] == f.n_centres
    assert np.max(np.abs(f(X) - Y)) < 1e-6
    # the candidates are deduplicated before their subsample, so 15 candidates are the 15 distinct
    # points (a subsample of the 60 raw rows would miss some) and the fit stays exact
    f = fit_expansion(kernel, X, Y, max_centres=100, max_candidates=15)
    assert f.n_centres == 15
    assert np.max(np.abs(f(X) - Y)) < 1e-6


def test_fit_expansion_with_singular_B_recovers_h():
    rng = np.random.default_rng(9)
    V = rng.normal(size=(3, 2))
    B = V @ V.T  # rank-2 PSD 3×3
    kernel = SeparableKernel(ScalarKernel("rbf", np.array([0.6, 0.9])), B)
    centres = rng.uniform(-1, 1, size=(12, 2))
    target = KernelExpansion(kernel, centres, rng.normal(size=(12, 3)))
    X = np.vstack([centres, rng.uniform(-1, 1, size=(60, 2))])
    f = fit_expansion(kernel, X, target(X), candidates=centres, max_centres=12)
    X_test = rng.uniform(-1, 1, size=(40, 2))
    scale = np.max(np.abs(target(X)))
    assert np.max(np.abs(f(X) - target(X))) < 1e-6 * scale
    assert np.max(np.abs(f(X_test) - target(X_test))) < 1e-5 * scale


@pytest.mark.reproducibility
def test_fit_expansion_subsampling_is_deterministic_given_rng():
    rng = np.random.default_rng(10)
    X = rng.normal(size=(500, 2))
    kernel = SeparableKernel(ScalarKernel("rbf", 1.0), action_dim=1)
    Y = np.tanh(X[:, :1])
    kwargs = dict(max_centres=10, max_points=200, max_candidates=50)
    f1 = fit_expansion(kernel, X, Y, rng=np.random.default_rng(3), **kwargs)
    f2 = fit_expansion(kernel, X, Y, rng=np.random.default_rng(3), **kwargs)
    np.testing.assert_array_equal(f1.centres, f2.centres)
    np.testing.assert_array_equal(f1.coefs, f2.coefs)
    assert f1.n_centres == 10


def _smooth_expansion_with_300_centres(kernel, rng):
    """10 underlying centres, each split into 30 jittered copies carrying 1/30 of its coefficient."""
    underlying = rng.uniform(-2, 2, size=(10, 2))
    coefs = rng.normal(size=(10, 2))
    centres = np.repeat(underlying, 30, axis=0) + 0.01 * rng.normal(size=(300, 2))
    return KernelExpansion(kernel, centres, np.repeat(coefs, 30, axis=0) / 30)


def _sparsified(f, max_centres, points=None, tol=0.0):
    """f refitted by KMP with centres among its own, on its centres and ``points``: what the
    controllers do after every step (``KernelSparsification._sparse_step``)."""
    X = f.centres if points is None else np.vstack([f.centres, points])
    return fit_expansion(
        f.kernel, X, f(X), candidates=f.centres, max_centres=max_centres, tol=tol, max_points=None, max_candidates=None
    )


def test_sparsifying_300_centres_to_20():
    rng = np.random.default_rng(11)
    kernel = SeparableKernel(ScalarKernel("rbf", 0.8), action_dim=2)
    f = _smooth_expansion_with_300_centres(kernel, rng)
    g = _sparsified(f, 20)
    assert g.n_centres <= 20
    values = f(f.centres)
    assert np.sqrt(np.mean((g(f.centres) - values) ** 2)) < 1e-3 * np.sqrt(np.mean(values**2))
    # With extra points the budget still holds and the fit matches there too, less tightly: greedy
    # selection then favours atoms between the clusters, which the spread-out points reward.
    points = rng.uniform(-2, 2, size=(100, 2))
    h = _sparsified(f, 20, points)
    assert h.n_centres <= 20
    for P in (f.centres, points):
        values = f(P)
        assert np.sqrt(np.mean((h(P) - values) ** 2)) < 5e-2 * np.sqrt(np.mean(values**2))


def test_sparsifying_respects_the_budget_with_a_tolerance_and_is_exact_under_it():
    rng = np.random.default_rng(12)
    kernel = SeparableKernel(ScalarKernel("laplacian", 1.0), action_dim=2)
    f = _smooth_expansion_with_300_centres(kernel, rng)
    for tol in (1e-12, 1e-3, 1.0):
        assert _sparsified(f, 15, tol=tol).n_centres <= 15
    loose = _sparsified(f, 15, tol=1e3)  # a tolerance above every score stops at once
    assert loose.n_centres == 0
    # duplicate centres are merged: 5 centres, 3 distinct, fit exactly with a budget of 4
    small = KernelExpansion(kernel, np.vstack([f.centres[:3], f.centres[:2]]), rng.normal(size=(5, 2)))
    exact = _sparsified(small, 4, f.centres)
    assert exact.n_centres == 3
    np.testing.assert_allclose(exact(f.centres), small(f.centres), rtol=1e-6, atol=1e-8)


def test_input_validation():
    G, Y = np.ones((4, 3)), np.ones((4, 2))
    with pytest.raises(ValueError, match=r"G has 4 rows .* but Y has 5"):
        matching_pursuit(G, np.ones((5, 2)), 2)
    with pytest.raises(ValueError, match=r"Y must be a 2-D array of shape \(N, m\)"):
        matching_pursuit(G, np.ones(4), 2)
    with pytest.raises(ValueError, match="G must contain only finite values"):
        matching_pursuit(np.full((4, 3), np.nan), Y, 2)
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="max_atoms must be an integer >= 1"):
            matching_pursuit(G, Y, bad)
    with pytest.raises(ValueError, match="tol must be a finite number >= 0"):
        matching_pursuit(G, Y, 2, tol=-1.0)
    with pytest.raises(ValueError, match="ridge must be a finite number >= 0"):
        matching_pursuit(G, Y, 2, ridge=np.nan)
    kernel = SeparableKernel(ScalarKernel(), action_dim=2)
    with pytest.raises(ValueError, match="Y has 3 columns, expected action_dim=2"):
        fit_expansion(kernel, np.ones((4, 2)), np.ones((4, 3)))
    with pytest.raises(ValueError, match="candidates have 3 features but X has 2"):
        fit_expansion(kernel, np.ones((4, 2)), Y, candidates=np.ones((2, 3)))
    with pytest.raises(ValueError, match="max_centres must be an integer >= 1"):
        fit_expansion(kernel, np.ones((4, 2)), Y, max_centres=0)
