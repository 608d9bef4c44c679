"""Pictures of a kernel policy for TensorBoard: its mean function with the centres marked.

The images are (H, W, 3) uint8 RGB arrays, drawn off-screen with matplotlib's Agg canvas (no display,
no pyplot state), for SB3's ``Image(array, "HWC")`` logger type. matplotlib is imported only when an
image is drawn, so runs without TensorBoard (or without matplotlib) never load it.

What is drawn depends on the dimension d of the state space:

- d = 1: a line plot of each action dimension of the mean against the state;
- d = 2: one heatmap per action dimension (up to :data:`MAX_PANELS`) over the two state dimensions;
- d > 2: the same heatmaps on a 2-D slice through a reference state (the start state during
  training): the two state dimensions are those along which the centres spread most, in units of
  the kernel bandwidth (dims 0 and 1 when there are fewer than two centres), and every other
  dimension is held at the reference value. Centres are projected onto the slice and drawn fainter
  the further they lie from it in the held dimensions (their RBF weight at one bandwidth).

The plotted range of each state dimension is its observation bound when that is finite, else the
span of the centres and the reference state padded by two bandwidths. Heatmap colours span the
action bounds when they are given, so images from successive iterations share one scale.
"""

import importlib.util
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from sb3_rkhs.rkhs_ac.policies import RKHSPolicy

#: most action dimensions drawn as separate heatmap panels
MAX_PANELS = 4


def matplotlib_available() -> bool:
    """Whether matplotlib can be imported; warns (once per caller) when it cannot."""
    if importlib.util.find_spec("matplotlib") is not None:
        return True
    warnings.warn(
        "matplotlib is not installed, so no policy images are logged: pip install 'sb3-rkhs[plots]'", stacklevel=2
    )
    return False


def coefficient_norms(coefs: np.ndarray) -> np.ndarray:
    """The Euclidean norms ‖α_i‖ of an expansion's (n, m) coefficient rows, as (n,) float64.

    :param coefs: the coefficients α, one row per centre
    """
    coefs = np.asarray(coefs, dtype=np.float64)
    if coefs.ndim != 2:
        raise ValueError(f"coefs must be a 2-D array of shape (n_centres, action_dim), got shape {coefs.shape}")
    return np.linalg.norm(coefs, axis=1)


