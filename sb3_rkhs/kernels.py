"""Scalar kernels on states and the separable operator-valued kernel K(s, s') = κ(s, s') B.

Every scalar kernel here is stationary and works on inputs scaled per dimension by a bandwidth
vector b: a kernel is a profile φ applied to a distance between x / b and y / b,

- ``rbf`` (alias ``gaussian``): exp(−½ Σ_k ((x_k − y_k) / b_k)²),
- ``laplacian``: exp(−Σ_k |x_k − y_k| / b_k),
- ``matern32``: (1 + √3 r) exp(−√3 r) with r = ‖(x − y) / b‖₂.

Distances come from :func:`scipy.spatial.distance.cdist` (or ``pdist`` when Y is omitted, which
makes the Gram matrix exactly symmetric with an exact unit diagonal).
"""

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy.spatial.distance import cdist, pdist, squareform

from sb3_rkhs.common.validation import check_int, check_matrix

_SQRT3 = float(np.sqrt(3.0))

#: kernel blocks are formed in row chunks of at most this many entries (32 MiB of float64), so that
#: evaluating a function on many points, or the critic on a whole batch, needs bounded memory
CHUNK_ENTRIES = 2**22


def row_chunks(n_rows: int, n_cols: int) -> list[slice]:
    """Slices of ``range(n_rows)`` whose blocks of ``n_cols`` columns have at most
    :data:`CHUNK_ENTRIES` entries each (one slice when the whole block is that small).

    :param n_rows: rows of the block
    :param n_cols: columns of the block
    """
    step = max(1, CHUNK_ENTRIES // max(1, n_cols))
    return [slice(start, min(n_rows, start + step)) for start in range(0, n_rows, step)] or [slice(0, 0)]


def _check_pair(X: np.ndarray, Y: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
    """Validate X and Y (Y may be None) and check that their feature counts agree.

    :param X: array of shape (n_x, d)
    :param Y: array of shape (n_y, d), or None
    """
    X = check_matrix(X, "X", "(n_samples, n_features)")
    if Y is None:
        return X, None
    Y = check_matrix(Y, "Y", "(n_samples, n_features)")
    if X.shape[1] != Y.shape[1]:
        raise ValueError(f"X has {X.shape[1]} features but Y has {Y.shape[1]}; they must match")
    return X, Y


def validate_bandwidth(bandwidth: float | np.ndarray, n_features: int) -> np.ndarray:
    """Return the bandwidth as a positive, finite float64 array of shape (n_features,).

    :param bandwidth: a positive float (shared by every dimension) or an array of shape (n_features,)
    :param n_features: number of input dimensions d
    """
    check_int("n_features", n_features, 1)
    try:
        b = np.asarray(bandwidth, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"bandwidth must be a positive float or an array of shape ({n_features},), got {bandwidth!r}"
        ) from None
    if b.ndim == 0:
        b = np.full(n_features, float(b))
    elif b.shape != (n_features,):
        raise ValueError(f"bandwidth has shape {b.shape}, expected a scalar or shape ({n_features},)")
    if not np.all(np.isfinite(b) & (b > 0)):
        raise ValueError(f"bandwidth must be positive and finite, got {bandwidth!r}")
    return b


def _scaled_distances(X: np.ndarray, Y: np.ndarray | None, bandwidth: float | np.ndarray, metric: str) -> np.ndarray:
    """Pairwise ``metric`` distances between the rows of X / b and Y / b (Y = X when None).

    :param X: array of shape (n_x, d)
    :param Y: array of shape (n_y, d), or None for Y = X
    :param bandwidth: positive float or array of shape (d,)
    :param metric: a :func:`scipy.spatial.distance.cdist` metric name
    """
    X, Y = _check_pair(X, Y)
    b = validate_bandwidth(bandwidth, X.shape[1])
    if Y is None:
        return squareform(pdist(X / b, metric))
    return cdist(X / b, Y / b, metric)


def _rbf_profile(sq_dist: np.ndarray) -> np.ndarray:
    """exp(−½ r²) from squared scaled distances."""
    return np.exp(-0.5 * sq_dist)


def _laplacian_profile(l1_dist: np.ndarray) -> np.ndarray:
    """exp(−r) from cityblock scaled distances."""
    return np.exp(-l1_dist)


def _matern32_profile(dist: np.ndarray) -> np.ndarray:
    """(1 + √3 r) exp(−√3 r) from Euclidean scaled distances.

    Evaluated as exp(log1p(√3 r) − √3 r): log1p(s) ≤ s holds after rounding, so values never
    exceed 1.
    """
    s = _SQRT3 * dist
    return np.exp(np.log1p(s) - s)


class KernelForm(NamedTuple):
    """A stationary kernel as a profile of a distance between bandwidth-scaled inputs.

    :param metric: the :func:`scipy.spatial.distance.cdist` metric on x / b and y / b
    :param profile: the function of that distance that gives the kernel value
    """

    metric: str
    profile: Callable[[np.ndarray], np.ndarray]


#: the kernels by name: the one registry that every kernel lookup reads
KERNELS: dict[str, KernelForm] = {
    "rbf": KernelForm("sqeuclidean", _rbf_profile),
    "gaussian": KernelForm("sqeuclidean", _rbf_profile),
    "laplacian": KernelForm("cityblock", _laplacian_profile),
    "matern32": KernelForm("euclidean", _matern32_profile),
}


def gemm_sqeuclidean(X: np.ndarray, Y: np.ndarray, Y_sq_norms: np.ndarray | None = None) -> np.ndarray:
    """Squared Euclidean distances ‖x − y‖² = ‖x‖² + ‖y‖² − 2 xᵀy by one matrix product (as
    scikit-learn's ``euclidean_distances``), clipped at 0.

    Faster than ``cdist`` for more than a few dimensions; the rounding error grows with ‖x‖² and
    ‖y‖², so the inputs should be centred and scaled first (it is then ~1e-15 of a typical distance).

    :param X: (n_x, d) inputs
    :param Y: (n_y, d) inputs
    :param Y_sq_norms: (n_y,) ‖y‖², when already computed
    :return: (n_x, n_y) squared distances
    """
    y_sq = np.einsum("ij,ij->i", Y, Y) if Y_sq_norms is None else Y_sq_norms
    sq = np.einsum("ij,ij->i", X, X)[:, None] + y_sq[None, :]
    sq -= 2.0 * (X @ Y.T)
    return np.maximum(sq, 0.0, out=sq)


#: the kernels whose profile is a function of the squared Euclidean distance (``gemm_sqeuclidean`` serves them),
#: and the transform of the squared distance their profile takes
SQEUCLIDEAN_PROFILES: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "rbf": _rbf_profile,
    "gaussian": _rbf_profile,
    "matern32": lambda sq: _matern32_profile(np.sqrt(sq)),
}


def pairwise_kernel(
    name: str, X: np.ndarray, Y: np.ndarray | None = None, bandwidth: float | np.ndarray = 1.0
) -> np.ndarray:
    """Gram matrix of the kernel ``name`` (see :data:`KERNELS` and the module docstring).

    :param name: the kernel's name
    :param X: array of shape (n_x, d)
    :param Y: array of shape (n_y, d); None means Y = X
    :param bandwidth: positive float or per-dimension array of shape (d,)
    :return: Gram matrix of shape (n_x, n_y)
    """
    if name not in KERNELS:
        raise ValueError(f"unknown kernel {name!r}; expected one of {sorted(KERNELS)}")
    metric, profile = KERNELS[name]
    return profile(_scaled_distances(X, Y, bandwidth, metric))


def rbf_kernel(X: np.ndarray, Y: np.ndarray | None = None, bandwidth: float | np.ndarray = 1.0) -> np.ndarray:
    """Gaussian (RBF) kernel exp(−½ Σ_k ((x_k − y_k) / b_k)²), see :func:`pairwise_kernel`."""
    return pairwise_kernel("rbf", X, Y, bandwidth)


def laplacian_kernel(X: np.ndarray, Y: np.ndarray | None = None, bandwidth: float | np.ndarray = 1.0) -> np.ndarray:
    """Laplacian kernel exp(−Σ_k |x_k − y_k| / b_k), see :func:`pairwise_kernel`."""
    return pairwise_kernel("laplacian", X, Y, bandwidth)


def matern32_kernel(X: np.ndarray, Y: np.ndarray | None = None, bandwidth: float | np.ndarray = 1.0) -> np.ndarray:
    """Matérn ν = 3/2 kernel (1 + √3 r) exp(−√3 r) with r = ‖(x − y) / b‖₂, see :func:`pairwise_kernel`."""
    return pairwise_kernel("matern32", X, Y, bandwidth)


def median_bandwidth(X: np.ndarray, max_points: int = 1000) -> np.ndarray:
    """Per-dimension median heuristic for the bandwidth.

    For each dimension k the bandwidth is the median of |x_ik − x_jk| over all pairs i < j.
    Above ``max_points`` rows, the heuristic uses ``max_points`` evenly spaced rows (deterministic).
    A dimension whose median is 0 (constant or mostly constant data) falls back to the standard
    deviation of that dimension over all rows, and to 1.0 if that is 0 as well. With a single row
    there are no pairs and every dimension gets the fallback.

    :param X: states of shape (n_samples, d)
    :param max_points: the largest number of rows used for the pairwise medians
    :return: bandwidth array of shape (d,)
    """
    X = check_matrix(X, "X", "(n_samples, n_features)")
    sample = X[np.linspace(0, X.shape[0] - 1, max_points).round().astype(np.intp)] if X.shape[0] > max_points else X
    if sample.shape[0] >= 2:
        medians = np.array([np.median(pdist(sample[:, [k]], "cityblock")) for k in range(X.shape[1])])
    else:
        medians = np.zeros(X.shape[1])
    fallback = np.std(X, axis=0)
    fallback[fallback <= 0] = 1.0
    return np.where(medians > 0, medians, fallback)


class ScalarKernel:
    """A named stationary scalar kernel κ with a fixed bandwidth.

    A scalar ``bandwidth`` is isotropic: it is stored as a shape-(1,) array and applies to inputs of
    any dimension (``n_features`` is None). An array bandwidth of shape (d,) fixes the input
    dimension: inputs with another number of features raise ValueError.

    :param name: one of :data:`KERNELS` (``"rbf"``, ``"gaussian"``, ``"laplacian"``, ``"matern32"``)
    :param bandwidth: a positive float or a per-dimension array of shape (d,)
    """

    def __init__(self, name: str = "rbf", bandwidth: float | np.ndarray = 1.0) -> None:
        if name not in KERNELS:
            raise ValueError(f"unknown kernel {name!r}; expected one of {sorted(KERNELS)}")
        self.name = name
        shape = np.shape(bandwidth)
        if len(shape) > 1 or shape == (0,):
            raise ValueError(f"bandwidth must be a scalar or a non-empty array of shape (d,), got shape {shape}")
        self.isotropic = len(shape) == 0
        self.bandwidth = validate_bandwidth(bandwidth, 1 if self.isotropic else shape[0])

    @property
    def n_features(self) -> int | None:
        """The input dimension fixed by a per-dimension bandwidth, or None when isotropic."""
        return None if self.isotropic else self.bandwidth.shape[0]

    def bandwidth_for(self, n_features: int) -> np.ndarray:
        """The bandwidth as an array of shape (n_features,).

        :param n_features: input dimension d
        """
        return validate_bandwidth(self._bandwidth_arg, n_features)

    @property
    def _bandwidth_arg(self) -> float | np.ndarray:
        return float(self.bandwidth[0]) if self.isotropic else self.bandwidth

    def __call__(self, X: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
        """Gram matrix κ(X, Y) of shape (n_x, n_y); Y = X when None.

        :param X: array of shape (n_x, d)
        :param Y: array of shape (n_y, d), or None
        """
        return pairwise_kernel(self.name, X, Y, self._bandwidth_arg)

    def scaled(self, X: np.ndarray) -> np.ndarray:
        """X / b: the inputs in bandwidth units, as :meth:`scaled_gram` takes them.

        :param X: a validated (n, d) float64 array
        """
        return X / self.bandwidth_for(X.shape[1])

    def scaled_gram(self, X_scaled: np.ndarray, Y_scaled: np.ndarray) -> np.ndarray:
        """κ(X, Y) from inputs already divided by the bandwidth (:meth:`scaled`), without validation.

        The same arithmetic as :meth:`__call__` with a Y (``cdist`` on the scaled inputs, then the
        profile), for the hot paths that evaluate one function at many small batches: an
        expansion's scaled centres are computed once.

        :param X_scaled: (n_x, d) X / b, finite
        :param Y_scaled: (n_y, d) Y / b, finite
        """
        metric, profile = KERNELS[self.name]
        return profile(cdist(X_scaled, Y_scaled, metric))

    def equivalent(self, other: object) -> bool:
        """Whether ``other`` is a ScalarKernel computing the same function.

        :param other: object to compare with
        """
        return (
            isinstance(other, ScalarKernel)
            and KERNELS[self.name] == KERNELS[other.name]
            and self.isotropic == other.isotropic
            and np.array_equal(self.bandwidth, other.bandwidth)
        )

    def __repr__(self) -> str:
        bandwidth = self._bandwidth_arg if self.isotropic else self.bandwidth.tolist()
        return f"ScalarKernel(name={self.name!r}, bandwidth={bandwidth!r})"


class SeparableKernel:
    """Separable operator-valued kernel K(s, s') = κ(s, s') B.

    B is a symmetric positive semi-definite (m, m) matrix encoding correlations between the m action
    dimensions. It is symmetrised exactly on construction, and its Moore–Penrose pseudo-inverse is
    computed once (``B_pinv``), used to recover coefficients α = γ B⁺ from fitted γ = α B.

    :param scalar: the scalar kernel κ on states
    :param B: (m, m) PSD matrix; the identity of size ``action_dim`` when None
    :param action_dim: m; required when B is None, checked against B otherwise
    """

    def __init__(self, scalar: ScalarKernel, B: np.ndarray | None = None, action_dim: int | None = None) -> None:
        if not isinstance(scalar, ScalarKernel):
            raise TypeError(f"scalar must be a ScalarKernel, got {type(scalar).__name__}")
        if action_dim is not None:
            check_int("action_dim", action_dim, 1)
        if B is None:
            if action_dim is None:
                raise ValueError("SeparableKernel needs B or action_dim (B then defaults to the identity)")
            B = np.eye(action_dim)
        B = np.array(B, dtype=np.float64)
        if B.ndim != 2 or B.shape[0] != B.shape[1] or B.shape[0] == 0:
            raise ValueError(f"B must be a square (m, m) matrix with m >= 1, got shape {B.shape}")
        if action_dim is not None and B.shape[0] != action_dim:
            raise ValueError(
                f"B has shape {B.shape} but action_dim is {action_dim}; expected ({action_dim}, {action_dim})"
            )
        if not np.all(np.isfinite(B)):
            raise ValueError("B must contain only finite values")
        scale = max(1.0, float(np.max(np.abs(B))))
        asymmetry = float(np.max(np.abs(B - B.T)))
        if asymmetry > 1e-8 * scale:
            raise ValueError(f"B must be symmetric; max |B - B.T| is {asymmetry:.3g}")
        B = 0.5 * (B + B.T)
        eigenvalues = np.linalg.eigvalsh(B)
        if eigenvalues[0] < -1e-10 * max(1.0, float(eigenvalues[-1]), float(-eigenvalues[0])):
            raise ValueError(f"B must be positive semi-definite; its smallest eigenvalue is {eigenvalues[0]:.3g}")
        self.scalar = scalar
        self.B = B
        self.B_pinv = np.linalg.pinv(B, hermitian=True)
        self.action_dim = B.shape[0]

    def __call__(self, X: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
        """Scalar Gram matrix κ(X, Y) of shape (n_x, n_y); the B factor is applied by the expansion.

        :param X: array of shape (n_x, d)
        :param Y: array of shape (n_y, d), or None for Y = X
        """
        return self.scalar(X, Y)

    def equivalent(self, other: object) -> bool:
        """Whether ``other`` is the same kernel or one with an equivalent κ and an equal B.

        :param other: object to compare with
        """
        return self is other or (
            isinstance(other, SeparableKernel)
            and self.scalar.equivalent(other.scalar)
            and np.array_equal(self.B, other.B)
        )

    def __repr__(self) -> str:
        return f"SeparableKernel(scalar={self.scalar!r}, B={self.B.tolist()!r})"
