"""RKHSActorCritic: the paper's compatible RKHS actor-critic ("RKHS2") as a Stable-Baselines3 algorithm."""

from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.logger import Image, TensorBoardOutputFormat
from stable_baselines3.common.type_aliases import GymEnv

from sb3_rkhs.common import plotting
from sb3_rkhs.common.base import BaseKernelActorCritic, check_int
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.matching_pursuit import fit_expansion
from sb3_rkhs.rkhs_ac.policies import RKHSPolicy


class RKHSActorCritic(BaseKernelActorCritic):
    """Compatible RKHS actor-critic (Lever & Stafford, AISTATS 2015, Algorithm 1).

    The policy is N(c + h(s), diag σ²) with h in the vector-valued RKHS of K(s, s') = κ(s, s') B.
    Each iteration estimates the functional gradient (paper eq. 12) with a compatible kernel
    critic, sparsifies it by vector-valued kernel matching pursuit, takes a step chosen on the
    line-search grid, and sparsifies the policy back to ``max_centres`` centres.

    KMP tolerances are relative: matching pursuit stops once the best remaining atom would lower
    the squared approximation error by less than ``tolerance`` times the target's squared norm on
    the fitting points (0 keeps adding atoms up to the budget).

    :param policy: ``"RKHSPolicy"`` or the class; its representation (``kernel``, ``bandwidth``,
        ``bandwidth_scale``, ``B``) goes in ``policy_kwargs``
    :param env: the environment (Box observations and a bounded Box action space)
    :param max_centres: centre budget of the policy's mean
    :param tolerance: relative KMP tolerance δ of the policy sparsification
    :param grad_max_centres: centre budget of the sparsified gradient (None: half of ``max_centres``,
        the paper found sparsifying the gradient harder than the policy works best)
    :param grad_tolerance: relative KMP tolerance of the gradient sparsification
    :param kmp_max_points: fitting points of each KMP call are subsampled to at most this many
    :param kmp_max_candidates: candidate centres of each KMP call are subsampled to at most this many
    :param plot_interval: when a TensorBoard output is configured, log the image of the mean function
        (``policy/mean_function``, drawn by :func:`~sb3_rkhs.common.plotting.policy_mean_image`;
        more than two state dimensions are sliced through the start state of the latest batch) and
        the histogram of the coefficient norms ‖α_i‖ (``policy/coef_norms``) at iterations 1, 1 + N,
        1 + 2N, ...; None or 0 disables both
    :param kwargs: the actor-critic loop's hyperparameters, see :class:`BaseKernelActorCritic`
    """

    policy_aliases: ClassVar[dict[str, type]] = {"RKHSPolicy": RKHSPolicy}
    policy: RKHSPolicy

    def __init__(
        self,
        policy: str | type[RKHSPolicy],
        env: GymEnv | str | None,
        max_centres: int = 100,
        tolerance: float = 1e-4,
        grad_max_centres: int | None = None,
        grad_tolerance: float = 1e-3,
        kmp_max_points: int = 2000,
        kmp_max_candidates: int = 1000,
        plot_interval: int | None = 10,
        **kwargs: Any,
    ) -> None:
        self.max_centres = max_centres
        self.tolerance = tolerance
        self.grad_max_centres = grad_max_centres
        self.grad_tolerance = grad_tolerance
        self.kmp_max_points = kmp_max_points
        self.kmp_max_candidates = kmp_max_candidates
        self.plot_interval = plot_interval if plot_interval else None
        self._start_state: np.ndarray | None = None
        super().__init__(policy, env, **kwargs)

    def _check_hyperparameters(self) -> None:
        super()._check_hyperparameters()
        check_int("max_centres", self.max_centres, 1)
        if self.grad_max_centres is not None:
            check_int("grad_max_centres", self.grad_max_centres, 1)
        check_int("kmp_max_points", self.kmp_max_points, 1)
        check_int("kmp_max_candidates", self.kmp_max_candidates, 1)
        if self.plot_interval not in (None, 0):
            check_int("plot_interval", self.plot_interval, 1)
        for name in ("tolerance", "grad_tolerance"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and 0.0 <= value < 1.0):
                raise ValueError(f"{name} is a relative KMP tolerance and must be in [0, 1), got {value}")

    @property
    def gradient_budget(self) -> int:
        """Centre budget of the sparsified gradient: ``grad_max_centres``, or half of ``max_centres``."""
        return self.grad_max_centres if self.grad_max_centres is not None else max(1, self.max_centres // 2)

    # ----------------------------------------------------------------- representation hooks
    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        self.policy.initialize(batch.observations)
        self._start_state = batch.observations[0].copy()  # every collection starts from env.reset()

    def _state_gram(self, observations: np.ndarray, other: np.ndarray | None = None) -> np.ndarray:
        return self.policy.state_gram(observations, other)

    def _action_correlation(self) -> np.ndarray | None:
        return self.policy.kernel.B

    def _sparsify(self, points: np.ndarray, values: np.ndarray, candidates: np.ndarray, budget: int, tolerance: float) -> KernelExpansion:
        """KMP fit of the function with ``values`` at ``points``, with centres among ``candidates``."""
        return fit_expansion(
            self.policy.kernel,
            points,
            values,
            candidates=candidates,
            max_centres=budget,
            rel_tol=tolerance,
            max_points=self.kmp_max_points,
            max_candidates=self.kmp_max_candidates,
            rng=self._rng,
        )

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> KernelExpansion:
        """Eq. 12 as an expansion on the visited states, sparsified to ``grad_max_centres`` by KMP."""
        obs = batch.observations
        gradient = KernelExpansion(self.policy.kernel, obs, self._gaussian_coefficients(batch, weights))
        return self._sparsify(obs, gradient(obs), obs, self.gradient_budget, self.grad_tolerance)

    def _direction_values(self, direction: KernelExpansion, observations: np.ndarray) -> np.ndarray:
        return direction(observations)

    def _direction_norm(self, direction: KernelExpansion) -> float:
        return direction.norm()

    def _stepped_policy(self, direction: KernelExpansion, step: float) -> RKHSPolicy:
        return self.policy.with_mean(self.policy.expansion + step * direction)

    def _apply_step(self, direction: KernelExpansion, step: float, batch: EpisodeBatch) -> None:
        """h ← h + η ĝ, then KMP back to ``max_centres`` on the old centres, the new ones and the batch's states."""
        updated = self.policy.expansion + step * direction
        points = np.concatenate([updated.centres, batch.observations])
        self.policy.expansion = self._sparsify(points, updated(points), updated.centres, self.max_centres, self.tolerance)

    def _log_representation(self) -> None:
        self.logger.record("train/h_rkhs_norm", self.policy.expansion.norm())
        if not (self.plot_interval and (self._n_iterations - 1) % int(self.plot_interval) == 0):
            return
        if not any(isinstance(output, TensorBoardOutputFormat) for output in self.logger.output_formats):
            return
        tensorboard_only = ("stdout", "log", "json", "csv")
        if self.policy.n_centres > 0:
            norms = plotting.coefficient_norms(self.policy.expansion.coefs)
            self.logger.record("policy/coef_norms", th.as_tensor(norms), exclude=tensorboard_only)
        if plotting.matplotlib_available():
            image = plotting.policy_mean_image(self.policy, self._start_state)
            self.logger.record("policy/mean_function", Image(image, "HWC"), exclude=tensorboard_only)
