"""Drawing one video frame with OpenCV into a numpy array (no window, no display).

:class:`FrameDrawer` draws an :class:`~physherd.render.instant.Instant` and
its :class:`~physherd.render.history.History` into a BGR ``uint8`` array:
the physics world's walls and arena, evaders coloured by model (discs of
their true size when the view is close enough), herders as robots with their
heading, trails, the herd's convex hull (Eq. 11), the KMeans clusters of its
vertices with their centres (Eq. 12), the controlled evaders (Eq. 13) as in
the paper's Fig. 1, the reference x* and its path, a metre grid with a scale
bar, and a side panel naming the controller, robots and world, with the
time, L_mu so far (Eq. 14), the evaders far from the centroid, chi (the
fraction of evaders within the goal radius of x*) and a legend.
Herders, evaders and x* outside the view (or so near its edge that they
would be cut) are drawn as markers on the edge, herders and x* with their
distance to the herd's centroid.
Everything is anti-aliased (``cv2.LINE_AA``) at sub-pixel precision; the
grid, scale bar and legend are drawn once and copied into each frame.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from . import style
from .camera import SUBPIXEL_BITS, Camera, FollowCamera, fit_camera, scene_bounds, wall_lines
from .instant import Instant
from .overview import draw_overview, inset_box, overview_camera
from .settings import VideoSettings

if TYPE_CHECKING:  # a painting worker imports neither (nor the models, controllers and worlds)
    from ..scenario import Scenario
    from .history import History

__all__ = [
    "FrameDrawer",
    "FrameState",
    "DRAWN_ROWS",
    "place_label",
    "nice_length",
    "inner_box",
    "clamp_to_box",
    "describe_run",
]

#: The drawer's image buffers (made by ``_make_buffers``, never pickled).
_BUFFERS = ("_background_for", "_blank", "_grid_row", "_background", "_frame")
_AA = cv2.LINE_AA
_SHIFT = SUBPIXEL_BITS
_ONE = 1 << SUBPIXEL_BITS
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_Colour = tuple[int, int, int]
#: A pixel point, (x, y).
_Point = tuple[float, float] | np.ndarray
#: Draws a legend symbol at a pixel point of an image.
_Draw = Callable[[np.ndarray, _Point], None]


@dataclass(frozen=True)
class FrameState:
    """What one frame shows: its instant, its camera and what it needs of the instants before.

    Made by :meth:`FrameDrawer.plan` in frame order, painted by
    :meth:`FrameDrawer.paint` (in this process or in a worker's).

    Attributes
    ----------
    inst : Instant
        The frame's instant.
    camera : Camera
        Its view.
    reference_path : ndarray, shape (P, 2)
        The reference's path so far [m].
    trails : (ndarray, ndarray)
        Evaders' ``(m, L, 2)`` and herders' ``(n, L, 2)`` past positions, oldest first [m].
    heading : ndarray, shape (n, 2), or None
        Unit heading of each herder.
    summary : dict
        The overlay's numbers (:meth:`History.summary`).
    """

    inst: Instant
    camera: Camera
    reference_path: np.ndarray
    trails: tuple[np.ndarray, np.ndarray]
    heading: np.ndarray | None
    summary: dict[str, float]
    legend: frozenset[str] = frozenset()
    overview: Camera | None = None


#: Legend rows listed only in the frames that show their symbol (the others, the evaders, the
#: herders and x*, are in every frame).  Without a hull (Strömbom's and the sector controller's
#: commands) the assignment's centres and controlled evaders are the herders' target points and
#: the evaders they act on: "target", "acted".
DRAWN_ROWS = (
    "controlled",
    "vertex",
    "centre",
    "hull",
    "acted",
    "target",
    "off_herder",
    "off_evader",
    "overview",
    "path",
    "wall",
)
#: The rows of the paper's assignment and those of target points, never in one frame.
_TARGET_ROWS = frozenset({"acted", "target"})


def place_label(
    anchor: np.ndarray,
    size: tuple[float, float],
    inward: np.ndarray,
    gap: float,
    bounds: tuple[float, float, float, float],
    obstacles: list[tuple[float, float, float, float]],
) -> tuple[float, float, float, float]:
    """Where to write an edge marker's label: a box ``(x0, y0, x1, y1)`` [pixels] beside it.

    Tried in turn: along the edge on either side of the marker, farther and
    farther along it, then inward from it; the first box inside ``bounds``
    that meets none of ``obstacles`` is taken (else the first inside ``bounds``).
    """
    w, h = size
    ax, ay = float(anchor[0]), float(anchor[1])
    steps = range(6)
    if abs(inward[0]) >= abs(inward[1]):  # on the left or right edge: above or below, along the edge
        x = ax - 0.5 * gap if inward[0] > 0 else ax + 0.5 * gap - w
        tries = [(x, y) for k in steps for y in (ay - gap - h - k * h, ay + gap + k * h)]
    else:  # on the top or bottom edge: right or left of it
        y = ay - 0.5 * h
        tries = [(x, y) for k in steps for x in (ax + gap + k * w, ax - gap - w - k * w)]
    boxes = [(x, y, x + w, y + h) for x, y in tries]
    fits = [b for b in boxes if _inside(b, bounds)] or boxes
    for b in fits:
        if not any(_meets(b, o) for o in obstacles):
            return b
    return fits[0]


def _inside(b: tuple[float, float, float, float], bounds: tuple[float, float, float, float]) -> bool:
    return b[0] >= bounds[0] and b[1] >= bounds[1] and b[2] <= bounds[2] and b[3] <= bounds[3]


def _meets(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    """Whether two boxes ``(x0, y0, x1, y1)`` overlap."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def nice_length(target: float) -> float:
    """The 1, 2 or 5 times a power of ten nearest below ``target`` (> 0)."""
    e = math.floor(math.log10(target))
    for f in (5.0, 2.0, 1.0):
        if f * 10.0**e <= target:
            return f * 10.0**e
    return 10.0**e


@functools.lru_cache(maxsize=512)
def _text_size(text: str, scale: float, thickness: int) -> tuple[tuple[int, int], int]:
    """``cv2.getTextSize`` in the frames' font, remembered: most lines are the same frame to frame."""
    (w, h), base = cv2.getTextSize(text, _FONT, scale, thickness)
    return (w, h), base


@functools.lru_cache(maxsize=64)
def _cluster_bgr(label: int) -> tuple[int, int, int]:
    """The BGR colour of cluster ``label`` (:func:`~physherd.render.style.cluster_colour`)."""
    return style.bgr(style.cluster_colour(label))


def _fixed(points: np.ndarray) -> list[tuple[int, int]]:
    """Pixel points ``(k, 2)`` in OpenCV's fixed point (``SUBPIXEL_BITS``), rounded as ``_fx`` rounds one."""
    q = np.rint(np.asarray(points, dtype=np.float64) * _ONE).astype(np.int64).tolist()
    return [(x, y) for x, y in q]


def _c(colour: tuple[int, int, int]) -> tuple[int, int, int]:
    return style.bgr(colour)


def inner_box(viewport: tuple[int, int, int, int], pad: float) -> tuple[np.ndarray, np.ndarray]:
    """The viewport shrunk by ``pad`` pixels on every side: ``(lo, hi)`` pixel corners."""
    x0, y0, w, h = viewport
    pad = min(pad, 0.25 * min(w, h))
    return np.array([x0 + pad, y0 + pad]), np.array([x0 + w - pad, y0 + h - pad])


def clamp_to_box(px: np.ndarray, box: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Pixel points ``(k, 2)`` clamped into ``box``, and which of them were outside it."""
    lo, hi = box
    clamped = np.clip(px, lo, hi)
    return clamped, np.any(clamped != px, axis=-1)


def describe_run(scenario: Scenario) -> tuple[str, str, str]:
    """The controller, herder robot model and world of a run, as the panel names them.

    Read from the scenario's dict (``controller.kind``, default ``"implicit"``,
    ``robot.model``), as saved in ``trajectory.npz``; the world describes
    itself (``physics (arena, 2 walls)``).
    """
    from ..worlds import world_of

    d = scenario.to_dict()
    controller = str(d["controller"].get("kind", "implicit"))
    robot = str(d["robot"]["model"])
    return controller, robot, world_of(scenario).describe(scenario)


def _body_sizes(scenario: Scenario) -> tuple[float, float, float]:
    """The evaders' and herders' disc radii and the walls' thickness [m] in the scenario's world."""
    from ..worlds import world_of

    sizes: tuple[float, float, float] = world_of(scenario).body_sizes(scenario)
    return sizes


class FrameDrawer:
    """Draws the frames of one run's video.

    Each frame's legend lists what that frame shows: the evaders, herders
    and x* always, the others (:data:`DRAWN_ROWS`) only while they are in
    view: the dynamic assignment's marks, named after what the controller's
    commands carry (hull, KMeans centres and controlled evaders for Implicit
    Control; target points and the evaders acted on for Strömbom's and the
    sector controller), the reference's path once it has moved, the walls,
    the edge markers of herders and evaders off view and the overview inset
    (:mod:`physherd.render.overview`), drawn while some herder is off view.
    A legend never keeps a row from an earlier frame.

    Parameters
    ----------
    scenario : Scenario
        The run (for the view, the walls, the panel and the metrics window).
    evader_models : ndarray of int, shape (m,)
        Model id of each evader (0 = Inverse, 1 = Exponential).
    settings : VideoSettings
        Frame size, camera.
    controller : str, optional
        What the panel names as the controller; None: the scenario's
        ``controller.kind`` (an environment's frames name its actions instead).

    Attributes
    ----------
    viewport : (int, int, int, int)
        The scene's area of the frame, ``(x0, y0, width, height)``; the side
        panel fills the rest on the right.
    camera : Camera
        The camera of the last frame drawn (the fixed one for ``"fit"``).
    off_view : dict
        How many herders and evaders the last frame drew as edge markers.
    label_boxes : list of (float, float, float, float)
        The boxes of the edge markers' labels in the last frame [pixels].
    obstacles : dict
        What the last frame's labels kept clear of: the boxes of the herd
        (``"herd"``), the scale bar (``"scale"``) and the inset (``"inset"``).
    """

    def __init__(
        self,
        scenario: Scenario,
        evader_models: np.ndarray,
        settings: VideoSettings,
        controller: str | None = None,
    ) -> None:
        self.scenario = scenario
        self.controller = controller
        self.settings = settings
        self.models = np.asarray(evader_models, dtype=np.intp)
        # looked up here, in the process that registered the models (frames may be painted in another)
        present = sorted(set(self.models.tolist()) | {0})
        self._model_rgb = {m: style.model_colour(m) for m in present}
        self._model_label = {m: style.model_label(m) for m in present}
        w, h = settings.size
        self.ui = ui = h / 720.0
        # panel text: never below 0.8 of its 720p size, so that it stays legible at 480p
        self.tu = tu = max(ui, 0.8)
        panel = min(int(round(300 * tu)) // 2 * 2, w // 2)
        self.viewport = (0, 0, w - panel, h)
        self.r_evader = 3.0 * ui
        self.r_herder = 9.0 * ui
        self.font = 0.5 * tu
        self.thick = 1 if tu < 1.5 else 2
        self.walls = wall_lines(scenario)
        self.line = min(22 * tu, self._line_room(h))
        self._model_bgr = [_c(style.model_colour(m)) for m in range(int(self.models.max(initial=0)) + 1)]
        self._panel_lines = self._describe()
        self.size_evader, self.size_herder, self.size_wall = _body_sizes(scenario)
        self.camera = fit_camera(*scene_bounds(scenario), self.viewport)
        self._follow = (
            FollowCamera(self.viewport, herd_pixels=160.0 * ui, walls=self.walls)
            if settings.camera == "follow"
            else None
        )
        self.off_view = {"herders": 0, "evaders": 0}
        self.label_boxes: list[tuple[float, float, float, float]] = []
        self.obstacles: dict[str, tuple[float, float, float, float]] = {}
        self._inset = inset_box(self.viewport, ui) if self._follow is not None else None
        self._inset_on = False
        self._panels: dict[frozenset[str], np.ndarray] = {}
        self._panel_width = panel
        self._panel_for(frozenset())  # the panel's layout (``_dynamic_y``), its first legend
        self._make_buffers()

    def _make_buffers(self) -> None:
        """The frame's buffer and the blank scene and grid colour it is painted from."""
        w, h = self.settings.size
        self._background_for: Camera | None = None
        self._blank = np.empty((h, w, 3), np.uint8)
        self._blank[:] = _c(style.BACKGROUND)
        self._grid_row = np.empty((w, 3), np.uint8)
        self._grid_row[:] = _c(style.GRID)
        self._background = np.empty((h, w, 3), np.uint8)
        self._frame = np.empty((h, w, 3), np.uint8)

    def _line_room(self, height: int) -> float:
        """Line spacing [pixels] that fits the panel's text and its longest legend in ``height``."""
        rows = len(self._legend_rows(frozenset(DRAWN_ROWS) - _TARGET_ROWS))
        lines = 1.2 + 5 + 0.4 + 7.4 + 1 + rows + 1.2
        return (height - 28 * self.tu - 4 * self.tu) / lines

    # ---------------------------------------------------------------- static layers
    def _draw_background(self, cam: Camera, img: np.ndarray) -> None:
        x0, y0, vw, vh = cam.viewport
        self._draw_grid(cam, img)
        self._draw_walls(img, cam)
        # scale bar, bottom left of the scene
        length = nice_length(150.0 * self.ui / cam.scale)
        bar = length * cam.scale
        ax, ay = x0 + 20 * self.ui, y0 + vh - 22 * self.ui
        tick = 5 * self.ui
        pts = [
            ((ax, ay - tick), (ax, ay + tick)),
            ((ax, ay), (ax + bar, ay)),
            ((ax + bar, ay - tick), (ax + bar, ay + tick)),
        ]
        for a, b in pts:
            cv2.line(img, self._fx(a), self._fx(b), _c(style.TEXT), max(1, self.thick + 1), _AA, _SHIFT)
        label = f"{length:g} m"
        scale = max(self.font, 0.45)
        org = (int(ax + bar + 8 * self.ui), int(ay + 5 * self.ui))
        cv2.putText(img, label, org, _FONT, scale, _c(style.TEXT), self.thick, _AA)
        (tw, th), _ = _text_size(label, scale, self.thick)
        self.obstacles["scale"] = (ax - tick, ay - max(tick, th), org[0] + tw + tick, ay + tick + 2)

    def _draw_grid(self, cam: Camera, img: np.ndarray) -> None:
        """The blank scene with the metre grid: one-pixel lines at whole pixels, not anti-aliased.

        The pixels of OpenCV's lines from the viewport's top to its bottom row
        and from its left to its right column (which span the frame's height,
        from column 0), set by array writes: one row holding the vertical
        lines copied down the scene, then the horizontal lines' rows.
        """
        x0, y0, vw, vh = cam.viewport
        right = self.viewport[2]  # the panel is copied over the rest of the frame
        (lx, ly), (hx, hy) = cam.to_world(np.array([[x0, y0 + vh], [x0 + vw, y0]], dtype=float))
        spacing = nice_length(80.0 * self.ui / cam.scale)
        xs = np.arange(math.ceil(lx / spacing), math.floor(hx / spacing) + 1) * spacing
        ys = np.arange(math.ceil(ly / spacing), math.floor(hy / spacing) + 1) * spacing
        cx, cy = cam.center
        px = np.rint(x0 + 0.5 * vw + (xs - cx) * cam.scale).astype(np.intp)
        py = np.rint(y0 + 0.5 * vh - (ys - cy) * cam.scale).astype(np.intp)
        row = self._blank[0, :right].copy()
        row[px[(px >= 0) & (px < right)]] = self._grid_row[0]
        img[:, :right] = row
        img[py[(py >= 0) & (py < img.shape[0])], x0 : x0 + vw] = self._grid_row[:vw]

    def _draw_walls(self, img: np.ndarray, cam: Camera) -> None:
        """The walls and the arena, as thick as they are (at least 3 pixels)."""
        if not self.walls:
            return
        width = max(3, int(round(2.0 * self.size_wall * cam.scale)))
        cv2.polylines(
            img,
            [cam.to_fixed(line) for line in self.walls],
            False,
            _c(style.WALL),
            width,
            _AA,
            _SHIFT,
        )

    @staticmethod
    def _fx(p: _Point) -> tuple[int, int]:
        return (int(round(p[0] * _ONE)), int(round(p[1] * _ONE)))

    def _panel_for(self, legend: frozenset[str]) -> np.ndarray:
        """The panel's static layer with the legend of ``legend``'s rows (cached)."""
        panel = self._panels.get(legend)
        if panel is None:
            panel = self._panels[legend] = self._draw_panel(self._panel_width, self.settings.size[1], legend)
        return panel

    def __getstate__(self) -> dict[str, Any]:
        """What a copy in a painting worker gets: neither the scenario (read in ``__init__``)
        nor the image buffers and panels (made again, by the same code, where it paints).

        So that unpickling the drawer imports only the drawing code (not the
        scenario's registry of models, controllers and worlds, nor scipy), and
        the drawer is a few kilobytes: the spawning process does not wait for a
        worker to read megabytes of pixels.
        """
        state = self.__dict__.copy()
        state["scenario"] = None
        for key in _BUFFERS:
            del state[key]
        state["_panels"] = {}
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._make_buffers()

    def panel_lines(self) -> list[str]:
        """The panel's lines under its title: the herd, the controller, the robots, the world, the seed."""
        return list(self._panel_lines)

    def _describe(self) -> list[str]:
        s = self.scenario
        controller, robot, world = describe_run(s)
        return [
            f"{s.herd.model} herd, m = {s.herd.count}, n = {s.herders.count}",
            f"controller: {self.controller or controller}",
            f"herders: {robot} robots",
            f"world: {world}",
            f"seed {s.seed}, T = {1000 * s.dt:g} ms",
        ]

    def _draw_panel(self, width: int, height: int, legend: frozenset[str]) -> np.ndarray:
        img = np.empty((height, width, 3), np.uint8)
        img[:] = _c(style.PANEL)
        cv2.line(img, (0, 0), (0, height - 1), _c(style.GRID), 1)
        x = int(12 * self.tu)
        y = 28 * self.tu
        cv2.putText(img, "physherd", (x, int(y)), _FONT, 0.7 * self.tu, _c(style.TEXT), self.thick + 1, _AA)
        y += self.line * 1.2
        for text in self.panel_lines():
            self._text(img, text, x, y)
            y += self.line
        self._dynamic_y = y + 0.4 * self.line
        y = self._dynamic_y + 7.4 * self.line
        self._text(img, "legend", x, y)
        self._draw_legend(img, x, y + self.line, legend)
        return img

    def _legend_rows(self, drawn: frozenset[str]) -> list[tuple[_Draw, str]]:
        """``(draw(img, point), label)`` for each legend row, those of :data:`DRAWN_ROWS` if in ``drawn``."""
        present = sorted(set(self.models.tolist())) or [0]
        first = self._model_rgb[present[0]]
        c0 = style.cluster_colour(0)

        def evader(m: int) -> _Draw:
            return lambda img, p: self._evader(img, p, self._model_rgb[m])

        def controlled(img: np.ndarray, p: _Point) -> None:
            self._evader(img, p, first)
            self._controlled(img, p, c0)

        def vertex(img: np.ndarray, p: _Point) -> None:
            self._evader(img, p, first)
            self._hull_vertex(img, p, c0)

        rows: list[tuple[_Draw, str]] = [(evader(m), f"{self._model_label[m]} evader") for m in present]
        optional: list[tuple[str, _Draw, str]] = [
            ("controlled", controlled, "controlled evader"),
            ("vertex", vertex, "other hull vertex"),
            ("centre", lambda img, p: self._centre(img, p, c0), "KMeans centre"),
            ("hull", lambda img, p: self._dash(img, p, style.HULL, 1.5), "convex hull"),
            ("acted", controlled, "evader a herder acts on"),
            ("target", lambda img, p: self._centre(img, p, c0), "herder's target point"),
        ]
        rows += [(draw, label) for key, draw, label in optional if key in drawn]
        # smaller than in the scene, so that the heading's tip stays clear of the label
        rows.append(
            (
                lambda img, p: self._herder(img, p, np.array([1.0, 0.0]), 0.7 * self.r_herder),
                "herder (heading)",
            )
        )
        if "off_herder" in drawn:
            rows.append(
                (
                    lambda img, p: self._edge_arrow(img, p, np.array([1.0, 0.0]), style.HERDER),
                    "off view: herder, dist. to x_c",
                )
            )
        if "off_evader" in drawn:
            rows.append((self._evader_ring, "off view: evader"))
        if "overview" in drawn:
            rows.append((self._inset_symbol, "overview (top right)"))
        rows.append((self._reference, "reference x*"))
        if "path" in drawn:
            rows.append((lambda img, p: self._dash(img, p, style.REFERENCE, 1.5), "x*'s path so far"))
        if "wall" in drawn:
            rows.append((lambda img, p: self._dash(img, p, style.WALL, 3.0), "wall"))
        return rows

    def _evader_ring(self, img: np.ndarray, p: _Point) -> None:
        """An evader drawn on the edge of the view, as :meth:`_draw_evaders` draws it."""
        colour = self._model_bgr[int(self.models[0])] if len(self.models) else _c(self._model_rgb[0])
        width = max(1, int(round(1.5 * self.ui)))
        cv2.circle(img, self._fx(p), int(round(self.r_evader * _ONE)), colour, width, _AA, _SHIFT)

    def _inset_symbol(self, img: np.ndarray, p: _Point) -> None:
        a = 7.0 * self.tu
        cv2.rectangle(
            img,
            self._fx((p[0] - a, p[1] - a)),
            self._fx((p[0] + a, p[1] + a)),
            _c(style.WALL),
            1,
            _AA,
            _SHIFT,
        )
        cv2.circle(img, self._fx(p), int(round(2.5 * self.tu * _ONE)), _c(style.HERDER), -1, _AA, _SHIFT)

    def _draw_legend(self, img: np.ndarray, x: float, y: float, drawn: frozenset[str]) -> None:
        sx = x + 10 * self.tu
        tx = int(x + 30 * self.tu)
        for draw, label in self._legend_rows(drawn):
            draw(img, (sx, y - 5 * self.tu))
            self._text(img, label, tx, y)
            y += self.line
        self._text(img, f"trails: last {self.settings.trail:g} s", x, y + 0.2 * self.line)

    def _dash(self, img: np.ndarray, p: _Point, colour: _Colour, width: float) -> None:
        """A short horizontal line centred on ``p``."""
        cv2.line(
            img,
            self._fx((p[0] - 10 * self.tu, p[1])),
            self._fx((p[0] + 10 * self.tu, p[1])),
            _c(colour),
            max(1, int(round(width * self.tu))),
            _AA,
            _SHIFT,
        )

    def _text(self, img: np.ndarray, text: str, x: float, y: float) -> None:
        """One line of panel text, shrunk if needed to fit the panel's width."""
        scale = self.font
        room = img.shape[1] - x - 6 * self.tu
        width = _text_size(text, scale, self.thick)[0][0]
        if width > room > 0:
            scale *= room / width
        cv2.putText(img, text, (int(x), int(y)), _FONT, scale, _c(style.TEXT), self.thick, _AA)

    # ---------------------------------------------------------------- symbols
    def _evader(self, img: np.ndarray, p: _Point, colour: _Colour) -> None:
        cv2.circle(img, self._fx(p), int(round(self.r_evader * _ONE)), _c(colour), -1, _AA, _SHIFT)

    def _controlled(self, img: np.ndarray, p: _Point, colour: _Colour, grow: float = 0.0) -> None:
        a = self.r_evader + grow + 3.0 * self.ui
        cv2.rectangle(
            img,
            self._fx((p[0] - a, p[1] - a)),
            self._fx((p[0] + a, p[1] + a)),
            _c(colour),
            max(1, int(round(2 * self.ui))),
            _AA,
            _SHIFT,
        )

    def _hull_vertex(self, img: np.ndarray, p: _Point, colour: _Colour, grow: float = 0.0) -> None:
        cv2.circle(
            img,
            self._fx(p),
            int(round((self.r_evader + grow + 2.0 * self.ui) * _ONE)),
            _c(colour),
            max(1, int(round(1.5 * self.ui))),
            _AA,
            _SHIFT,
        )

    def _centre(self, img: np.ndarray, p: _Point, colour: _Colour) -> None:
        a = 5.0 * self.ui
        t = max(1, int(round(2 * self.ui)))
        cv2.line(
            img,
            self._fx((p[0] - a, p[1] - a)),
            self._fx((p[0] + a, p[1] + a)),
            _c(colour),
            t,
            _AA,
            _SHIFT,
        )
        cv2.line(
            img,
            self._fx((p[0] - a, p[1] + a)),
            self._fx((p[0] + a, p[1] - a)),
            _c(colour),
            t,
            _AA,
            _SHIFT,
        )

    def _herder(
        self, img: np.ndarray, p: _Point, heading: np.ndarray | None, radius: float | None = None
    ) -> None:
        r = self.r_herder if radius is None else radius
        if heading is not None and np.all(np.isfinite(heading)):
            # heading in pixels: y flips
            d = np.array([heading[0], -heading[1]])
            n = np.array([-d[1], d[0]])
            c = np.asarray(p, dtype=float)
            tri = np.array(
                [
                    c + d * (r + 7.0 * self.ui),
                    c + d * (0.35 * r) + n * 0.8 * r,
                    c + d * (0.35 * r) - n * 0.8 * r,
                ]
            )
            cv2.fillConvexPoly(img, np.rint(tri * _ONE).astype(np.int32), _c(style.HERDER_EDGE), _AA, _SHIFT)
        cv2.circle(img, self._fx(p), int(round(r * _ONE)), _c(style.HERDER), -1, _AA, _SHIFT)
        cv2.circle(
            img,
            self._fx(p),
            int(round(r * _ONE)),
            _c(style.HERDER_EDGE),
            max(1, int(round(1.5 * self.ui))),
            _AA,
            _SHIFT,
        )

    def _reference(self, img: np.ndarray, p: _Point) -> None:
        a = 9.0 * self.ui
        t = max(1, int(round(2 * self.ui)))
        col = _c(style.REFERENCE)
        cv2.circle(img, self._fx(p), int(round(0.6 * a * _ONE)), col, t, _AA, _SHIFT)
        cv2.line(img, self._fx((p[0] - a, p[1])), self._fx((p[0] + a, p[1])), col, t, _AA, _SHIFT)
        cv2.line(img, self._fx((p[0], p[1] - a)), self._fx((p[0], p[1] + a)), col, t, _AA, _SHIFT)

    def _edge_arrow(self, img: np.ndarray, p: _Point, direction: np.ndarray, colour: _Colour) -> None:
        """A triangle at ``p`` pointing along ``direction`` (pixels, y down): something off view."""
        d = np.asarray(direction, dtype=float)
        d = d / max(float(np.linalg.norm(d)), 1e-12)
        n = np.array([-d[1], d[0]])
        c = np.asarray(p, dtype=float)
        a = 8.0 * self.ui
        tri = np.array([c + d * a, c - d * a + n * 0.8 * a, c - d * a - n * 0.8 * a])
        cv2.fillConvexPoly(img, np.rint(tri * _ONE).astype(np.int32), _c(colour), _AA, _SHIFT)
        cv2.polylines(
            img, [np.rint(tri * _ONE).astype(np.int32)], True, _c(style.HERDER_EDGE), 1, _AA, _SHIFT
        )

    # ---------------------------------------------------------------- one frame
    def draw(self, inst: Instant, history: History) -> np.ndarray:
        """The frame of ``inst``, with ``history`` fed up to and including it.

        The same as ``paint(plan(inst, history))``.

        Returns
        -------
        ndarray of uint8, shape (height, width, 3)
            BGR image; the drawer's own buffer, overwritten by the next call.
        """
        return self.paint(self.plan(inst, history))

    def plan(self, inst: Instant, history: History) -> FrameState:
        """What the frame of ``inst`` shows: moves the follow camera, copies what it needs of the past.

        Frames must be planned in order (the follow camera and ``history``
        depend on the frames before); they can then be painted in any order,
        by any copy of this drawer (:meth:`paint`).
        """
        if self._follow is not None:
            self.camera = self._follow.update(inst.evaders, inst.herders, inst.reference)
        path = history.reference_path()
        drawn = self._drawn(inst, self.camera, path)
        heading = None if history.heading is None else history.heading.copy()
        overview = None
        if "overview" in drawn and self._inset is not None:
            overview = overview_camera(inst, self._inset)
        return FrameState(
            inst,
            self.camera,
            path,
            history.trails(),
            heading,
            history.summary(),
            legend=drawn,
            overview=overview,
        )

    def _drawn(self, inst: Instant, cam: Camera, path: np.ndarray | None = None) -> frozenset[str]:
        """Which of :data:`DRAWN_ROWS` the frame of ``inst`` shows in its view.

        A mark counts when it is inside the view: a KMeans centre or target
        point (not hidden under a herder, which is drawn over it), a controlled (or acted-on) evader, another hull vertex, a point
        of the reference's path (``path``, when it has more than one point),
        a wall segment; the edge markers of herders and evaders off view count
        when there are any.
        """
        hull = inst.hull.tolist()
        paper = len(hull) > 0  # the paper's assignment (Eqs. 11-13), or target points
        ev = cam.to_pixel(inst.evaders)
        seen = self._in_view(ev)
        controlled = set(inst.controlled.tolist())
        centres = cam.to_pixel(inst.centres)
        shown = self._in_view(centres)
        if not paper and len(centres):  # a target point under its herder's disc is not seen
            r, hp = self._herder_marks(cam, inst)[:2]
            gap = np.linalg.norm(centres[:, None, :] - hp[None, :, :], axis=-1)
            shown &= np.all(gap > r, axis=1)
        out = {
            "hull": len(hull) > 1 and bool(np.any(seen[inst.hull])),
            "centre" if paper else "target": bool(np.any(shown)),
            "controlled" if paper else "acted": len(inst.controlled) > 0
            and bool(np.any(seen[inst.controlled])),
            "vertex": any(seen[j] for j in hull if j not in controlled),
            "path": path is not None and len(path) > 1 and bool(np.any(self._in_view(cam.to_pixel(path)))),
            "wall": self._wall_in_view(cam),
        }
        r = self._evader_radius(cam)
        out["off_evader"] = bool(np.any(clamp_to_box(ev, inner_box(self.viewport, r + 1.0))[1]))
        off = bool(np.any(self._herder_marks(cam, inst)[3]))
        out["off_herder"] = off
        out["overview"] = off and self._inset is not None
        return frozenset(k for k, v in out.items() if v)

    def _in_view(self, px: np.ndarray) -> np.ndarray:
        """Which pixel points ``(k, 2)`` are inside the scene's viewport."""
        x0, y0, w, h = self.viewport
        return (px[:, 0] >= x0) & (px[:, 0] < x0 + w) & (px[:, 1] >= y0) & (px[:, 1] < y0 + h)

    def _wall_in_view(self, cam: Camera) -> bool:
        """Whether some wall segment crosses the scene's viewport."""
        x0, y0, w, h = self.viewport
        for line in self.walls:
            px = np.rint(cam.to_pixel(line)).astype(np.int64)
            for a, b in zip(px[:-1].tolist(), px[1:].tolist(), strict=True):
                if cv2.clipLine((x0, y0, w, h), tuple(a), tuple(b))[0]:
                    return True
        return False

    def _herder_marks(self, cam: Camera, inst: Instant) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """Herder radius [px], pixel positions, positions clamped into the view, which are off view."""
        r = max(self.r_herder, self.size_herder * cam.scale)
        px = cam.to_pixel(inst.herders)
        p, out = clamp_to_box(px, inner_box(self.viewport, r + 8.0 * self.ui))
        return r, px, p, out

    def paint(self, state: FrameState) -> np.ndarray:
        """The frame a :meth:`plan` describes (BGR ``uint8``; the drawer's own buffer)."""
        cam, inst = state.camera, state.inst
        img = self._frame
        self.label_boxes = []
        self._inset_on = state.overview is not None
        if self._follow is not None:
            self._draw_background(cam, img)
        else:
            if self._background_for != cam:
                self._draw_background(cam, self._background)
                self._background_for = cam
            right = self.viewport[2]
            np.copyto(img[:, :right], self._background[:, :right])
        self._draw_trails(img, cam, state)
        self._draw_assignment(img, cam, inst)
        self._draw_evaders(img, cam, inst)
        self._draw_marks(img, cam, inst)
        self._draw_herders(img, cam, inst, state.heading)
        if state.overview is not None and self._inset is not None:
            x0, y0, vw, vh = self.viewport
            lo = cam.to_world(np.array([x0, y0 + vh]))
            hi = cam.to_world(np.array([x0 + vw, y0]))
            view = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
            draw_overview(img, self._inset, state.overview, inst, self._model_bgr, self.models, view, self.ui)
        x0 = self.viewport[2]
        img[:, x0:] = self._panel_for(state.legend)
        self._overlay(img[:, x0:], inst, state.summary)
        return img

    def _draw_trails(self, img: np.ndarray, cam: Camera, state: FrameState) -> None:
        """The reference's path so far and the trails of the evaders and herders."""
        path = state.reference_path
        if len(path) > 1:
            cv2.polylines(
                img,
                [cam.to_fixed(path)],
                False,
                _c(style.REFERENCE),
                max(1, int(round(1.5 * self.ui))),
                _AA,
                _SHIFT,
            )
        ev_trail, he_trail = state.trails
        if ev_trail.shape[1] > 1:
            cv2.polylines(img, list(cam.to_fixed(ev_trail)), False, _c(style.TRAIL_EVADER), 1, _AA, _SHIFT)
            cv2.polylines(
                img,
                list(cam.to_fixed(he_trail)),
                False,
                _c(style.TRAIL_HERDER),
                max(1, int(round(2 * self.ui))),
                _AA,
                _SHIFT,
            )

    def _draw_assignment(self, img: np.ndarray, cam: Camera, inst: Instant) -> None:
        """The convex hull (Eq. 11) and each vertex's link to its KMeans centre (Eq. 12)."""
        if len(inst.hull) > 1:
            cv2.polylines(
                img,
                [cam.to_fixed(inst.evaders[inst.hull])],
                True,
                _c(style.HULL),
                max(1, int(round(1.5 * self.ui))),
                _AA,
                _SHIFT,
            )
        centres = cam.to_pixel(inst.centres)
        labels = np.asarray(inst.labels, dtype=np.intp)
        linked = labels < len(centres)
        ends = cam.to_pixel(inst.evaders[np.asarray(inst.hull, dtype=np.intp)[linked]])
        labels = labels[linked]
        for a, b, label in zip(_fixed(centres[labels]), _fixed(ends), labels.tolist(), strict=True):
            cv2.line(img, a, b, _cluster_bgr(label), 1, _AA, _SHIFT)

    def _evader_radius(self, cam: Camera) -> float:
        """Evader disc radius [pixels]: its true size when that is larger than the symbol."""
        return max(self.r_evader, self.size_evader * cam.scale)

    def _draw_evaders(self, img: np.ndarray, cam: Camera, inst: Instant) -> None:
        """Evaders coloured by model; those off view as rings on the edge."""
        r = self._evader_radius(cam)
        px, out = clamp_to_box(cam.to_pixel(inst.evaders), inner_box(self.viewport, r + 1.0))
        self.off_view["evaders"] = int(np.count_nonzero(out))
        shown = px[~out]
        if len(shown):
            lo, hi = shown.min(axis=0) - r, shown.max(axis=0) + r
            self.obstacles["herd"] = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
        else:
            self.obstacles.pop("herd", None)
        colours = self._model_bgr
        rad = int(round(r * _ONE))
        ring = int(round(self.r_evader * _ONE))
        fixed = np.rint(px * _ONE).astype(np.int64).tolist()
        for (x, y), model, off in zip(fixed, self.models.tolist(), out.tolist(), strict=True):
            if off:
                cv2.circle(
                    img,
                    (x, y),
                    ring,
                    colours[model],
                    max(1, int(round(1.5 * self.ui))),
                    _AA,
                    _SHIFT,
                )
            else:
                cv2.circle(img, (x, y), rad, colours[model], -1, _AA, _SHIFT)

    def _draw_marks(self, img: np.ndarray, cam: Camera, inst: Instant) -> None:
        """Controlled evaders (Eq. 13), other hull vertices, KMeans centres, and x*.

        Without a hull (Strömbom's and the sector controller's commands) the
        evaders the herders act on are marked as controlled evaders are and
        the centres are the herders' target points.
        """
        ev = cam.to_pixel(inst.evaders)
        grow = self._evader_radius(cam) - self.r_evader
        controlled = set(inst.controlled.tolist())
        for j, label in zip(inst.hull.tolist(), inst.labels.tolist(), strict=True):
            colour = style.cluster_colour(label)
            if j in controlled:
                self._controlled(img, ev[j], colour, grow)
            else:
                self._hull_vertex(img, ev[j], colour, grow)
        if len(inst.hull) == 0:  # target points: the evaders acted on, in the legend's colour
            for j in inst.controlled.tolist():
                self._controlled(img, ev[j], style.cluster_colour(0), grow)
        for label, c in enumerate(cam.to_pixel(inst.centres)):
            self._centre(img, c, style.cluster_colour(label))
        ref = cam.to_pixel(inst.reference)[None]
        box = inner_box(self.viewport, 12.0 * self.ui)
        p, out = clamp_to_box(ref, box)
        if out[0]:
            centroid = inst.evaders.mean(axis=0)
            self._off_view_marker(
                img,
                p[0],
                ref[0] - p[0],
                style.REFERENCE,
                f"x* {np.linalg.norm(inst.reference - centroid):.0f} m",
            )
        else:
            self._reference(img, p[0])

    def _draw_herders(self, img: np.ndarray, cam: Camera, inst: Instant, heading: np.ndarray | None) -> None:
        """Herders on top; those off view (or cut by the edge) as arrows with their distance."""
        r, px, p, out = self._herder_marks(cam, inst)
        self.off_view["herders"] = int(np.count_nonzero(out))
        centroid = inst.evaders.mean(axis=0)
        dist = np.linalg.norm(inst.herders - centroid, axis=1)
        for i in range(len(px)):
            if out[i]:
                self._off_view_marker(img, p[i], px[i] - p[i], style.HERDER, f"{dist[i]:.0f} m")
            else:
                self._herder(img, p[i], None if heading is None else heading[i], r)

    def _dodge_inset(self, p: np.ndarray) -> np.ndarray:
        """An edge marker's point moved out from under the overview inset (below it, or left of it)."""
        if not self._inset_on or self._inset is None:
            return p
        x0, y0, w, h = self._inset
        gap = 10.0 * self.ui
        if not (p[0] > x0 - gap and p[1] < y0 + h + gap):
            return p
        q = np.array(p, dtype=float)
        if x0 + w - p[0] < y0 + h - p[1]:  # nearer the right edge: below the inset
            q[1] = y0 + h + gap
        else:  # on the top edge: left of the inset
            q[0] = x0 - gap
        return q

    def _off_view_marker(
        self, img: np.ndarray, p: np.ndarray, direction: np.ndarray, colour: _Colour, label: str
    ) -> None:
        """An edge arrow towards something off view, its label beside it, clear of the herd,
        the scale bar, the inset and the other labels (:func:`place_label`)."""
        p = self._dodge_inset(p)
        self._edge_arrow(img, p, direction, colour)
        d = direction / max(float(np.linalg.norm(direction)), 1e-12)
        scale = max(self.font, 0.4)
        (tw, th), base = _text_size(label, scale, self.thick)
        x0, y0, vw, vh = self.viewport
        obstacles = [*self.obstacles.values(), *self.label_boxes]
        if self._inset_on and self._inset is not None:
            ix, iy, iw, ih = self._inset
            obstacles.append((ix, iy, ix + iw, iy + ih))
        box = place_label(
            p, (tw, th + base), -d, 12.0 * self.ui, (x0 + 2, y0 + 2, x0 + vw - 2, y0 + vh - 2), obstacles
        )
        self.label_boxes.append(box)
        org = (int(round(box[0])), int(round(box[1] + th)))
        cv2.putText(img, label, org, _FONT, scale, _c(style.BACKGROUND), self.thick + 2, _AA)
        cv2.putText(img, label, org, _FONT, scale, _c(colour), self.thick, _AA)

    def _overlay(self, panel: np.ndarray, inst: Instant, s: dict[str, float]) -> None:
        x = 12 * self.tu
        y = self._dynamic_y
        if math.isfinite(s["L_mu"]):
            lmu = f"L_mu so far = {s['L_mu']:.3g} m"
            lmu2 = f"  = {s['L_mu_paper']:.3g} in paper units (10 m)"
        else:
            lmu = "L_mu so far: -"
            lmu2 = f"  (its window starts at t = {s['window_start']:g} s)"
        far = f"far from x_c now: {s['escaped']} of {len(inst.evaders)} (> {s['escape_radius']:g} m)"
        off = self.off_view
        chi = f"chi = {s['chi']:.2f} (within {s['goal_radius']:g} m of x*)"
        lines = [f"t = {inst.t:7.1f} s", lmu, lmu2, f"|x_c - x*| = {s['error']:.3g} m", far, chi]
        if off["herders"] or off["evaders"]:
            h, e = off["herders"], off["evaders"]
            lines.append(f"off view: {h} herder{'s' * (h != 1)}, {e} evader{'s' * (e != 1)}")
        for text in lines:
            self._text(panel, text, x, y)
            y += self.line
