"""The non-parametric policy of RKHSActorCritic: a Gaussian whose mean is a vector-valued RKHS function.

π(a|s) = N(a; c + h(s), diag σ²), with h in the RKHS of the sum of two separable kernels,

    K(s, s') = κ(s, s') B + (f(s)ᵀ f(s')) I,    f(s) = [clip((s − μ) / sd, ±clip); 1],

so that h(·) = Σ_i κ(c_i, ·) B α_i + Wᵀ f(·): a :class:`~sb3_rkhs.expansion.KernelExpansion`
whose number of centres changes during training, plus a linear part held exactly as the
(d + 1, m) matrix W (the linear kernel's RKHS is finite-dimensional). The linear part gives the
policy a global linear feedback, which balance tasks need far from the kernel's centres; it is
optional (``linear=False`` is the paper's pure RBF mean). μ and sd are the states' running
statistics, a snapshot of which the policy uses until :meth:`RKHSPolicy.refresh_statistics` takes
a new one (the ``"std"`` bandwidth follows the same snapshot).
"""

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.running_mean_std import RunningMeanStd

from sb3_rkhs.common.bandwidth import ExpansionPolicyMixin, StateBandwidthMixin, std_bandwidth
from sb3_rkhs.common.critic import standardised_features
from sb3_rkhs.common.linalg import solve_psd
from sb3_rkhs.common.policies import BaseGaussianPolicy
from sb3_rkhs.common.validation import check_positive
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.export import PolicyForm
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel

#: standard deviations are floored at this value (in observation units), so that a nearly
#: constant state dimension neither dominates the kernel nor blows up the linear part's features
STD_FLOOR = 1e-3
#: ridge of the least-squares refit of the linear part, per fitting point
LINEAR_REFIT_RIDGE = 1e-6


