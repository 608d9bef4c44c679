"""Linear algebra shared by the critics, the trust region and the sparsification."""

import numpy as np
from scipy.linalg import LinAlgError, cho_factor, cho_solve

from sb3_rkhs.common.constants import SCALE_EPS

#: Cholesky attempts of a positive semi-definite solve, the jitter raised after each failure
JITTER_RETRIES = 8


def solve_psd(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A x = b for a symmetric PSD A by Cholesky, raising a relative jitter until it factorises.

    :param A: (p, p) symmetric positive semi-definite matrix
    :param b: (p,) or (p, k) right-hand side
    """
    scale = max(float(np.mean(np.diag(A))), SCALE_EPS)
    jitter = 1e-10 * scale
    eye = np.eye(A.shape[0])
    for _ in range(JITTER_RETRIES):
        try:
            return cho_solve(cho_factor(A + jitter * eye, lower=True, check_finite=False), b, check_finite=False)
        except LinAlgError:
            jitter *= 100.0
    raise LinAlgError(f"a PSD system stayed singular with jitter up to {jitter:.3g}")
