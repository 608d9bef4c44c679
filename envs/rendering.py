"""A tiny numpy rasteriser for the environments' ``rgb_array`` frames (no pygame, no display).

Every primitive is vectorised over the pixels of its bounding box. Coordinates are pixels, with
x to the right and y downwards, as in image arrays; :meth:`Canvas.to_pixels` maps world coordinates.
"""

import itertools
from collections.abc import Sequence

import numpy as np

Color = tuple[int, int, int]


class Canvas:
    """An RGB frame to draw on.

    :param width: frame width in pixels
    :param height: frame height in pixels
    :param background: fill colour
    """

    def __init__(self, width: int, height: int, background: Color = (255, 255, 255)) -> None:
        self.width = int(width)
        self.height = int(height)
        self.frame = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.frame[...] = np.asarray(background, dtype=np.uint8)

    def to_pixels(
        self, x: float, y: float, x_range: tuple[float, float], y_range: tuple[float, float]
    ) -> tuple[float, float]:
        """Map world point (x, y) to pixels, with y up in the world and down in the frame.

        :param x: world x
        :param y: world y
        :param x_range: world (min, max) shown across the width
        :param y_range: world (min, max) shown across the height
        """
        px = (x - x_range[0]) / (x_range[1] - x_range[0]) * (self.width - 1)
        py = (y_range[1] - y) / (y_range[1] - y_range[0]) * (self.height - 1)
        return float(px), float(py)

    def _box(self, x0: float, y0: float, x1: float, y1: float):
        """Integer pixel grids of the clipped bounding box, or None when it is off the frame."""
        i0, i1 = max(int(np.floor(min(y0, y1))), 0), min(int(np.ceil(max(y0, y1))) + 1, self.height)
        j0, j1 = max(int(np.floor(min(x0, x1))), 0), min(int(np.ceil(max(x0, x1))) + 1, self.width)
        if i0 >= i1 or j0 >= j1:
            return None
        yy, xx = np.mgrid[i0:i1, j0:j1]
        return (slice(i0, i1), slice(j0, j1)), xx.astype(float), yy.astype(float)

    def line(self, p0: Sequence[float], p1: Sequence[float], color: Color, width: float = 2.0) -> None:
        """Draw a thick segment from ``p0`` to ``p1`` (pixel coordinates)."""
        half = max(width / 2.0, 0.5)
        box = self._box(
            min(p0[0], p1[0]) - half, min(p0[1], p1[1]) - half, max(p0[0], p1[0]) + half, max(p0[1], p1[1]) + half
        )
        if box is None:
            return
        sl, xx, yy = box
        d = np.array([p1[0] - p0[0], p1[1] - p0[1]], dtype=float)
        length2 = float(d @ d)
        t = np.zeros_like(xx) if length2 == 0 else ((xx - p0[0]) * d[0] + (yy - p0[1]) * d[1]) / length2
        t = np.clip(t, 0.0, 1.0)
        dist2 = (xx - (p0[0] + t * d[0])) ** 2 + (yy - (p0[1] + t * d[1])) ** 2
        self.frame[sl][dist2 <= half**2] = color

    def polyline(self, points: np.ndarray, color: Color, width: float = 2.0) -> None:
        """Draw consecutive segments through ``points`` (k x 2 pixel coordinates)."""
        for p0, p1 in itertools.pairwise(points):
            self.line(p0, p1, color, width)

    def circle(self, center: Sequence[float], radius: float, color: Color) -> None:
        """Draw a filled disc."""
        box = self._box(center[0] - radius, center[1] - radius, center[0] + radius, center[1] + radius)
        if box is None:
            return
        sl, xx, yy = box
        self.frame[sl][(xx - center[0]) ** 2 + (yy - center[1]) ** 2 <= radius**2] = color

    def rect(self, p0: Sequence[float], p1: Sequence[float], color: Color) -> None:
        """Fill the axis-aligned rectangle with corners ``p0`` and ``p1``."""
        box = self._box(p0[0], p0[1], p1[0], p1[1])
        if box is not None:
            self.frame[box[0]] = color

    def get(self) -> np.ndarray:
        """The frame, as a fresh (height, width, 3) uint8 array."""
        return self.frame.copy()