def plot_ranges(
    low: np.ndarray,
    high: np.ndarray,
    centres: np.ndarray,
    reference: np.ndarray | None = None,
    bandwidth: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The (d,) lower and upper plotted values of each state dimension.

    Finite observation bounds are used as they are; an unbounded dimension spans the centres and
    the reference state, padded by two bandwidths (by 2 without a bandwidth).

    :param low: observation lower bounds
    :param high: observation upper bounds
    :param centres: (n, d) centres
    :param reference: (d,) reference state, or None
    :param bandwidth: (d,) kernel bandwidth, or None
    """
    low = np.asarray(low, dtype=np.float64)
    high = np.asarray(high, dtype=np.float64)
    points = np.asarray(centres, dtype=np.float64).reshape(-1, low.size)
    if reference is not None:
        points = np.vstack([points, np.asarray(reference, dtype=np.float64).reshape(1, -1)])
    pad = 2.0 * (np.ones(low.size) if bandwidth is None else np.asarray(bandwidth, dtype=np.float64))
    data_low = points.min(axis=0) if points.shape[0] else np.zeros(low.size)
    data_high = points.max(axis=0) if points.shape[0] else np.zeros(low.size)
    bounded = np.isfinite(low) & np.isfinite(high) & (high > low)
    return np.where(bounded, low, data_low - pad), np.where(bounded, high, data_high + pad)


def slice_dimensions(centres: np.ndarray, bandwidth: np.ndarray | None = None) -> tuple[int, int]:
    """The two state dimensions (in increasing order) along which the centres spread most.

    The spread is the standard deviation of the centres divided by the bandwidth; ties go to the
    lower dimension, and fewer than two centres give (0, 1).

    :param centres: (n, d) centres, d ≥ 2
    :param bandwidth: (d,) kernel bandwidth, or None for raw standard deviations
    """
    centres = np.asarray(centres, dtype=np.float64)
    if centres.ndim != 2 or centres.shape[1] < 2:
        raise ValueError(f"slices need (n, d) centres with d >= 2, got shape {centres.shape}")
    if centres.shape[0] < 2:
        return 0, 1
    spread = centres.std(axis=0) / (1.0 if bandwidth is None else np.asarray(bandwidth, dtype=np.float64))
    first, second = np.argsort(-spread, kind="stable")[:2]
    return int(min(first, second)), int(max(first, second))


def mean_function_image(
    mean: Callable[[np.ndarray], np.ndarray],
    low: np.ndarray,
    high: np.ndarray,
    centres: np.ndarray,
    reference: np.ndarray | None = None,
    bandwidth: np.ndarray | None = None,
    action_low: np.ndarray | None = None,
    action_high: np.ndarray | None = None,
    resolution: int = 64,
    title: str = "policy mean",
) -> np.ndarray:
    """Draw a mean function over the state space with its centres marked (see the module docstring).

    :param mean: maps an (N, d) float64 batch of states to the (N, m) mean actions
    :param low: (d,) observation lower bounds (may be infinite)
    :param high: (d,) observation upper bounds (may be infinite)
    :param centres: (n, d) centres to mark
    :param reference: (d,) reference state, marked in the plot, through which the slice passes when
        d > 2 (None: no mark, and the slice passes through the middle of the plotted range)
    :param bandwidth: (d,) kernel bandwidth, used for unbounded ranges, slice selection and centre shading
    :param action_low: (m,) action lower bounds (heatmap colour range and dashed lines of the 1-D plot)
    :param action_high: (m,) action upper bounds
    :param resolution: grid points per plotted state dimension (the 1-D plot uses 4 × resolution)
    :param title: figure title
    :return: an (H, W, 3) uint8 RGB image
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    low = np.asarray(low, dtype=np.float64).reshape(-1)
    high = np.asarray(high, dtype=np.float64).reshape(-1)
    d = low.size
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, d)
    if resolution < 2:
        raise ValueError(f"resolution must be at least 2, got {resolution}")
    if high.shape != (d,):
        raise ValueError(f"low and high must have the same shape, got {low.shape} and {high.shape}")
    lo, hi = plot_ranges(low, high, centres, reference, bandwidth)
    ref = None if reference is None else np.asarray(reference, dtype=np.float64).reshape(d)

    if d == 1:
        fig = Figure(figsize=(5.0, 3.2), dpi=80, layout="constrained")
        _draw_line(fig, mean, lo[0], hi[0], centres[:, 0], ref, action_low, action_high, 4 * resolution)
    else:
        dims = (0, 1) if d == 2 else slice_dimensions(centres, bandwidth)
        through = 0.5 * (lo + hi) if ref is None else ref
        panels = min(np.asarray(mean(through[None, :])).shape[1], MAX_PANELS)
        fig = Figure(figsize=(4.2 * panels, 3.4), dpi=80, layout="constrained")
        _draw_heatmaps(
            fig,
            mean,
            lo,
            hi,
            centres,
            through,
            ref is not None,
            dims,
            bandwidth,
            action_low,
            action_high,
            resolution,
            panels,
        )
        if d > 2:
            title = f"{title}, slice through the {'middle of the range' if ref is None else 'reference state'}"
    fig.suptitle(title)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def policy_mean_image(policy: "RKHSPolicy", reference: np.ndarray | None = None, resolution: int = 64) -> np.ndarray:
    """:func:`mean_function_image` of a Gaussian kernel policy with an ``expansion`` (e.g. RKHSPolicy).

    The plotted function is the action mean c + h(s), which is h itself on symmetric action boxes.

    :param policy: the policy (any policy with the same ``observation_space``, ``action_low``,
        ``action_high``, ``mean``, ``expansion`` and ``bandwidth`` attributes works)
    :param reference: (d,) reference state (the start state during training), or None
    :param resolution: grid points per plotted state dimension
    """
    expansion = policy.expansion
    centres = np.zeros((0, policy.obs_dim)) if expansion is None else expansion.centres
    return mean_function_image(
        policy.mean,
        policy.observation_space.low,
        policy.observation_space.high,
        centres,
        reference=reference,
        bandwidth=policy.bandwidth,
        action_low=policy.action_low,
        action_high=policy.action_high,
        resolution=resolution,
        title=f"policy mean, {centres.shape[0]} centres",
    )


