"""The non-parametric policy of RKHSActorCritic: a Gaussian whose mean is a vector-valued RKHS function.

π(a|s) = N(a; c + h(s), diag σ²), h(·) = Σ_i κ(c_i, ·) B α_i, held as a
:class:`~sb3_rkhs.expansion.KernelExpansion` whose number of centres changes during training.
"""

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_rkhs.common.bandwidth import ExpansionPolicyMixin, StateBandwidthMixin
from sb3_rkhs.common.policies import BaseGaussianPolicy
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel


class RKHSPolicy(ExpansionPolicyMixin, StateBandwidthMixin, BaseGaussianPolicy):
    """Gaussian policy with an RKHS mean function, for Box observation and action spaces.

    :param observation_space: Box observation space (1-D)
    :param action_space: bounded Box action space (1-D)
    :param kernel: scalar kernel κ: ``"rbf"`` (``"gaussian"``), ``"laplacian"`` or ``"matern32"``
    :param bandwidth: κ's bandwidth: a positive float, a per-dimension array, ``"range"`` (a tenth
        of each bounded observation dimension's range; unbounded dimensions take the median
        heuristic on the first batch) or ``"auto"`` (the per-dimension median heuristic on the first
        batch of states)
    :param bandwidth_scale: multiplies the ``"range"`` and ``"auto"`` bandwidths
    :param B: (m, m) PSD action-correlation matrix of K(s, s') = κ(s, s') B; identity when None
    :param sigma_init: initial σ as a fraction of each action dimension's half-range
    :param seed: seed of the generator used by ``predict(deterministic=False)``
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        kernel: str = "rbf",
        bandwidth: float | np.ndarray | str = "range",
        bandwidth_scale: float = 1.0,
        B: np.ndarray | None = None,
        sigma_init: float = 0.5,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, sigma_init=sigma_init, seed=seed)
        self._init_bandwidth_options(kernel, bandwidth, bandwidth_scale)
        self.B = None if B is None else np.asarray(B, dtype=np.float64)
        # validates B (shape, symmetry, PSD) at construction, with a kernel of unit bandwidth
        SeparableKernel(ScalarKernel(kernel, 1.0), self.B, action_dim=self.action_dim)
        self.kernel: SeparableKernel | None = None
        self.expansion: KernelExpansion | None = None
        self._resolve_bandwidth(None)

    # ----------------------------------------------------------------- kernel
    def set_bandwidth(self, bandwidth: np.ndarray) -> None:
        """Set κ's bandwidth (a (d,) array) and start from h = 0 if there was no expansion yet."""
        self.kernel = SeparableKernel(ScalarKernel(self.kernel_name, bandwidth), self.B, action_dim=self.action_dim)
        if self.expansion is None:
            self.expansion = KernelExpansion.zeros(self.kernel, self.obs_dim)
        else:
            self.expansion = KernelExpansion(self.kernel, self.expansion.centres, self.expansion.coefs)

    def _state_kernel(self) -> ScalarKernel | None:
        return None if self.kernel is None else self.kernel.scalar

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
            "sigma_init": self.sigma_init,
        }

    def _describe(self) -> dict[str, Any]:
        return {**self._kernel_description(), "n_centres": self.n_centres, **super()._describe()}

    # ----------------------------------------------------------------- mean
    def mean_offset(self, observations: np.ndarray) -> np.ndarray:
        """h(S) for an (N, d) batch; zero before the first update."""
        if self.expansion is None:
            return np.zeros((observations.shape[0], self.action_dim))
        return self.expansion(observations)

    def log_prob_gradient(
        self, observations: np.ndarray, actions: np.ndarray, weights: np.ndarray | None = None
    ) -> KernelExpansion:
        """The functional gradient of Σ_t w_t log π(a_t|s_t) in H_K (paper eq. 9).

        ∇_h log π(a|s) = K(s, ·) Σ⁻¹(a − h(s)): one centre s with coefficient Σ⁻¹(a − c − h(s)), so
        the weighted sum has the centres s_t and the coefficients w_t Σ⁻¹(a_t − c − h(s_t)).

        :param observations: (N, d) states
        :param actions: (N, m) actions
        :param weights: (N,) weights w_t (None: all 1)
        """
        assert self.kernel is not None, "the kernel bandwidth is resolved from the first batch; call initialize()"
        score = self.score(observations, actions)
        return KernelExpansion(self.kernel, observations, score if weights is None else weights[:, None] * score)

    def with_mean(self, expansion: KernelExpansion) -> "RKHSPolicy":
        """A copy of this policy whose mean function is ``expansion`` (σ and kernel shared by value)."""
        return self._copy_with(expansion=expansion)

    # ----------------------------------------------------------------- state dict
    def _arrays(self) -> dict[str, np.ndarray]:
        arrays = super()._arrays()
        expansion = self.expansion
        arrays["bandwidth"] = np.zeros(0) if self.kernel is None else self.kernel.scalar.bandwidth
        arrays["centres"] = np.zeros((0, self.obs_dim)) if expansion is None else expansion.centres
        arrays["coefs"] = np.zeros((0, self.action_dim)) if expansion is None else expansion.coefs
        return arrays

    def _set_arrays(self, arrays: dict[str, Any]) -> None:
        centres, coefs, bandwidth = arrays["centres"], arrays["coefs"], arrays["bandwidth"]
        bandwidth = self._checked_expansion_arrays(centres, coefs, bandwidth, self.obs_dim, self.action_dim)
        super()._set_arrays(arrays)
        if bandwidth.size == 0:
            self.kernel, self.expansion = None, None
            self._resolve_bandwidth(None)
            return
        self.expansion = None
        self.set_bandwidth(bandwidth)
        self.expansion = KernelExpansion(self.function.kernel, centres, coefs)
