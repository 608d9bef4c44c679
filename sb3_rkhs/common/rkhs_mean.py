"""What every learner of an RKHS-mean Gaussian policy (:class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`)
shares, whatever its step rule: the step direction in H_K (a kernel expansion and the linear part's
change), the start state kept for the mean-function picture, and the logs (RKHS norms, the picture
and the coefficient histogram in TensorBoard)."""

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import torch as th
from stable_baselines3.common.logger import Image, TensorBoardOutputFormat

from sb3_rkhs.common import plotting
from sb3_rkhs.common.base import BaseKernelActorCritic
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.validation import check_int
from sb3_rkhs.expansion import KernelExpansion

if TYPE_CHECKING:
    from sb3_rkhs.rkhs_ac.policies import RKHSPolicy


@dataclass
class RKHSDirection:
    """A step direction in H_K: a kernel expansion, and the linear part's change (None without one).

    :param expansion: the kernel part
    :param linear: (d + 1, m) the change of the linear part's weights W, or None
    """

    expansion: KernelExpansion
    linear: np.ndarray | None = None

    def norm(self) -> float:
        """The RKHS norm: the kernel part's and the linear part's (Frobenius, the linear kernel's RKHS)."""
        linear = 0.0 if self.linear is None else float(np.sum(self.linear**2))
        return float(np.sqrt(self.expansion.norm() ** 2 + linear))


class RKHSMeanMixin(BaseKernelActorCritic):
    """The start state, the validation of ``plot_interval`` and the ``train/*`` and ``policy/*`` logs
    of a learner of :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`."""

    policy: "RKHSPolicy"
    plot_interval: int | None

    def _init_state(self) -> None:
        super()._init_state()
        self._start_state: np.ndarray | None = None

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        if self.plot_interval is not None:
            check_int("plot_interval", self.plot_interval, 0)

    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        super()._prepare_policy(batch)
        self._start_state = batch.observations[0].copy()

    def _log_update(self, direction: RKHSDirection) -> None:
        """The RKHS norms of the step and of h; every ``plot_interval`` iterations, with a TensorBoard
        output, the picture of the mean (``policy/mean_function``) and the histogram of ‖α_i‖."""
        policy = self.policy
        self.logger.record("train/grad_rkhs_norm", direction.norm())
        self.logger.record(
            "train/h_rkhs_norm", RKHSDirection(policy.function, policy.linear_weights if policy.linear else None).norm()
        )
        if not (self.plot_interval and (self._n_iterations - 1) % int(self.plot_interval) == 0):
            return
        if not any(isinstance(output, TensorBoardOutputFormat) for output in self.logger.output_formats):
            return
        tensorboard_only = ("stdout", "log", "json", "csv")
        if policy.n_centres > 0:
            norms = plotting.coefficient_norms(policy.function.coefs)
            self.logger.record("policy/coef_norms", th.as_tensor(norms), exclude=tensorboard_only)
        if plotting.matplotlib_available():
            image = plotting.policy_mean_image(policy, self._start_state)
            self.logger.record("policy/mean_function", Image(image, "HWC"), exclude=tensorboard_only)