class RKHSPolicy(ExpansionPolicyMixin, StateBandwidthMixin, BaseGaussianPolicy):
    """Gaussian policy with an RKHS mean function, for Box observation and action spaces.

    :param observation_space: Box observation space (1-D)
    :param action_space: bounded Box action space (1-D)
    :param kernel: scalar kernel κ: ``"rbf"`` (``"gaussian"``), ``"laplacian"`` or ``"matern32"``
    :param bandwidth: κ's bandwidth: a positive float, a per-dimension array, ``"std"`` (0.5·√d times
        each dimension's standard deviation over the states seen so far, kept up to date by
        :meth:`refresh_statistics`; the default), ``"range"`` (a tenth of each bounded observation
        dimension's range; unbounded dimensions take the median heuristic on the first batch) or
        ``"auto"`` (the per-dimension median heuristic on the first batch of states)
    :param bandwidth_scale: multiplies the ``"std"``, ``"range"`` and ``"auto"`` bandwidths
    :param B: (m, m) PSD action-correlation matrix of the kernel part κ(s, s') B; identity when None
    :param linear: add the linear kernel on the standardised states, a global linear feedback Wᵀ f(s)
    :param clip_observations: the linear part's standardised states are clipped to ± this many
        standard deviations
    :param sigma_init: initial σ as a fraction of each action dimension's half-range (1.0, a broad
        start that the natural step on log σ narrows; the paper's setting is 0.5)
    :param seed: seed of the generator used by ``predict(deterministic=False)``
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        kernel: str = "rbf",
        bandwidth: float | np.ndarray | str = "std",
        bandwidth_scale: float = 1.0,
        B: np.ndarray | None = None,
        linear: bool = True,
        clip_observations: float = 5.0,
        sigma_init: float = 1.0,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, sigma_init=sigma_init, seed=seed)
        self._init_bandwidth_options(kernel, bandwidth, bandwidth_scale)
        if not isinstance(linear, (bool, np.bool_)):
            raise ValueError(f"linear must be True or False, got {linear!r}")
        self.linear = bool(linear)
        self.clip_observations = check_positive(
            "clip_observations", clip_observations, "a positive number of standard deviations"
        )
        self.B = None if B is None else np.asarray(B, dtype=np.float64)
        # validates B (shape, symmetry, PSD) at construction, with a kernel of unit bandwidth
        SeparableKernel(ScalarKernel(kernel, 1.0), self.B, action_dim=self.action_dim)
        self.kernel: SeparableKernel | None = None
        self.expansion: KernelExpansion | None = None
        self.state_statistics = RunningMeanStd(shape=(self.obs_dim,))
        self.feature_mean = np.zeros(self.obs_dim)
        self.feature_std = np.ones(self.obs_dim)
        self.linear_weights = np.zeros((self.obs_dim + 1, self.action_dim))
        self._resolve_bandwidth(None)

    # ----------------------------------------------------------------- kernel and statistics
    def set_bandwidth(self, bandwidth: np.ndarray) -> None:
        """Set κ's bandwidth (a (d,) array) and start from h = 0 if there was no expansion yet."""
        self.kernel = SeparableKernel(ScalarKernel(self.kernel_name, bandwidth), self.B, action_dim=self.action_dim)
        if self.expansion is None:
            self.expansion = KernelExpansion.zeros(self.kernel, self.obs_dim)
        else:
            self.expansion = KernelExpansion(self.kernel, self.expansion.centres, self.expansion.coefs)

    def _state_kernel(self) -> ScalarKernel | None:
        return None if self.kernel is None else self.kernel.scalar

    def initialize(self, observations: np.ndarray, rng: np.random.Generator | None = None) -> None:
        """On the first batch: take its state statistics and resolve the bandwidth (no-op afterwards).

        :param observations: (N, d) states of the first batch
        :param rng: unused
        """
        if self.state_statistics.count >= 1:  # states seen already (a trained or loaded policy)
            return
        self.observe(observations)
        self.feature_mean, self.feature_std = self._statistics()
        if self.bandwidth_spec == "std":
            self.set_bandwidth(self.bandwidth_scale * std_bandwidth(self.feature_std))
        elif self.bandwidth is None:
            self._resolve_bandwidth(observations)

    def observe(self, observations: np.ndarray) -> None:
        """Add states to the running statistics (the snapshot in use changes only by :meth:`refresh_statistics`).

        :param observations: (N, d) states
        """
        self.state_statistics.update(np.asarray(observations, dtype=np.float64))

    def _statistics(self) -> tuple[np.ndarray, np.ndarray]:
        """The running mean and standard deviation of the states seen so far."""
        std = np.sqrt(np.maximum(self.state_statistics.var, 0.0))
        return self.state_statistics.mean.copy(), np.maximum(std, STD_FLOOR)

    def statistics_drift(self) -> float:
        """How far the running statistics moved from the snapshot in use: the larger of the largest
        relative change of a standard deviation and the largest move of a mean, in snapshot
        standard deviations (0 for no change)."""
        mean, std = self._statistics()
        return max(
            float(np.max(np.abs(np.log(std / self.feature_std)))),
            float(np.max(np.abs(mean - self.feature_mean) / self.feature_std)),
        )

    def refresh_statistics(self, points: np.ndarray | None = None) -> KernelExpansion | None:
        """Take the running statistics as the snapshot of the linear part and of the ``"std"`` bandwidth.

        The linear part is re-expressed in the new coordinates: by least squares at ``points``
        (faithful there even where the clip of the standardised states binds, which an exact
        re-expression is not), or exactly when no points are given (the same function wherever no
        standardised state is clipped). A ``"std"`` bandwidth changes the kernel, which changes
        the function the expansion computes: the expansion as it was (on the old kernel) is
        returned, for the caller to refit on the new one; otherwise None.

        :param points: (P, d) states at which the linear part is refitted, or None
        """
        mean, std = self._statistics()
        if points is None:
            weights, bias = self.linear_weights[:-1], self.linear_weights[-1]
            new_bias = bias + ((mean - self.feature_mean) / self.feature_std) @ weights
            self.linear_weights = np.vstack([weights * (std / self.feature_std)[:, None], new_bias])
            self.feature_mean, self.feature_std = mean, std
        else:
            points = np.asarray(points, dtype=np.float64)
            target = self.linear_features(points) @ self.linear_weights
            self.feature_mean, self.feature_std = mean, std
            features = self.linear_features(points)
            gram = features.T @ features + LINEAR_REFIT_RIDGE * points.shape[0] * np.eye(features.shape[1])
            self.linear_weights = solve_psd(gram, features.T @ target)
        if self.bandwidth_spec != "std" or self.expansion is None:
            return None
        previous = self.expansion
        self.set_bandwidth(self.bandwidth_scale * std_bandwidth(std))
        return previous

    def linear_features(self, observations: np.ndarray) -> np.ndarray:
        """f(S) = [clip((S − μ) / sd, ±clip); 1], the (N, d + 1) features of the linear part."""
        return standardised_features(observations, self.feature_mean, self.feature_std, self.clip_observations)

    @property
    def n_centres(self) -> int:
        """Number of centres of the mean's expansion."""
        return 0 if self.expansion is None else self.expansion.n_centres

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {
            "observation_space": self.observation_space,
            "action_space": self.action_space,
            **self._kernel_options(),
            "B": self.B,
            "linear": self.linear,
            "clip_observations": self.clip_observations,
            "sigma_init": self.sigma_init,
        }

    def _describe(self) -> dict[str, Any]:
        return {**self._kernel_description(), "n_centres": self.n_centres, "linear": self.linear, **super()._describe()}

    # ----------------------------------------------------------------- mean
    def mean_offset(self, observations: np.ndarray) -> np.ndarray:
        """h(S) for an (N, d) batch: the expansion plus the linear part; zero before the first update."""
        if self.expansion is None:
            return np.zeros((observations.shape[0], self.action_dim))
        values = self.expansion(observations)
        if self.linear:
            values = values + self.linear_features(observations) @ self.linear_weights
        return values

    def log_prob_gradient(
        self, observations: np.ndarray, actions: np.ndarray, weights: np.ndarray | None = None
    ) -> KernelExpansion:
        """The kernel part of the functional gradient of Σ_t w_t log π(a_t|s_t) in H_K (paper eq. 9).

        ∇_h log π(a|s) = K(s, ·) Σ⁻¹(a − h(s)): in the kernel part, one centre s with coefficient
        Σ⁻¹(a − c − h(s)), so the weighted sum has the centres s_t and the coefficients
        w_t Σ⁻¹(a_t − c − h(s_t)) (the linear part's is Σ_t f(s_t) w_t Σ⁻¹(a_t − c − h(s_t))ᵀ).

        :param observations: (N, d) states
        :param actions: (N, m) actions
        :param weights: (N,) weights w_t (None: all 1)
        """
        score = self.score(observations, actions)
        return KernelExpansion(
            self.function.kernel, observations, score if weights is None else weights[:, None] * score
        )

    def with_mean(self, expansion: KernelExpansion, linear_weights: np.ndarray | None = None) -> "RKHSPolicy":
        """A copy of this policy whose mean is ``expansion`` (and ``linear_weights``); σ and kernel shared by value."""
        weights = self.linear_weights if linear_weights is None else np.asarray(linear_weights, dtype=np.float64)
        return self._copy_with(expansion=expansion, linear_weights=weights)

    def export_form(self) -> PolicyForm:
        """The mean c + h(s) clipped to the action box, as arrays (see :mod:`sb3_rkhs.export`)."""
        d, m = self.obs_dim, self.action_dim
        box: dict[str, Any] = dict(offset=self.action_centre, head="clip", low=self.action_low, high=self.action_high)
        if self.expansion is None or self.kernel is None:  # h = 0 before the first update
            return PolicyForm.constant(self.kernel_name, d, **box)
        return PolicyForm(
            self.kernel.scalar.name, self.kernel.scalar.bandwidth_for(d), self.expansion.centres,
            self.expansion.coefs @ self.kernel.B, **box,
            linear_weights=self.linear_weights if self.linear else np.zeros((0, m)),
            feature_mean=self.feature_mean, feature_std=self.feature_std, clip=self.clip_observations,
        )  # fmt: skip

    # ----------------------------------------------------------------- state dict
    def _arrays(self) -> dict[str, np.ndarray]:
        arrays = super()._arrays()
        expansion = self.expansion
        arrays["bandwidth"] = np.zeros(0) if self.kernel is None else self.kernel.scalar.bandwidth
        arrays["centres"] = np.zeros((0, self.obs_dim)) if expansion is None else expansion.centres
        arrays["coefs"] = np.zeros((0, self.action_dim)) if expansion is None else expansion.coefs
        arrays["linear_weights"] = self.linear_weights
        arrays["feature_mean"] = self.feature_mean
        arrays["feature_std"] = self.feature_std
        arrays["state_mean"] = self.state_statistics.mean
        arrays["state_var"] = self.state_statistics.var
        arrays["state_count"] = np.array([self.state_statistics.count])
        return arrays

    def _set_arrays(self, arrays: dict[str, Any]) -> None:
        centres, coefs, bandwidth = arrays["centres"], arrays["coefs"], arrays["bandwidth"]
        bandwidth = self._checked_expansion_arrays(centres, coefs, bandwidth, self.obs_dim, self.action_dim)
        d, m = self.obs_dim, self.action_dim
        shapes = {
            "linear_weights": (d + 1, m), "feature_mean": (d,), "feature_std": (d,),
            "state_mean": (d,), "state_var": (d,), "state_count": (1,),
        }  # fmt: skip
        for name, shape in shapes.items():
            if arrays[name].shape != shape or not np.all(np.isfinite(arrays[name])):
                raise ValueError(f"{name} must be finite with shape {shape}, got {arrays[name].shape}")
        if np.any(arrays["feature_std"] <= 0) or np.any(arrays["state_var"] < 0) or arrays["state_count"][0] <= 0:
            raise ValueError("feature_std and state_count must be positive and state_var non-negative")
        super()._set_arrays(arrays)
        self.linear_weights = arrays["linear_weights"]
        self.feature_mean, self.feature_std = arrays["feature_mean"], arrays["feature_std"]
        self.state_statistics.mean, self.state_statistics.var = arrays["state_mean"], arrays["state_var"]
        self.state_statistics.count = float(arrays["state_count"][0])
        if bandwidth.size == 0:
            self.kernel, self.expansion = None, None
            self._resolve_bandwidth(None)
            return
        self.expansion = None
        self.set_bandwidth(bandwidth)
        self.expansion = KernelExpansion(self.function.kernel, centres, coefs)