def _draw_line(
    fig: "Figure",
    mean: Callable[[np.ndarray], np.ndarray],
    lo: float,
    hi: float,
    centres: np.ndarray,
    reference: np.ndarray | None,
    action_low: np.ndarray | None,
    action_high: np.ndarray | None,
    n_points: int,
) -> None:
    """Each action dimension of the mean against the state, the centres as dots on the curves."""
    ax = fig.add_subplot()
    states = np.linspace(lo, hi, n_points)
    values = np.asarray(mean(states[:, None]))
    at_centres = np.asarray(mean(centres[:, None])) if centres.size else np.zeros((0, values.shape[1]))
    for j in range(values.shape[1]):
        (line,) = ax.plot(states, values[:, j], label=f"a[{j}]")
        ax.scatter(
            centres, at_centres[:, j], color=line.get_color(), s=18, zorder=3, edgecolors="black", linewidths=0.5
        )
        if action_low is not None and action_high is not None:
            ax.axhline(action_low[j], color=line.get_color(), linestyle="--", linewidth=0.8)
            ax.axhline(action_high[j], color=line.get_color(), linestyle="--", linewidth=0.8)
    if reference is not None:
        ax.axvline(reference[0], color="grey", linestyle=":", linewidth=1.0)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("s[0]")
    ax.set_ylabel("mean action")
    if values.shape[1] > 1:
        ax.legend(loc="best", fontsize="small")


def _draw_heatmaps(
    fig: "Figure",
    mean: Callable[[np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    centres: np.ndarray,
    reference: np.ndarray,
    mark_reference: bool,
    dims: tuple[int, int],
    bandwidth: np.ndarray | None,
    action_low: np.ndarray | None,
    action_high: np.ndarray | None,
    resolution: int,
    panels: int,
) -> None:
    """One heatmap per action dimension over state dims ``dims``, the others held at ``reference``."""
    i, k = dims
    xs = np.linspace(lo[i], hi[i], resolution)
    ys = np.linspace(lo[k], hi[k], resolution)
    grid_x, grid_y = np.meshgrid(xs, ys)
    states = np.repeat(reference[None, :], grid_x.size, axis=0)
    states[:, i] = grid_x.ravel()
    states[:, k] = grid_y.ravel()
    values = np.asarray(mean(states)).reshape(resolution, resolution, -1)
    held = [j for j in range(reference.size) if j not in dims]
    if held and centres.shape[0]:
        scale = np.ones(len(held)) if bandwidth is None else np.asarray(bandwidth, dtype=np.float64)[held]
        distance = np.sum(((centres[:, held] - reference[held]) / scale) ** 2, axis=1)
        alpha = 0.15 + 0.85 * np.exp(-0.5 * distance)
    else:
        alpha = np.ones(centres.shape[0])
    for j in range(panels):
        ax = fig.add_subplot(1, panels, j + 1)
        bounds = {} if action_low is None or action_high is None else {"vmin": action_low[j], "vmax": action_high[j]}
        image = ax.imshow(
            values[:, :, j],
            origin="lower",
            extent=(lo[i], hi[i], lo[k], hi[k]),
            aspect="auto",
            cmap="coolwarm",
            **bounds,
        )
        fig.colorbar(image, ax=ax, shrink=0.85)
        colours = np.zeros((centres.shape[0], 4))
        colours[:, 3] = alpha
        ax.scatter(centres[:, i], centres[:, k], s=16, c=colours, edgecolors="white", linewidths=0.5)
        if mark_reference:
            ax.scatter([reference[i]], [reference[k]], marker="*", s=90, c="gold", edgecolors="black", linewidths=0.6)
        ax.set_xlim(lo[i], hi[i])
        ax.set_ylim(lo[k], hi[k])
        ax.set_xlabel(f"s[{i}]")
        ax.set_ylabel(f"s[{k}]")
        ax.set_title(f"a[{j}]")
