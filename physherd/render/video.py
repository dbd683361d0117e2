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
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Protocol

import cv2
import numpy as np

from ..errors import ConfigError
from .settings import VideoSettings, check_video_path

__all__ = [
    "FrameSink",
    "FrameList",
    "VideoFile",
    "open_video",
    "require_codec",
    "to_i420",
    "SegmentSpec",
    "Packet",
    "encode_segment",
]

#: One encoded H.264 packet: its bytes, presentation and decoding times [frames], whether it is a keyframe.
Packet = tuple[bytes, int, int, bool]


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

    def prepare(self, frame: np.ndarray) -> np.ndarray:
        return frame

    def encode(self, frame: np.ndarray) -> None:
        self.writer.write(frame)

    def close(self) -> None:
        self.writer.release()


def to_i420(frame: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """A BGR ``uint8`` frame as the H.264 encoder takes it: planar YUV 4:2:0, shape (3h/2, w).

    ITU-R BT.601 in limited range (white is Y = 235, greys have
    Cb = Cr = 128).  The luma, ``Y = 16 + (65.481 R + 128.553 G + 24.966 B) / 255``,
    is OpenCV's; each chroma sample is that of the mean colour of its 2x2
    block (so thin coloured lines keep their colour):
    ``Cb = 128 + (224 / 255) 0.564 (B - Y')``, ``Cr = 128 + (224 / 255) 0.713 (R - Y')``
    with ``Y' = 0.299 R + 0.587 G + 0.114 B`` (OpenCV's full-range YCrCb, scaled).

    Parameters
    ----------
    frame : ndarray of uint8, shape (h, w, 3)
        The BGR frame (h and w even).
    out : ndarray of uint8, shape (3h/2, w), optional
        C-contiguous; receives the planes (no new picture is made).
    """
    h, w = frame.shape[:2]
    out = cv2.cvtColor(frame, cv2.COLOR_BGR2YUV_I420, dst=out)
    flat, n = out.reshape(-1), h * w
    shape = (h // 2, w // 2)
    _write_chroma(frame, flat[n : n + n // 4].reshape(shape), flat[n + n // 4 :].reshape(shape))
    return out


def _write_chroma(frame: np.ndarray, cb: np.ndarray, cr: np.ndarray) -> None:
    """:func:`to_i420`'s Cb (U) and Cr (V) planes of ``frame``, written into ``cb`` and ``cr``."""
    h, w = frame.shape[:2]
    mean = cv2.resize(frame, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
    full = cv2.cvtColor(mean, cv2.COLOR_BGR2YCrCb)
    ycc = cv2.convertScaleAbs(full, alpha=224.0 / 255.0, beta=128.0 * 31.0 / 255.0)
    np.copyto(cb, ycc[..., 2])
    np.copyto(cr, ycc[..., 1])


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


@dataclass(frozen=True)
class SegmentSpec:
    """How the segments of one H.264 video are encoded (:func:`encode_segment`).

    Parameters
    ----------
    fps : float
        Frames per second.
    size : (int, int)
        Frame width and height [pixels].
    crf : int
        libx264's quality.
    preset : str
        libx264's speed preset.
    """

    fps: float
    size: tuple[int, int]
    crf: int
    preset: str

    @property
    def rate(self) -> Fraction:
        """The frame rate as the container stores it."""
        return Fraction(self.fps).limit_denominator(1001)


def encode_segment(frames: Iterable[np.ndarray], start: int, spec: SegmentSpec) -> list[Packet]:
    """Encode consecutive frames as an H.264 segment that a :class:`VideoFile` can append.

    The segment starts with a keyframe carrying its own parameter sets, so
    segments encoded apart (in worker processes) join into one stream; libx264
    runs in one thread with ``stitchable`` headers.

    Parameters
    ----------
    frames : iterable of ndarray
        The BGR ``uint8`` frames, in order (each converted by :func:`to_i420` into
        the one picture buffer libx264 reads; a frame may be overwritten once
        the next one is asked for).
    start : int
        Index of the first frame in the video (its presentation time, in frames).
    spec : SegmentSpec
        The encoder's settings (those of the video).

    Returns
    -------
    list of Packet
        The packets in decoding order, times counted from the video's first frame.
    """
    av = require_codec("h264")
    cc = av.CodecContext.create("libx264", "w")
    cc.width, cc.height = spec.size
    cc.pix_fmt = "yuv420p"
    cc.time_base = 1 / spec.rate
    cc.framerate = spec.rate
    cc.options = {
        "crf": str(spec.crf),
        "preset": spec.preset,
        "threads": "1",
        "x264-params": "stitchable=1",
    }
    out: list[Packet] = []

    def keep(packets: Any) -> None:
        out.extend((bytes(p), int(p.pts) + start, int(p.dts) + start, bool(p.is_keyframe)) for p in packets)

    w, h = spec.size
    picture = np.empty((h * 3 // 2, w), np.uint8)  # one buffer: libx264 copies each picture in
    for i, frame in enumerate(frames):
        vf = av.VideoFrame.from_numpy_buffer(to_i420(frame, picture), format="yuv420p")
        vf.pts = i
        vf.time_base = cc.time_base
        keep(cc.encode(vf))
    keep(cc.encode(None))
    return out


class _AvWriter:
    """libx264 through PyAV: frames encoded here, or segments encoded elsewhere muxed as they are.

    The stream is made at the first frame or segment (an encoder's stream, or
    a stream of packets encoded by :func:`encode_segment`).
    """

    def __init__(self, path: str, spec: SegmentSpec) -> None:
        av = require_codec("h264")
        self.av = av
        self.spec = spec
        # the index up front, so that browsers start playing before the download ends
        self.container = av.open(path, mode="w", options={"movflags": "faststart"})
        self.stream: Any = None
        self.muxing = False

    def _encoder(self) -> Any:
        if self.stream is None:
            self.stream = self.container.add_stream("libx264", rate=self.spec.rate)
            self.stream.width, self.stream.height = self.spec.size
            self.stream.pix_fmt = "yuv420p"
            self.stream.options = {"crf": str(self.spec.crf), "preset": self.spec.preset}
        elif self.muxing:
            raise RuntimeError("a video takes frames or segments, not both")
        return self.stream

    def prepare(self, frame: np.ndarray) -> np.ndarray:
        return to_i420(frame)

    def encode(self, data: np.ndarray) -> None:
        stream = self._encoder()
        vf = self.av.VideoFrame.from_ndarray(data, format="yuv420p")
        for packet in stream.encode(vf):
            self.container.mux(packet)

    def mux_segment(self, packets: list[Packet]) -> None:
        if self.stream is None:
            w, h = self.spec.size
            self.stream = self.container.add_mux_stream("h264", rate=self.spec.rate, width=w, height=h)
            self.muxing = True
        elif not self.muxing:
            raise RuntimeError("a video takes frames or segments, not both")
        frame_time = 1 / self.spec.rate  # the packets' time unit (the muxer picks the stream's)
        for data, pts, dts, key in packets:
            p = self.av.Packet(data)
            p.pts, p.dts = pts, dts
            p.time_base = frame_time
            p.is_keyframe = key
            p.stream = self.stream
            self.container.mux(p)

    def close(self) -> None:
        if not self.muxing:
            for packet in self._encoder().encode():
                self.container.mux(packet)
        self.container.close()


class _EncoderThread:
    """Runs an encoder in a worker thread, so encoding overlaps drawing and simulating.

    OpenCV and PyAV release the GIL while they convert and encode.  Frames
    are copied (the caller may reuse its own buffer at once) into a queue of
    at most ``depth``; an encoder error is raised at the next write or at close.
    """

    def __init__(self, writer: Any, depth: int = 4) -> None:
        self.writer = writer
        self._work: queue.Queue[tuple[np.ndarray, bool] | None] = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        # started at the first frame: until then the process has no thread of ours (fork-safe)
        self._thread: threading.Thread | None = None

    def _run(self) -> None:
        while True:
            item = self._work.get()
            if item is None:
                return
            if self._error is None:
                data, prepared = item
                try:
                    self.writer.encode(data if prepared else self.writer.prepare(data))
                except BaseException as exc:  # noqa: BLE001 - re-raised in the caller's thread
                    self._error = exc

    def write(self, frame: np.ndarray, prepared: bool = False) -> None:
        self._raise()
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="physherd-video", daemon=True)
            self._thread.start()
        self._work.put((frame if prepared else frame.copy(), prepared))

    def mux(self, packets: list[Packet]) -> None:
        """Mux a segment's packets, in this thread (no frame may have been written)."""
        self._raise()
        if self._thread is not None:
            raise RuntimeError("a video takes frames or segments, not both")
        self.writer.mux_segment(packets)

    def close(self) -> None:
        if self._thread is not None and self._thread.is_alive():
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
    preset : str
        libx264's speed preset (:data:`~physherd.render.settings.PRESETS`).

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
        preset: str = "ultrafast",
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
        #: Applied to each frame before encoding (H.264: :func:`to_i420`); see :meth:`write_prepared`.
        self.prepare: Callable[[np.ndarray], np.ndarray] | None = to_i420 if codec == "h264" else None
        try:
            #: The settings of the segments :meth:`write_segment` takes (H.264 only).
            self.segments: SegmentSpec | None = (
                SegmentSpec(float(fps), tuple(size), crf, preset) if codec == "h264" else None  # type: ignore[arg-type]
            )
            encoder = (
                _AvWriter(tmp, self.segments)
                if self.segments is not None
                else _CvWriter(tmp, fps, size, self.path)
            )
            self._writer = _EncoderThread(encoder)
        except BaseException:
            self._discard()
            raise

    def write(self, frame: np.ndarray) -> None:
        """Encode one BGR ``uint8`` frame."""
        self._writer.write(frame)
        self.frames += 1

    def write_prepared(self, data: np.ndarray) -> None:
        """Encode one frame already passed through :attr:`prepare` (the array is kept, not copied)."""
        self._writer.write(data, prepared=True)
        self.frames += 1

    def write_segment(self, packets: list[Packet], frames: int) -> None:
        """Append ``frames`` frames encoded by :func:`encode_segment` with :attr:`segments`.

        A video takes either frames (:meth:`write`, :meth:`write_prepared`) or
        segments, in order, never both.

        Parameters
        ----------
        packets : list of Packet
            The segment's packets, times counted from the video's first frame.
        frames : int
            How many frames the segment holds.
        """
        self._writer.mux(packets)
        self.frames += frames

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
    return VideoFile(path, settings.fps, settings.size, settings.codec, preset=settings.preset)
