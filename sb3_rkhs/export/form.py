"""The exportable form of a kernel policy's deterministic action: a few arrays and two names.

Every kernel policy of this package acts deterministically as

    out(s) = offset + κ(s, C) W + [clip((s − mean) / std, ±clip); 1] L,    action = head(out),

(see :mod:`sb3_rkhs.export.kernel_policy`, which evaluates it with numpy alone). A policy class
gives its :class:`PolicyForm` with ``export_form()``; the ONNX, numpy and C exporters write that
form and nothing else, so each exporter is checked against the policy once, through it.
"""

import numpy as np

from sb3_rkhs.export import kernel_policy

#: the form's arrays, as the .npz layout names them
ARRAY_NAMES = (
    "bandwidth", "centres", "weights", "offset", "low", "high", "linear_weights", "feature_mean", "feature_std", "grid",
)  # fmt: skip
#: kernel names of the policies and the exported kernel they compute
EXPORTED_KERNELS = {"rbf": "rbf", "gaussian": "rbf", "laplacian": "laplacian", "matern32": "matern32"}


class PolicyForm:
    """A deterministic kernel policy as arrays (float64), validated on construction (its arrays are read-only copies).

    :param kernel: the scalar kernel, ``"rbf"`` (or ``"gaussian"``), ``"laplacian"`` or ``"matern32"``
    :param bandwidth: (d,) the kernel's per-dimension bandwidth
    :param centres: (n, d) the kernel centres (n may be 0)
    :param weights: (n, k) their output weights
    :param offset: (k,) the constant output
    :param head: ``"clip"``, ``"tanh"`` or ``"argmax"`` (see :mod:`sb3_rkhs.export.kernel_policy`)
    :param low: (m,) the action box's lower bounds
    :param high: (m,) its upper bounds
    :param linear_weights: (d + 1, k) the linear part on the standardised states, or (0, k) for none
    :param feature_mean: (d,) the linear part's state mean
    :param feature_std: (d,) its state standard deviation (positive)
    :param clip: the standardised states are clipped to ± this
    :param grid: (k, m) the actions of the ``argmax`` head (one per output), (0, m) otherwise
    :param tie_tolerance: the ``argmax`` head's outputs within this relative distance of the largest
        are tied; the first tied one is taken (the grid is ordered for the tie-break)
    """

    def __init__(
        self,
        kernel: str,
        bandwidth: np.ndarray,
        centres: np.ndarray,
        weights: np.ndarray,
        offset: np.ndarray,
        head: str,
        low: np.ndarray,
        high: np.ndarray,
        linear_weights: np.ndarray | None = None,
        feature_mean: np.ndarray | None = None,
        feature_std: np.ndarray | None = None,
        clip: float = np.inf,
        grid: np.ndarray | None = None,
        tie_tolerance: float = 0.0,
    ) -> None:
        if kernel not in EXPORTED_KERNELS:
            raise ValueError(f"unknown kernel {kernel!r}; expected one of {sorted(EXPORTED_KERNELS)}")
        if head not in kernel_policy.HEADS:
            raise ValueError(f"unknown head {head!r}; expected one of {kernel_policy.HEADS}")
        centres, weights = np.asarray(centres, dtype=np.float64), np.asarray(weights, dtype=np.float64)
        if centres.ndim != 2 or weights.ndim != 2 or np.ndim(low) != 1:
            raise ValueError(
                f"centres and weights must be 2-D and low 1-D, got shapes {centres.shape}, {weights.shape}, "
                f"{np.shape(low)}"
            )
        (n, d), k, m = centres.shape, weights.shape[1], np.shape(low)[0]
        linear = np.zeros((0, k)) if linear_weights is None else np.asarray(linear_weights, dtype=np.float64)
        shapes = {
            "bandwidth": (bandwidth, (d,)), "centres": (centres, (n, d)), "weights": (weights, (n, k)),
            "offset": (offset, (k,)), "low": (low, (m,)), "high": (high, (m,)),
            "linear_weights": (linear, (d + 1, k) if linear.size else (0, k)),
            "feature_mean": (np.zeros(d) if feature_mean is None else feature_mean, (d,)),
            "feature_std": (np.ones(d) if feature_std is None else feature_std, (d,)),
            "grid": (np.zeros((0, m)) if grid is None else grid, (k, m) if head == "argmax" else (0, m)),
        }  # fmt: skip
        arrays = {}
        for name, (value, shape) in shapes.items():
            array = np.array(value, dtype=np.float64)
            if array.shape != shape or not np.all(np.isfinite(array)):
                raise ValueError(f"{name} must be finite with shape {shape}, got shape {array.shape}")
            array.flags.writeable = False
            arrays[name] = array
        if np.any(arrays["bandwidth"] <= 0) or np.any(arrays["feature_std"] <= 0):
            raise ValueError("bandwidth and feature_std must be positive")
        if not np.all(arrays["low"] <= arrays["high"]):
            raise ValueError("low must not exceed high")
        if head != "argmax" and k != m:
            raise ValueError(f"a {head!r} head needs one output per action dimension ({m}), got {k}")
        if not (np.isfinite(tie_tolerance) and tie_tolerance >= 0):
            raise ValueError(f"tie_tolerance must be finite and non-negative, got {tie_tolerance}")
        if linear.size and not clip > 0:
            raise ValueError(f"clip must be positive, got {clip}")
        self.kernel, self.head = EXPORTED_KERNELS[kernel], head
        self.bandwidth, self.centres, self.weights = arrays["bandwidth"], arrays["centres"], arrays["weights"]
        self.offset, self.low, self.high = arrays["offset"], arrays["low"], arrays["high"]
        self.linear_weights, self.grid = arrays["linear_weights"], arrays["grid"]
        self.feature_mean, self.feature_std = arrays["feature_mean"], arrays["feature_std"]
        self.clip, self.tie_tolerance = float(clip), float(tie_tolerance)

    @classmethod
    def constant(
        cls, kernel: str, obs_dim: int, offset: np.ndarray, head: str, low: np.ndarray, high: np.ndarray
    ) -> "PolicyForm":
        """The form of a policy without centres or linear part yet (before its first update): the constant output
        ``offset`` through the head.

        :param kernel: the policy's kernel (unused by the form, kept in it)
        :param obs_dim: d
        :param offset: (m,) the constant output
        :param head: ``"clip"`` or ``"tanh"``
        :param low: (m,) the action box's lower bounds
        :param high: (m,) its upper bounds
        """
        m = np.shape(offset)[0]
        return cls(kernel, np.ones(obs_dim), np.zeros((0, obs_dim)), np.zeros((0, m)), offset, head, low, high)

    @property
    def obs_dim(self) -> int:
        """d, the observation dimension."""
        return int(self.centres.shape[1])

    @property
    def action_dim(self) -> int:
        """m, the action dimension."""
        return int(self.low.shape[0])

    @property
    def n_centres(self) -> int:
        """n, the number of kernel centres."""
        return int(self.centres.shape[0])

    @property
    def n_outputs(self) -> int:
        """k, the number of outputs before the head (m, or the grid size of an ``argmax`` head)."""
        return int(self.weights.shape[1])

    @property
    def has_linear(self) -> bool:
        """Whether the policy has a linear part."""
        return bool(self.linear_weights.shape[0])

    def arrays(self) -> dict[str, np.ndarray]:
        """The form as the arrays of the ``.npz`` layout (:mod:`sb3_rkhs.export.kernel_policy`)."""
        return {
            "format_version": np.array(kernel_policy.FORMAT_VERSION),
            "kernel": np.array(self.kernel),
            "head": np.array(self.head),
            "clip": np.array(float(self.clip) if self.has_linear else 0.0),
            "tie_tolerance": np.array(float(self.tie_tolerance)),
            **{name: getattr(self, name) for name in ARRAY_NAMES},
        }

    def predict(self, observations: np.ndarray) -> np.ndarray:
        """The (N, m) deterministic actions on an (N, d) batch (the exported numpy predictor's computation).

        :param observations: (N, d) states
        """
        return kernel_policy.act(self.arrays(), np.asarray(observations, dtype=np.float64))


def sorted_grid(grid: np.ndarray, weights: np.ndarray, centre: np.ndarray, half_range: np.ndarray) -> tuple:
    """An ``argmax`` head's grid and weight columns reordered nearest the box centre first (stable),
    so that the first of exactly tied outputs is the action nearest the centre.

    :param grid: (G, m) the grid actions
    :param weights: (n, G) the weights of the grid outputs
    :param centre: (m,) the action box's centre
    :param half_range: (m,) its half-range
    :return: the reordered grid (G, m), weights (n, G) and the order (G,)
    """
    order = np.argsort(np.sum(((grid - centre) / half_range) ** 2, axis=1), kind="stable")
    return grid[order], weights[:, order], order
