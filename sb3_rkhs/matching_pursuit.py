"""Vector-valued kernel matching pursuit with back-fitting (Vincent & Bengio 2002; paper §2.2).

Given targets Y (N×m) at N points and the scalar kernel columns g_j = κ(X, c_j) of M candidate
centres, the greedy loop scores every unselected candidate by the drop in Σ‖residual‖² that the
single atom would give, score_j = ‖Rᵀ g_j‖² / ‖g_j‖², adds the best one, and back-fits every
selected coefficient by ridge least squares, (G_Sᵀ G_S + ridge·I) γ = G_Sᵀ Y. The normal equations
are solved through a Cholesky factor grown by one row per atom (one triangular solve), so a
selection costs O(N·M·m).

Numerically dependent candidates: when the new Cholesky pivot² is at most
``dependence_tol · (‖g_j‖² + ridge)`` (the candidate lies, to that relative precision, in the span of
the selected columns, e.g. a duplicate), the candidate is excluded for good (its span test can only
get worse as the selection grows), recorded in ``MatchingPursuitResult.dependent`` and the next best
candidate is tried. The ridge is never raised, so ``jitter`` is the ridge that was asked for.
Columns whose squared norm is at most machine epsilon times the largest one are never selected.

For a separable operator-valued kernel K = κ B, :func:`fit_expansion` fits γ = α B against the
h-values directly and recovers α = γ B⁺.
"""

import logging
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import solve_triangular

from sb3_rkhs.common.linalg import solve_psd
from sb3_rkhs.common.validation import check_int, check_matrix, check_real
from sb3_rkhs.expansion import KernelExpansion, unique_rows
from sb3_rkhs.kernels import SeparableKernel

logger = logging.getLogger(__name__)

#: what the tolerances and the ridge must be
NONNEGATIVE = "a finite number >= 0"


@dataclass
class MatchingPursuitResult:
    """Outcome of :func:`matching_pursuit`.

    :param indices: selected candidate columns, in selection order, shape (k,)
    :param coefs: back-fitted coefficients of the selected columns, shape (k, m)
    :param residual_norms: Σ‖R‖² (squared Frobenius norm) before any atom and after each one, shape (k+1,);
        non-increasing up to rounding while the ridge is negligible (a large ridge trades residual
        for smaller coefficients, so the residual alone may then rise slightly)
    :param stopped: ``"tolerance"`` (best score ≤ tol), ``"budget"`` (max_atoms reached) or
        ``"exhausted"`` (no usable candidate left)
    :param jitter: the ridge added to the normal equations
    :param dependent: candidates excluded as numerically dependent on the selection, in the order found
    """

    indices: np.ndarray
    coefs: np.ndarray
    residual_norms: np.ndarray
    stopped: str
    jitter: float
    dependent: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))


class _IncrementalLeastSquares:
    """Ridge least squares on a growing set of columns via an incrementally extended Cholesky factor.

    Keeps the selected columns G_S (and their candidate ``indices``), L with
    L Lᵀ = G_Sᵀ G_S + ridge·I and Z = L⁻¹ G_Sᵀ Y, so that γ = L⁻ᵀ Z.
    """

    def __init__(self, Y: np.ndarray, capacity: int, ridge: float, dependence_tol: float) -> None:
        self.Y = Y
        self.ridge = ridge
        self.dependence_tol = dependence_tol
        self.size = 0
        self.indices: list[int] = []
        self.L = np.zeros((capacity, capacity))
        self.Z = np.zeros((capacity, Y.shape[1]))
        self.columns = np.zeros((Y.shape[0], capacity), order="F")

    def append(self, g: np.ndarray, g_sq: float, index: int) -> bool:
        """Add column g (‖g‖² = g_sq, candidate ``index``) unless numerically dependent; return whether added."""
        k = self.size
        diag = g_sq + self.ridge
        if k:
            w = solve_triangular(self.L[:k, :k], self.columns[:, :k].T @ g, lower=True, check_finite=False)
        else:
            w = np.zeros(0)
        pivot_sq = diag - float(w @ w)
        if not pivot_sq > self.dependence_tol * diag:
            return False
        pivot = np.sqrt(pivot_sq)
        self.L[k, :k] = w
        self.L[k, k] = pivot
        self.Z[k] = (g @ self.Y - w @ self.Z[:k]) / pivot
        self.columns[:, k] = g
        self.indices.append(index)
        self.size = k + 1
        return True

    def coefs(self) -> np.ndarray:
        """Back-fitted coefficients γ of shape (size, m)."""
        k = self.size
        return solve_triangular(self.L[:k, :k], self.Z[:k], lower=True, trans="T", check_finite=False)

    def fitted(self, coefs: np.ndarray) -> np.ndarray:
        """G_S γ of shape (N, m)."""
        return self.columns[:, : self.size] @ coefs


