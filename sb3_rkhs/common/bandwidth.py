"""Kernel bandwidth options shared by every kernel policy (RKHS, parametric and exponential-family).

A policy's ``bandwidth`` is a positive float, a per-dimension array, ``"range"`` (a tenth of each
bounded dimension's range; unbounded dimensions take the median heuristic on the first batch),
``"auto"`` (the per-dimension median heuristic on the first batch) or ``"std"`` (0.5·√d times each
dimension's standard deviation, over the first batch; RKHSPolicy keeps it up to date with the
states seen since). ``bandwidth_scale`` multiplies the ``"range"``, ``"auto"`` and ``"std"``
bandwidths. Every controller resolves its state kernel through
:func:`resolve_bandwidth`, so the same options give the same kernel in each (the paper's fairness
condition "the same kernels").
"""

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_rkhs.expansion import KernelExpansion
from sb3_rkhs.kernels import KERNELS, ScalarKernel, median_bandwidth, validate_bandwidth

#: the error of a kernel used before its data-dependent bandwidth was resolved
NOT_RESOLVED = "the kernel bandwidth is resolved from the first batch of states; call initialize() with it first"

#: a tenth of each dimension's range is the "range" bandwidth before ``bandwidth_scale``
RANGE_FRACTION = 0.1

#: the "std" bandwidth is this multiple of √d times each dimension's standard deviation (before
#: ``bandwidth_scale``): on standardised states two typical points are √(2d) apart, so a typical
#: pair has κ ≈ e⁻⁴ and a centre reaches the states within about one standard deviation of it
STD_FRACTION = 0.5

BANDWIDTH_MODES = ("range", "auto", "std")


def std_bandwidth(std: np.ndarray) -> np.ndarray:
    """The "std" bandwidth of states with per-dimension standard deviations ``std``: STD_FRACTION·√d·std,
    with a constant dimension (std 0) taking 1.

    :param std: (d,) standard deviations
    """
    std = np.asarray(std, dtype=np.float64)
    return STD_FRACTION * np.sqrt(std.shape[0]) * np.where(std > 0, std, 1.0)


def check_bandwidth_options(kernel: str, bandwidth: float | np.ndarray | str, bandwidth_scale: float) -> None:
    """Raise a ValueError unless the kernel name, the bandwidth spec and its scale are valid.

    :param kernel: a name in :data:`sb3_rkhs.kernels.KERNELS`
    :param bandwidth: a positive float, an array, ``"range"`` or ``"auto"`` (arrays are checked on resolution)
    :param bandwidth_scale: positive factor of the ``"range"`` and ``"auto"`` bandwidths
    """
    if kernel not in KERNELS:
        raise ValueError(f"unknown kernel {kernel!r}; expected one of {sorted(KERNELS)}")
    if not (np.isfinite(bandwidth_scale) and bandwidth_scale > 0):
        raise ValueError(f"bandwidth_scale must be positive and finite, got {bandwidth_scale}")
    if isinstance(bandwidth, str) and bandwidth not in BANDWIDTH_MODES:
        raise ValueError(f"bandwidth must be a positive float, an array, 'range', 'auto' or 'std', got {bandwidth!r}")


def resolve_bandwidth(
    spec: float | np.ndarray | str,
    scale: float,
    low: np.ndarray,
    high: np.ndarray,
    observations: np.ndarray | None = None,
) -> np.ndarray | None:
    """The (d,) bandwidth that ``spec`` gives on a box, or None while it needs a first batch.

    :param spec: a positive float, an array of shape (d,), ``"range"``, ``"auto"`` or ``"std"``
    :param scale: multiplies the ``"range"``, ``"auto"`` and ``"std"`` bandwidths
    :param low: (d,) lower bounds of the box (may be infinite)
    :param high: (d,) upper bounds of the box (may be infinite)
    :param observations: (N, d) first batch of points for the median heuristic, or None
    """
    low = np.asarray(low, dtype=np.float64)
    high = np.asarray(high, dtype=np.float64)
    if isinstance(spec, str):
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        if spec == "range" and np.all(finite):
            bandwidth = RANGE_FRACTION * (high - low)
        elif observations is None:
            return None
        elif spec == "std":
            bandwidth = std_bandwidth(np.std(observations, axis=0))
        else:
            bandwidth = median_bandwidth(observations)
            if spec == "range":
                bandwidth = np.where(finite, RANGE_FRACTION * np.where(finite, high - low, 1.0), bandwidth)
        bandwidth = scale * bandwidth
    else:
        bandwidth = spec
    return validate_bandwidth(bandwidth, low.shape[0])


