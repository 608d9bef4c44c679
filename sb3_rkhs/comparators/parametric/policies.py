"""The policy of the parametric comparators (the paper's Para, Nat and ParaC, §3.1 eq. 19).

π(a|s) = N(a; c + h(s), diag σ²) with h(s) = Σ_i w_i κ(s, c_i): n centres c_i ∈ R^d and weights
w_i ∈ R^m (the rows of W), and c the centre of the action box (see :mod:`sb3_rkhs.common.policies`).
The parameter vector θ = (vec W, vec C) is ordered row-major: W[i, k] is θ[i·m + k] and C[j, l] is
θ[n·m + j·d + l].

Centre placement (``centres``), chosen once and then fixed unless the algorithm adapts them:

- ``"grid"``: the midpoints of a regular grid of k^d cells over the observation box (n must be k^d);
- ``"lhs"``: a centred Latin hypercube over the box (each dimension's n strata used once, in an
  order drawn from the seed), which spreads any n over any d;
- ``"batch"``: n distinct states drawn (with the algorithm's generator) from the first batch;
- ``"auto"`` (default): ``"grid"`` when the box is bounded and n is a perfect d-th power (so n
  centres on a 1-D box are the midpoints of n equal cells), ``"lhs"`` when it is bounded otherwise,
  and ``"batch"`` when any observation dimension is unbounded;
- an (n, d) array: those centres.
"""

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_rkhs.common.bandwidth import StateBandwidthMixin
from sb3_rkhs.common.policies import BaseGaussianPolicy
from sb3_rkhs.common.validation import check_int, check_real
from sb3_rkhs.export import PolicyForm
from sb3_rkhs.kernels import ScalarKernel, validate_bandwidth

CENTRE_MODES = ("auto", "grid", "lhs", "batch")


def kernel_centre_gradient(kernel: ScalarKernel, X: np.ndarray, C: np.ndarray) -> np.ndarray:
    """∂κ(x_t, c_j)/∂c_j for every pair, as an (N, n, d) array.

    - RBF: κ(x, c) Λ⁻¹(x − c) with Λ = diag(b²) (the paper's ∂h/∂c_i = w_i κ(s, c_i) Λ⁻¹(s − c_i));
    - Laplacian: κ(x, c) sign(x − c)/b (the subgradient 0 where x_l = c_l);
    - Matérn 3/2: 3 exp(−√3 r)(x − c)/b², with r = ‖(x − c)/b‖.

    :param kernel: the scalar kernel κ
    :param X: (N, d) points
    :param C: (n, d) centres
    """
    b = kernel.bandwidth_for(X.shape[1])
    diff = X[:, None, :] - C[None, :, :]
    if kernel.name in ("rbf", "gaussian"):
        return kernel(X, C)[:, :, None] * diff / b**2
    if kernel.name == "laplacian":
        return kernel(X, C)[:, :, None] * np.sign(diff) / b
    r = np.sqrt(np.einsum("tjl,tjl->tj", diff / b, diff / b))
    return 3.0 * np.exp(-np.sqrt(3.0) * r)[:, :, None] * diff / b**2


