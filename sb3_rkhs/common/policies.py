"""Policy bases shared by the kernel controllers. They are plain objects, not torch modules.

:class:`BaseKernelPolicy` owns the spaces, observation validation, ``predict`` and the SB3
state-dict protocol (torch tensors, so that ``weights_only`` loading works, and arrays whose sizes
may change). :class:`BaseGaussianPolicy` is π(a|s) = N(a; c + h(s), diag σ²), whose subclasses
say how the mean function h is represented (an RKHS expansion, a fixed-centre parametric model).

Choice (documented): the Gaussian mean is offset by the centre c of the action box, so h = 0 acts
in the middle of the box on any Box action space; on symmetric boxes c = 0 and h is the mean itself.
"""

import copy
import pathlib
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_rkhs.common.validation import check_positive
from sb3_rkhs.export import ExportablePolicy
from sb3_rkhs.kernels import ScalarKernel

LOG_2PI = float(np.log(2.0 * np.pi))

SelfPolicy = TypeVar("SelfPolicy", bound="BaseKernelPolicy")


class PolicyStateError(RuntimeError, ValueError):
    """Saved policy arrays that do not fit the policy (missing or extra names, wrong shapes, non-finite values).

    A ValueError, as every bad input here; also a RuntimeError, so that SB3's ``load`` passes it on
    instead of reading it as the old-DQN case it handles for ValueErrors (which would surface as
    ``KeyError: 'policy.optimizer'``).
    """


def check_box_spaces(observation_space: spaces.Space, action_space: spaces.Space) -> None:
    """Raise a ValueError unless both spaces are flat Boxes and the action box is bounded.

    :param observation_space: the observation space
    :param action_space: the action space
    """
    if not isinstance(action_space, spaces.Box):
        raise ValueError(
            f"kernel actor-critic policies need a Box action space, got {action_space}; "
            "Discrete, MultiDiscrete, MultiBinary and Dict action spaces are not supported"
        )
    if len(action_space.shape) != 1:
        raise ValueError(f"the action Box must be 1-D, got shape {action_space.shape}")
    if not np.all(np.isfinite(action_space.low)) or not np.all(np.isfinite(action_space.high)):
        raise ValueError(
            f"the action Box must have finite bounds, got low={action_space.low}, high={action_space.high}"
        )
    if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
        raise ValueError(
            f"kernel actor-critic policies need a 1-D Box observation space, got {observation_space}; "
            "flatten Dict or image observations first (gymnasium.wrappers.FlattenObservation)"
        )


def check_observation(observation: Any, observation_space: spaces.Box) -> tuple[np.ndarray, bool]:
    """Validate an observation or a batch of them for a policy on a 1-D Box.

    :param observation: one observation of the space's shape, or a batch (n, *shape)
    :param observation_space: the policy's observation space
    :return: an (N, d) float64 array, and whether the input was a batch
    """
    if isinstance(observation, tuple) and len(observation) == 2 and isinstance(observation[1], dict):
        raise ValueError(
            "predict() got a tuple (observation, info): the Gymnasium API env.reset() returns one; pass only "
            "the observation (obs, info = env.reset(); model.predict(obs)). A VecEnv's reset() returns the "
            "observation alone"
        )
    try:
        obs = np.asarray(observation, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"observation could not be converted to float64 ({exc}); expected an array of shape "
            f"{observation_space.shape}"
        ) from exc
    shape = observation_space.shape
    if obs.shape == shape:
        batch, obs = False, obs[None, :]
    elif obs.ndim == 2 and obs.shape[1:] == shape:
        batch = True
    else:
        raise ValueError(f"observation has shape {obs.shape}, expected {shape} or (n_envs, {shape[0]})")
    if not np.all(np.isfinite(obs)):
        raise ValueError(f"observation contains NaN or inf: {observation}")
    return obs, batch


