"""The critics: the compatible critic (paper §2.3) with an optional kernel state-value baseline, and
a kernel value function fitted on its own (for GAE advantages).

The advantage is modelled in the RKHS of the compatible kernel
K_h((s,a),(s',a')) = (Σ⁻¹(a−h(s)))ᵀ K(s,s') Σ⁻¹(a'−h(s')), whose Gram matrix on a batch is
κ(S,S) ∘ (U B Uᵀ) with U the rows Σ⁻¹(a_t − h(s_t)). Compatible features have zero mean under
π, so the critic models the advantage, not Q (Sutton et al. 1999; Peters & Schaal 2008); the
state-value baseline V is fitted jointly, by kernel ridge regression on the sum kernel
K_V + K_h, or replaced by the batch mean.

Choice (documented): the compatible kernel is built from the whitened noise Σ^{-1/2}(a − h(s)),
which spans the same function class as Σ⁻¹(a − h(s)) but keeps the Gram matrix O(1) as σ decays,
so the ridge has the same meaning at every iteration. Targets are standardised for the same reason.
"""

import logging
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.linalg import LinAlgError, cho_factor, cho_solve

from sb3_rkhs.common.constants import SCALE_EPS
from sb3_rkhs.common.linalg import JITTER_RETRIES, solve_psd
from sb3_rkhs.common.validation import check_memory
from sb3_rkhs.kernels import ScalarKernel, row_chunks
from sb3_rkhs.matching_pursuit import matching_pursuit

logger = logging.getLogger(__name__)

BASELINES = ("kernel", "constant", "none")


CRITIC_METHODS = ("ridge", "kmp")

#: (N, M + d + 1) arrays the value function's fit holds at once: Φ and the kernel block it is built from
VALUE_ARRAYS = 2


def compatible_gram(
    state_gram: np.ndarray, noise: np.ndarray, B: np.ndarray | None = None, noise_cols: np.ndarray | None = None
) -> np.ndarray:
    """Gram matrix of the compatible kernel: ``state_gram ∘ (U B Vᵀ)``, with V = U unless given.

    :param state_gram: (N, M) scalar kernel κ(S, S') (or the parametric features' Φ Φ'ᵀ)
    :param noise: (N, m) rows u_t (Σ⁻¹(a_t − h(s_t)), or its whitened form)
    :param B: (m, m) PSD action-correlation matrix; identity when None
    :param noise_cols: (M, m) the columns' rows v_j (None: the square Gram matrix, V = U)
    """
    other = noise if noise_cols is None else noise_cols
    action_gram = noise @ other.T if B is None else noise @ B @ other.T
    return state_gram * action_gram


class CompatibleFactors(Protocol):
    """What a representation computes once per batch so that any block of the critic's compatible
    Gram matrix can be formed (the whole of it, or rows × a subset of fitting points)."""

    def gram(self, rows: np.ndarray | None, cols: np.ndarray | None, state_gram: np.ndarray) -> np.ndarray:
        """The block of the compatible Gram matrix.

        :param rows: batch indices of the rows (None: all, with ``cols`` None too: the square matrix)
        :param cols: batch indices of the columns
        :param state_gram: κ(S_rows, S_cols), the state kernel's block
        """
        ...


@dataclass
class CriticFit:
    """Result of a critic fit on one batch.

    :param advantages: (N,) Â(z_t) at the batch points
    :param values: (N,) baseline V(s_t) at the batch points
    :param weights: (N,) dual weights β_t of the fit (zero where KMP did not select the point)
    :param value_mean: constant part of V; with the kernel baseline V(s) = value_mean + Σ_j β_j κ(s_j, s)
    :param r2: coefficient of determination of V + Â on the targets
    :param n_atoms: number of points with a non-zero weight
    """

    advantages: np.ndarray
    values: np.ndarray
    weights: np.ndarray
    value_mean: float
    r2: float
    n_atoms: int


