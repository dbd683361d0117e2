"""World-to-pixel transforms: a fixed view of the whole scene, or one following the herd.

A :class:`Camera` maps metres to pixels with the y axis pointing up, uniform
scale, centred in a viewport.  :func:`fit_camera` frames a box of the world;
:func:`scene_bounds` is the box a whole run needs, predicted from its scenario
alone (so a video rendered during the run and one rendered afterwards use the
same view); :class:`FollowCamera` re-frames the herd and its herders at each
frame, smoothly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..reference import PaperReference
from ..scenario import Scenario

__all__ = ["Camera", "fit_camera", "scene_bounds", "FollowCamera", "SUBPIXEL_BITS"]

#: Fractional bits of the fixed-point pixel coordinates passed to OpenCV.
SUBPIXEL_BITS = 4
_ONE = 1 << SUBPIXEL_BITS


@dataclass(frozen=True)
class Camera:
    """Uniform world-to-pixel transform, y up.

    Parameters
    ----------
    center : (float, float)
        World point at the viewport's centre [m].
    scale : float
        Pixels per metre.
    viewport : (int, int, int, int)
        ``(x0, y0, width, height)`` of the drawing area in the frame [pixels].
    """

    center: tuple[float, float]
    scale: float
    viewport: tuple[int, int, int, int]

    def to_pixel(self, points: np.ndarray) -> np.ndarray:
        """World points ``(..., 2)`` [m] to pixels ``(..., 2)`` (float; x right, y down)."""
        p = np.asarray(points, dtype=np.float64)
        x0, y0, w, h = self.viewport
        px = x0 + 0.5 * w + (p[..., 0] - self.center[0]) * self.scale
        py = y0 + 0.5 * h - (p[..., 1] - self.center[1]) * self.scale
        return np.stack([px, py], axis=-1)

    def to_fixed(self, points: np.ndarray) -> np.ndarray:
        """World points to OpenCV's fixed-point pixel coordinates (int32, ``SUBPIXEL_BITS``)."""
        q = np.rint(self.to_pixel(points) * _ONE)
        return np.clip(q, -(1 << 28), 1 << 28).astype(np.int32)

    def to_world(self, pixels: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_pixel`."""
        q = np.asarray(pixels, dtype=np.float64)
        x0, y0, w, h = self.viewport
        x = self.center[0] + (q[..., 0] - x0 - 0.5 * w) / self.scale
        y = self.center[1] - (q[..., 1] - y0 - 0.5 * h) / self.scale
        return np.stack([x, y], axis=-1)


def fit_camera(lo: np.ndarray, hi: np.ndarray, viewport: tuple[int, int, int, int],
               margin: float = 0.05) -> Camera:
    """The camera that shows the box ``[lo, hi]`` [m] whole inside ``viewport``.

    Parameters
    ----------
    lo, hi : array_like, shape (2,)
        Opposite corners of the box [m].
    viewport : (int, int, int, int)
        ``(x0, y0, width, height)`` [pixels].
    margin : float
        Free border around the box, as a fraction of the viewport.
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    span = np.maximum(hi - lo, 1e-6)
    _, _, w, h = viewport
    scale = (1.0 - 2.0 * margin) * min(w / span[0], h / span[1])
    c = 0.5 * (lo + hi)
    return Camera((float(c[0]), float(c[1])), float(scale), viewport)


def scene_bounds(scenario: Scenario, samples: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """The box holding a run's herders' circle, initial herd (3 sigma) and reference path.

    Computed from the scenario alone, so it is known before the run starts.

    Returns
    -------
    lo, hi : ndarray, shape (2,)
        Corners of the box [m].
    """
    h, r = scenario.herd, scenario.herders
    ref = PaperReference(scenario.reference)
    path = np.array([ref.position(t) for t in np.linspace(0.0, scenario.duration, samples)])
    pts = np.vstack([
        np.asarray(r.center) - r.radius, np.asarray(r.center) + r.radius,
        np.asarray(h.mean) - 3.0 * h.std, np.asarray(h.mean) + 3.0 * h.std,
        path,
    ])
    return pts.min(axis=0), pts.max(axis=0)


class FollowCamera:
    """A view that follows the herd and its herders, smoothed from frame to frame.

    Each frame it aims at the box around the herders and the central 90 % of
    the evaders (escaped evaders do not drag the view away), at least
    ``min_span`` wide, and moves a fraction ``smoothing`` of the way there.

    Parameters
    ----------
    viewport : (int, int, int, int)
        ``(x0, y0, width, height)`` [pixels].
    min_span : float
        Smallest width and height of the view [m].
    smoothing : float
        In (0, 1]: 1 jumps to each frame's target.
    """

    def __init__(self, viewport: tuple[int, int, int, int], min_span: float = 40.0,
                 smoothing: float = 0.15) -> None:
        self.viewport = viewport
        self.min_span = min_span
        self.smoothing = smoothing
        self.camera: Camera | None = None

    def update(self, evaders: np.ndarray, herders: np.ndarray) -> Camera:
        """The camera for the next frame, given the positions it shows."""
        lo = np.percentile(evaders, 5.0, axis=0)
        hi = np.percentile(evaders, 95.0, axis=0)
        lo = np.minimum(lo, herders.min(axis=0))
        hi = np.maximum(hi, herders.max(axis=0))
        c = 0.5 * (lo + hi)
        half = 0.5 * np.maximum(hi - lo, self.min_span)
        target = fit_camera(c - half, c + half, self.viewport, margin=0.08)
        if self.camera is None:
            self.camera = target
        else:
            a = self.smoothing
            old = self.camera
            center = (1 - a) * np.asarray(old.center) + a * np.asarray(target.center)
            scale = float(np.exp((1 - a) * np.log(old.scale) + a * np.log(target.scale)))
            self.camera = Camera((float(center[0]), float(center[1])), scale, self.viewport)
        return self.camera
