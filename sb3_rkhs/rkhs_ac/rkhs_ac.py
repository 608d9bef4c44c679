"""RKHSActorCritic: the paper's compatible RKHS actor-critic ("RKHS2") as a Stable-Baselines3 algorithm."""

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch as th
from scipy.linalg import block_diag
from stable_baselines3.common.logger import Image, TensorBoardOutputFormat
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_rkhs.common import plotting
from sb3_rkhs.common.gaussian import GaussianKernelActorCritic, IncrementBasis
from sb3_rkhs.common.rollout import EpisodeBatch
from sb3_rkhs.common.sparsification import KernelSparsification
from sb3_rkhs.common.validation import check_choice, check_int, check_memory, check_positive, check_real
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.matching_pursuit import backward_elimination, subsample
from sb3_rkhs.rkhs_ac.policies import RKHSPolicy

#: how the trust region brings the expansion back to ``max_centres`` centres
COMPRESSIONS = ("backward", "kmp")

#: (N, p) arrays a trust-region batch holds at once in its basis of p functions: the features Φ, the
#: kernel block they are built from, and the per-step regression targets
BASIS_ARRAYS = 3

#: the paper's Algorithm 1 as this class ran it before the trust region became the default: whole
#: episodes, returns-to-go regressed jointly by the kernel baseline and the compatible critic, the
#: vanilla functional gradient (eq. 12) with the importance-sampled line search, σ decayed per
#: iteration, KMP to 100 centres, and the pure RBF mean on a tenth of each state range.
#: ``RKHSActorCritic("RKHSPolicy", env, **PAPER_SETTINGS)`` reproduces its results number for number.
PAPER_SETTINGS: dict[str, Any] = {
    "n_steps": None,
    "n_episodes": 10,
    "advantage": "returns",
    "step_size": "importance",
    "gradient": "vanilla",
    "sigma_mode": "decay",
    "sigma_decay": 0.93,
    "sigma_lr": 0.1,
    "max_centres": 100,
    "tolerance": 1e-4,
    "policy_kwargs": {"bandwidth": "range", "linear": False, "sigma_init": 0.5},
}


def _add_on_dictionary(function: KernelExpansion, step: KernelExpansion, eta: float) -> KernelExpansion:
    """f + η g, with g's leading centres f's own (the trust region's basis) merged into f's coefficients."""
    n = function.n_centres
    if step.n_centres >= n and np.array_equal(step.centres[:n], function.centres):
        coefs = eta * step.coefs
        coefs[:n] += function.coefs
        return KernelExpansion(function.kernel, step.centres, coefs)
    return function + eta * step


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


