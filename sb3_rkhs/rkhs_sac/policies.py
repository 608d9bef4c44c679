"""The policy of RKHSSAC: a tanh-squashed Gaussian whose mean is a vector-valued RKHS function, and
SAC's twin Q-networks.

The actor's pre-squash mean is μ(s) = Σ_i κ(c_i, s) α_i + Wᵀ f(s): a kernel expansion on a bounded
dictionary of centres C (at most ``max_centres``, taken from replay states) plus a linear part on
the standardised states f(s) = [clip((s − m) / sd, ±c); 1] (c = ``clip_observations``, 5 by
default), the same function class as RKHSActorCritic's mean. Its log-std is state-independent.
Actions are a = tanh(μ(s) + σ ε) in [-1, 1], rescaled to the action box, as SB3's SAC acts.

The kernel part is held in an orthonormal basis of the dictionary's span: with K_CC = L Lᵀ (an
incremental Cholesky factor, so adding a centre changes no earlier coordinate), α = L⁻ᵀ θ and the
RKHS norm of the kernel part is ‖θ‖. In these coordinates the Euclidean gradient of a loss of μ
on a batch is the RKHS functional gradient (1/B) Σ_t K(s_t, ·) g_t projected onto the span of the
dictionary: L⁻¹ κ(C, S) G / B. L⁻¹ is kept beside L (bordered like it when a centre is added, in
O(n²)), so that a step multiplies by it instead of solving. The actor computes in numpy (no
autograd); its arrays are torch parameters and buffers of fixed shape only so that SB3's save
format, and torch's Adam, hold them.
"""

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy, ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_rkhs.common.bandwidth import std_bandwidth
from sb3_rkhs.common.critic import standardised_features
from sb3_rkhs.common.linalg import solve_psd
from sb3_rkhs.common.policies import LOG_2PI, check_box_spaces, check_observation
from sb3_rkhs.common.validation import check_int, check_positive
from sb3_rkhs.export import ExportablePolicy, PolicyForm
from sb3_rkhs.kernels import KERNELS, SQEUCLIDEAN_PROFILES, ScalarKernel, gemm_sqeuclidean

#: SB3's guard inside log(1 − tanh(u)²), so that the log-density stays finite where tanh saturates
SQUASH_EPS = 1e-6
#: the log-std is clipped to this range (SB3's SAC clips its state-dependent log-std to [-20, 2])
LOG_STD_BOUNDS = (-5.0, 2.0)
#: relative jitter on the dictionary's kernel diagonal; a candidate centre whose residual variance
#: (κ(c, c) − ‖L⁻¹ κ(C, c)‖²) falls below it is linearly dependent on the dictionary and is not added
DICTIONARY_JITTER = 1e-6
#: the default clip of the linear part's standardised states, in standard deviations
CLIP_OBSERVATIONS = 5.0
#: the ridge of :meth:`KernelActor.refresh`'s fit, times the number of states: a penalty on the RKHS
#: norm of the refitted kernel part (and on the linear weights), small against κ's values (≤ 1)
REFRESH_RIDGE = 1e-6


def squash_log_det_gradient(a: np.ndarray) -> np.ndarray:
    """∂/∂u of −Σ log(1 − tanh(u)² + ε) at a = tanh(u): 2a(1 − a²) / (1 − a² + ε), elementwise."""
    one_minus = 1.0 - a * a
    return 2.0 * a * one_minus / (one_minus + SQUASH_EPS)


def ridge_fit(design: np.ndarray, targets: np.ndarray, ridge: float) -> np.ndarray:
    """(p, m) argmin_w ‖design w − targets‖² + ridge ‖w‖², for a (N, p) design and (N, m) targets."""
    normal = design.T @ design
    normal[np.diag_indices_from(normal)] += ridge
    return solve_psd(normal, design.T @ targets)


