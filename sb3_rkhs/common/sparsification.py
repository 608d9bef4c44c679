"""Kernel-matching-pursuit sparsification of a kernel expansion and its gradient, shared by the RKHS
controllers (RKHSActorCritic's Gaussian mean and RKHS1's exponential-family f).

KMP tolerances are relative: matching pursuit stops once the best remaining atom would lower the
squared approximation error by less than ``tolerance`` times the target's squared norm on the
fitting points (0 keeps adding atoms up to the budget).
"""

from collections.abc import Callable

import numpy as np

from sb3_rkhs.common.validation import check_int, check_real
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import SeparableKernel
from sb3_rkhs.matching_pursuit import fit_expansion, subsample


class KernelSparsification:
    """Mixin of an actor-critic whose policy is one kernel expansion (``policy.expansion``, ``policy.kernel``).

    The algorithm sets the attributes below in its constructor; this mixin validates them and does
    the two sparsifications of an iteration: the gradient to ``grad_max_centres`` centres and the
    stepped function back to ``max_centres``.

    :ivar max_centres: centre budget of the policy's function
    :ivar tolerance: relative KMP tolerance of the policy sparsification
    :ivar grad_max_centres: centre budget of the sparsified gradient (None: half of ``max_centres``)
    :ivar grad_tolerance: relative KMP tolerance of the gradient sparsification
    :ivar kmp_max_points: fitting points of each KMP call are subsampled to at most this many
    :ivar kmp_max_candidates: candidate centres of each KMP call are subsampled to at most this many
    """

    max_centres: int
    tolerance: float
    grad_max_centres: int | None
    grad_tolerance: float
    kmp_max_points: int
    kmp_max_candidates: int
    _rng: np.random.Generator | None

    def _validate_sparsification(self) -> None:
        """Validate the KMP budgets and tolerances (a ValueError naming the problem)."""
        check_int("max_centres", self.max_centres, 1)
        if self.grad_max_centres is not None:
            check_int("grad_max_centres", self.grad_max_centres, 1)
        check_int("kmp_max_points", self.kmp_max_points, 1)
        check_int("kmp_max_candidates", self.kmp_max_candidates, 1)
        for name in ("tolerance", "grad_tolerance"):
            check_real(
                name, getattr(self, name), 0.0, 1.0, high_open=True, expected="a relative KMP tolerance in [0, 1)"
            )

    @property
    def gradient_budget(self) -> int:
        """Centre budget of the sparsified gradient: ``grad_max_centres``, or half of ``max_centres``."""
        return self.grad_max_centres if self.grad_max_centres is not None else max(1, self.max_centres // 2)

    def _sparsify(
        self,
        kernel: SeparableKernel,
        points: np.ndarray,
        values: np.ndarray,
        candidates: np.ndarray,
        budget: int,
        tolerance: float,
    ) -> KernelExpansion:
        """KMP fit of the function with ``values`` at ``points``, with centres among ``candidates``."""
        return fit_expansion(
            kernel,
            points,
            values,
            candidates=candidates,
            max_centres=budget,
            rel_tol=tolerance,
            max_points=self.kmp_max_points,
            max_candidates=self.kmp_max_candidates,
            rng=self._rng,
        )

    def _sparse_gradient(
        self, kernel: SeparableKernel, points: np.ndarray, values_at: Callable[[np.ndarray], np.ndarray]
    ) -> KernelExpansion:
        """The gradient sparsified to :attr:`gradient_budget` centres among ``points``, fitted on at
        most ``kmp_max_points`` of them.

        The fitting points are drawn first, and the gradient is evaluated there only
        (``values_at(indices)``, an (n, m) array): a gradient with a centre per batch step is never
        evaluated on the whole batch, which would need an N × N kernel block.

        :param kernel: the kernel of the expansion to fit
        :param points: (N, ·) candidate centres and fitting points
        :param values_at: the gradient's values at ``points[indices]``
        """
        assert self._rng is not None
        keep = subsample(points.shape[0], self.kmp_max_points, self._rng)
        return fit_expansion(
            kernel,
            points[keep],
            values_at(keep),
            candidates=points,
            max_centres=self.gradient_budget,
            rel_tol=self.grad_tolerance,
            max_points=None,
            max_candidates=self.kmp_max_candidates,
            rng=self._rng,
        )

    def _sparse_step(
        self, function: KernelExpansion, direction: KernelExpansion, step: float, points: np.ndarray
    ) -> KernelExpansion:
        """f + η g, sparsified back to ``max_centres`` centres among f's and g's, fitted on those
        centres and on ``points`` (where the policy acts)."""
        updated = function + step * direction
        fit_points = np.concatenate([updated.centres, points])
        return self._sparsify(
            updated.kernel, fit_points, updated(fit_points), updated.centres, self.max_centres, self.tolerance
        )