class RKHSActorCritic(KernelSparsification, GaussianKernelActorCritic):
    """Compatible RKHS actor-critic (Lever & Stafford, AISTATS 2015, Algorithm 1).

    The policy is N(c + h(s), diag σ²) with h in the vector-valued RKHS of K(s, s') = κ(s, s') B.
    Each iteration estimates the functional gradient (paper eq. 12) with a compatible kernel
    critic, sparsifies it by vector-valued kernel matching pursuit, takes a step chosen on the
    line-search grid, and sparsifies the policy back to ``max_centres`` centres.

    What the policy *is* goes in ``policy_kwargs`` (see :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`):
    ``kernel``, ``bandwidth``, ``bandwidth_scale``, ``B`` and the initial ``sigma_init``. How it
    learns is this constructor's.

    KMP tolerances are relative: matching pursuit stops once the best remaining atom would lower
    the squared approximation error by less than ``tolerance`` times the target's squared norm on
    the fitting points (0 keeps adding atoms up to the budget).

    :param policy: ``"RKHSPolicy"`` or the class
    :param env: the environment (Box observations and a bounded Box action space)
    :param gamma: discount factor γ in (0, 1]
    :param n_steps: env steps per env per batch, as PPO collects them (episodes cross batches, a cut
        one is bootstrapped with V); ``"auto"``: batches of about
        min(1024, max(256, budget // 40)) steps over all envs for a learn() call of ``budget``
        steps, evened out to fill the budget, unless ``n_episodes`` is given; None:
        batches of n_episodes whole episodes
    :param n_episodes: whole episodes collected per iteration (rounded up to a multiple of the number of envs)
    :param advantage: ``"gae"`` (GAE(λ) from a kernel value function fitted on its own) or
        ``"returns"`` (the paper's returns-to-go, regressed jointly by the kernel baseline and the
        compatible critic)
    :param gae_lambda: λ of GAE(λ)
    :param normalize_advantage: scale the advantages to zero mean and unit variance over the batch
        before the trust-region steps
    :param value_centres: the GAE value function is kernel ridge regression on this many of the
        batch's states (subset of regressors) plus a linear part
    :param value_ridge: ridge of the GAE value function's kernel regression, relative to the standardised targets
    :param step_size: ``"importance"`` (per-decision self-normalised importance sampling of the
        line-search grid on the current batch, no extra env steps), ``"line_search"`` (each
        candidate is scored on fresh episodes; those env steps count in ``num_timesteps``), or a
        fixed step in action half-ranges: a float, an SB3 schedule or a ``"lin_X"`` string
    :param n_epochs: the most natural steps per batch with ``step_size="trust_region"``
    :param step_kl: the KL of each natural step of the trust region (mean over the batch's states)
    :param target_kl: the trust region: the natural steps stop before the KL from the batch's policy exceeds it
    :param clip_range: the trust-region steps ignore the samples whose importance weight left [1 −
        clip_range, 1 + clip_range] in the direction of their advantage (PPO's clipping)
    :param grad_ridge: ridge of the natural-gradient regression of the trust-region steps, relative
        to its features' scale
    :param n_step_candidates: size of the line-search grid η_k = 0.01 (1.1^k − 1) + 1e-7
    :param line_search_episodes: episodes per candidate with ``step_size="line_search"``
    :param line_search_deterministic: score rollout candidates with their mean action (True) or by sampling
    :param min_ess_fraction: the importance line search considers candidates only until the
        effective sample size of the episode weights falls below this fraction of the episodes
    :param sigma_mode: ``"decay"`` (σ ← max(σ_min, σ·decay) per iteration), ``"schedule"``
        (``sigma_schedule``) or ``"gradient"`` (a likelihood-ratio step on log σ)
    :param sigma_schedule: with ``sigma_mode="schedule"``, σ as a fraction of each action
        half-range after each update (a float, a schedule or ``"lin_X"``); the first batch uses
        the policy's ``sigma_init``
    :param sigma_decay: multiplicative σ decay per iteration, in (0, 1]
    :param sigma_min: floor of σ as a fraction of the half-range
    :param sigma_lr: step on log σ in ``"gradient"`` mode
    :param baseline: ``"kernel"`` (V fitted jointly with the critic on K_V + K_h), ``"constant"`` or ``"none"``
    :param critic: ``"ridge"`` or ``"kmp"`` (kernel matching pursuit) fit of the compatible critic
    :param critic_ridge: ridge of the critic fit, in units of the return variance
    :param critic_max_centres: budget of points of the KMP critic
    :param critic_max_points: the critic is fitted on at most this many of the batch's steps (a subset
        drawn without replacement beyond it), so that its Gram matrices stay bounded
    :param gradient: ``"vanilla"`` (paper eq. 12, coefficients Â(z_t)Σ⁻¹(a_t − h(s_t))) or
        ``"natural"`` (the compatible critic's weights, the natural gradient; Kakade 2001)
    :param bootstrap_truncated: bootstrap returns with V where an episode is truncated, not terminated
    :param max_centres: centre budget of the policy's mean
    :param tolerance: relative KMP tolerance δ of the policy sparsification
    :param grad_max_centres: centre budget of the sparsified gradient (None: half of ``max_centres``,
        the paper found sparsifying the gradient harder than the policy works best)
    :param grad_tolerance: relative KMP tolerance of the gradient sparsification
    :param grad_centres: the trust-region steps move the mean in the span of this many of the batch's
        states (the kernel part) and of the linear part
    :param compression: how the trust region brings the expansion back to max_centres centres:
        ``"backward"`` (backward elimination, the reverse greedy of matching pursuit) or ``"kmp"``
        (matching pursuit, as the paper's steps)
    :param compression_ridge: ridge of the backward elimination's least squares, per fitting point
    :param drift_tolerance: the trust region refreshes the state statistics (and refits the mean)
        once a standard deviation changed by a factor e^drift_tolerance or a mean moved by
        drift_tolerance standard deviations
    :param kmp_max_points: fitting points of each KMP call are subsampled to at most this many
    :param kmp_max_candidates: candidate centres of each KMP call are subsampled to at most this many
    :param plot_interval: when a TensorBoard output is configured, log the image of the mean function
        (``policy/mean_function``, drawn by :func:`~sb3_rkhs.common.plotting.policy_mean_image`;
        more than two state dimensions are sliced through the start state of the latest batch) and
        the histogram of the coefficient norms ‖α_i‖ (``policy/coef_norms``) at iterations 1, 1 + N,
        1 + 2N, ...; None or 0 disables both
    :param n_threads: BLAS threads used during ``learn`` (None: the library default; 1 by default,
        see :class:`~sb3_rkhs.common.base.BaseKernelActorCritic`)
    :param policy_kwargs: keyword arguments of :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy`
    :param stats_window_size: window of episodes for ``rollout/ep_rew_mean``
    :param tensorboard_log: TensorBoard log folder
    :param seed: random seed
    :param verbose: 0 none, 1 training information, 2 debug
    :param device: torch device (the numerics are numpy; torch is used only by the save format)
    :param _init_setup_model: whether to build the policy at construction
    """

    policy_aliases: ClassVar[dict[str, type]] = {"RKHSPolicy": RKHSPolicy}
    policy: RKHSPolicy

    def __init__(
        self,
        policy: str | type[RKHSPolicy],
        env: GymEnv | str | None,
        gamma: float = 0.99,
        n_steps: int | str | None = "auto",
        n_episodes: int | None = None,
        advantage: str = "gae",
        gae_lambda: float = 0.95,
        normalize_advantage: bool = True,
        value_centres: int = 300,
        value_ridge: float = 1e-3,
        step_size: str | float | Schedule = "trust_region",
        n_epochs: int = 10,
        step_kl: float = 0.005,
        target_kl: float = 0.02,
        clip_range: float | Schedule = 0.2,
        grad_ridge: float = 1e-2,
        n_step_candidates: int = 50,
        line_search_episodes: int = 1,
        line_search_deterministic: bool = True,
        min_ess_fraction: float = 0.3,
        sigma_mode: str = "natural",
        sigma_schedule: float | str | Schedule | None = None,
        sigma_decay: float = 0.93,
        sigma_min: float = 0.02,
        sigma_lr: float = 0.2,
        baseline: str = "kernel",
        critic: str = "ridge",
        critic_ridge: float = 0.1,
        critic_max_centres: int = 200,
        critic_max_points: int = 4000,
        gradient: str = "natural",
        bootstrap_truncated: bool = True,
        max_centres: int = 400,
        tolerance: float = 0.0,
        grad_max_centres: int | None = None,
        grad_tolerance: float = 1e-3,
        grad_centres: int = 100,
        compression: str = "backward",
        compression_ridge: float = 1e-5,
        drift_tolerance: float = 0.25,
        kmp_max_points: int = 2000,
        kmp_max_candidates: int = 1000,
        plot_interval: int | None = 10,
        n_threads: int | None = 1,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        seed: int | None = None,
        verbose: int = 0,
        device: th.device | str = "cpu",
        _init_setup_model: bool = True,
    ) -> None:
        super().__init__(
            policy,
            env,
            gamma=gamma,
            n_steps=n_steps,
            n_episodes=n_episodes,
            advantage=advantage,
            gae_lambda=gae_lambda,
            normalize_advantage=normalize_advantage,
            value_centres=value_centres,
            value_ridge=value_ridge,
            step_size=step_size,
            n_epochs=n_epochs,
            step_kl=step_kl,
            target_kl=target_kl,
            clip_range=clip_range,
            grad_ridge=grad_ridge,
            n_step_candidates=n_step_candidates,
            line_search_episodes=line_search_episodes,
            line_search_deterministic=line_search_deterministic,
            min_ess_fraction=min_ess_fraction,
            sigma_mode=sigma_mode,
            sigma_schedule=sigma_schedule,
            sigma_decay=sigma_decay,
            sigma_min=sigma_min,
            sigma_lr=sigma_lr,
            baseline=baseline,
            critic=critic,
            critic_ridge=critic_ridge,
            critic_max_centres=critic_max_centres,
            critic_max_points=critic_max_points,
            gradient=gradient,
            bootstrap_truncated=bootstrap_truncated,
            n_threads=n_threads,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            seed=seed,
            verbose=verbose,
            device=device,
            _init_setup_model=False,
        )
        self.max_centres = max_centres
        self.tolerance = tolerance
        self.grad_max_centres = grad_max_centres
        self.grad_tolerance = grad_tolerance
        self.grad_centres = grad_centres
        self.compression = compression
        self.compression_ridge = compression_ridge
        self.drift_tolerance = drift_tolerance
        self.kmp_max_points = kmp_max_points
        self.kmp_max_candidates = kmp_max_candidates
        self.plot_interval = plot_interval
        self._start_state: np.ndarray | None = None
        if _init_setup_model:
            self._setup_model()

    def _validate_hyperparameters(self) -> None:
        super()._validate_hyperparameters()
        self._validate_sparsification()
        check_int("grad_centres", self.grad_centres, 1)
        check_choice("compression", self.compression, COMPRESSIONS)
        check_real("compression_ridge", self.compression_ridge, 0.0, expected="a finite number >= 0")
        check_positive("drift_tolerance", self.drift_tolerance)
        if self.plot_interval is not None:
            check_int("plot_interval", self.plot_interval, 0)

    # ----------------------------------------------------------------- representation hooks
    def _prepare_policy(self, batch: EpisodeBatch) -> None:
        super()._prepare_policy(batch)
        self._start_state = batch.observations[0].copy()

    def _action_correlation(self) -> np.ndarray | None:
        return self.policy.function.kernel.B

    def _compatible_added_state_features(self, observations: np.ndarray) -> np.ndarray | None:
        """The linear part's features f(s): its compatible features f(s) ⊗ Σ^{-1/2}(a − h(s)) add
        f(S) f(S)ᵀ to the state factor κ(S, S) of the compatible kernel."""
        return self.policy.linear_features(observations) if self.policy.linear else None

    def _linear_part(self, observations: np.ndarray, coefficients: np.ndarray) -> np.ndarray | None:
        """The linear part of Σ_t K(s_t, ·) c_t: f(S)ᵀ C (None without a linear part)."""
        return self.policy.linear_features(observations).T @ coefficients if self.policy.linear else None

    def _gradient_direction(self, batch: EpisodeBatch, weights: np.ndarray) -> RKHSDirection:
        """Eq. 12 (Σ_t weights_t ∇_h log π(a_t|s_t), paper eq. 9) or the natural gradient (the critic's
        weights on the compatible features): an expansion on the visited states, sparsified to
        ``grad_max_centres`` by KMP, and the linear part's change, exact."""
        obs = batch.observations
        coefficients = self._score_coefficients(batch, weights)
        kernel = self.policy.function.kernel
        if self.gradient == "natural":
            gradient = KernelExpansion(kernel, obs, coefficients)
        else:
            gradient = self.policy.log_prob_gradient(obs, batch.actions, weights)
        expansion = self._sparse_gradient(kernel, obs, lambda keep: gradient(obs[keep]))
        return RKHSDirection(expansion, self._linear_part(obs, coefficients))

    def _direction_values(self, direction: RKHSDirection, observations: np.ndarray) -> np.ndarray:
        values = direction.expansion(observations)
        if direction.linear is not None:
            values = values + self.policy.linear_features(observations) @ direction.linear
        return values

    def _stepped_policy(self, direction: RKHSDirection, step: float) -> RKHSPolicy:
        policy = self.policy
        linear = None if direction.linear is None else policy.linear_weights + step * direction.linear
        return policy.with_mean(policy.function + step * direction.expansion, linear)

    def _apply_step(self, direction: RKHSDirection, step: float, batch: EpisodeBatch) -> None:
        """h ← h + η ĝ. The paper's step rules then sparsify h by KMP back to ``max_centres`` on the
        old centres, the new ones and the batch's states; the trust region adds the step exactly and
        compresses only once the centres exceed ``max_centres`` (see :meth:`_compress`)."""
        policy = self.policy
        if direction.linear is not None:
            policy.linear_weights = policy.linear_weights + step * direction.linear
        if self.step_size != "trust_region":
            policy.expansion = self._sparse_step(policy.function, direction.expansion, step, batch.observations)
            return
        policy.expansion = _add_on_dictionary(policy.function, direction.expansion, step)
        policy.observe(batch.observations)
        drifted = policy.statistics_drift() > self.drift_tolerance
        if policy.n_centres > self.max_centres or drifted:
            self._compress(batch, drifted)

    def _compress(self, batch: EpisodeBatch, refresh: bool) -> None:
        """Bring the expansion back to ``max_centres`` centres, after refreshing the state statistics.

        With the ``"std"`` bandwidth the refresh changes the kernel, so the expansion as it was (on
        the old kernel) is refitted on the new one. The fit is on the expansion's centres and the
        batch's states (at most ``kmp_max_points``), with centres among the expansion's, by
        ``compression``: backward elimination or matching pursuit.

        :param batch: the iteration's batch
        :param refresh: take the running state statistics first (they drifted)
        """
        policy = self.policy
        assert self._rng is not None
        points = np.concatenate([policy.function.centres, batch.observations])
        points = points[subsample(points.shape[0], self.kmp_max_points, self._rng)]
        previous = (policy.refresh_statistics(points) if refresh else None) or policy.function
        kernel = policy.function.kernel
        budget = min(self.max_centres, previous.n_centres)
        if self.compression == "kmp":
            policy.expansion = self._sparsify(
                kernel, points, previous(points), previous.centres, budget, self.tolerance
            )
            return
        result = backward_elimination(
            kernel(points, previous.centres), previous(points), budget, self.compression_ridge
        )
        policy.expansion = KernelExpansion(kernel, previous.centres[result.indices], result.coefs @ kernel.B_pinv)

    def _increment_basis(self, batch: EpisodeBatch) -> IncrementBasis:
        """The expansion's centres and ``grad_centres`` new ones drawn from the batch's states, C:
        Φ = [κ(S, C), f(S)], with the RKHS penalty R = diag(κ(C, C), I) (the kernel part's norm,
        exactly for B = I). The steps can then reshape the current expansion as well as add to it."""
        assert self._rng is not None
        obs = batch.observations
        centres = np.concatenate(
            [self.policy.function.centres, obs[subsample(obs.shape[0], self.grad_centres, self._rng)]]
        )
        kernel = self.policy.function.kernel
        width = centres.shape[0] + (self.policy.linear_features(obs[:1]).shape[1] if self.policy.linear else 0)
        check_memory("max_centres + grad_centres", width, BASIS_ARRAYS, obs.shape[0], width)
        features, penalty = kernel(obs, centres), kernel(centres)
        if self.policy.linear:
            linear = self.policy.linear_features(obs)
            features = np.hstack([features, linear])
            penalty = block_diag(penalty, np.eye(linear.shape[1]))
        return IncrementBasis(features, penalty, centres)

    def _increment_direction(self, basis: IncrementBasis, coefficients: np.ndarray) -> RKHSDirection:
        centres = basis.context
        kernel = self.policy.function.kernel
        expansion = KernelExpansion(kernel, centres, coefficients[: centres.shape[0]] @ kernel.B_pinv)
        return RKHSDirection(expansion, coefficients[centres.shape[0] :] if self.policy.linear else None)

    def _log_update(self, direction: RKHSDirection) -> None:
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
