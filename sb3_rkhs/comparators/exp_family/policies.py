"""The policy of the paper's RKHS1 comparator (Bagnell & Schneider 2003; paper §3.2, eq. 20–21).

π_f(a|s) ∝ exp(f(s, a)/τ), with f(·) = Σ_i α_i k((s_i, a_i), ·) in the RKHS of the product kernel
k((s, a), (s', a')) = κ_S(s, s') κ_A(a, a') on S × A, and τ a temperature (below).

Choices (documented):

- **Actions live on a grid.** π_f is the discrete distribution on the ``action_grid``^m points of a
  regular grid over the action box (both bounds included), p_j(s) = softmax_j f(s, b_j)/τ. Sampling
  is exact (one vectorised inverse-CDF draw per state), so the expectation in the gradient,
  E_{b∼π_f(·|s)} k((s, b), ·) = Σ_j p_j(s) k((s, b_j), ·), is computed exactly with the grid
  probabilities (no self-normalised sampling). ``log_prob(s, a)`` is f(s, a)/τ − log Σ_j exp f(s, b_j)/τ,
  the exact log-probability for a grid action. Evaluating f on the grid at every visited state
  (N · G^m kernel products) is the cost of acting that the paper reports.
- **Kernels.** κ_S is the state kernel of every other controller (same ``kernel``/``bandwidth``
  options, resolved by the same code); κ_A is the same kernel family on actions with
  ``action_bandwidth``. The product kernel is held as one kernel on the joint (s, a) space with the
  concatenated bandwidth, which is exact for the kernels that factorise over dimensions (RBF and
  Laplacian); Matérn does not, and is refused.
- **Temperature.** f alone would leave the policy's sharpness to the RKHS norm. τ starts at 1 and
  follows the loop's σ schedule relative to σ's initial value (decay, schedule, or a
  likelihood-ratio step on log τ), which is what the Gaussian controllers' σ schedule does to their
  exploration. ``sigma`` is τ as a (1,) array and log τ is stored as ``log_sigma`` (the loop's
  exploration parameter in every policy's state dict), so the loop and code that reads
  ``policy.sigma`` work unchanged. f = 0 is the uniform policy.
- **Deterministic action**: the grid point of largest f(s, ·); ties (e.g. f = 0) go to the tied
  point nearest the centre of the action box.
"""

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from scipy.special import logsumexp, softmax

from sb3_rkhs.common.bandwidth import ExpansionPolicyMixin, StateBandwidthMixin, resolve_bandwidth
from sb3_rkhs.common.policies import BaseKernelPolicy
from sb3_rkhs.common.validation import check_int, check_positive
from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.export import PolicyForm
from sb3_rkhs.export.form import sorted_grid
from sb3_rkhs.kernels import ScalarKernel, SeparableKernel, row_chunks

#: logits within this relative distance of the largest count as tied for the greedy action
TIE_TOLERANCE = 1e-12

#: kernels whose product over (s, a) is the same kernel on the joint space with concatenated bandwidths
PRODUCT_KERNELS = ("rbf", "gaussian", "laplacian")