class StateBandwidthMixin:
    """The state kernel's options on a policy: validation at construction and resolution, at once or
    from the first batch. The policy implements ``set_bandwidth(bandwidth)`` to build its kernels.

    Used by every kernel policy, so that the same options give the same κ in each controller.
    """

    observation_space: spaces.Box  # set by BaseKernelPolicy

    def _init_bandwidth_options(self, kernel: str, bandwidth: float | np.ndarray | str, bandwidth_scale: float) -> None:
        """Validate and store the kernel name, the bandwidth spec and its scale."""
        check_bandwidth_options(kernel, bandwidth, bandwidth_scale)
        self.kernel_name = kernel
        self.bandwidth_spec = bandwidth
        self.bandwidth_scale = float(bandwidth_scale)

    def set_bandwidth(self, bandwidth: np.ndarray) -> None:
        """Build the policy's kernels with this (d,) state bandwidth."""
        raise NotImplementedError

    def _kernel_options(self) -> dict[str, Any]:
        """The kernel options as given to the constructor (for ``_get_constructor_parameters``)."""
        return {"kernel": self.kernel_name, "bandwidth": self.bandwidth_spec, "bandwidth_scale": self.bandwidth_scale}

    def _kernel_description(self) -> dict[str, Any]:
        """The kernel's name and its resolved bandwidth (or the pending spec), for ``__repr__``."""
        bandwidth = self.bandwidth
        shown: Any = (
            f"{self.bandwidth_spec!r} (resolved from the first batch)"
            if bandwidth is None
            else np.round(bandwidth, 4).tolist()
        )
        return {"kernel": repr(self.kernel_name), "bandwidth": shown}

    def _state_kernel(self) -> ScalarKernel | None:
        """The scalar state kernel κ, or None while its bandwidth waits for the first batch."""
        raise NotImplementedError

    @property
    def bandwidth(self) -> np.ndarray | None:
        """κ's (d,) bandwidth, or None while it waits for the first batch."""
        kernel = self._state_kernel()
        return None if kernel is None else kernel.bandwidth

    def resolved_state_kernel(self) -> ScalarKernel:
        """The scalar state kernel κ; a RuntimeError while its bandwidth still waits for the first batch."""
        kernel = self._state_kernel()
        if kernel is None:
            raise RuntimeError(NOT_RESOLVED)
        return kernel

    def state_gram(self, X: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
        """The scalar Gram matrix κ(X, Y) (the baseline's kernel)."""
        return self.resolved_state_kernel()(X, Y)

    def initialize(self, observations: np.ndarray, rng: np.random.Generator | None = None) -> None:
        """Resolve a data-dependent bandwidth from the first batch of states (no-op once known).

        :param observations: (N, d) states of the first batch
        :param rng: unused here (policies that draw centres from the batch use it)
        """
        if self.bandwidth is None:
            self._resolve_bandwidth(observations)

    def _checked_expansion_arrays(
        self, centres: np.ndarray, coefs: np.ndarray, bandwidth: np.ndarray, n_features: int, n_outputs: int
    ) -> np.ndarray:
        """Validate the saved arrays of a kernel expansion on this state kernel (for ``_set_arrays``).

        :param centres: (n, n_features) centres
        :param coefs: (n, n_outputs) coefficients
        :param bandwidth: the state bandwidth, or an empty array while it is not resolved
        :param n_features: input dimension of the expansion
        :param n_outputs: coefficients per centre
        :return: the validated (d,) bandwidth, or the empty array
        """
        if centres.ndim != 2 or centres.shape[1] != n_features:
            raise ValueError(f"centres must have shape (n, {n_features}), got {centres.shape}")
        if coefs.shape != (centres.shape[0], n_outputs):
            raise ValueError(
                f"coefs must have shape ({centres.shape[0]}, {n_outputs}) to match centres {centres.shape}, "
                f"got {coefs.shape}"
            )
        if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(coefs))):
            raise ValueError("centres and coefs must be finite, got NaN or inf")
        if bandwidth.size == 0 and centres.shape[0] > 0:
            raise ValueError("a policy with centres needs a bandwidth, got an empty bandwidth array")
        return validate_bandwidth(bandwidth, self.observation_space.shape[0]) if bandwidth.size else bandwidth

    def _resolve_bandwidth(self, observations: np.ndarray | None) -> None:
        """Build the kernel once its bandwidth is known (at once, or from the first batch)."""
        space = self.observation_space
        bandwidth = resolve_bandwidth(self.bandwidth_spec, self.bandwidth_scale, space.low, space.high, observations)
        if bandwidth is not None:
            self.set_bandwidth(bandwidth)


class ExpansionPolicyMixin:
    """A policy whose learnt part is one kernel expansion (``expansion``), unknown until the first
    batch resolves its bandwidth: the RKHS mean of RKHSPolicy and RKHS1's f."""

    expansion: KernelExpansion | None

    @property
    def function(self) -> KernelExpansion:
        """The expansion; a RuntimeError while its bandwidth still waits for the first batch."""
        if self.expansion is None:
            raise RuntimeError(NOT_RESOLVED)
        return self.expansion