def _ridge_solve(gram: np.ndarray, targets: np.ndarray, ridge: float) -> np.ndarray:
    """Solve (gram + ridge·I) β = targets by Cholesky, raising the jitter if the matrix is not PD."""
    jitter = ridge
    scale = max(float(np.mean(np.diag(gram))), 1.0)
    for _ in range(JITTER_RETRIES):
        try:
            factor = cho_factor(gram + jitter * np.eye(gram.shape[0]), lower=True, check_finite=False)
            return cho_solve(factor, targets, check_finite=False)
        except LinAlgError:
            jitter = max(jitter * 10.0, 1e-8 * scale)
            logger.info("critic Gram matrix not positive definite; retrying with jitter %.3g", jitter)
    raise LinAlgError(f"critic Gram matrix stayed singular with jitter up to {jitter:.3g}")


def fit_critic(
    state_gram: np.ndarray,
    compat_gram: np.ndarray,
    targets: np.ndarray,
    baseline: str = "kernel",
    method: str = "ridge",
    ridge: float = 0.1,
    max_atoms: int = 200,
    rng: np.random.Generator | None = None,
    max_candidates: int = 1000,
) -> CriticFit:
    """Fit G ≈ V(s) + Â(s, a) on a batch.

    :param state_gram: (N, N) κ(S, S), the baseline's kernel (ignored unless ``baseline="kernel"``)
    :param compat_gram: (N, N) compatible Gram matrix (see :func:`compatible_gram`)
    :param targets: (N,) returns-to-go G_t
    :param baseline: ``"kernel"`` (joint fit on K_V + K_h), ``"constant"`` (batch mean) or ``"none"``
    :param method: ``"ridge"`` (kernel ridge regression) or ``"kmp"`` (kernel matching pursuit)
    :param ridge: ridge on the standardised targets (the noise variance in units of their variance)
    :param max_atoms: KMP budget of points
    :param rng: random generator for the KMP candidate subsample
    :param max_candidates: KMP candidates are subsampled to at most this many points
    """
    targets = np.asarray(targets, dtype=float)
    mean = float(targets.mean()) if baseline != "none" else 0.0
    scale = float(targets.std())
    scale = scale if scale > SCALE_EPS else 1.0
    y = (targets - mean) / scale
    gram = compat_gram + state_gram if baseline == "kernel" else compat_gram
    n = targets.shape[0]
    weights = np.zeros(n)
    if not np.any(y):
        n_atoms = 0
    elif method == "ridge":
        weights = _ridge_solve(gram, y, ridge)
        n_atoms = n
    else:
        rng = np.random.default_rng(0) if rng is None else rng
        candidates = np.arange(n) if n <= max_candidates else np.sort(rng.choice(n, max_candidates, replace=False))
        result = matching_pursuit(
            gram[:, candidates], y[:, None], max_atoms=min(max_atoms, candidates.size), ridge=ridge
        )
        weights[candidates[result.indices]] = result.coefs[:, 0]
        n_atoms = int(result.indices.size)
    advantages = compat_gram @ weights
    values_std = state_gram @ weights if baseline == "kernel" else np.zeros(n)
    residual = y - advantages - values_std
    total = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(residual @ residual) / total if total > 0 else 0.0
    return CriticFit(
        advantages=scale * advantages,
        values=mean + scale * values_std,
        weights=scale * weights,
        value_mean=mean,
        r2=r2,
        n_atoms=n_atoms,
    )


def standardised_features(observations: np.ndarray, mean: np.ndarray, std: np.ndarray, clip: float) -> np.ndarray:
    """[clip((S − mean) / std, ±clip); 1]: the (N, d + 1) features of a linear function of the standardised states.

    :param observations: (N, d) states
    :param mean: (d,) the states' mean
    :param std: (d,) their standard deviation (positive)
    :param clip: the clip, in standard deviations
    """
    z = np.clip((observations - mean) / std, -clip, clip)
    return np.hstack([z, np.ones((observations.shape[0], 1))])


