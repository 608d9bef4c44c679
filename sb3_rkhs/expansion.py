"""Finite kernel expansions h(·) = Σ_i K(c_i, ·) α_i in the vector-valued RKHS of a separable kernel.

With K(s, s') = κ(s, s') B, a batch evaluation is h(S) = κ(S, C) α B, and the RKHS inner product
is ⟨f, g⟩ = Σ_ij α_iᵀ κ(c_i, c'_j) B β_j. Expansions are values: arithmetic returns new objects
and the stored ``centres`` and ``coefs`` arrays are read-only.
"""

import numbers

import numpy as np

from sb3_rkhs.kernels import SeparableKernel, row_chunks


def unique_rows(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the first occurrence of each distinct row, in order, and the inverse map.

    :param X: array of shape (n, d)
    :return: ``(first, inverse)`` with X[first] the distinct rows in first-occurrence order and
        X[first][inverse] == X
    """
    X = np.asarray(X)
    if X.shape[0] == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    _, first, inverse = np.unique(X, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return first[order], rank[inverse.reshape(-1)]


def _as_scalar(c: object) -> float | None:
    """``c`` as a float if it is a real scalar (Python, NumPy or 0-d array), else None."""
    if isinstance(c, numbers.Real) or (isinstance(c, np.ndarray) and c.shape == () and c.dtype.kind in "biuf"):
        return float(c)
    return None


class KernelExpansion:
    """h(·) = Σ_i κ(c_i, ·) B α_i with centres c_i ∈ R^d and coefficients α_i ∈ R^m.

    :param kernel: the separable kernel K = κ B
    :param centres: (n, d) centres
    :param coefs: (n, m) coefficients, m = ``kernel.action_dim``
    """

    __array_ufunc__ = None  # make ``numpy_scalar * expansion`` defer to __rmul__

    def __init__(self, kernel: SeparableKernel, centres: np.ndarray, coefs: np.ndarray) -> None:
        if not isinstance(kernel, SeparableKernel):
            raise TypeError(f"kernel must be a SeparableKernel, got {type(kernel).__name__}")
        centres = np.array(centres, dtype=np.float64)
        coefs = np.array(coefs, dtype=np.float64)
        if centres.ndim != 2:
            raise ValueError(f"centres must be a 2-D array of shape (n, d), got shape {centres.shape}")
        if coefs.ndim != 2:
            raise ValueError(f"coefs must be a 2-D array of shape (n, m), got shape {coefs.shape}")
        if centres.shape[0] != coefs.shape[0]:
            raise ValueError(f"centres has {centres.shape[0]} rows but coefs has {coefs.shape[0]}; they must match")
        if coefs.shape[1] != kernel.action_dim:
            raise ValueError(f"coefs has {coefs.shape[1]} columns, expected action_dim={kernel.action_dim}")
        d_kernel = kernel.scalar.n_features
        if d_kernel is not None and centres.shape[1] != d_kernel:
            raise ValueError(f"centres have {centres.shape[1]} features but the kernel bandwidth expects {d_kernel}")
        if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(coefs))):
            raise ValueError("centres and coefs must contain only finite values")
        centres.flags.writeable = False
        coefs.flags.writeable = False
        self.kernel = kernel
        self.centres = centres
        self.coefs = coefs
        self._scaled_centres: np.ndarray | None = None
        self._weights: np.ndarray | None = None

    @classmethod
    def zeros(cls, kernel: SeparableKernel, n_features: int) -> "KernelExpansion":
        """The zero function (no centres) on inputs of dimension ``n_features``.

        :param kernel: the separable kernel
        :param n_features: input dimension d
        """
        return cls(kernel, np.zeros((0, n_features)), np.zeros((0, kernel.action_dim)))

    @property
    def n_centres(self) -> int:
        """Number of centres n."""
        return self.centres.shape[0]

    @property
    def n_features(self) -> int:
        """Input dimension d."""
        return self.centres.shape[1]

    @property
    def action_dim(self) -> int:
        """Output dimension m."""
        return self.coefs.shape[1]

    def _check_inputs(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_features:
            raise ValueError(f"X must have shape (N, {self.n_features}), got shape {X.shape}")
        return X

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """h(X) = κ(X, C) α B, formed in row chunks when κ(X, C) is large (:func:`~sb3_rkhs.kernels.row_chunks`).

        :param X: (N, d) inputs
        :return: (N, m) values
        """
        X = self._check_inputs(X)
        if self.n_centres == 0:
            return np.zeros((X.shape[0], self.action_dim))
        if self._scaled_centres is None:  # computed once: an expansion is a value
            self._scaled_centres = self.kernel.scalar.scaled(self.centres)
            self._weights = self.coefs @ self.kernel.B
        scalar, centres, weights = self.kernel.scalar, self._scaled_centres, self._weights
        if not np.all(np.isfinite(X)):
            raise ValueError("X must contain only finite values")
        chunks = row_chunks(X.shape[0], self.n_centres)
        if len(chunks) == 1:
            return scalar.scaled_gram(scalar.scaled(X), centres) @ weights
        return np.concatenate([scalar.scaled_gram(scalar.scaled(X[chunk]), centres) @ weights for chunk in chunks])

    __call__ = evaluate

    def _check_compatible(self, other: "KernelExpansion") -> None:
        if not self.kernel.equivalent(other.kernel):
            raise ValueError(f"expansions use different kernels: {self.kernel!r} and {other.kernel!r}")
        if self.n_features != other.n_features:
            raise ValueError(f"expansions have different input dimensions: {self.n_features} and {other.n_features}")

    def __add__(self, other: object) -> "KernelExpansion":
        if not isinstance(other, KernelExpansion):
            return NotImplemented
        self._check_compatible(other)
        return KernelExpansion(
            self.kernel, np.vstack([self.centres, other.centres]), np.vstack([self.coefs, other.coefs])
        )

    def __sub__(self, other: object) -> "KernelExpansion":
        if not isinstance(other, KernelExpansion):
            return NotImplemented
        return self + other.scale(-1.0)

    def __neg__(self) -> "KernelExpansion":
        return self.scale(-1.0)

    def __mul__(self, c: object) -> "KernelExpansion":
        value = _as_scalar(c)
        if value is None:
            return NotImplemented
        return self.scale(value)

    __rmul__ = __mul__

    def scale(self, c: float) -> "KernelExpansion":
        """The function c·h (coefficients scaled by c).

        :param c: finite real scalar
        """
        value = _as_scalar(c)
        if value is None:
            raise TypeError(f"an expansion can only be scaled by a real scalar, got {type(c).__name__}")
        if not np.isfinite(value):
            raise ValueError(f"scale factor must be finite, got {value}")
        return KernelExpansion(self.kernel, self.centres, value * self.coefs)

    def inner(self, other: "KernelExpansion") -> float:
        """RKHS inner product ⟨f, g⟩ = Σ_ij α_iᵀ κ(c_i, c'_j) B β_j.

        :param other: expansion g with an equivalent kernel
        """
        self._check_compatible(other)
        if self.n_centres == 0 or other.n_centres == 0:
            return 0.0
        gram = self.kernel(self.centres, other.centres)
        return float(np.sum((self.coefs @ self.kernel.B) * (gram @ other.coefs)))

    def norm(self) -> float:
        """RKHS norm sqrt(⟨h, h⟩) (rounding below zero is clipped)."""
        return float(np.sqrt(max(self.inner(self), 0.0)))

    def __repr__(self) -> str:
        return (
            f"KernelExpansion(n_centres={self.n_centres}, n_features={self.n_features}, "
            f"action_dim={self.action_dim}, kernel={self.kernel!r})"
        )
