"""Writing frames to an MP4 file: H.264 through PyAV (the default), or OpenCV's 'mp4v'.

H.264 (libx264, yuv420p, ``faststart``) is what web browsers play; PyAV's
wheels carry libx264, while OpenCV's wheels cannot open an H.264 writer.

Both writers encode into a hidden temporary file beside the destination and
rename it into place on :meth:`~VideoFile.close`, so a video path holds a
whole video or nothing.  The temporary file is created when the writer is
opened, so an unwritable path fails at once, before any frame is drawn.
"""

from __future__ import annotations

import os
import queue
import tempfile
import threading
from pathlib import Path
from typing import Any, Protocol

import cv2
import numpy as np

from ..errors import ConfigError
from .settings import VideoSettings, check_video_path

__all__ = ["FrameSink", "FrameList", "VideoFile", "open_video", "require_codec"]


class FrameSink(Protocol):
    """Where rendered frames go."""

    def write(self, frame: np.ndarray) -> None:
        """Append one BGR ``uint8`` frame."""

    def close(self) -> None:
        """Finish the output."""


class FrameList:
    """A sink that keeps the frames in memory (tests, notebooks).

    Attributes
    ----------
    frames : list of ndarray
        The frames written, in order.
    """

    def __init__(self) -> None:
        self.frames: list[np.ndarray] = []

    def write(self, frame: np.ndarray) -> None:
        """Keep a copy of ``frame``."""
        self.frames.append(frame.copy())

    def close(self) -> None:
        """Nothing to finish."""


class _CvWriter:
    def __init__(self, path: str, fps: float, size: tuple[int, int], shown: Path) -> None:
        level = cv2.utils.logging.getLogLevel()
        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)  # one line, ours
        try:
            fourcc = cv2.VideoWriter.fourcc(*"mp4v")
            self.writer = cv2.VideoWriter(path, fourcc, float(fps), size)
        finally:
            cv2.utils.logging.setLogLevel(level)
        if not self.writer.isOpened():
            raise ConfigError(
                f"OpenCV cannot write an mp4v video of {size[0]}x{size[1]} at "
                f"{fps:g} fps to {shown}; check --size and --fps"
            )

    def write(self, frame: np.ndarray) -> None:
        self.writer.write(frame)

    def close(self) -> None:
        self.writer.release()


def require_codec(codec: str) -> Any:
    """Check that ``codec`` can be written; returns the PyAV module for ``"h264"``.

    Raises
    ------
    ConfigError
        For ``"h264"`` without PyAV installed.
    """
    if codec != "h264":
        return None
    try:
        import av
    except ImportError:
        raise ConfigError(
            "--codec h264 (the default) needs PyAV, a dependency of physherd: "
            "pip install av (or use --codec mp4v)"
        ) from None
    return av


class _AvWriter:
    def __init__(self, path: str, fps: float, size: tuple[int, int], crf: int) -> None:
        from fractions import Fraction

        av = require_codec("h264")
        self.av = av
        # the index up front, so that browsers start playing before the download ends
        self.container = av.open(path, mode="w", options={"movflags": "faststart"})
        rate = Fraction(fps).limit_denominator(1001)
        self.stream = self.container.add_stream("libx264", rate=rate)
        self.stream.width, self.stream.height = size
        self.stream.pix_fmt = "yuv420p"
        self.stream.options = {"crf": str(crf), "preset": "veryfast"}

    def write(self, frame: np.ndarray) -> None:
        vf = self.av.VideoFrame.from_ndarray(frame, format="bgr24")
        for packet in self.stream.encode(vf):
            self.container.mux(packet)

    def close(self) -> None:
        for packet in self.stream.encode():
            self.container.mux(packet)
        self.container.close()