def _add_best(
    fit: _IncrementalLeastSquares,
    G: np.ndarray,
    col_sq: np.ndarray,
    scores: np.ndarray,
    tol: float,
    available: np.ndarray,
    dependent: list[int],
) -> str | None:
    """Append the best-scoring independent candidate to ``fit``; return a stop reason if there is none.

    Candidates found dependent are marked unavailable and recorded in ``dependent``.
    """
    while True:
        j = int(np.argmax(scores))
        if scores[j] == -np.inf:
            return "exhausted"
        if scores[j] <= tol:
            return "tolerance"
        available[j] = False
        if fit.append(G[:, j], float(col_sq[j]), j):
            return None
        dependent.append(j)
        scores[j] = -np.inf


def matching_pursuit(
    G: np.ndarray,
    Y: np.ndarray,
    max_atoms: int,
    tol: float = 0.0,
    ridge: float = 1e-10,
    dependence_tol: float = 1e-10,
) -> MatchingPursuitResult:
    """Vector-valued kernel matching pursuit with back-fitting on a precomputed kernel matrix.

    :param G: (N, M) kernel values between N evaluation points and M candidate centres
    :param Y: (N, m) targets
    :param max_atoms: budget of selected columns (≥ 1)
    :param tol: stop when the best score (drop in Σ‖R‖²) is at most tol
    :param ridge: ridge added to the normal equations of the back-fit
    :param dependence_tol: relative Cholesky pivot threshold below which a candidate counts as dependent
    """
    G = check_matrix(G, "G", "(N, M)")
    Y = check_matrix(Y, "Y", "(N, m)")
    if G.shape[0] != Y.shape[0]:
        raise ValueError(f"G has {G.shape[0]} rows (points) but Y has {Y.shape[0]}; they must match")
    max_atoms = check_int("max_atoms", max_atoms, 1)
    tol = check_real("tol", tol, 0.0, expected=NONNEGATIVE)
    ridge = check_real("ridge", ridge, 0.0, expected=NONNEGATIVE)
    dependence_tol = check_real("dependence_tol", dependence_tol, 0.0, expected=NONNEGATIVE)

    n_candidates = G.shape[1]
    col_sq = np.einsum("ij,ij->j", G, G)
    usable = col_sq > max(np.finfo(np.float64).eps * col_sq.max(initial=0.0), np.finfo(np.float64).tiny)
    safe_col_sq = np.where(usable, col_sq, 1.0)
    available = usable.copy()
    fit = _IncrementalLeastSquares(Y, min(max_atoms, n_candidates), ridge, dependence_tol)
    dependent: list[int] = []
    coefs = np.zeros((0, Y.shape[1]))
    residual = Y.copy()
    residual_norms = [float(np.sum(residual * residual))]
    while True:
        if fit.size == max_atoms:
            stopped = "budget"
            break
        if residual_norms[-1] <= tol:
            stopped = "tolerance"  # every score is at most Σ‖R‖²
            break
        if not available.any():
            stopped = "exhausted"
            break
        projections = np.ascontiguousarray(residual.T) @ G
        scores = np.where(available, np.einsum("ij,ij->j", projections, projections) / safe_col_sq, -np.inf)
        reason = _add_best(fit, G, col_sq, scores, tol, available, dependent)
        if reason is not None:
            stopped = reason
            break
        coefs = fit.coefs()
        residual = Y - fit.fitted(coefs)
        residual_norms.append(float(np.sum(residual * residual)))
    if dependent:
        logger.info(
            "matching pursuit excluded %d numerically dependent candidates (duplicate or ill-conditioned columns)",
            len(dependent),
        )
    return MatchingPursuitResult(
        indices=np.asarray(fit.indices, dtype=np.intp),
        coefs=coefs,
        residual_norms=np.asarray(residual_norms),
        stopped=stopped,
        jitter=ridge,
        dependent=np.asarray(dependent, dtype=np.intp),
    )


