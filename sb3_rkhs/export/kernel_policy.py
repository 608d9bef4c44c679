"""Run a kernel policy exported by sb3-rkhs with numpy alone.

Copy this file into any project, beside the ``.npz`` that ``policy.export(path, format="numpy")``
wrote; it needs numpy and nothing else (no sb3-rkhs, no torch)::

    from kernel_policy import KernelPolicy

    policy = KernelPolicy("policy.npz")
    action = policy.predict(observation)  # (m,) for one observation, (n, m) for a batch

The policy is the deterministic action of the trained one:

    out(s) = offset + κ(s, C) W + [clip((s − mean) / std, ±clip); 1] L

with κ the kernel on the bandwidth-scaled states (``rbf``: exp(−½‖(s − c) / b‖²), ``laplacian``:
exp(−‖(s − c) / b‖₁), ``matern32``: (1 + √3 r) exp(−√3 r) with r = ‖(s − c) / b‖₂), then the head:
``clip`` (out clipped to the action box), ``tanh`` (tanh(out) rescaled from [-1, 1] to the box) or
``argmax`` (the grid action of the largest output; outputs within ``tie_tolerance`` (relative) of
the largest are tied, and the grid is stored nearest the centre of the action box first, so a tie
goes to the tied action nearest the centre).
"""

import numpy as np

#: the version of the .npz layout this file reads
FORMAT_VERSION = 1
#: the heads the layout defines
HEADS = ("clip", "tanh", "argmax")
#: the kernels the layout defines
KERNELS = ("rbf", "laplacian", "matern32")
#: rows of the (rows, centres, d) difference block formed at a time
ROWS_PER_BLOCK = 256


def kernel_values(kernel: str, scaled_states: np.ndarray, scaled_centres: np.ndarray) -> np.ndarray:
    """κ(S, C) from states and centres already divided by the bandwidth.

    :param kernel: ``"rbf"``, ``"laplacian"`` or ``"matern32"``
    :param scaled_states: (N, d) S / b
    :param scaled_centres: (n, d) C / b
    :return: (N, n) kernel values
    """
    blocks = []
    for start in range(0, scaled_states.shape[0], ROWS_PER_BLOCK):
        diff = scaled_states[start : start + ROWS_PER_BLOCK, None, :] - scaled_centres[None, :, :]
        if kernel == "rbf":
            blocks.append(np.exp(-0.5 * np.sum(diff * diff, axis=2)))
        elif kernel == "laplacian":
            blocks.append(np.exp(-np.sum(np.abs(diff), axis=2)))
        elif kernel == "matern32":
            s = np.sqrt(3.0) * np.sqrt(np.sum(diff * diff, axis=2))
            blocks.append((1.0 + s) * np.exp(-s))
        else:
            raise ValueError(f"unknown kernel {kernel!r}; expected one of {KERNELS}")
    if not blocks:
        return np.zeros((0, scaled_centres.shape[0]))
    return np.concatenate(blocks)


def act(arrays: dict, observations: np.ndarray) -> np.ndarray:
    """The deterministic actions of an exported policy on an (N, d) batch, as (N, m).

    :param arrays: the exported arrays (see the module docstring), by name
    :param observations: (N, d) float64 states
    """
    centres, weights = arrays["centres"], arrays["weights"]
    out = np.broadcast_to(arrays["offset"], (observations.shape[0], weights.shape[1])).copy()
    if centres.shape[0]:
        bandwidth = arrays["bandwidth"]
        out += kernel_values(str(arrays["kernel"]), observations / bandwidth, centres / bandwidth) @ weights
    linear = arrays["linear_weights"]
    if linear.shape[0]:
        clip = float(arrays["clip"])
        z = np.clip((observations - arrays["feature_mean"]) / arrays["feature_std"], -clip, clip)
        out += z @ linear[:-1] + linear[-1]
    head, low, high = str(arrays["head"]), arrays["low"], arrays["high"]
    if head == "clip":
        return np.clip(out, low, high)
    if head == "tanh":
        return low + 0.5 * (np.tanh(out) + 1.0) * (high - low)
    if head == "argmax":
        best = out.max(axis=1, keepdims=True)
        tied = out >= best - float(arrays["tie_tolerance"]) * np.maximum(1.0, np.abs(best))
        return arrays["grid"][np.argmax(tied, axis=1)]
    raise ValueError(f"unknown head {head!r}; expected one of {HEADS}")


class KernelPolicy:
    """An exported kernel policy, loaded from its ``.npz``.

    :param path: the file written by ``export(path, format="numpy")``
    """

    def __init__(self, path: str) -> None:
        with np.load(path, allow_pickle=False) as data:
            self.arrays = {name: data[name] for name in data.files}
        version = int(self.arrays.get("format_version", -1))
        if version != FORMAT_VERSION:
            raise ValueError(f"{path} has format version {version}; this file reads version {FORMAT_VERSION}")
        self.obs_dim = int(self.arrays["feature_mean"].shape[0])
        self.action_dim = int(self.arrays["low"].shape[0])

    def predict(self, observation: np.ndarray) -> np.ndarray:
        """The deterministic action: (m,) for one observation of shape (d,), (n, m) for a batch (n, d).

        :param observation: one observation or a batch
        """
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = obs.reshape(1, -1) if single else obs
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            raise ValueError(
                f"observation has shape {np.shape(observation)}, expected ({self.obs_dim},) or (n, {self.obs_dim})"
            )
        if not np.all(np.isfinite(obs)):
            raise ValueError("observation contains NaN or inf")
        actions = act(self.arrays, obs)
        return actions[0] if single else actions

    __call__ = predict