def action_grid_points(low: np.ndarray, high: np.ndarray, n_per_dim: int) -> np.ndarray:
    """(n_per_dim^m, m) points of the regular grid over the box [low, high], bounds included."""
    axes = [np.linspace(lo, hi, n_per_dim) for lo, hi in zip(low, high, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, low.shape[0])


@dataclass
class ExpFamilyCompatibleFactors:
    """⟨ψ_t, ψ_t'⟩ = κ_S(s_t, s_t') [κ_A(a_t, a_t') − A_tᵀ P_t' − P_tᵀ A_t' + P_tᵀ K_GG P_t'] (closed form),
    with A_t = κ_A(a_t, grid), P_t the grid probabilities and K_GG = κ_A(grid, grid).

    :param action_kernel: κ_A
    :param actions: (N, m) the batch's actions
    :param grid_kernel: (N, G) A, the actions' kernel row on the grid
    :param probs: (N, G) P, the grid probabilities at the batch's states
    :param grid_gram: (G, G) K_GG
    """

    action_kernel: ScalarKernel
    actions: np.ndarray
    grid_kernel: np.ndarray
    probs: np.ndarray
    grid_gram: np.ndarray

    def gram(self, rows: np.ndarray | None, cols: np.ndarray | None, state_gram: np.ndarray) -> np.ndarray:
        """The rows × cols block of the compatible Gram matrix (the whole square one for None, None)."""
        if rows is None and cols is None:
            probs = self.probs
            cross = self.grid_kernel @ probs.T
            action_part = self.action_kernel(self.actions) - cross - cross.T + probs @ self.grid_gram @ probs.T
            return state_gram * action_part
        r = slice(None) if rows is None else rows
        c = slice(None) if cols is None else cols
        p_r, p_c = self.probs[r], self.probs[c]
        action_part = (
            self.action_kernel(self.actions[r], self.actions[c])
            - self.grid_kernel[r] @ p_c.T
            - p_r @ self.grid_kernel[c].T
            + p_r @ self.grid_gram @ p_c.T
        )
        return state_gram * action_part


class ExpFamilyPolicy(ExpansionPolicyMixin, StateBandwidthMixin, BaseKernelPolicy):
    """π_f(a|s) ∝ exp(f(s, a)/τ) on an action grid, with f in the RKHS of κ_S ⊗ κ_A.

    :param observation_space: Box observation space (1-D)
    :param action_space: bounded Box action space (1-D)
    :param action_grid: grid points per action dimension (G^m actions in all)
    :param kernel: ``"rbf"`` (``"gaussian"``) or ``"laplacian"``, for both κ_S and κ_A
    :param bandwidth: κ_S's bandwidth: a positive float, a per-dimension array, ``"range"`` or ``"auto"``
    :param bandwidth_scale: multiplies the ``"range"`` and ``"auto"`` bandwidths (κ_S's and κ_A's)
    :param action_bandwidth: κ_A's bandwidth: a positive float, a per-dimension array or ``"range"``
        (a tenth of each action dimension's range)
    :param sigma_init: the σ (a fraction of the action half-range) that τ = 1 stands for: τ starts at 1
        and follows the loop's σ rule relative to it, floored at ``sigma_min / sigma_init`` (the
        Gaussian controllers' σ schedule, applied to the temperature)
    :param seed: seed of the generator used by ``predict(deterministic=False)``
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        action_grid: int = 21,
        kernel: str = "rbf",
        bandwidth: float | np.ndarray | str = "range",
        bandwidth_scale: float = 1.0,
        action_bandwidth: float | np.ndarray | str = "range",
        sigma_init: float = 0.5,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, seed=seed)
        self._init_bandwidth_options(kernel, bandwidth, bandwidth_scale)
        if kernel not in PRODUCT_KERNELS:
            raise ValueError(f"RKHS1's product kernel on S x A needs a kernel in {PRODUCT_KERNELS}, got {kernel!r}")
        check_int("action_grid", action_grid, 2)
        self.sigma_init = check_positive("sigma_init", sigma_init, "a positive fraction of the action half-range")
        if isinstance(action_bandwidth, str) and action_bandwidth != "range":
            raise ValueError(
                f"action_bandwidth must be a positive float, an array or 'range', got {action_bandwidth!r}"
            )
        self.action_grid = int(action_grid)
        self.grid = action_grid_points(self.action_low, self.action_high, self.action_grid)
        self._action_bandwidth_option = action_bandwidth
        action_bandwidth_array = resolve_bandwidth(
            action_bandwidth, self.bandwidth_scale, self.action_low, self.action_high
        )
        assert action_bandwidth_array is not None  # the action box is bounded: "range" and numbers resolve at once
        self.action_bandwidth = action_bandwidth_array
        self.action_kernel = ScalarKernel(kernel, self.action_bandwidth)
        self._grid_gram = self.action_kernel(self.grid)
        self._grid_distance = np.sum(((self.grid - self.action_centre) / self.action_half_range) ** 2, axis=1)
        self.log_sigma = np.zeros(1)
        self.state_kernel: ScalarKernel | None = None
        self.kernel: SeparableKernel | None = None
        self.expansion: KernelExpansion | None = None
        self._resolve_bandwidth(None)

    # ----------------------------------------------------------------- kernels
    def set_bandwidth(self, bandwidth: np.ndarray) -> None:
        """Set κ_S's (d,) bandwidth and the joint kernel; start from f = 0 if there was no expansion yet."""
        self.state_kernel = ScalarKernel(self.kernel_name, bandwidth)
        joint = ScalarKernel(self.kernel_name, np.concatenate([bandwidth, self.action_bandwidth]))
        self.kernel = SeparableKernel(joint, action_dim=1)
        if self.expansion is None:
            self.expansion = KernelExpansion.zeros(self.kernel, self.obs_dim + self.action_dim)
        else:
            self.expansion = KernelExpansion(self.kernel, self.expansion.centres, self.expansion.coefs)

    def _state_kernel(self) -> ScalarKernel | None:
        return self.state_kernel

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {
            "observation_space": self.observation_space,
            "action_space": self.action_space,
            "action_grid": self.action_grid,
            **self._kernel_options(),
            "action_bandwidth": self._action_bandwidth_option,
            "sigma_init": self.sigma_init,
        }

    def _describe(self) -> dict[str, Any]:
        return {
            **self._kernel_description(),
            "action_grid": self.action_grid,
            "n_centres": self.n_centres,
            "temperature": round(self.temperature, 4),
            **super()._describe(),
        }

    @property
    def n_centres(self) -> int:
        """Number of centres (s_i, a_i) of f."""
        return 0 if self.expansion is None else self.expansion.n_centres

    # ----------------------------------------------------------------- temperature
    @property
    def temperature(self) -> float:
        """τ > 0."""
        return float(np.exp(self.log_sigma[0]))

    @temperature.setter
    def temperature(self, value: float | np.ndarray) -> None:
        value = float(np.asarray(value, dtype=np.float64).reshape(-1)[0])
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"the temperature must be positive and finite, got {value}")
        self.log_sigma = np.array([np.log(value)])

    @property
    def sigma(self) -> np.ndarray:
        """τ as a (1,) array: this policy's exploration scale, in the place of a Gaussian's σ."""
        return np.exp(self.log_sigma)

    @sigma.setter
    def sigma(self, value: float | np.ndarray) -> None:
        self.temperature = value

    # ----------------------------------------------------------------- f on the grid
    def grid_values(self, function: KernelExpansion | None, observations: np.ndarray) -> np.ndarray:
        """(N, G) values g(s_t, b_j) of a function on S × A at every state and grid action.

        Uses the product form: g(S, grid) = κ_S(S, C_S) diag(α) κ_A(C_A, grid).
        """
        if function is None or function.n_centres == 0:
            return np.zeros((observations.shape[0], self.grid.shape[0]))
        centres, alpha = function.centres, function.coefs[:, 0]
        per_centre = alpha[:, None] * self.action_kernel(centres[:, self.obs_dim :], self.grid)
        return self.resolved_state_kernel()(observations, centres[:, : self.obs_dim]) @ per_centre

    def pair_values(
        self, function: KernelExpansion | None, observations: np.ndarray, actions: np.ndarray
    ) -> np.ndarray:
        """(N,) values g(s_t, a_t) of a function on S × A at state-action pairs."""
        if function is None or function.n_centres == 0:
            return np.zeros(observations.shape[0])
        centres, alpha = function.centres, function.coefs[:, 0]
        state = self.resolved_state_kernel()(observations, centres[:, : self.obs_dim])
        return (state * self.action_kernel(actions, centres[:, self.obs_dim :])) @ alpha

    def logits(self, observations: np.ndarray) -> np.ndarray:
        """(N, G) f(s, b_j)/τ."""
        return self.grid_values(self.expansion, observations) / self.temperature

    def probabilities(self, observations: np.ndarray) -> np.ndarray:
        """(N, G) π_f(b_j|s)."""
        return softmax(self.logits(observations), axis=1)

    def log_prob(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """(N,) f(s, a)/τ − log Σ_j exp f(s, b_j)/τ (the exact log-probability for grid actions)."""
        own = self.pair_values(self.expansion, observations, actions) / self.temperature
        return own - logsumexp(self.logits(observations), axis=1)

    def sample(self, observations: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Grid actions a ~ π_f(·|s) for an (N, d) batch, by one inverse-CDF draw per state."""
        cdf = np.cumsum(self.probabilities(observations), axis=1)
        u = rng.random((observations.shape[0], 1)) * cdf[:, -1:]
        index = np.minimum(np.sum(cdf < u, axis=1), self.grid.shape[0] - 1)
        return self.grid[index]

    def deterministic_action(self, observations: np.ndarray) -> np.ndarray:
        """The grid action of largest f(s, ·), ties to the point nearest the box centre."""
        logits = self.logits(observations)
        best = logits.max(axis=1, keepdims=True)
        tied = logits >= best - TIE_TOLERANCE * np.maximum(1.0, np.abs(best))
        return self.grid[np.argmin(np.where(tied, self._grid_distance, np.inf), axis=1)]

    # ----------------------------------------------------------------- gradient features
    def _centred_action_features(self, observations: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The grid probabilities P (N, G) and κ_A(a_t, ·) − Σ_j p_tj κ_A(b_j, ·) on the grid, (N, G)."""
        probs = self.probabilities(observations)
        return probs, self.action_kernel(actions, self.grid) - probs @ self._grid_gram

    def score_values_on_grid(
        self, observations: np.ndarray, actions: np.ndarray, weights: np.ndarray, at: np.ndarray
    ) -> np.ndarray:
        """(M, G) values of Σ_t w_t ψ_t at (s, b_k) for each s in ``at``, in O(M N G) without forming the expansion.

        ψ_t = k((s_t, a_t), ·) − E_{b∼π_f(·|s_t)} k((s_t, b), ·): as an expansion on S × A it has the
        centres (s_t, a_t) with weight w_t and (s_t, b_j) with weight −w_t p_j(s_t) (N (1 + G)
        centres); ∇_f log π_f(a|s) = ψ/τ, so ``weights = Â/(N τ)`` gives the functional policy gradient.

        :param observations: (N, d) states
        :param actions: (N, m) actions
        :param weights: (N,) per-sample weights
        :param at: (M, d) states at which to evaluate, on the whole grid
        """
        _, centred = self._centred_action_features(observations, actions)
        weighted = weights[:, None] * centred
        kernel = self.resolved_state_kernel()
        chunks = row_chunks(at.shape[0], observations.shape[0])
        if len(chunks) == 1:
            return kernel(at, observations) @ weighted
        return np.concatenate([kernel(at[chunk], observations) @ weighted for chunk in chunks])

    def compatible_factors(self, observations: np.ndarray, actions: np.ndarray) -> "ExpFamilyCompatibleFactors":
        """The compatible kernel's factors on a batch: the actions, their kernel row on the grid and
        the grid probabilities (see :class:`ExpFamilyCompatibleFactors`)."""
        probs, _ = self._centred_action_features(observations, actions)
        return ExpFamilyCompatibleFactors(
            self.action_kernel, actions, self.action_kernel(actions, self.grid), probs, self._grid_gram
        )

    def compatible_gram(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """(N, N) ⟨ψ_t, ψ_t'⟩ on a batch (see :class:`ExpFamilyCompatibleFactors`)."""
        return self.compatible_factors(observations, actions).gram(None, None, self.state_gram(observations))

    def temperature_score(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """(N,) ∂ log π(a|s)/∂ log τ = −(f(s, a) − E_{b∼π} f(s, b))/τ."""
        values = self.grid_values(self.expansion, observations)
        mean = np.sum(softmax(values / self.temperature, axis=1) * values, axis=1)
        return -(self.pair_values(self.expansion, observations, actions) - mean) / self.temperature

    def with_function(self, expansion: KernelExpansion) -> "ExpFamilyPolicy":
        """A copy of this policy whose f is ``expansion`` (τ and kernels shared by value)."""
        return self._copy_with(expansion=expansion)

    def export_form(self) -> PolicyForm:
        """The greedy grid action as arrays (see :mod:`sb3_rkhs.export`): the outputs are f(s, b_j) on
        the grid, κ_S(s, C_S) (α ⊙ κ_A(C_A, grid)), with the grid nearest the box centre first and
        the tie tolerance of :meth:`deterministic_action`, so that a tie is broken as there."""
        d, n_grid = self.obs_dim, self.grid.shape[0]
        function = self.expansion
        if function is None or function.n_centres == 0 or self.state_kernel is None:
            centres, weights, bandwidth = np.zeros((0, d)), np.zeros((0, n_grid)), np.ones(d)
        else:
            centres, bandwidth = function.centres[:, :d], self.state_kernel.bandwidth_for(d)
            weights = function.coefs[:, 0:1] * self.action_kernel(function.centres[:, d:], self.grid)
        grid, weights, _ = sorted_grid(self.grid, weights, self.action_centre, self.action_half_range)
        return PolicyForm(
            self.kernel_name, bandwidth, centres, weights, np.zeros(n_grid), "argmax", self.action_low,
            self.action_high, grid=grid, tie_tolerance=TIE_TOLERANCE,
        )  # fmt: skip

    # ----------------------------------------------------------------- state dict
    def _arrays(self) -> dict[str, np.ndarray]:
        joint = self.obs_dim + self.action_dim
        expansion = self.expansion
        return {
            "log_sigma": self.log_sigma,
            "bandwidth": np.zeros(0) if self.state_kernel is None else self.state_kernel.bandwidth,
            "centres": np.zeros((0, joint)) if expansion is None else expansion.centres,
            "coefs": np.zeros((0, 1)) if expansion is None else expansion.coefs,
        }

    def _set_arrays(self, arrays: dict[str, Any]) -> None:
        log_sigma, bandwidth = arrays["log_sigma"], arrays["bandwidth"]
        centres, coefs = arrays["centres"], arrays["coefs"]
        joint = self.obs_dim + self.action_dim
        if log_sigma.shape != (1,) or not np.all(np.isfinite(log_sigma)):
            raise ValueError(f"log_sigma must be finite with shape (1,), got {log_sigma.shape}")
        bandwidth = self._checked_expansion_arrays(centres, coefs, bandwidth, joint, 1)
        self.log_sigma = log_sigma
        self.state_kernel, self.kernel, self.expansion = None, None, None
        if bandwidth.size == 0:
            self._resolve_bandwidth(None)
            return
        self.set_bandwidth(bandwidth)
        self.expansion = KernelExpansion(self.function.kernel, centres, coefs)
