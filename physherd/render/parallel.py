"""Painting video frames in worker processes, written in order.

Frames are planned in order in the calling process
(:meth:`~physherd.render.frame.FrameDrawer.plan`: the follow camera, the
trails and the metrics depend on the frames before) and painted by copies of
the same :class:`~physherd.render.frame.FrameDrawer` in worker processes
(:meth:`~physherd.render.frame.FrameDrawer.paint`), so a frame painted in a
worker is the frame painted in the calling process, pixel for pixel.  A sink
with a ``prepare`` function (the H.264 writer's conversion to YUV 4:2:0) has
it applied in the workers too, and gets the results by ``write_prepared``.
An H.264 video (a sink with ``write_segment``) is painted and encoded in
the workers in segments of consecutive frames (:class:`SegmentPool`): each
worker converts its frames into the one picture buffer libx264 reads, encodes them with libx264 in one thread
(:func:`~physherd.render.video.encode_segment`) and hands back packets, which
the calling process muxes into one stream in order; no frame crosses between
processes.
Workers are spawned (a forked child would miss the threads of OpenCV's pool
that its parent had started, and wait for them for ever); at most ``2 * workers + 2`` frames are in flight.
"""

from __future__ import annotations

import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any

import numpy as np

from .frame import FrameDrawer, FrameState
from .video import Packet, SegmentSpec, encode_segment

#: Frames per H.264 segment (each starts with a keyframe: 4 s of video at 25 fps).
SEGMENT_FRAMES = 100
#: The fewest frames in a segment, but for a video's last.
MIN_SEGMENT_FRAMES = 10

__all__ = ["FramePool", "SegmentPool", "SEGMENT_FRAMES", "default_workers"]

#: The drawer (and sink conversion) of this worker process, set by :func:`_start`.
_WORKER: dict[str, Any] = {}


def default_workers() -> int:
    """Worker processes to paint frames with: the CPUs this process may use, at most 4; 0 for one."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cpus = os.cpu_count() or 1
    return 0 if cpus < 2 else min(cpus, 4)


def _start(drawer: FrameDrawer, prepare: Callable[[np.ndarray], np.ndarray] | None) -> None:
    import cv2

    cv2.setNumThreads(1)  # the workers are the parallelism
    _WORKER["drawer"] = drawer
    _WORKER["prepare"] = prepare


def _paint(state: FrameState) -> np.ndarray:
    frame = _WORKER["drawer"].paint(state)
    prepare = _WORKER["prepare"]
    return frame.copy() if prepare is None else prepare(frame)


def _spawned(
    workers: int, initializer: Callable[..., None], initargs: tuple[Any, ...]
) -> ProcessPoolExecutor:
    """A pool of spawned workers, all started now (an executor starts one per task submitted
    while none is idle), so that they import and unpickle while the first frames are planned."""
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=initializer,
        initargs=initargs,
    )
    for _ in range(workers):
        pool.submit(int)
    return pool


def _start_segments(drawer: FrameDrawer, spec: SegmentSpec) -> None:
    _start(drawer, None)
    _WORKER["spec"] = spec


def _paint_segment(states: list[FrameState], start: int) -> list[Packet]:
    drawer = _WORKER["drawer"]
    return encode_segment((drawer.paint(s) for s in states), start, _WORKER["spec"])


class SegmentPool:
    """Worker processes painting and encoding segments of planned frames, handed back in order.

    Parameters
    ----------
    drawer : FrameDrawer
        The drawer whose copies paint (pickled into each worker once).
    workers : int
        Number of worker processes (>= 1).
    spec : SegmentSpec
        The video's encoder settings (``VideoFile.segments``).
    frames : int, optional
        Frames per segment (default :data:`SEGMENT_FRAMES`).
    total : int, optional
        The frames the video will have, if known: the segments then shrink
        towards the end (:meth:`segment_size`), so that the workers finish
        together rather than one encoding a whole last segment alone.
    """

    def __init__(
        self,
        drawer: FrameDrawer,
        workers: int,
        spec: SegmentSpec,
        frames: int | None = None,
        total: int | None = None,
    ) -> None:
        self.frames = SEGMENT_FRAMES if frames is None else frames
        self.total = total
        self.workers = workers
        self.depth = workers + 1
        self._states: list[FrameState] = []
        self._start = 0
        self._pending: deque[tuple[int, Future[list[Packet]]]] = deque()
        self._pool = _spawned(workers, _start_segments, (drawer, spec))

    def submit(self, state: FrameState) -> Iterator[tuple[list[Packet], int]]:
        """Queue a planned frame; yields ``(packets, frames)`` of the segments done once the queue is full.

        Parameters
        ----------
        state : FrameState
            The next frame, planned (:meth:`~physherd.render.frame.FrameDrawer.plan`).
        """
        self._states.append(state)
        if len(self._states) >= self.segment_size():
            self._flush()
        while len(self._pending) > self.depth:
            yield self._result()

    def segment_size(self) -> int:
        """Frames in the segment being gathered: ``frames``, or, with ``total`` known, the
        frames left shared among twice as many segments as workers, if that is fewer
        (at least :data:`MIN_SEGMENT_FRAMES`)."""
        if self.total is None:
            return self.frames
        left = self.total - self._start
        return min(self.frames, max(MIN_SEGMENT_FRAMES, -(-left // (2 * self.workers))))

    def drain(self) -> Iterator[tuple[list[Packet], int]]:
        """Yields the segments still to come, in order, then stops the workers."""
        self._flush()
        while self._pending:
            yield self._result()
        self.close()

    def close(self) -> None:
        """Stop the workers (segments still in flight are dropped)."""
        for _, f in self._pending:
            f.cancel()
        self._pending.clear()
        self._pool.shutdown(wait=True, cancel_futures=True)

    def _flush(self) -> None:
        if self._states:
            states, self._states = self._states, []
            self._pending.append((len(states), self._pool.submit(_paint_segment, states, self._start)))
            self._start += len(states)

    def _result(self) -> tuple[list[Packet], int]:
        count, future = self._pending.popleft()
        return future.result(), count


class FramePool:
    """Worker processes painting planned frames, handed back in the order they were planned.

    Parameters
    ----------
    drawer : FrameDrawer
        The drawer whose copies paint (it is pickled into each worker once).
    workers : int
        Number of worker processes (>= 1).
    prepare : callable, optional
        Applied to each painted frame in the worker (the sink's ``prepare``).
    """

    def __init__(
        self,
        drawer: FrameDrawer,
        workers: int,
        prepare: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        self.depth = 2 * workers + 2
        self._pending: deque[Future[np.ndarray]] = deque()
        self._pool = _spawned(workers, _start, (drawer, prepare))

    def submit(self, state: FrameState) -> Iterator[np.ndarray]:
        """Queue a planned frame; yields the frames that are done, once the queue is full, in order."""
        self._pending.append(self._pool.submit(_paint, state))
        while len(self._pending) > self.depth:
            yield self._pending.popleft().result()

    def drain(self) -> Iterator[np.ndarray]:
        """Yields the frames still in flight, in order, then stops the workers."""
        while self._pending:
            yield self._pending.popleft().result()
        self.close()

    def close(self) -> None:
        """Stop the workers (frames still in flight are dropped)."""
        for f in self._pending:
            f.cancel()
        self._pending.clear()
        self._pool.shutdown(wait=True, cancel_futures=True)