class KernelActor(nn.Module):
    """The tanh-squashed Gaussian kernel policy (numpy numerics; torch tensors only hold the arrays).

    :param obs_dim: dimension d of the states
    :param action_dim: dimension m of the actions
    :param max_centres: the dictionary's budget M
    :param kernel: the scalar kernel κ (``"rbf"``, ``"laplacian"``, ``"matern32"``)
    :param bandwidth_scale: multiplies the ``"std"`` bandwidth 0.5·√d·std of the states the
        statistics are taken on
    :param linear: add the linear part Wᵀ f(s)
    :param sigma_init: the initial σ of the pre-squash Gaussian
    :param state_dependent_std: log σ(s) = log_std + Σ_i κ(c_i, s) β_i on the same dictionary (its
        coordinates in the same orthonormal basis, trained by the same functional gradient), instead
        of one log σ for every state
    :param clip_observations: the linear part's standardised states are clipped to ± this many
        standard deviations of the states the statistics are taken on
    """

    centres: th.Tensor
    chol: th.Tensor
    chol_inv: th.Tensor
    bandwidth: th.Tensor
    feature_mean: th.Tensor
    feature_std: th.Tensor
    n_centres_: th.Tensor
    optimizer: th.optim.Optimizer

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        max_centres: int = 500,
        kernel: str = "rbf",
        bandwidth_scale: float = 1.0,
        linear: bool = True,
        sigma_init: float = 1.0,
        state_dependent_std: bool = False,
        clip_observations: float = CLIP_OBSERVATIONS,
    ) -> None:
        super().__init__()
        if kernel not in KERNELS:
            raise ValueError(f"unknown kernel {kernel!r}; expected one of {sorted(KERNELS)}")
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.max_centres = check_int("max_centres", max_centres, 1)
        self.kernel_name = kernel
        self.bandwidth_scale = check_positive("bandwidth_scale", bandwidth_scale)
        if not isinstance(linear, (bool, np.bool_)):
            raise ValueError(f"linear must be True or False, got {linear!r}")
        self.linear = bool(linear)
        self.sigma_init = check_positive("sigma_init", sigma_init)
        if not isinstance(state_dependent_std, (bool, np.bool_)):
            raise ValueError(f"state_dependent_std must be True or False, got {state_dependent_std!r}")
        self.state_dependent_std = bool(state_dependent_std)
        self.clip_observations = check_positive(
            "clip_observations", clip_observations, "a positive number of standard deviations"
        )
        m, d = action_dim, obs_dim
        self.theta = nn.Parameter(th.zeros(max_centres, m, dtype=th.float64), requires_grad=False)
        self.linear_weights = nn.Parameter(th.zeros(d + 1, m, dtype=th.float64), requires_grad=False)
        self.log_std = nn.Parameter(th.full((m,), float(np.log(sigma_init)), dtype=th.float64), requires_grad=False)
        if self.state_dependent_std:  # log σ(s) = log_std + Σ_i κ(c_i, s) β_i, β = L⁻ᵀ log_std_theta
            self.log_std_theta = nn.Parameter(th.zeros(max_centres, m, dtype=th.float64), requires_grad=False)
        for name, shape in (
            ("centres", (max_centres, d)), ("chol", (max_centres, max_centres)),
            ("chol_inv", (max_centres, max_centres)), ("bandwidth", (d,)),
            ("feature_mean", (d,)), ("feature_std", (d,)), ("n_centres_", (1,)),
        ):  # fmt: skip
            self.register_buffer(name, th.zeros(shape, dtype=th.float64))
        self.feature_std.fill_(1.0)
        self._kernel: ScalarKernel | None = None
        self._coefficients: dict[str, tuple[tuple[int, ...], np.ndarray]] = {}
        self._n_grown = 0
        self._views: dict[str, np.ndarray] = {}
        self._scaled_centres: tuple[tuple[int, ...], np.ndarray, np.ndarray] | None = None

    # ----------------------------------------------------------------- numpy views of the arrays
    def _np(self, name: str) -> np.ndarray:
        """A numpy view of an array (kept while the tensor's storage stays the same)."""
        tensor = getattr(self, name)
        view = self._views.get(name)
        if view is None or view.ctypes.data != tensor.data_ptr() or view.shape != tuple(tensor.shape):
            view = self._views[name] = tensor.detach().numpy()
        return view

    def _state_key(self, *names: str) -> tuple[int, ...]:
        """A key that changes whenever the named arrays or the dictionary change: their torch version
        counters (advanced by every optimizer step and state-dict load) and the dictionary's growth
        count (growth writes through numpy views, which the counters do not see)."""
        return (self._n_grown, *(getattr(self, name)._version for name in names))

    @property
    def n_centres(self) -> int:
        """The number of centres in the dictionary."""
        return int(self._np("n_centres_")[0])

    @property
    def initialized(self) -> bool:
        """Whether the bandwidth and the state statistics have been taken (the first training step)."""
        return bool(self._np("bandwidth")[0] > 0)

    @property
    def kernel(self) -> ScalarKernel:
        """κ with the bandwidth taken on the first states (a RuntimeError before)."""
        if not self.initialized:
            raise RuntimeError("the kernel's bandwidth is taken on the first training batch; train first")
        if self._kernel is None or not np.array_equal(self._kernel.bandwidth, self._np("bandwidth")):
            self._kernel = ScalarKernel(self.kernel_name, self._np("bandwidth").copy())
        return self._kernel

    def centres_array(self) -> np.ndarray:
        """(n, d) the dictionary's centres."""
        return self._np("centres")[: self.n_centres]

    def coefficients(self, name: str = "theta") -> np.ndarray:
        """(n, m) α = L⁻ᵀ θ, the kernel part's coefficients on the centres (``name="log_std_theta"``: the
        log-std expansion's β).

        Computed once per change of the coordinates, of the factor or of the dictionary
        (:meth:`_state_key`), so that acting between two gradient steps recomputes nothing.
        """
        n = self.n_centres
        if n == 0:
            return np.zeros((0, self.action_dim))
        key = self._state_key(name, "chol_inv", "n_centres_")
        cached = self._coefficients.get(name)
        if cached is None or cached[0] != key:
            cached = self._coefficients[name] = (key, self._np("chol_inv")[:n, :n].T @ self._np(name)[:n])
        return cached[1]

    def initialize(self, observations: np.ndarray) -> None:
        """Take the bandwidth and the linear part's standardisation from states (no-op once taken).

        :param observations: (N, d) states (the replay buffer's when training starts)
        """
        if self.initialized:
            return
        std = observations.std(axis=0)
        self.feature_mean.copy_(th.from_numpy(observations.mean(axis=0)))
        self.feature_std.copy_(th.from_numpy(np.where(std > 1e-8, std, 1.0)))
        self.bandwidth.copy_(th.from_numpy(self.bandwidth_scale * std_bandwidth(std)))

    def linear_features(self, observations: np.ndarray) -> np.ndarray:
        """f(S), the (N, d + 1) features of the linear part."""
        mean, std = self._np("feature_mean"), self._np("feature_std")
        return standardised_features(observations, mean, std, self.clip_observations)

    # ----------------------------------------------------------------- the policy
    def gram(self, observations: np.ndarray) -> np.ndarray:
        """κ(S, C), the (N, n) kernel block of states and the dictionary (computed once per minibatch).

        The RBF and Matérn kernels take their squared distances by one matrix product on states
        centred at the linear part's mean and scaled by the bandwidth (the centres' side is cached
        until the dictionary changes); the Laplacian takes ``cdist``'s.
        """
        centres = self.centres_array()
        profile = SQEUCLIDEAN_PROFILES.get(self.kernel_name)
        if profile is None or centres.shape[0] == 0:
            return self.kernel(observations, centres)
        mean, bandwidth = self._np("feature_mean"), self._np("bandwidth")
        key = self._state_key("centres", "n_centres_", "bandwidth", "feature_mean")
        if self._scaled_centres is None or self._scaled_centres[0] != key:
            scaled = (centres - mean) / bandwidth
            self._scaled_centres = (key, scaled, np.einsum("ij,ij->i", scaled, scaled))
        _, scaled, sq_norms = self._scaled_centres
        return profile(gemm_sqeuclidean((observations - mean) / bandwidth, scaled, sq_norms))

    def mean(self, observations: np.ndarray, gram: np.ndarray | None = None) -> np.ndarray:
        """μ(S), the (N, m) pre-squash means (0 before the first training step).

        :param observations: (N, d) states
        :param gram: κ(S, C), when already computed
        """
        values = np.zeros((observations.shape[0], self.action_dim))
        if not self.initialized:
            return values
        if self.n_centres > 0:
            values += (self.gram(observations) if gram is None else gram) @ self.coefficients()
        if self.linear:
            values += self.linear_features(observations) @ self._np("linear_weights")
        return values

    def log_std_at(self, observations: np.ndarray, gram: np.ndarray | None = None) -> np.ndarray:
        """log σ(S), the (N, m) pre-squash log-stds: ``log_std`` everywhere, or with
        ``state_dependent_std`` plus the kernel expansion Σ_i κ(c_i, s) β_i, clipped to
        :data:`LOG_STD_BOUNDS`.

        :param observations: (N, d) states
        :param gram: κ(S, C), when already computed
        """
        base = self._np("log_std")
        if not self.state_dependent_std or not self.initialized or self.n_centres == 0:
            return np.broadcast_to(base, (observations.shape[0], self.action_dim))
        gram = self.gram(observations) if gram is None else gram
        return np.clip(base + gram @ self.coefficients("log_std_theta"), *LOG_STD_BOUNDS)

    def sample(
        self,
        observations: np.ndarray,
        rng: np.random.Generator,
        mean: np.ndarray | None = None,
        gram: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Squashed actions and their log-densities on a batch.

        :param observations: (N, d) states
        :param rng: the generator of the noise
        :param mean: μ(S), when already computed
        :param gram: κ(S, C), when already computed
        :return: the (N, m) noise ε, the (N, m) actions a = tanh(μ + σ ε) and the (N,) log π(a|s)
        """
        if gram is None and self.initialized and self.n_centres > 0:
            gram = self.gram(observations)
        mean = self.mean(observations, gram) if mean is None else mean
        log_std = self.log_std_at(observations, gram)
        noise = rng.standard_normal(mean.shape)
        actions = np.tanh(mean + np.exp(log_std) * noise)
        return noise, actions, self.log_prob(noise, actions, log_std)

    def log_prob(self, noise: np.ndarray, actions: np.ndarray, log_std: np.ndarray) -> np.ndarray:
        """log π(a|s) of a = tanh(μ + σ ε): the Gaussian's log-density at ε minus Σ log(1 − a² + ε₀).

        :param noise: (N, m) the noise ε
        :param actions: (N, m) the actions
        :param log_std: (N, m) or (m,) log σ at the states
        """
        log_det = np.sum(np.broadcast_to(log_std, noise.shape), axis=1)
        gaussian = -0.5 * np.sum(noise**2, axis=1) - log_det - 0.5 * self.action_dim * LOG_2PI
        return gaussian - np.sum(np.log(1.0 - actions**2 + SQUASH_EPS), axis=1)

    def deterministic_action(self, observations: np.ndarray) -> np.ndarray:
        """tanh(μ(s)), the (N, m) squashed means."""
        return np.tanh(self.mean(observations))

    # ----------------------------------------------------------------- the dictionary and the gradient
    def grow(self, candidates: np.ndarray, n_new: int) -> int:
        """Add up to ``n_new`` of the candidate states, the most novel first (the smallest largest
        kernel value to the dictionary), while the budget allows; the function is unchanged (their
        coordinates θ start at 0).

        :param candidates: (N, d) states
        :param n_new: the most centres to add
        :return: the number added
        """
        added = 0
        kernel = self.kernel
        chol, inverse = self._np("chol"), self._np("chol_inv")
        centres, theta = self._np("centres"), self._np("theta")
        start = self.n_centres
        n_new = max(0, min(n_new, self.max_centres - start))
        if n_new == 0:
            return 0
        # κ(candidates, C), one column more per added centre, and each candidate's largest value
        cross = np.empty((candidates.shape[0], start + n_new))
        cross[:, :start] = kernel(candidates, centres[:start]) if start else 0.0
        nearest = cross[:, :start].max(axis=1) if start else None
        for _ in range(n_new):
            n = self.n_centres
            j = int(np.argmin(nearest)) if nearest is not None else 0
            diag = float(kernel(candidates[j : j + 1])[0, 0]) * (1.0 + DICTIONARY_JITTER)
            row = inverse[:n, :n] @ cross[j, :n] if n else np.zeros(0)  # L⁻¹ κ(C, c)
            residual = diag - float(row @ row)
            if residual <= DICTIONARY_JITTER * diag:  # dependent on the dictionary: nothing new to add
                break
            pivot = np.sqrt(residual)
            chol[n, :n], chol[n, n] = row, pivot
            # the bordered factor's inverse: its new row is [−(row L⁻¹) / pivot, 1 / pivot]
            inverse[n, :n], inverse[n, n] = -(row @ inverse[:n, :n]) / pivot, 1.0 / pivot
            centres[n], theta[n] = candidates[j], 0.0
            if self.state_dependent_std:
                self._np("log_std_theta")[n] = 0.0
            self._np("n_centres_")[0] = n + 1
            self._n_grown += 1
            added += 1
            if added < n_new:  # the new centre's column, for the next pick
                cross[:, n] = kernel(candidates, centres[n : n + 1])[:, 0]
                nearest = cross[:, n] if nearest is None else np.maximum(nearest, cross[:, n])
        return added

    def refresh(self, states: np.ndarray) -> float:
        """Re-take the statistics and the dictionary on ``states``, and refit the policy to what it was there.

        The bandwidth and the linear part's standardisation are taken again on the states, the
        dictionary is emptied and regrown from them, and the new coordinates are the ridge fit of
        the old mean μ(S) (and, with ``state_dependent_std``, of the old log-std expansion) on the
        states (:meth:`fit`). ``log_std`` is kept. The statistics taken when training starts come
        from random-action states; a refresh lets the kernel's scale and centres follow the states
        the policy visits later. The optimizer's moments, which are in the old basis, are the
        caller's to reset.

        :param states: (N, d) states, N ≥ 2 (replay states)
        :return: the root-mean-square change of μ on the states (pre-squash units)
        """
        if not self.initialized:
            raise RuntimeError("refresh() needs the statistics taken first; train first")
        states = self._checked_states("refresh", states)
        old_gram = self.gram(states) if self.n_centres else None
        old_mean = self.mean(states, old_gram)
        old_log_std = (
            old_gram @ self.coefficients("log_std_theta") if self.state_dependent_std and old_gram is not None else None
        )
        self.fit(states, old_mean, old_log_std)
        return float(np.sqrt(np.mean((self.mean(states) - old_mean) ** 2)))

    def fit(
        self,
        states: np.ndarray,
        mean_targets: np.ndarray,
        log_std_targets: np.ndarray | None = None,
        take_statistics: bool = True,
    ) -> None:
        """Rebuild the dictionary on ``states`` and set the policy to the ridge fit of given values there.

        With ``take_statistics`` the bandwidth and the linear part's standardisation are taken
        again on the states (otherwise those already taken are kept). The dictionary is emptied and
        regrown from the states (the most novel first, up to ``max_centres``, as :meth:`grow` adds),
        and the coordinates are min ‖Φ w − targets‖² + λN‖w‖², Φ = [κ(S, C′) L′⁻ᵀ, f′(S)],
        λ = :data:`REFRESH_RIDGE` (‖θ‖ is the RKHS norm of the kernel part, so λ penalises it and
        the linear weights). ``log_std`` is kept; with ``state_dependent_std`` the log-std
        expansion is fitted to ``log_std_targets`` (zero when None) on the kernel features alone.

        :param states: (N, d) states, N ≥ 2
        :param mean_targets: (N, m) the pre-squash means μ(S) to fit
        :param log_std_targets: (N, m) the log-std expansion's values to fit (``state_dependent_std`` only)
        :param take_statistics: take the bandwidth and the standardisation on ``states`` first
        """
        states = self._checked_states("fit", states)
        mean_targets = np.asarray(mean_targets, dtype=np.float64)
        if mean_targets.shape != (states.shape[0], self.action_dim) or not np.all(np.isfinite(mean_targets)):
            raise ValueError(
                f"fit() takes finite (N, {self.action_dim}) mean targets for N = {states.shape[0]} states, "
                f"got shape {mean_targets.shape}"
            )
        if not take_statistics and not self.initialized:
            raise RuntimeError("fit(take_statistics=False) needs the statistics taken first")
        if take_statistics:
            self.bandwidth.zero_()  # not initialized: initialize() takes the statistics again
            self.initialize(states)
        for name in ("centres", "chol", "chol_inv", "theta", *(("log_std_theta",) if self.state_dependent_std else ())):
            self._np(name)[:] = 0.0
        self._np("n_centres_")[0] = 0
        self._n_grown += 1
        self.grow(states, self.max_centres)
        n, batch = self.n_centres, states.shape[0]
        kernel_features = self.gram(states) @ self._np("chol_inv")[:n, :n].T  # κ(S, C′) L′⁻ᵀ
        design = np.hstack([kernel_features, self.linear_features(states)]) if self.linear else kernel_features
        solution = ridge_fit(design, mean_targets, REFRESH_RIDGE * batch)
        self._np("theta")[:n] = solution[:n]
        if self.linear:
            self._np("linear_weights")[:] = solution[n:]
        if self.state_dependent_std and log_std_targets is not None:
            self._np("log_std_theta")[:n] = ridge_fit(kernel_features, log_std_targets, REFRESH_RIDGE * batch)
        self._n_grown += 1  # the coordinates were written through numpy views

    def _checked_states(self, caller: str, states: np.ndarray) -> np.ndarray:
        """``states`` as a finite (N, d) float64 array with N ≥ 2, or a ValueError naming ``caller``."""
        states = np.asarray(states, dtype=np.float64)
        if states.ndim != 2 or states.shape[1] != self.obs_dim or states.shape[0] < 2:
            raise ValueError(f"{caller}() takes (N, {self.obs_dim}) states with N >= 2, got shape {states.shape}")
        if not np.all(np.isfinite(states)):
            raise ValueError(f"{caller}() takes finite states; got NaN or infinite values")
        return states

    def loss_gradients(
        self,
        observations: np.ndarray,
        noise: np.ndarray,
        actions: np.ndarray,
        action_gradient: np.ndarray,
        ent_coef: float,
        gram: np.ndarray | None = None,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Gradients of SAC's actor loss L = mean_t[α log π(a_t|s_t) − Q(s_t, a_t)], a_t = tanh(μ(s_t) + σ(s_t) ε_t).

        With the noise ε fixed (the reparametrisation), the loss at s_t depends on μ(s_t) through
        g_t = α ∂/∂u[−Σ log(1 − tanh(u)² + ε₀)] − ∂Q/∂a ⊙ (1 − a_t²), so its functional gradient is
        (1/B) Σ_t K(s_t, ·) g_t: projected onto the dictionary's span, the θ-coordinates
        L⁻¹ κ(C, S) G / B; the linear part's is f(S)ᵀ G / B. It depends on log σ(s_t) through
        h_t = −α + g_t ⊙ σ(s_t) ε_t: log_std's gradient is mean_t h_t and, with
        ``state_dependent_std``, the log-std expansion's L⁻¹ κ(C, S) H / B (h_t is 0 where log σ(s_t)
        is clipped).

        :param observations: (B, d) states
        :param noise: (B, m) the noise ε of the actions
        :param actions: (B, m) the actions tanh(μ + σ ε)
        :param action_gradient: (B, m) ∂Q/∂a at the actions (of the critic the loss uses)
        :param ent_coef: the entropy coefficient α
        :param gram: κ(S, C), when already computed
        :return: g (B, m), and the gradients by parameter name: ``theta`` (M, m, zero beyond the
            dictionary), ``linear_weights``, ``log_std`` and, with ``state_dependent_std``,
            ``log_std_theta`` (M, m)
        """
        batch = observations.shape[0]
        n = self.n_centres
        if gram is None and n > 0:
            gram = self.gram(observations)
        g = ent_coef * squash_log_det_gradient(actions) - action_gradient * (1.0 - actions**2)
        log_std = self.log_std_at(observations, gram)
        h = -ent_coef + g * np.exp(log_std) * noise
        if self.state_dependent_std:
            h = np.where((log_std > LOG_STD_BOUNDS[0]) & (log_std < LOG_STD_BOUNDS[1]), h, 0.0)
        gradients = {"theta": self._projected(g, gram, batch)}
        gradients["linear_weights"] = (
            self.linear_features(observations).T @ g / batch
            if self.linear
            else np.zeros((self.obs_dim + 1, self.action_dim))
        )
        gradients["log_std"] = np.mean(h, axis=0)
        if self.state_dependent_std:
            gradients["log_std_theta"] = self._projected(h, gram, batch)
        return g, gradients

    def _projected(self, per_state: np.ndarray, gram: np.ndarray | None, batch: int) -> np.ndarray:
        """(M, m) the coordinates L⁻¹ κ(C, S) V / B of the functional gradient (1/B) Σ_t K(s_t, ·) v_t
        projected onto the dictionary's span (zero beyond the dictionary)."""
        out = np.zeros((self.max_centres, self.action_dim))
        n = self.n_centres
        if n > 0:
            assert gram is not None
            out[:n] = self._np("chol_inv")[:n, :n] @ (gram.T @ per_state / batch)
        return out


class RKHSSACPolicy(ExportablePolicy, BasePolicy):
    """RKHSSAC's policy: the kernel actor and SAC's twin Q-networks with their target copies.

    :param observation_space: 1-D Box observation space
    :param action_space: bounded 1-D Box action space
    :param lr_schedule: the critics' (and the actor's Adam) learning-rate schedule
    :param max_centres: the actor dictionary's budget
    :param kernel: the actor's scalar kernel
    :param bandwidth_scale: multiplies the actor's ``"std"`` bandwidth
    :param linear: add a linear part to the actor's mean
    :param sigma_init: the actor's initial pre-squash σ
    :param state_dependent_std: make the actor's log σ(s) a kernel expansion on the dictionary (plus
        the state-independent ``log_std``) instead of one value for every state
    :param clip_observations: the clip of the actor's linear part's standardised states, in standard
        deviations
    :param actor_lr: the actor's Adam step size (None: the critics' learning rate)
    :param net_arch: the Q-networks' hidden layers
    :param activation_fn: the Q-networks' activation
    :param n_critics: the number of Q-networks
    :param optimizer_class: the optimizer of the critics and of the actor's coordinates
    :param optimizer_kwargs: its keyword arguments
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        max_centres: int = 500,
        kernel: str = "rbf",
        bandwidth_scale: float = 1.0,
        linear: bool = True,
        sigma_init: float = 1.0,
        state_dependent_std: bool = False,
        clip_observations: float = CLIP_OBSERVATIONS,
        actor_lr: float | None = None,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        n_critics: int = 2,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
    ) -> None:
        check_box_spaces(observation_space, action_space)
        super().__init__(
            observation_space,
            action_space,
            features_extractor_class=FlattenExtractor,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            squash_output=True,
        )
        self.net_arch = [256, 256] if net_arch is None else list(net_arch)
        self.activation_fn = activation_fn
        self.n_critics = n_critics
        self.actor_kwargs: dict[str, Any] = dict(
            max_centres=max_centres, kernel=kernel, bandwidth_scale=bandwidth_scale, linear=linear,
            sigma_init=sigma_init, state_dependent_std=state_dependent_std, clip_observations=clip_observations,
        )  # fmt: skip
        self.actor_lr = None if actor_lr is None else check_positive("actor_lr", actor_lr)
        self.rng = np.random.default_rng()
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        assert isinstance(self.observation_space, spaces.Box)
        obs_dim, action_dim = int(self.observation_space.shape[0]), get_action_dim(self.action_space)
        self.actor = KernelActor(obs_dim, action_dim, **self.actor_kwargs)
        actor_lr = lr_schedule(1) if self.actor_lr is None else self.actor_lr
        self.actor.optimizer = self.optimizer_class(self.actor.parameters(), lr=actor_lr, **self.optimizer_kwargs)  # type: ignore[call-arg]
        self.critic = self.make_critic()
        self.critic_target = self.make_critic()
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.critic.optimizer = self.optimizer_class(
            self.critic.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )  # type: ignore[call-arg]
        self.critic_target.set_training_mode(False)

    def make_critic(self) -> ContinuousCritic:
        """Twin Q-networks on their own flattening features extractor, as SB3's SAC builds them."""
        extractor = self.make_features_extractor()
        assert isinstance(self.observation_space, spaces.Box) and isinstance(self.action_space, spaces.Box)
        return ContinuousCritic(
            self.observation_space, self.action_space, net_arch=self.net_arch, features_extractor=extractor,
            features_dim=extractor.features_dim, activation_fn=self.activation_fn, n_critics=self.n_critics,
        ).to(self.device)  # fmt: skip

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            dict(
                **self.actor_kwargs, actor_lr=self.actor_lr, net_arch=self.net_arch, activation_fn=self.activation_fn,
                n_critics=self.n_critics, lr_schedule=self._dummy_schedule, optimizer_class=self.optimizer_class,
                optimizer_kwargs=self.optimizer_kwargs,
            )
        )  # fmt: skip
        return data

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The kernel actor's action in numpy (no torch round trip), rescaled to the action box.

        :param observation: one observation or a batch
        :param state: unused (no recurrent state), returned as is
        :param episode_start: unused
        :param deterministic: return tanh(μ(s)) instead of a sample
        :return: the actions (shape (m,) or (n, m)) and ``state``
        """
        assert isinstance(self.observation_space, spaces.Box)
        obs, batch = check_observation(observation, self.observation_space)
        squashed = self.actor.deterministic_action(obs) if deterministic else self.actor.sample(obs, self.rng)[1]
        actions = self.unscale_action(squashed).astype(self.action_space.dtype)
        return (actions if batch else actions[0]), state

    def export_form(self) -> PolicyForm:
        """The squashed mean tanh(μ(s)), rescaled to the action box, as arrays (see :mod:`sb3_rkhs.export`)."""
        actor = self.actor
        d, m = actor.obs_dim, actor.action_dim
        assert isinstance(self.action_space, spaces.Box)
        low, high = self.action_space.low, self.action_space.high
        box: dict[str, Any] = dict(offset=np.zeros(m), head="tanh", low=low, high=high)
        if not actor.initialized:  # μ = 0 before the first training step
            return PolicyForm.constant(actor.kernel_name, d, **box)
        return PolicyForm(
            actor.kernel_name, actor.kernel.bandwidth_for(d), actor.centres_array(), actor.coefficients(), **box,
            linear_weights=actor._np("linear_weights") if actor.linear else np.zeros((0, m)),
            feature_mean=actor._np("feature_mean"), feature_std=actor._np("feature_std"), clip=actor.clip_observations,
        )  # fmt: skip

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        obs = th.as_tensor(observation).detach().cpu().numpy().astype(np.float64).reshape(-1, self.actor.obs_dim)
        squashed = self.actor.deterministic_action(obs) if deterministic else self.actor.sample(obs, self.rng)[1]
        return th.as_tensor(squashed, dtype=th.float32)

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic=deterministic)

    def set_training_mode(self, mode: bool) -> None:
        """Put the critics in training or evaluation mode (the actor has no layers)."""
        self.critic.set_training_mode(mode)
        self.training = mode