class _EncoderThread:
    """Runs an encoder in a worker thread, so encoding overlaps drawing and simulating.

    OpenCV and PyAV release the GIL while they encode.  Frames are copied into
    a few preallocated buffers (the caller may reuse its own at once); an
    encoder error is raised at the next write or at close.
    """

    def __init__(self, writer: Any, shape: tuple[int, int, int], depth: int = 4) -> None:
        self.writer = writer
        self._free: queue.Queue[np.ndarray] = queue.Queue()
        for _ in range(depth):
            self._free.put(np.empty(shape, np.uint8))
        self._work: queue.Queue[np.ndarray | None] = queue.Queue()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="physherd-video", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            buf = self._work.get()
            if buf is None:
                return
            if self._error is None:
                try:
                    self.writer.write(buf)
                except BaseException as exc:  # noqa: BLE001 - re-raised in the caller's thread
                    self._error = exc
            self._free.put(buf)

    def write(self, frame: np.ndarray) -> None:
        self._raise()
        buf = self._free.get()
        np.copyto(buf, frame)
        self._work.put(buf)

    def close(self) -> None:
        if self._thread.is_alive():
            self._work.put(None)
            self._thread.join()
        self._raise()
        self.writer.close()

    def _raise(self) -> None:
        if self._error is not None:
            raise self._error


class VideoFile:
    """An MP4 video being written, moved into place when closed.

    Frames are encoded in a worker thread.

    Parameters
    ----------
    path : path
        Destination, ending in ``.mp4``.
    fps : float
        Frames per second.
    size : (int, int)
        Frame width and height [pixels].
    codec : {"h264", "mp4v"}
        Encoder: libx264 through PyAV (plays in browsers), or OpenCV's MPEG-4 Part 2.
    crf : int
        H.264 quality (lower is better and bigger; 23 is x264's default).

    Raises
    ------
    ConfigError
        If the folder is missing or unwritable, or PyAV is missing for h264.
    """

    def __init__(
        self,
        path: str | Path,
        fps: float,
        size: tuple[int, int],
        codec: str = "h264",
        crf: int = 23,
    ) -> None:
        self.path = check_video_path(path)
        self.frames = 0
        if self.path.is_dir():
            raise ConfigError(f"video path {self.path} is a folder")
        try:
            fd, tmp = tempfile.mkstemp(
                prefix=f".{self.path.stem}.",
                suffix=".partial.mp4",
                dir=self.path.parent if str(self.path.parent) else ".",
            )
            os.close(fd)
        except OSError as exc:
            raise ConfigError(f"cannot write video {self.path}: {exc.strerror or exc}") from None
        self._tmp: str | None = tmp
        try:
            encoder = (
                _AvWriter(tmp, fps, size, crf) if codec == "h264" else _CvWriter(tmp, fps, size, self.path)
            )
            self._writer = _EncoderThread(encoder, (size[1], size[0], 3))
        except BaseException:
            self._discard()
            raise

    def write(self, frame: np.ndarray) -> None:
        """Encode one BGR ``uint8`` frame."""
        self._writer.write(frame)
        self.frames += 1

    def close(self) -> None:
        """Finish encoding and move the file into place."""
        if self._tmp is None:
            return
        try:
            self._writer.close()
            os.chmod(self._tmp, 0o644)
            os.replace(self._tmp, self.path)
            self._tmp = None
        except OSError as exc:
            raise ConfigError(f"cannot write video {self.path}: {exc.strerror or exc}") from None
        finally:
            self._discard()

    def abort(self) -> None:
        """Stop without a video: the temporary file is removed."""
        try:
            self._writer.close()
        except Exception:  # noqa: BLE001 - the file is being thrown away
            pass
        self._discard()

    def _discard(self) -> None:
        if self._tmp is not None:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None


def open_video(path: str | Path, settings: VideoSettings) -> VideoFile:
    """A :class:`VideoFile` with the frame rate, size and codec of ``settings`` (VideoSettings)."""
    return VideoFile(path, settings.fps, settings.size, settings.codec)
