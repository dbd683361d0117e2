"""Turning a stream of instants into video frames, live or from a saved run.

:class:`VideoRenderer` is fed the instants of a run in order and writes frame
k from the instant nearest to ``t_k = k * speed / fps`` (the earlier one on a
tie), with the trails and metrics of every instant fed up to it.  Rendering
during a run (:class:`LiveVideo`, fed by ``Simulation.run``'s ``on_step``)
and rendering the saved run (:func:`render_run`) feed it the same instants
-- the ones the recorder keeps, every ``record_every``-th and the last --
with the same values, so they draw the same frames.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..observation import Command, Observation
from ..scenario import Scenario
from ..simulation import initial_state
from .frame import FrameDrawer
from .history import History
from .instant import Instant, SavedRun, instant_from_step
from .parallel import FramePool, SegmentPool
from .settings import TIME_SLACK, VideoSettings, frame_count
from .video import FrameList, FrameSink, open_video

__all__ = [
    "VideoRenderer",
    "LiveVideo",
    "render_run",
    "render_stills",
    "scenario_evader_models",
]


class VideoRenderer:
    """Draws the frames of a run from its instants, fed in time order.

    Parameters
    ----------
    scenario : Scenario
        The run.
    evader_models : ndarray of int, shape (m,)
        Model id of each evader.
    settings : VideoSettings
        Timing, size, trails, camera.
    sink : FrameSink
        Receives the frames (a video file, or a :class:`~physherd.render.video.FrameList`).
    workers : int
        Worker processes painting the frames (0: this process paints them).
    only : set of int, optional
        Paint and write only these frame indices (every frame is still planned).
    total : int, optional
        The frames the video will have, if known (it sizes the workers' last segments).

    Attributes
    ----------
    frames : int
        Frames written so far.
    history : History
        Trails and metrics of the instants fed so far.
    """

    def __init__(
        self,
        scenario: Scenario,
        evader_models: np.ndarray,
        settings: VideoSettings,
        sink: FrameSink,
        workers: int = 0,
        only: set[int] | None = None,
        total: int | None = None,
    ) -> None:
        self.settings = settings
        self.sink = sink
        self.drawer = FrameDrawer(scenario, evader_models, settings)
        self.history = History(scenario, settings.trail)
        self.frames = 0
        self.only = only
        self._last: Instant | None = None
        self._prepared = getattr(sink, "prepare", None) is not None
        spec = getattr(sink, "segments", None)
        self._pool: FramePool | None = None
        self._segments: SegmentPool | None = None
        if workers > 0 and spec is not None and only is None:
            self._segments = SegmentPool(self.drawer, workers, spec, total=total)
        elif workers > 0:
            self._pool = FramePool(self.drawer, workers, getattr(sink, "prepare", None))

    def feed(self, inst: Instant) -> None:
        """Take the next instant; writes the frames whose nearest instant was the previous one."""
        last = self._last
        if last is not None:
            while True:
                tk = self.settings.frame_time(self.frames)
                if tk - last.t > inst.t - tk:
                    break
                self._emit(last)
        self.history.add(inst)
        self._last = inst

    def close(self) -> None:
        """Write the frames up to the last instant and close the sink."""
        last = self._last
        if last is not None:
            while self.settings.frame_time(self.frames) <= last.t + TIME_SLACK:
                self._emit(last)
        if self._pool is not None:
            for out in self._pool.drain():
                self._write(out)
        if self._segments is not None:
            for packets, count in self._segments.drain():
                self.sink.write_segment(packets, count)  # type: ignore[attr-defined]
        self.sink.close()

    def abort(self) -> None:
        """Stop the worker processes, if any (frames in flight are dropped)."""
        if self._pool is not None:
            self._pool.close()
        if self._segments is not None:
            self._segments.close()

    def _emit(self, inst: Instant) -> None:
        k = self.frames
        self.frames += 1
        if self.only is not None and k not in self.only:
            self.drawer.plan(inst, self.history)  # the follow camera still moves
            return
        if self._segments is not None:
            for packets, count in self._segments.submit(self.drawer.plan(inst, self.history)):
                self.sink.write_segment(packets, count)  # type: ignore[attr-defined]
            return
        if self._pool is None:
            self.sink.write(self.drawer.draw(inst, self.history))
            return
        for out in self._pool.submit(self.drawer.plan(inst, self.history)):
            self._write(out)

    def _write(self, out: np.ndarray) -> None:
        if self._prepared:
            self.sink.write_prepared(out)  # type: ignore[attr-defined]
        else:
            self.sink.write(out)


def scenario_evader_models(scenario: Scenario) -> np.ndarray:
    """The evader models a run of ``scenario`` draws, without running it.

    Draws the run's initial state with :func:`~physherd.simulation.initial_state`,
    the same function (and so the same draw order) :meth:`Simulation.reset` uses.
    """
    _, _, herd = initial_state(scenario, np.random.default_rng(scenario.seed))
    return herd.model_ids.astype(np.intp)


def render_run(
    run: SavedRun,
    sink: FrameSink,
    settings: VideoSettings,
    workers: int = 0,
    only: set[int] | None = None,
) -> int:
    """Render a saved run into ``sink``; returns the number of frames.

    Parameters
    ----------
    run : SavedRun
        The run, from :func:`~physherd.render.instant.load_run`.
    sink : FrameSink
        A :class:`~physherd.render.video.VideoFile` (closed, or aborted on
        error, here) or any other sink.
    settings : VideoSettings
        Timing, size, trails, camera.
    workers : int
        Worker processes painting the frames (:mod:`physherd.render.parallel`;
        :func:`~physherd.render.parallel.default_workers` is one per CPU);
        0 (default) paints them in this process.  The frames are the same
        either way.  Workers are spawned: a script calling this with workers
        must guard its top level with ``if __name__ == "__main__":``.
    only : set of int, optional
        Paint and write only these frame indices (every frame is still planned).
    """
    renderer: VideoRenderer | None = None
    try:
        renderer = VideoRenderer(
            run.scenario,
            run.evader_models,
            settings,
            sink,
            workers=workers,
            only=only,
            total=frame_count(float(run.t[-1]), settings.speed, settings.fps),
        )
        for k in range(len(run)):
            renderer.feed(run.instant(k))
        renderer.close()
    except BaseException:
        if renderer is not None:
            renderer.abort()
        abort = getattr(sink, "abort", None)
        if abort is not None:
            abort()
        raise
    return renderer.frames


def render_stills(
    run: SavedRun, settings: VideoSettings, fractions: list[float]
) -> list[tuple[float, np.ndarray]]:
    """The video frames at fractions of a saved run's duration, as the video shows them.

    Every frame is planned in order (the follow camera and the trails depend
    on the frames before), only the wanted ones are painted, none is encoded;
    frame ``round(f (K - 1))`` of the ``K`` frames is kept for each fraction ``f``.

    Returns
    -------
    list of (float, ndarray)
        The simulated time [s] and BGR image of each still, in the order of ``fractions``.
    """
    if not fractions or any(not 0.0 <= f <= 1.0 for f in fractions):
        raise ConfigError(f"--at takes fractions of the run in [0, 1], got {fractions}")
    count = frame_count(float(run.t[-1]), settings.speed, settings.fps)
    wanted = [int(round(f * (count - 1))) for f in fractions]
    sink = FrameList()
    render_run(run, sink, settings, workers=0, only=set(wanted))
    frames = dict(zip(sorted(set(wanted)), sink.frames, strict=True))
    return [(settings.frame_time(k), frames[k]) for k in wanted]


class LiveVideo:
    """Renders a run while it is simulated, through ``Simulation.run``'s ``on_step``.

    Feeds the renderer the instants the recorder keeps (every
    ``record_every``-th and the last), stored as the recorder stores them, so
    the video equals the one :func:`render_run` makes of the saved run.  A
    failure to write the video (an unwritable path, a full disk) does not stop
    the run: it is kept in :attr:`error` and the run's results are saved as usual.

    Parameters
    ----------
    scenario : Scenario
        The run.
    path : path, optional
        Video file (``.mp4``); None to render into ``sink`` instead.
    settings : VideoSettings
        Timing, size, trails, camera, codec.
    record_every : int
        The recorder's sampling.
    float32 : bool
        Whether the recorder stores positions as float32.
    sink : FrameSink, optional
        Frames go here instead of a file when ``path`` is None.

    Attributes
    ----------
    error : str or None
        Why there is no video, if there is none.
    """

    def __init__(
        self,
        scenario: Scenario,
        path: str | Path | None,
        settings: VideoSettings,
        record_every: int = 1,
        float32: bool = False,
        sink: FrameSink | None = None,
    ) -> None:
        self.steps = scenario.steps
        self.record_every = max(1, int(record_every))
        self.dtype: Any = np.float32 if float32 else np.float64
        self.error: str | None = None
        self.path = path
        self.renderer: VideoRenderer | None = None
        out: Any = None
        try:
            out = open_video(path, settings) if path is not None else sink
            if out is None:
                raise ConfigError("LiveVideo needs a path or a sink")
            self.renderer = VideoRenderer(scenario, scenario_evader_models(scenario), settings, out)
        except BaseException as exc:  # a signal while starting too: no temporary video left
            if out is not None and out is not sink:
                out.abort()
            if not isinstance(exc, ConfigError):
                raise
            self.error = str(exc)

    def on_step(self, k: int, obs: Observation, cmd: Command) -> None:
        """The ``on_step`` hook: render instant ``k`` if the recorder keeps it."""
        if self.renderer is None or not (k % self.record_every == 0 or k == self.steps):
            return
        try:
            self.renderer.feed(instant_from_step(obs, cmd, self.dtype))
        except Exception as exc:  # noqa: BLE001 - a video failure must not stop the run
            self._fail(exc)

    def close(self) -> int:
        """Finish the video; returns its number of frames (0 if there is none)."""
        if self.renderer is None:
            return 0
        try:
            self.renderer.close()
        except Exception as exc:  # noqa: BLE001
            self._fail(exc)
            return 0
        return self.renderer.frames

    def abort(self) -> None:
        """Stop rendering and throw the partial video away."""
        if self.renderer is not None:
            abort = getattr(self.renderer.sink, "abort", None)
            if abort is not None:
                abort()
            self.renderer = None

    def _fail(self, exc: BaseException) -> None:
        self.error = str(exc) if isinstance(exc, ConfigError) else f"video {self.path}: {exc}"
        self.abort()
