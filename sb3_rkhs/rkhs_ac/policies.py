"""The non-parametric policy of RKHSActorCritic: a Gaussian whose mean is a vector-valued RKHS function.

π(a|s) = N(a; c + h(s), diag σ²), h(·) = Σ_i κ(c_i, ·) B α_i, held as a
:class:`~sb3_rkhs.expansion.KernelExpansion` whose number of centres changes during training.
"""

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_rkhs.common.policies import BaseGaussianPolicy
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import KERNELS, ScalarKernel, SeparableKernel, median_bandwidth, validate_bandwidth

#: a tenth of each observation dimension's range is the "range" bandwidth before ``bandwidth_scale``
RANGE_FRACTION = 0.1


class RKHSPolicy(BaseGaussianPolicy):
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
        if kernel not in KERNELS:
            raise ValueError(f"unknown kernel {kernel!r}; expected one of {sorted(KERNELS)}")
        if not (np.isfinite(bandwidth_scale) and bandwidth_scale > 0):
            raise ValueError(f"bandwidth_scale must be positive and finite, got {bandwidth_scale}")
        if isinstance(bandwidth, str) and bandwidth not in ("range", "auto"):
            raise ValueError(f"bandwidth must be a positive float, an array, 'range' or 'auto', got {bandwidth!r}")
        self.kernel_name = kernel
        self.bandwidth_spec = bandwidth
        self.bandwidth_scale = float(bandwidth_scale)
        self.B = None if B is None else np.asarray(B, dtype=np.float64)
        # validates B (shape, symmetry, PSD) at construction, with a kernel of unit bandwidth
        SeparableKernel(ScalarKernel(kernel, 1.0), self.B, action_dim=self.action_dim)
        self.kernel: SeparableKernel | None = None
        self.expansion: KernelExpansion | None = None
        self._resolve_bandwidth(None)

    # ----------------------------------------------------------------- kernel
    def _resolve_bandwidth(self, observations: np.ndarray | None) -> None:
        """Build the kernel once its bandwidth is known (at once, or from the first batch)."""
        spec = self.bandwidth_spec
        if isinstance(spec, str):
            low = self.observation_space.low.astype(np.float64)
            high = self.observation_space.high.astype(np.float64)
            finite = np.isfinite(low) & np.isfinite(high) & (high > low)
            if spec == "range" and np.all(finite):
                bandwidth = RANGE_FRACTION * (high - low)
            elif observations is None:
                return
            else:
                bandwidth = median_bandwidth(observations)
                if spec == "range":
                    bandwidth = np.where(finite, RANGE_FRACTION * np.where(finite, high - low, 1.0), bandwidth)
            bandwidth = self.bandwidth_scale * bandwidth
        else:
            bandwidth = spec
        self.set_bandwidth(validate_bandwidth(bandwidth, self.obs_dim))

    def set_bandwidth(self, bandwidth: np.ndarray) -> None:
        """Set κ's bandwidth (a (d,) array) and start from h = 0 if there was no expansion yet."""
        self.kernel = SeparableKernel(ScalarKernel(self.kernel_name, bandwidth), self.B, action_dim=self.action_dim)
        if self.expansion is None:
            self.expansion = KernelExpansion.zeros(self.kernel, self.obs_dim)
        else:
            self.expansion = KernelExpansion(self.kernel, self.expansion.centres, self.expansion.coefs)

    def initialize(self, observations: np.ndarray) -> None:
        """Resolve a data-dependent bandwidth from the first batch of states (no-op once known)."""
        if self.kernel is None:
            self._resolve_bandwidth(observations)

    @property
    def bandwidth(self) -> np.ndarray | None:
        """κ's (d,) bandwidth, or None while it waits for the first batch."""
        return None if self.kernel is None else self.kernel.scalar.bandwidth

    @property
    def n_centres(self) -> int:
        """Number of centres of the mean's expansion."""
        return 0 if self.expansion is None else self.expansion.n_centres

    def state_gram(self, X: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
        """The scalar Gram matrix κ(X, Y)."""
        assert self.kernel is not None, "the kernel bandwidth is resolved from the first batch; call initialize()"
        return self.kernel(X, Y)

    # ----------------------------------------------------------------- mean
    def mean_offset(self, observations: np.ndarray) -> np.ndarray:
        """h(S) for an (N, d) batch; zero before the first update."""
        if self.expansion is None:
            return np.zeros((observations.shape[0], self.action_dim))
        return self.expansion(observations)

    def log_prob_gradient(self, observations: np.ndarray, actions: np.ndarray) -> KernelExpansion:
        """The functional gradient of Σ_t log π(a_t|s_t) in H_K (paper eq. 9).

        ∇_h log π(a|s) = K(s, ·) Σ⁻¹(a − h(s)): one centre s with coefficient Σ⁻¹(a − c − h(s)).

        :param observations: (N, d) states
        :param actions: (N, m) actions
        """
        assert self.kernel is not None, "the kernel bandwidth is resolved from the first batch; call initialize()"
        return KernelExpansion(self.kernel, observations, self.score(observations, actions))

    def with_mean(self, expansion: KernelExpansion) -> "RKHSPolicy":
        """A copy of this policy whose mean function is ``expansion`` (σ and kernel shared by value)."""
        clone = object.__new__(RKHSPolicy)
        clone.__dict__.update(self.__dict__)
        clone.log_sigma = self.log_sigma.copy()
        clone.expansion = expansion
        return clone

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
        if centres.ndim != 2 or centres.shape[1] != self.obs_dim:
            raise ValueError(f"centres must have shape (n, {self.obs_dim}), got {centres.shape}")
        if coefs.shape != (centres.shape[0], self.action_dim):
            raise ValueError(
                f"coefs must have shape ({centres.shape[0]}, {self.action_dim}) to match centres {centres.shape}, got {coefs.shape}"
            )
        if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(coefs))):
            raise ValueError("centres and coefs must be finite, got NaN or inf")
        if bandwidth.size == 0 and centres.shape[0] > 0:
            raise ValueError("a policy with centres needs a bandwidth, got an empty bandwidth array")
        if bandwidth.size:
            bandwidth = validate_bandwidth(bandwidth, self.obs_dim)
        super()._set_arrays(arrays)
        if bandwidth.size == 0:
            self.kernel, self.expansion = None, None
            self._resolve_bandwidth(None)
            return
        self.expansion = None
        self.set_bandwidth(bandwidth)
        self.expansion = KernelExpansion(self.kernel, centres, coefs)
