"""Colours and symbol sizes shared by the videos and the figures.

Colours are RGB tuples in 0-255 (matplotlib's ``tab10`` hues); :func:`bgr`
converts one for OpenCV.  Evaders are coloured by model, herders are red,
and the KMeans clusters of the hull take the remaining hues in turn.
"""

from __future__ import annotations

__all__ = ["MODEL_COLOURS", "MODEL_NAMES", "HERDER", "HERDER_EDGE", "REFERENCE", "HULL",
           "BACKGROUND", "GRID", "PANEL", "TEXT", "TRAIL_EVADER", "TRAIL_HERDER",
           "CLUSTER_COLOURS", "WALL", "FINAL_COLOURS", "cluster_colour", "model_colour",
           "model_label", "final_colour", "bgr", "rgb01"]

Colour = tuple[int, int, int]

#: Evader colour by model id (0 = Inverse, 1 = Exponential).
MODEL_COLOURS: tuple[Colour, ...] = ((31, 119, 180), (255, 127, 14))
MODEL_NAMES = ("Inverse", "Exponential")
HERDER: Colour = (214, 39, 40)
HERDER_EDGE: Colour = (110, 15, 15)
REFERENCE: Colour = (0, 0, 0)
HULL: Colour = (110, 110, 110)
BACKGROUND: Colour = (255, 255, 255)
GRID: Colour = (232, 232, 232)
PANEL: Colour = (244, 244, 244)
TEXT: Colour = (25, 25, 25)
TRAIL_EVADER: Colour = (165, 195, 220)
TRAIL_HERDER: Colour = (240, 160, 160)
WALL: Colour = (70, 70, 80)
#: Final positions in the trajectory figures, by model: dark shades of the model colours.
FINAL_COLOURS: tuple[Colour, ...] = ((10, 50, 95), (150, 65, 0))
CLUSTER_COLOURS: tuple[Colour, ...] = (
    (44, 160, 44), (148, 103, 189), (227, 119, 194), (23, 190, 207),
    (188, 189, 34), (140, 86, 75), (127, 127, 127),
)


def cluster_colour(label: int) -> Colour:
    """Colour of KMeans cluster ``label`` (cycling)."""
    return CLUSTER_COLOURS[int(label) % len(CLUSTER_COLOURS)]


def model_colour(model_id: int) -> Colour:
    """Colour of the evaders of model ``model_id``."""
    return MODEL_COLOURS[int(model_id) % len(MODEL_COLOURS)]


def model_label(model_id: int) -> str:
    """Name of evader model ``model_id``, as legends write it."""
    return MODEL_NAMES[int(model_id) % len(MODEL_NAMES)]


def final_colour(model_id: int) -> Colour:
    """Colour of the final positions of model ``model_id``'s evaders in the figures."""
    return FINAL_COLOURS[int(model_id) % len(FINAL_COLOURS)]


def bgr(colour: Colour) -> tuple[int, int, int]:
    """RGB -> OpenCV's BGR order."""
    r, g, b = colour
    return (b, g, r)


def rgb01(colour: Colour) -> tuple[float, float, float]:
    """RGB 0-255 -> matplotlib's 0-1 floats."""
    return (colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0)