def box_centres(low: np.ndarray, high: np.ndarray, n: int, mode: str, rng: np.random.Generator) -> np.ndarray:
    """n centres spread over the box [low, high] by ``"grid"`` or ``"lhs"`` placement (see the module docstring).

    :param low: (d,) finite lower bounds
    :param high: (d,) finite upper bounds
    :param n: number of centres
    :param mode: ``"grid"`` or ``"lhs"``
    :param rng: generator of the Latin hypercube's strata orders
    """
    d = low.shape[0]
    if mode == "grid":
        k = round(n ** (1.0 / d))
        if k**d != n:
            raise ValueError(f"centres='grid' needs n_centres = k^d for an integer k (d={d}), got {n}; use 'lhs'")
        axes = [low[dim] + (np.arange(k) + 0.5) * (high[dim] - low[dim]) / k for dim in range(d)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(n, d)
    strata = np.stack([rng.permutation(n) for _ in range(d)], axis=1)
    return low + (strata + 0.5) / n * (high - low)


class ParametricPolicy(StateBandwidthMixin, BaseGaussianPolicy):
    """Gaussian policy whose mean is a fixed-size kernel network h(s) = Σ_i w_i κ(s, c_i).

    The kernel options are those of :class:`~sb3_rkhs.rkhs_ac.policies.RKHSPolicy` and resolve
    through the same code, so the same options give the same κ in both.

    :param observation_space: Box observation space (1-D)
    :param action_space: bounded Box action space (1-D)
    :param n_centres: number n of centres (the parametric budget)
    :param centres: centre placement, see the module docstring
    :param init_scale: the initial weights are N(0, (init_scale · half-range)²) per action
        dimension, drawn from the seed (0 or None: h = 0; ParaC's algorithm gives 0.1 when it is
        left out, since its centre gradient vanishes at W = 0)
    :param kernel: scalar kernel κ: ``"rbf"`` (``"gaussian"``), ``"laplacian"`` or ``"matern32"``
    :param bandwidth: κ's bandwidth: a positive float, a per-dimension array, ``"range"`` or ``"auto"``
    :param bandwidth_scale: multiplies the ``"range"`` and ``"auto"`` bandwidths
    :param sigma_init: initial σ as a fraction of each action dimension's half-range
    :param seed: seed of the initial weights, the Latin hypercube and ``predict(deterministic=False)``
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        n_centres: int = 100,
        centres: str | np.ndarray = "auto",
        init_scale: float | None = 0.0,
        kernel: str = "rbf",
        bandwidth: float | np.ndarray | str = "range",
        bandwidth_scale: float = 1.0,
        sigma_init: float = 0.5,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, sigma_init=sigma_init, seed=seed)
        self._init_bandwidth_options(kernel, bandwidth, bandwidth_scale)
        check_int("n_centres", n_centres, 1)
        init_scale = (
            0.0
            if init_scale is None
            else check_real("init_scale", init_scale, 0.0, expected="a finite fraction >= 0 of the action half-range")
        )
        low = observation_space.low.astype(np.float64)
        high = observation_space.high.astype(np.float64)
        bounded = bool(np.all(np.isfinite(low) & np.isfinite(high) & (high > low)))
        init_rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        self.centres: np.ndarray | None = None
        if isinstance(centres, str):
            if centres not in CENTRE_MODES:
                raise ValueError(f"centres must be one of {CENTRE_MODES} or an (n, d) array, got {centres!r}")
            mode = centres
            if mode == "auto":
                k = round(n_centres ** (1.0 / self.obs_dim))
                mode = ("grid" if k**self.obs_dim == n_centres else "lhs") if bounded else "batch"
            if mode in ("grid", "lhs"):
                if not bounded:
                    raise ValueError(f"centres={mode!r} needs a bounded observation box; use 'batch' or an array")
                self.centres = box_centres(low, high, int(n_centres), mode, init_rng)
        else:
            mode = "array"
            given = np.array(centres, dtype=np.float64)
            if given.shape != (n_centres, self.obs_dim) or not np.all(np.isfinite(given)):
                raise ValueError(
                    f"centres must be a finite array of shape ({n_centres}, {self.obs_dim}), got shape {given.shape}"
                )
            self.centres = given
        self.centre_mode = mode
        self._centres_option = centres
        self.init_scale = init_scale
        self.weights = init_scale * self.action_half_range * init_rng.standard_normal((int(n_centres), self.action_dim))
        self.kernel: ScalarKernel | None = None
        self._resolve_bandwidth(None)

    # ----------------------------------------------------------------- kernel and centres
    def set_bandwidth(self, bandwidth: np.ndarray) -> None:
        """Set κ's (d,) bandwidth."""
        self.kernel = ScalarKernel(self.kernel_name, bandwidth)

    def initialize(self, observations: np.ndarray, rng: np.random.Generator | None = None) -> None:
        """Resolve a data-dependent bandwidth and ``"batch"`` centres from the first batch (no-op once known).

        ``"batch"`` draws n distinct states without replacement; if the batch has fewer distinct
        states than n, the rest are drawn again from them with replacement.

        :param observations: (N, d) states of the first batch
        :param rng: the algorithm's generator (None: the policy's own)
        """
        super().initialize(observations, rng)
        if self.centres is None:
            rng = self.rng if rng is None else rng
            distinct = np.unique(observations, axis=0)
            n = self.n_centres
            first = rng.choice(distinct.shape[0], size=min(n, distinct.shape[0]), replace=False)
            rest = rng.choice(distinct.shape[0], size=n - first.size, replace=True)
            self.centres = distinct[np.concatenate([first, rest])]

    @property
    def n_centres(self) -> int:
        """Number n of centres (fixed; their positions may still be unknown before the first batch)."""
        return int(self.weights.shape[0])

    def _state_kernel(self) -> ScalarKernel | None:
        return self.kernel

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {
            "observation_space": self.observation_space,
            "action_space": self.action_space,
            "n_centres": self.n_centres,
            "centres": self._centres_option,
            "init_scale": self.init_scale,
            **self._kernel_options(),
            "sigma_init": self.sigma_init,
        }

    def _describe(self) -> dict[str, Any]:
        return {
            **self._kernel_description(),
            "n_centres": self.n_centres,
            "centres": repr(self.centre_mode),
            **super()._describe(),
        }

    def features(self, observations: np.ndarray) -> np.ndarray:
        """Φ(S) = κ(S, C), the (N, n) features of eq. 19."""
        assert self.kernel is not None and self.centres is not None, "call initialize() with the first batch first"
        return self.kernel(observations, self.centres)

    def centre_gradient(self, observations: np.ndarray) -> np.ndarray:
        """(N, n, d) ∂κ(s_t, c_j)/∂c_j (see :func:`kernel_centre_gradient`)."""
        assert self.kernel is not None and self.centres is not None, "call initialize() with the first batch first"
        return kernel_centre_gradient(self.kernel, observations, self.centres)

    def jacobian(self, observations: np.ndarray, with_centres: bool) -> np.ndarray:
        """(N, m, P) Jacobian ∂h_k(s_t)/∂θ_p of the mean in θ = (vec W[, vec C]).

        ∂h_k/∂W_ik' = δ_kk' φ_i(s) and ∂h_k/∂c_j = W_jk ∂κ(s, c_j)/∂c_j.

        :param observations: (N, d) states
        :param with_centres: include the centre parameters (P = n·m + n·d) or not (P = n·m)
        """
        phi = self.features(observations)
        n_obs, n, m = phi.shape[0], self.n_centres, self.action_dim
        jac = np.einsum("ti,kl->tkil", phi, np.eye(m)).reshape(n_obs, m, n * m)
        if with_centres:
            jac_c = np.einsum("jk,tjl->tkjl", self.weights, self.centre_gradient(observations)).reshape(n_obs, m, -1)
            jac = np.concatenate([jac, jac_c], axis=2)
        return jac

    # ----------------------------------------------------------------- mean
    def mean_offset(self, observations: np.ndarray) -> np.ndarray:
        """h(S) = κ(S, C) W for an (N, d) batch; zero while the centres wait for the first batch."""
        if self.kernel is None or self.centres is None:
            return np.zeros((observations.shape[0], self.action_dim))
        return self.features(observations) @ self.weights

    def with_parameters(self, weights: np.ndarray, centres: np.ndarray) -> "ParametricPolicy":
        """A copy of this policy with other weights and centres (σ and kernel shared by value)."""
        return self._copy_with(weights=np.array(weights, dtype=np.float64), centres=np.array(centres, dtype=np.float64))

    def export_form(self) -> PolicyForm:
        """The mean c + κ(s, C) W clipped to the action box, as arrays (see :mod:`sb3_rkhs.export`)."""
        d = self.obs_dim
        box: dict[str, Any] = dict(offset=self.action_centre, head="clip", low=self.action_low, high=self.action_high)
        if self.kernel is None or self.centres is None:  # h = 0 until the first batch resolves them
            return PolicyForm.constant(self.kernel_name, d, **box)
        return PolicyForm(self.kernel.name, self.kernel.bandwidth_for(d), self.centres, self.weights, **box)

    # ----------------------------------------------------------------- state dict
    def _arrays(self) -> dict[str, np.ndarray]:
        arrays = super()._arrays()
        arrays["bandwidth"] = np.zeros(0) if self.kernel is None else self.kernel.bandwidth
        arrays["centres"] = np.zeros((0, self.obs_dim)) if self.centres is None else self.centres
        arrays["weights"] = self.weights
        return arrays

    def _set_arrays(self, arrays: dict[str, Any]) -> None:
        centres, weights, bandwidth = arrays["centres"], arrays["weights"], arrays["bandwidth"]
        if weights.ndim != 2 or weights.shape[1] != self.action_dim or weights.shape[0] < 1:
            raise ValueError(f"weights must have shape (n, {self.action_dim}) with n >= 1, got {weights.shape}")
        if centres.shape not in ((weights.shape[0], self.obs_dim), (0, self.obs_dim)):
            raise ValueError(
                f"centres must have shape ({weights.shape[0]}, {self.obs_dim}) to match weights {weights.shape} "
                f"(or (0, {self.obs_dim}) before the first batch), got {centres.shape}"
            )
        if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(weights))):
            raise ValueError("centres and weights must be finite, got NaN or inf")
        if bandwidth.size:  # empty: not resolved yet (an "auto" bandwidth before the first batch)
            bandwidth = validate_bandwidth(bandwidth, self.obs_dim)
        super()._set_arrays(arrays)
        self.weights = weights
        self.centres = centres if centres.shape[0] else None
        self.kernel = None
        if bandwidth.size:
            self.set_bandwidth(bandwidth)
        else:
            self._resolve_bandwidth(None)