@dataclass
class KernelValueFunction:
    """V(s) = mean + scale · (κ(s, C) w + f(s)ᵀ u), with f the standardised states' linear features.

    A value function on its own: the kernel, the centres and the standardisation are its own
    copies, so it stays the same function when the policy's kernel changes.

    :param kernel: the state kernel κ (the policy's, when fitted)
    :param centres: (M, d) centres C
    :param weights: (M,) their weights w
    :param linear_weights: (d + 1,) the linear part's weights u
    :param feature_mean: (d,) mean of the standardisation
    :param feature_std: (d,) standard deviation of the standardisation
    :param mean: the targets' mean
    :param scale: the targets' standard deviation
    :param clip: the standardised states' clip
    """

    kernel: ScalarKernel
    centres: np.ndarray
    weights: np.ndarray
    linear_weights: np.ndarray
    feature_mean: np.ndarray
    feature_std: np.ndarray
    mean: float
    scale: float
    clip: float = 5.0

    def _features(self, observations: np.ndarray) -> np.ndarray:
        return standardised_features(observations, self.feature_mean, self.feature_std, self.clip)

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        """V at an (N, d) batch of states, as (N,); the kernel block is formed in row chunks."""
        values = self._features(observations) @ self.linear_weights
        for chunk in row_chunks(observations.shape[0], self.centres.shape[0]):
            values[chunk] += self.kernel(observations[chunk], self.centres) @ self.weights
        return self.mean + self.scale * values


def fit_value_function(
    kernel: ScalarKernel,
    observations: np.ndarray,
    targets: np.ndarray,
    n_centres: int,
    ridge: float,
    rng: np.random.Generator,
    clip: float = 5.0,
) -> tuple[KernelValueFunction, float]:
    """Fit V to targets by kernel ridge regression in the subset-of-regressors form (Nyström).

    The centres are ``n_centres`` of the states drawn without replacement, and the regression is
    on the features [κ(s, C), f(s)] with the RKHS penalty ridge · (wᵀ κ(C, C) w + ‖u‖²):
    (Φᵀ Φ / N + ridge · R) θ = Φᵀ y / N on the standardised targets y. Its cost is O(N M²) and its
    memory O(N M), however large the batch.

    :param kernel: the state kernel κ
    :param observations: (N, d) states
    :param targets: (N,) regression targets (λ-returns)
    :param n_centres: the most centres M
    :param ridge: the ridge, relative to the standardised targets' unit variance
    :param rng: generator of the centres' draw
    :param clip: the standardised states' clip of the linear features
    :return: the value function, and the R² of its fit on the standardised targets
    """
    targets = np.asarray(targets, dtype=float)
    n = observations.shape[0]
    # Φ, the kernel block it is built from, and the normal equations: check before allocating them
    check_memory("value_centres", n_centres, VALUE_ARRAYS, n, min(n, n_centres) + observations.shape[1] + 1)
    mean, std = float(targets.mean()), float(targets.std())
    scale = std if std > SCALE_EPS else 1.0
    y = (targets - mean) / scale
    centres = observations[np.sort(rng.choice(n, size=min(n, n_centres), replace=False))]
    feature_mean = observations.mean(axis=0)
    feature_std = observations.std(axis=0)
    feature_std = np.where(feature_std > SCALE_EPS, feature_std, 1.0)
    phi = np.hstack(
        [kernel(observations, centres), standardised_features(observations, feature_mean, feature_std, clip)]
    )
    m = centres.shape[0]
    penalty = np.zeros((phi.shape[1], phi.shape[1]))
    penalty[:m, :m] = kernel(centres)
    penalty[m:, m:] = np.eye(phi.shape[1] - m)
    theta = solve_psd(phi.T @ phi / n + ridge * penalty, phi.T @ y / n)
    residual = y - phi @ theta
    r2 = 1.0 - float(residual @ residual) / n if np.any(y) else 0.0
    value = KernelValueFunction(kernel, centres, theta[:m], theta[m:], feature_mean, feature_std, mean, scale, clip)
    return value, r2
