"""Headless rendering of herding runs: MP4 videos with OpenCV, paper-style figures.

Videos are drawn frame by frame with OpenCV into numpy arrays (no window, no
display server, no matplotlib) and written as MP4 ('mp4v' through OpenCV, or
H.264 through PyAV).  The same frames come out whether a run is rendered
while it is simulated (:class:`LiveVideo`) or afterwards from its
``trajectory.npz`` (:func:`render_run`).  The figures
(:mod:`physherd.render.figures`) are PNGs drawn with matplotlib.
"""

from .camera import Camera, FollowCamera, fit_camera, scene_bounds
from .frame import FrameDrawer
from .instant import Instant, SavedRun, instant_from_step, load_run
from .renderer import LiveVideo, VideoRenderer, render_run, scenario_evader_models
from .settings import VideoSettings, frame_count
from .video import FrameList, VideoFile, open_video

__all__ = [
    "Camera",
    "FollowCamera",
    "fit_camera",
    "scene_bounds",
    "FrameDrawer",
    "Instant",
    "SavedRun",
    "instant_from_step",
    "load_run",
    "LiveVideo",
    "VideoRenderer",
    "render_run",
    "scenario_evader_models",
    "VideoSettings",
    "frame_count",
    "FrameList",
    "VideoFile",
    "open_video",
]