def subsample(n: int, limit: int | None, rng: np.random.Generator) -> np.ndarray:
    """Sorted indices of ``limit`` of n rows drawn without replacement (all rows when n ≤ limit or
    limit is None, without drawing from ``rng``).

    :param n: number of rows
    :param limit: the most rows to keep (None: all)
    :param rng: the generator of the draw
    """
    if limit is None or n <= limit:
        return np.arange(n)
    return np.sort(rng.choice(n, size=limit, replace=False))


def fit_expansion(
    kernel: SeparableKernel,
    X: np.ndarray,
    Y: np.ndarray,
    candidates: np.ndarray | None = None,
    max_centres: int = 100,
    tol: float = 0.0,
    ridge: float = 1e-10,
    max_points: int | None = 4000,
    max_candidates: int | None = 1000,
    rng: np.random.Generator | None = None,
    rel_tol: float = 0.0,
) -> KernelExpansion:
    """Sparse expansion h ≈ Y at X with centres chosen among ``candidates`` by matching pursuit.

    Y holds values of h (they already include the B factor). Matching pursuit fits γ = α B against
    Y with the scalar Gram columns κ(X, c_j), and α = γ B⁺. With a singular B, the fitted h is the
    projection of the fit onto the range of B (exact when the rows of Y lie in it).

    X is subsampled to ``max_points`` rows; the candidates (X after that subsample when None) are
    deduplicated and then subsampled to ``max_candidates`` rows, both without replacement using
    ``rng`` (default ``np.random.default_rng(0)``), so the result is deterministic given rng.

    :param kernel: the separable kernel K = κ B
    :param X: (N, d) evaluation points
    :param Y: (N, m) values of h at X
    :param candidates: (M, d) candidate centres; X when None
    :param max_centres: budget of centres (≥ 1)
    :param tol: matching pursuit tolerance on the drop in Σ‖residual‖² over the evaluation points
    :param ridge: ridge of the back-fit
    :param max_points: subsample X above this many rows (None: never)
    :param max_candidates: subsample the candidates above this many rows (None: never)
    :param rng: random generator for the subsamples
    :param rel_tol: tolerance relative to Σ‖Y‖² on the (subsampled) evaluation points; the larger
        of ``tol`` and ``rel_tol·Σ‖Y‖²`` applies
    """
    if not isinstance(kernel, SeparableKernel):
        raise TypeError(f"kernel must be a SeparableKernel, got {type(kernel).__name__}")
    X = check_matrix(X, "X", "(N, d)")
    Y = check_matrix(Y, "Y", "(N, m)")
    if X.shape[0] != Y.shape[0]:
        raise ValueError(f"X has {X.shape[0]} rows but Y has {Y.shape[0]}; they must match")
    if Y.shape[1] != kernel.action_dim:
        raise ValueError(f"Y has {Y.shape[1]} columns, expected action_dim={kernel.action_dim}")
    max_centres = check_int("max_centres", max_centres, 1)
    for limit, name in ((max_points, "max_points"), (max_candidates, "max_candidates")):
        if limit is not None:
            check_int(name, limit, 1)
    rng = np.random.default_rng(0) if rng is None else rng

    keep = subsample(X.shape[0], max_points, rng)
    X, Y = X[keep], Y[keep]
    if candidates is None:
        candidates = X
    else:
        candidates = check_matrix(candidates, "candidates", "(M, d)")
        if candidates.shape[1] != X.shape[1]:
            raise ValueError(f"candidates have {candidates.shape[1]} features but X has {X.shape[1]}")
    candidates = candidates[unique_rows(candidates)[0]]
    candidates = candidates[subsample(candidates.shape[0], max_candidates, rng)]
    if X.shape[0] == 0 or candidates.shape[0] == 0:
        return KernelExpansion.zeros(kernel, X.shape[1])
    tol = max(
        check_real("tol", tol, 0.0, expected=NONNEGATIVE),
        check_real("rel_tol", rel_tol, 0.0, expected=NONNEGATIVE) * float(np.sum(Y * Y)),
    )
    result = matching_pursuit(kernel(X, candidates), Y, max_centres, tol=tol, ridge=ridge)
    return KernelExpansion(kernel, candidates[result.indices], result.coefs @ kernel.B_pinv)