class BaseKernelPolicy(ExportablePolicy, ABC):
    """A stochastic policy over a bounded Box action space, for the kernel actor-critic loop.

    :param observation_space: Box observation space
    :param action_space: bounded Box action space
    :param seed: seed of the generator used by ``predict(deterministic=False)``
    """

    #: log of the exploration scale (σ per action dimension for a Gaussian, RKHS1's temperature)
    log_sigma: np.ndarray
    #: the state-value function V(s) of the learner that trains this policy (an (N, d) → (N,) callable;
    #: None until the learner has fitted one)
    value_function: Callable[[np.ndarray], np.ndarray] | None = None

    def __init__(self, observation_space: spaces.Box, action_space: spaces.Box, seed: int | None = None) -> None:
        check_box_spaces(observation_space, action_space)
        self.observation_space = observation_space
        self.action_space = action_space
        self.obs_dim = int(observation_space.shape[0])
        self.action_dim = int(action_space.shape[0])
        self.action_low = action_space.low.astype(np.float64)
        self.action_high = action_space.high.astype(np.float64)
        self.action_centre = 0.5 * (self.action_low + self.action_high)
        self.action_half_range = 0.5 * (self.action_high - self.action_low)
        self.rng = np.random.default_rng(seed)

    @abstractmethod
    def sample(self, observations: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Actions a ~ π(·|s) for an (N, d) batch, as (N, m), before clipping to the box."""

    @abstractmethod
    def log_prob(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """log π(a|s) for each row of a batch, as (N,)."""

    @abstractmethod
    def deterministic_action(self, observations: np.ndarray) -> np.ndarray:
        """The action taken with ``deterministic=True`` (for example the mean), as (N, m)."""

    @abstractmethod
    def state_gram(self, X: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
        """The scalar state kernel's Gram matrix κ(X, Y) (the kernel of the loop's baseline V)."""

    @abstractmethod
    def resolved_state_kernel(self) -> ScalarKernel:
        """The scalar state kernel κ (a RuntimeError while it waits for the first batch)."""

    def initialize(self, observations: np.ndarray, rng: np.random.Generator | None = None) -> None:
        """Resolve what the representation takes from the first batch of states (no-op once known).

        :param observations: (N, d) states of the first batch
        :param rng: the algorithm's generator, for representations that draw from the batch
        """

    @property
    def n_centres(self) -> int:
        """Number of kernel centres of the representation."""
        return 0

    def _copy_with(self: SelfPolicy, **attributes: Any) -> SelfPolicy:
        """A shallow copy of this policy with ``attributes`` replaced and its own exploration array.

        The kernels and other arrays are shared by value (none of them is changed in place), so a
        copy is cheap: the line searches build one per candidate step.

        :param attributes: attribute names and their new values
        """
        clone = copy.copy(self)
        clone.log_sigma = self.log_sigma.copy()
        clone.__dict__.update(attributes)
        return clone

    # ----------------------------------------------------------------- SB3 interface
    def check_observation(self, observation: Any) -> tuple[np.ndarray, bool]:
        """Validate an observation or a batch of them (see :func:`check_observation`).

        :param observation: one observation of the space's shape, or a batch (n, *shape)
        :return: an (N, d) float64 array, and whether the input was a batch
        """
        return check_observation(observation, self.observation_space)

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Act like an SB3 policy: the mean (deterministic) or a sample, clipped to the action bounds.

        :param observation: one observation or a batch
        :param state: unused (no recurrent state), returned as is
        :param episode_start: unused
        :param deterministic: return the mean instead of a sample
        :return: the actions (shape (m,) or (n, m)) and ``state``
        """
        obs, batch = self.check_observation(observation)
        actions = self.deterministic_action(obs) if deterministic else self.sample(obs, self.rng)
        actions = np.clip(actions, self.action_low, self.action_high).astype(self.action_space.dtype)
        return (actions if batch else actions[0]), state

    def predict_values(self, observation: np.ndarray) -> np.ndarray:
        """V(s), the state value of the learner's last fitted value function, as SB3's policies give it.

        The learner's value function (the trust-region learner's GAE value function, the paper's
        kernel baseline) estimates the return from s under this policy, with the learner's γ.

        :param observation: one observation or a batch
        :return: the values, of shape (1,) for one observation or (n, 1) for a batch
        """
        obs, batch = self.check_observation(observation)
        if self.value_function is None:
            raise RuntimeError(
                f"{type(self).__name__} has no value function yet: it is fitted on the first batch of learn() "
                "(a policy loaded on its own, without its algorithm, has none)"
            )
        values = np.asarray(self.value_function(obs), dtype=np.float64).reshape(-1, 1)
        return values if batch else values[0]

    def set_training_mode(self, mode: bool) -> None:
        """No-op, for API parity with SB3 policies (there are no layers whose mode changes)."""

    @property
    def device(self) -> th.device:
        """The CPU: the policy's arrays are numpy (torch only carries them in saved files)."""
        return th.device("cpu")

    # ----------------------------------------------------------------- persistence of the policy alone
    @abstractmethod
    def _get_constructor_parameters(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this policy (its spaces and options), as SB3 policies give them."""

    def save(self, path: str | pathlib.Path) -> None:
        """Save the policy alone (its constructor arguments and learnt arrays), as SB3's ``BasePolicy.save``.

        :param path: the file to write
        """
        th.save({"state_dict": self.state_dict(), "data": self._get_constructor_parameters()}, path)

    @classmethod
    def load(cls: type[SelfPolicy], path: str | pathlib.Path, device: th.device | str = "auto") -> SelfPolicy:
        """Load a policy saved by :meth:`save` (as SB3's ``BasePolicy.load``).

        The file holds the spaces, so it is read with ``weights_only=False`` (pickle): only load
        files from trusted sources.

        :param path: the file written by :meth:`save`
        :param device: unused (the arrays live on the CPU as numpy); kept for API parity
        """
        try:
            saved = th.load(path, map_location="cpu", weights_only=False)
            data, state_dict = saved["data"], saved["state_dict"]
        except Exception as exc:
            raise ValueError(
                f"could not load a {cls.__name__} from {path!r}: not a policy saved by {cls.__name__}.save "
                f"({type(exc).__name__}: {exc})"
            ) from exc
        policy = cls(**data)
        policy.load_state_dict(state_dict)
        return policy

    def _describe(self) -> dict[str, Any]:
        """The fields :meth:`__repr__` shows (subclasses add their kernel, centres and exploration)."""
        return {"observation_dim": self.obs_dim, "action_dim": self.action_dim}

    def __repr__(self) -> str:
        fields = ", ".join(f"{key}={value}" for key, value in self._describe().items())
        return f"{type(self).__name__}({fields})"

    # ----------------------------------------------------------------- state dict
    @abstractmethod
    def _arrays(self) -> dict[str, np.ndarray]:
        """The policy's learnt arrays by name."""

    @abstractmethod
    def _set_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        """Replace the learnt arrays after validating all of them (nothing changes on error)."""

    def state_dict(self) -> dict[str, th.Tensor]:
        """The learnt arrays as torch tensors, so SB3's ``weights_only`` load accepts them."""
        return {name: th.from_numpy(np.array(arr, dtype=np.float64, copy=True)) for name, arr in self._arrays().items()}

    def load_state_dict(self, state_dict: dict[str, Any], strict: bool = True) -> None:
        """Replace the learnt arrays (their sizes may differ from the current ones).

        :param state_dict: mapping from array name to tensor (or array)
        :param strict: require exactly the expected keys
        """
        expected = set(self._arrays())
        given = set(state_dict)
        if strict and given != expected:
            raise PolicyStateError(
                f"policy state dict does not match {type(self).__name__}: "
                f"missing keys {sorted(expected - given)}, unexpected keys {sorted(given - expected)}"
            )
        arrays = {}
        for name in expected & given:
            value = state_dict[name]
            value = value.detach().cpu().numpy() if isinstance(value, th.Tensor) else value
            arrays[name] = np.array(value, dtype=np.float64, copy=True)
        current = self._arrays()
        try:
            self._set_arrays({name: arrays.get(name, current[name]) for name in expected})
        except PolicyStateError:
            raise
        except ValueError as exc:
            raise PolicyStateError(f"policy arrays do not fit {type(self).__name__}: {exc}") from exc


def gaussian_log_density(z: np.ndarray, log_sigma: np.ndarray) -> np.ndarray:
    """log N(a; μ, diag σ²) from the standardised residuals z = (a − μ) / σ.

    :param z: (..., m) standardised residuals
    :param log_sigma: (m,) log σ
    :return: (...) log densities
    """
    return -0.5 * np.sum(z * z, axis=-1) - float(np.sum(log_sigma)) - 0.5 * z.shape[-1] * LOG_2PI


class BaseGaussianPolicy(BaseKernelPolicy):
    """Gaussian policy with a state-dependent mean and a diagonal covariance.

    :param observation_space: Box observation space
    :param action_space: bounded Box action space
    :param sigma_init: initial σ as a fraction of each action dimension's half-range
    :param seed: seed of the generator used by ``predict(deterministic=False)``
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        sigma_init: float = 0.5,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, seed=seed)
        self.sigma_init = check_positive("sigma_init", sigma_init, "a positive fraction of the action half-range")
        self.log_sigma = np.log(self.sigma_init * self.action_half_range)

    # ----------------------------------------------------------------- mean function
    @abstractmethod
    def mean_offset(self, observations: np.ndarray) -> np.ndarray:
        """h(S): the learnt part of the mean on a validated (N, d) float64 batch, as (N, m)."""

    def mean(self, observations: np.ndarray) -> np.ndarray:
        """The action mean c + h(s) on an (N, d) batch."""
        return self.action_centre + self.mean_offset(observations)

    # ----------------------------------------------------------------- noise
    @property
    def sigma(self) -> np.ndarray:
        """(m,) standard deviations of the exploration noise, in action units."""
        return np.exp(self.log_sigma)

    @sigma.setter
    def sigma(self, value: np.ndarray) -> None:
        value = np.broadcast_to(np.asarray(value, dtype=np.float64), (self.action_dim,))
        if not np.all(np.isfinite(value)) or np.any(value <= 0):
            raise ValueError(f"sigma must be positive and finite, got {value}")
        self.log_sigma = np.log(value).copy()

    def standardized_noise(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """(a − mean(s)) / σ on a batch, as (N, m)."""
        return (actions - self.mean(observations)) / self.sigma

    def score(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Σ⁻¹(a − mean(s)) on a batch, as (N, m): the gradient of log π(a|s) with respect to the mean."""
        return (actions - self.mean(observations)) / self.sigma**2

    def log_prob(self, observations: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """log π(a|s) for each row of a batch, as (N,). Finite for any σ > 0."""
        return self.log_prob_from_mean(self.mean(observations), actions)

    def log_prob_from_mean(self, means: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """log N(a; mean, diag σ²) row-wise, for means given as (..., N, m)."""
        return gaussian_log_density((actions - means) / self.sigma, self.log_sigma)

    def sample(self, observations: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Unclipped actions a ~ π(·|s) for an (N, d) batch."""
        means = self.mean(observations)
        return means + self.sigma * rng.standard_normal(means.shape)

    def deterministic_action(self, observations: np.ndarray) -> np.ndarray:
        """The mean c + h(s)."""
        return self.mean(observations)

    def _describe(self) -> dict[str, Any]:
        return {
            **super()._describe(),
            "sigma_action_units": np.round(self.sigma, 4).tolist(),
            "sigma_fraction_of_half_range": np.round(self.sigma / self.action_half_range, 4).tolist(),
        }

    # ----------------------------------------------------------------- state dict
    def _arrays(self) -> dict[str, np.ndarray]:
        return {"log_sigma": self.log_sigma}

    def _set_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        log_sigma = arrays["log_sigma"]
        if log_sigma.shape != (self.action_dim,) or not np.all(np.isfinite(log_sigma)):
            raise ValueError(f"log_sigma must be finite with shape ({self.action_dim},), got {log_sigma.shape}")
        self.log_sigma = log_sigma
