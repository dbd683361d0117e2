"""Drawing one video frame with OpenCV into a numpy array (no window, no display).

:class:`FrameDrawer` draws an :class:`~physherd.render.instant.Instant` and
its :class:`~physherd.render.history.History` into a BGR ``uint8`` array:
evaders coloured by model, herders as robots with their heading, trails, the
herd's convex hull (Eq. 11), the KMeans clusters of its vertices with their
centres (Eq. 12), the controlled evaders (Eq. 13) as in the paper's Fig. 1,
the reference x* and its path, a metre grid with a scale bar, and a side
panel with the time, L_mu so far (Eq. 14), the escaped evaders and a legend.
Everything is anti-aliased (``cv2.LINE_AA``) at sub-pixel precision; the
grid, scale bar and legend are drawn once and copied into each frame.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..scenario import Scenario
from . import style
from .camera import SUBPIXEL_BITS, Camera, FollowCamera, fit_camera, scene_bounds
from .history import History
from .instant import Instant
from .settings import VideoSettings

__all__ = ["FrameDrawer", "nice_length"]

_AA = cv2.LINE_AA
_SHIFT = SUBPIXEL_BITS
_ONE = 1 << SUBPIXEL_BITS
_FONT = cv2.FONT_HERSHEY_SIMPLEX


def nice_length(target: float) -> float:
    """The 1, 2 or 5 times a power of ten nearest below ``target`` (> 0)."""
    e = math.floor(math.log10(target))
    for f in (5.0, 2.0, 1.0):
        if f * 10.0**e <= target:
            return f * 10.0**e
    return 10.0**e


def _c(colour: tuple[int, int, int]) -> tuple[int, int, int]:
    return style.bgr(colour)


class FrameDrawer:
    """Draws the frames of one run's video.

    Parameters
    ----------
    scenario : Scenario
        The run (for the view, the title and the metrics window).
    evader_models : ndarray of int, shape (m,)
        Model id of each evader (0 = Inverse, 1 = Exponential).
    settings : VideoSettings
        Frame size, camera.

    Attributes
    ----------
    viewport : (int, int, int, int)
        The scene's area of the frame, ``(x0, y0, width, height)``; the side
        panel fills the rest on the right.
    camera : Camera
        The camera of the last frame drawn (the fixed one for ``"fit"``).
    """

    def __init__(self, scenario: Scenario, evader_models: np.ndarray,
                 settings: VideoSettings) -> None:
        self.scenario = scenario
        self.settings = settings
        self.models = np.asarray(evader_models, dtype=np.intp)
        w, h = settings.size
        self.ui = ui = h / 720.0
        panel = min(int(round(300 * ui)) // 2 * 2, w // 2)
        self.viewport = (0, 0, w - panel, h)
        self.r_evader = 3.0 * ui
        self.r_herder = 9.0 * ui
        self.font = 0.5 * ui
        self.thick = 1 if ui < 1.5 else 2
        self.line = 24 * ui
        self.camera = fit_camera(*scene_bounds(scenario), self.viewport)
        self._follow = FollowCamera(self.viewport) if settings.camera == "follow" else None
        self._background_for: Camera | None = None
        self._blank = np.empty((h, w, 3), np.uint8)
        self._blank[:] = _c(style.BACKGROUND)
        self._background = np.empty((h, w, 3), np.uint8)
        self._frame = np.empty((h, w, 3), np.uint8)
        self._panel = self._draw_panel(panel, h)

    # ---------------------------------------------------------------- static layers
    def _draw_background(self, cam: Camera, img: np.ndarray) -> None:
        np.copyto(img, self._blank)
        x0, y0, vw, vh = cam.viewport
        lo = cam.to_world(np.array([x0, y0 + vh]))
        hi = cam.to_world(np.array([x0 + vw, y0]))
        spacing = nice_length(80.0 * self.ui / cam.scale)
        for x in np.arange(math.ceil(lo[0] / spacing), math.floor(hi[0] / spacing) + 1) * spacing:
            px = int(round(cam.to_pixel(np.array([x, 0.0]))[0]))
            cv2.line(img, (px, y0), (px, y0 + vh - 1), _c(style.GRID), 1)
        for y in np.arange(math.ceil(lo[1] / spacing), math.floor(hi[1] / spacing) + 1) * spacing:
            py = int(round(cam.to_pixel(np.array([0.0, y]))[1]))
            cv2.line(img, (x0, py), (x0 + vw - 1, py), _c(style.GRID), 1)
        # scale bar, bottom left of the scene
        length = nice_length(150.0 * self.ui / cam.scale)
        px = length * cam.scale
        ax, ay = x0 + 20 * self.ui, y0 + vh - 22 * self.ui
        tick = 5 * self.ui
        pts = [((ax, ay - tick), (ax, ay + tick)), ((ax, ay), (ax + px, ay)),
               ((ax + px, ay - tick), (ax + px, ay + tick))]
        for a, b in pts:
            cv2.line(img, self._fx(a), self._fx(b), _c(style.TEXT), max(1, self.thick + 1), _AA,
                     _SHIFT)
        label = f"{length:g} m"
        cv2.putText(img, label, (int(ax + px + 8 * self.ui), int(ay + 5 * self.ui)), _FONT,
                    self.font, _c(style.TEXT), self.thick, _AA)

    @staticmethod
    def _fx(p: tuple[float, float]) -> tuple[int, int]:
        return (int(round(p[0] * _ONE)), int(round(p[1] * _ONE)))

    def _draw_panel(self, width: int, height: int) -> np.ndarray:
        img = np.empty((height, width, 3), np.uint8)
        img[:] = _c(style.PANEL)
        cv2.line(img, (0, 0), (0, height - 1), _c(style.GRID), 1)
        s = self.scenario
        x = int(14 * self.ui)
        y = 30 * self.ui
        cv2.putText(img, "physherd", (x, int(y)), _FONT, 0.7 * self.ui, _c(style.TEXT),
                    self.thick + 1, _AA)
        y += self.line * 1.2
        for text in (f"{s.herd.model} herd, m = {s.herd.count}, n = {s.herders.count}",
                     f"seed {s.seed}, {s.backend} world"):
            self._text(img, text, x, y)
            y += self.line
        self._dynamic_y = y + 0.5 * self.line
        y = self._dynamic_y + 5.8 * self.line
        self._text(img, "legend", x, y)
        y += self.line
        sx = x + 10 * self.ui
        tx = int(x + 30 * self.ui)
        present = sorted(set(self.models.tolist())) or [0]
        for model in present:
            self._evader(img, (sx, y - 5 * self.ui), style.model_colour(model))
            self._text(img, f"{style.model_label(model)} evader", tx, y)
            y += self.line
        c0 = style.cluster_colour(0)
        self._evader(img, (sx, y - 5 * self.ui), style.model_colour(present[0]))
        self._controlled(img, (sx, y - 5 * self.ui), c0)
        self._text(img, "controlled evader", tx, y)
        y += self.line
        self._evader(img, (sx, y - 5 * self.ui), style.model_colour(present[0]))
        self._hull_vertex(img, (sx, y - 5 * self.ui), c0)
        self._text(img, "other hull vertex", tx, y)
        y += self.line
        self._centre(img, (sx, y - 5 * self.ui), c0)
        self._text(img, "KMeans centre", tx, y)
        y += self.line
        cv2.line(img, self._fx((sx - 10 * self.ui, y - 5 * self.ui)),
                 self._fx((sx + 10 * self.ui, y - 5 * self.ui)), _c(style.HULL),
                 max(1, int(round(1.5 * self.ui))), _AA, _SHIFT)
        self._text(img, "convex hull", tx, y)
        y += self.line
        self._herder(img, (sx, y - 5 * self.ui), np.array([1.0, 0.0]))
        self._text(img, "herder (heading)", tx, y)
        y += self.line
        self._reference(img, (sx, y - 5 * self.ui))
        self._text(img, "reference x* and path", tx, y)
        y += self.line
        self._text(img, f"trails: last {self.settings.trail:g} s", x, y + 0.3 * self.line)
        return img

    def _text(self, img: np.ndarray, text: str, x: float, y: float) -> None:
        """One line of panel text, shrunk if needed to fit the panel's width."""
        scale = self.font
        room = img.shape[1] - x - 6 * self.ui
        width = cv2.getTextSize(text, _FONT, scale, self.thick)[0][0]
        if width > room > 0:
            scale *= room / width
        cv2.putText(img, text, (int(x), int(y)), _FONT, scale, _c(style.TEXT), self.thick, _AA)

    # ---------------------------------------------------------------- symbols
    def _evader(self, img: np.ndarray, p: tuple[float, float], colour) -> None:
        cv2.circle(img, self._fx(p), int(round(self.r_evader * _ONE)), _c(colour), -1, _AA, _SHIFT)

    def _controlled(self, img: np.ndarray, p: tuple[float, float], colour) -> None:
        a = self.r_evader + 3.0 * self.ui
        cv2.rectangle(img, self._fx((p[0] - a, p[1] - a)), self._fx((p[0] + a, p[1] + a)),
                      _c(colour), max(1, int(round(2 * self.ui))), _AA, _SHIFT)

    def _hull_vertex(self, img: np.ndarray, p: tuple[float, float], colour) -> None:
        cv2.circle(img, self._fx(p), int(round((self.r_evader + 2.0 * self.ui) * _ONE)),
                   _c(colour), 1, _AA, _SHIFT)

    def _centre(self, img: np.ndarray, p: tuple[float, float], colour) -> None:
        a = 5.0 * self.ui
        t = max(1, int(round(2 * self.ui)))
        cv2.line(img, self._fx((p[0] - a, p[1] - a)), self._fx((p[0] + a, p[1] + a)), _c(colour),
                 t, _AA, _SHIFT)
        cv2.line(img, self._fx((p[0] - a, p[1] + a)), self._fx((p[0] + a, p[1] - a)), _c(colour),
                 t, _AA, _SHIFT)

    def _herder(self, img: np.ndarray, p: tuple[float, float], heading: np.ndarray | None) -> None:
        r = self.r_herder
        if heading is not None and np.all(np.isfinite(heading)):
            # heading in pixels: y flips
            d = np.array([heading[0], -heading[1]])
            n = np.array([-d[1], d[0]])
            c = np.asarray(p, dtype=float)
            tri = np.array([c + d * (r + 7.0 * self.ui), c + d * (0.35 * r) + n * 0.8 * r,
                            c + d * (0.35 * r) - n * 0.8 * r])
            cv2.fillConvexPoly(img, np.rint(tri * _ONE).astype(np.int32), _c(style.HERDER_EDGE),
                               _AA, _SHIFT)
        cv2.circle(img, self._fx(p), int(round(r * _ONE)), _c(style.HERDER), -1, _AA, _SHIFT)
        cv2.circle(img, self._fx(p), int(round(r * _ONE)), _c(style.HERDER_EDGE),
                   max(1, int(round(1.5 * self.ui))), _AA, _SHIFT)

    def _reference(self, img: np.ndarray, p: tuple[float, float]) -> None:
        a = 9.0 * self.ui
        t = max(1, int(round(2 * self.ui)))
        col = _c(style.REFERENCE)
        cv2.circle(img, self._fx(p), int(round(0.6 * a * _ONE)), col, t, _AA, _SHIFT)
        cv2.line(img, self._fx((p[0] - a, p[1])), self._fx((p[0] + a, p[1])), col, t, _AA, _SHIFT)
        cv2.line(img, self._fx((p[0], p[1] - a)), self._fx((p[0], p[1] + a)), col, t, _AA, _SHIFT)

    # ---------------------------------------------------------------- one frame
    def draw(self, inst: Instant, history: History) -> np.ndarray:
        """The frame of ``inst``, with ``history`` fed up to and including it.

        Returns
        -------
        ndarray of uint8, shape (height, width, 3)
            BGR image; the drawer's own buffer, overwritten by the next call.
        """
        if self._follow is not None:
            self.camera = self._follow.update(inst.evaders, inst.herders)
        cam = self.camera
        img = self._frame
        if self._follow is not None:
            self._draw_background(cam, img)
        else:
            if self._background_for != cam:
                self._draw_background(cam, self._background)
                self._background_for = cam
            np.copyto(img, self._background)
        ui = self.ui
        # reference path and trails
        path = history.reference_path()
        if len(path) > 1:
            cv2.polylines(img, [cam.to_fixed(path)], False, _c(style.REFERENCE),
                          max(1, int(round(1.5 * ui))), _AA, _SHIFT)
        ev_trail, he_trail = history.trails()
        if ev_trail.shape[1] > 1:
            cv2.polylines(img, list(cam.to_fixed(ev_trail)), False, _c(style.TRAIL_EVADER), 1,
                          _AA, _SHIFT)
            cv2.polylines(img, list(cam.to_fixed(he_trail)), False, _c(style.TRAIL_HERDER),
                          max(1, int(round(2 * ui))), _AA, _SHIFT)
        # convex hull and clusters (Eqs. 11-12)
        ev = cam.to_pixel(inst.evaders)
        if len(inst.hull) > 1:
            cv2.polylines(img, [cam.to_fixed(inst.evaders[inst.hull])], True, _c(style.HULL),
                          max(1, int(round(1.5 * ui))), _AA, _SHIFT)
        centres = cam.to_pixel(inst.centres)
        for j, label in zip(inst.hull.tolist(), inst.labels.tolist()):
            if label < len(centres):
                cv2.line(img, self._fx(centres[label]), self._fx(ev[j]),
                         _c(style.cluster_colour(label)), 1, _AA, _SHIFT)
        # evaders, coloured by model
        colours = {m: _c(style.model_colour(m)) for m in set(self.models.tolist())}
        rad = int(round(self.r_evader * _ONE))
        for (x, y), model in zip(cam.to_fixed(inst.evaders).tolist(), self.models.tolist()):
            cv2.circle(img, (x, y), rad, colours[model], -1, _AA, _SHIFT)
        controlled = set(inst.controlled.tolist())
        for j, label in zip(inst.hull.tolist(), inst.labels.tolist()):
            colour = style.cluster_colour(label)
            if j in controlled:
                self._controlled(img, ev[j], colour)
            else:
                self._hull_vertex(img, ev[j], colour)
        for label, c in enumerate(centres):
            self._centre(img, c, style.cluster_colour(label))
        self._reference(img, cam.to_pixel(inst.reference))
        # herders on top
        heading = history.heading
        for i, p in enumerate(cam.to_pixel(inst.herders)):
            self._herder(img, p, None if heading is None else heading[i])
        # side panel
        x0 = self.viewport[2]
        img[:, x0:] = self._panel
        self._overlay(img[:, x0:], inst, history)
        return img

    def _overlay(self, panel: np.ndarray, inst: Instant, history: History) -> None:
        s = history.summary()
        x = 14 * self.ui
        y = self._dynamic_y
        if math.isfinite(s["L_mu"]):
            lmu = f"L_mu so far = {s['L_mu']:.3g} m"
            lmu2 = f"  ({s['L_mu_paper']:.3g} x 10 m, paper)"
        else:
            lmu = "L_mu so far = -"
            lmu2 = f"  (window from t = {s['window_start']:g} s)"
        escaped = (f"escaped: {s['escaped']} of {len(inst.evaders)} "
                   f"(> {s['escape_radius']:g} m from x_c)")
        lines = (f"t = {inst.t:7.1f} s", lmu, lmu2, f"|x_c - x*| = {s['error']:.3g} m", escaped)
        for text in lines:
            self._text(panel, text, x, y)
            y += self.line