def backward_elimination(
    G: np.ndarray, Y: np.ndarray, budget: int, ridge: float = 1e-5, rounds: int = 4
) -> MatchingPursuitResult:
    """Sparse ridge least squares by backward elimination: the reverse greedy of matching pursuit.

    Starting from every candidate column, the columns whose removal raises the ridge least-squares
    residual least are dropped, in ``rounds`` rounds, until ``budget`` remain; their coefficients
    are then refitted. The cost of removing column j is β_j² / (A⁻¹)_jj (the exact increase of
    the penalised residual), read off one inverse of A = GᵀG + λI that each round downdates to
    the remaining columns (the inverse of a principal submatrix from the inverse of the whole).
    Matching pursuit adds the best atom one at a time; starting from an expansion that is already
    a good fit (a policy after a small step), dropping its least useful centres is cheaper and
    keeps more of the function.

    :param G: (N, M) kernel values between N fitting points and M candidate centres
    :param Y: (N, m) targets
    :param budget: the columns kept (≥ 1)
    :param ridge: ridge per fitting point (λ = ridge · N)
    :param rounds: rounds of removal (more: closer to one-at-a-time removal, and slower)
    :return: the kept columns (sorted) and their coefficients; ``residual_norms`` holds the
        residual of the final fit, ``stopped`` is ``"budget"``
    """
    G = check_matrix(G, "G", "(N, M)")
    Y = check_matrix(Y, "Y", "(N, m)")
    if G.shape[0] != Y.shape[0]:
        raise ValueError(f"G has {G.shape[0]} rows (points) but Y has {Y.shape[0]}; they must match")
    budget = check_int("budget", budget, 1)
    rounds = check_int("rounds", rounds, 1)
    lam = check_real("ridge", ridge, 0.0, expected=NONNEGATIVE) * G.shape[0]
    keep = np.arange(G.shape[1])
    gram, cross = G.T @ G, G.T @ Y
    n_remove = keep.size - budget
    if n_remove > 0:
        inverse = np.linalg.inv(gram + lam * np.eye(keep.size))
        per_round = -(-n_remove // rounds)
        removed = 0
        while removed < n_remove:
            beta = inverse @ cross[keep]
            cost = np.sum(beta**2, axis=1) / np.diag(inverse)
            drop = np.argsort(cost, kind="stable")[: min(per_round, n_remove - removed)]
            rest = np.setdiff1d(np.arange(keep.size), drop)
            # inverse of A's principal submatrix on `rest`: B_rr − B_rd B_dd⁻¹ B_dr
            b_rd = inverse[np.ix_(rest, drop)]
            inverse = inverse[np.ix_(rest, rest)] - b_rd @ np.linalg.solve(inverse[np.ix_(drop, drop)], b_rd.T)
            keep = keep[rest]
            removed += drop.size
    coefs = solve_psd(gram[np.ix_(keep, keep)] + lam * np.eye(keep.size), cross[keep])
    residual = Y - G[:, keep] @ coefs
    norms = np.array([float(np.sum(Y * Y)), float(np.sum(residual * residual))])
    return MatchingPursuitResult(indices=keep, coefs=coefs, residual_norms=norms, stopped="budget", jitter=lam)
