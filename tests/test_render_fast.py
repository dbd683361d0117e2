"""The fast video path: frames painted in worker processes, stills, the encoder's input."""

import argparse
import math

import cv2
import numpy as np
import pytest

from physherd.cli import main
from physherd.commands.render import add_video_arguments
from physherd.errors import ConfigError
from physherd.render import FrameList, VideoSettings, frame_count, load_run, render_run
from physherd.render.renderer import render_stills
from physherd.render.settings import PRESETS
from physherd.render.video import to_i420
from physherd.runner import run_to_folder
from physherd.scenario import Scenario


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    out = tmp_path_factory.mktemp("fast")
    s = Scenario().replace(
        {"herd.count": 20, "herders.count": 3, "seed": 2, "duration": 6.0, "herd.model": "mix"}
    )
    run_to_folder(s, out)
    return load_run(out)


class PreparedList:
    """A sink that, like the H.264 writer, takes frames converted by ``prepare``."""

    prepare = staticmethod(to_i420)

    def __init__(self) -> None:
        self.frames: list[np.ndarray] = []

    def write(self, frame: np.ndarray) -> None:
        raise AssertionError("frames must come prepared")

    def write_prepared(self, data: np.ndarray) -> None:
        self.frames.append(data)

    def close(self) -> None:
        pass


@pytest.mark.parametrize("camera", ["follow", "fit"])
def test_worker_processes_paint_the_same_frames(saved, camera):
    settings = VideoSettings(speed=1.0, fps=10.0, size=(480, 270), trail=2.0, camera=camera)
    reference, fast, prepared = FrameList(), FrameList(), PreparedList()
    n = render_run(saved, reference, settings, workers=0)
    assert n == frame_count(6.0, 1.0, 10.0) == len(reference.frames)
    assert render_run(saved, fast, settings, workers=2) == n
    assert all(np.array_equal(a, b) for a, b in zip(reference.frames, fast.frames, strict=True))
    assert render_run(saved, prepared, settings, workers=2) == n
    for a, b in zip(reference.frames, prepared.frames, strict=True):
        assert np.array_equal(to_i420(a), b)
    assert not np.array_equal(reference.frames[0], reference.frames[-1])  # the scene moves


def test_a_pickled_drawer_is_small_and_paints_the_same_frames(saved):
    """A worker's copy of the drawer carries no pixels (the spawning process need not wait for
    the worker to read them through its pipe, 64 KiB) and makes its buffers and panels again."""
    import pickle

    from physherd.render.renderer import VideoRenderer

    settings = VideoSettings(speed=1.0, fps=10.0, size=(1280, 720), trail=2.0)
    reference = FrameList()
    render_run(saved, reference, settings, workers=0)
    renderer = VideoRenderer(saved.scenario, saved.evader_models, settings, FrameList())
    data = pickle.dumps(renderer.drawer)
    assert len(data) < 64 * 1024
    renderer.drawer.paint = pickle.loads(data).paint  # planned here, painted by the copy
    for i in range(len(saved)):
        renderer.feed(saved.instant(i))
    renderer.close()
    assert len(renderer.sink.frames) == len(reference.frames) > 10
    for got, want in zip(renderer.sink.frames, reference.frames, strict=True):
        assert np.array_equal(got, want)


def test_stills_are_the_video_frames(saved):
    settings = VideoSettings(speed=1.0, fps=10.0, size=(480, 270), trail=2.0)
    video = FrameList()
    count = render_run(saved, video, settings, workers=0)
    stills = render_stills(saved, settings, [0.9, 0.1, 0.5, 0.1])
    for f, (t, img) in zip([0.9, 0.1, 0.5, 0.1], stills, strict=True):
        k = int(round(f * (count - 1)))
        assert t == settings.frame_time(k)
        assert np.array_equal(img, video.frames[k])


def _bt601(bgr):
    """Limited-range BT.601 (Y, Cb, Cr) of one BGR colour, from the standard's equations."""
    b, g, r = (c / 255.0 for c in bgr)
    y = 16 + 65.481 * r + 128.553 * g + 24.966 * b
    cb = 128 - 37.797 * r - 74.203 * g + 112.0 * b
    cr = 128 + 112.0 * r - 93.786 * g - 18.214 * b
    return np.array([y, cb, cr])


@pytest.mark.parametrize("h, w", [(180, 320), (270, 480)])
@pytest.mark.parametrize("bgr", [(255, 255, 255), (255, 0, 0), (40, 39, 214), (30, 160, 44)])
def test_i420_of_a_flat_colour(h, w, bgr):
    frame = np.empty((h, w, 3), np.uint8)
    frame[:] = bgr
    out = to_i420(frame)
    assert out.shape == (h * 3 // 2, w) and out.dtype == np.uint8
    flat, n = out.reshape(-1), h * w
    got = np.array([flat[:n].mean(), flat[n : n + n // 4].mean(), flat[n + n // 4 :].mean()])
    assert np.all(flat[:n] == flat[0]) and np.all(flat[n : n + n // 4] == flat[n])
    assert np.abs(got - _bt601(bgr)).max() <= 1.0


def test_i420_keeps_the_colour_of_a_thin_line():
    # a one-pixel red line on white, on an odd row: a chroma sample taken from one pixel of
    # each 2x2 block would miss it; the block's mean colour keeps it
    frame = np.full((180, 320, 3), 255, np.uint8)
    frame[51, :] = (40, 39, 214)
    out = to_i420(frame)
    n = 180 * 320
    cr = out.reshape(-1)[n + n // 4 :].reshape(90, 160)
    expect = 0.5 * _bt601((40, 39, 214))[2] + 0.5 * 128  # two of each block's four pixels are red
    assert abs(float(cr[25].mean()) - expect) <= 1.0
    assert np.all(cr[24] == 128) and np.all(cr[26] == 128)
    back = cv2.cvtColor(out, cv2.COLOR_YUV2BGR_I420)
    assert back[51, 100, 2] > back[51, 100, 0] + 30  # still red after the round trip


@pytest.mark.parametrize("w, h", [(320, 180), (854, 480)])
def test_encoder_pictures_are_to_i420(w, h):
    # a segment's frames are converted into one reused buffer; its packets are those of
    # to_i420's pictures handed to libx264 as fresh frames, one by one (854 px: odd chroma width)
    from fractions import Fraction

    av = pytest.importorskip("av")
    from physherd.render.video import SegmentSpec, encode_segment

    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 256, (h, w, 3), dtype=np.uint8) for _ in range(4)]
    for f in frames:
        f[h // 3, :] = (40, 39, 214)
    spec = SegmentSpec(25.0, (w, h), 23, "ultrafast")
    got = encode_segment(iter(frames), 0, spec)
    cc = av.CodecContext.create("libx264", "w")
    cc.width, cc.height, cc.pix_fmt = w, h, "yuv420p"
    cc.time_base, cc.framerate = Fraction(1, 25), Fraction(25)
    cc.options = {"crf": "23", "preset": "ultrafast", "threads": "1", "x264-params": "stitchable=1"}
    want = []
    for i, f in enumerate(frames):
        vf = av.VideoFrame.from_ndarray(to_i420(f), format="yuv420p")
        vf.pts, vf.time_base = i, cc.time_base
        want += [bytes(p) for p in cc.encode(vf)]
    want += [bytes(p) for p in cc.encode(None)]
    assert [p[0] for p in got] == want and len(want) == 4


def test_presets_are_checked():
    with pytest.raises(ConfigError, match="--preset"):
        VideoSettings(preset="placebo")
    p = argparse.ArgumentParser()
    add_video_arguments(p)
    (action,) = [a for a in p._actions if a.dest == "preset"]
    assert tuple(action.choices) == PRESETS and action.default == VideoSettings().preset


@pytest.mark.parametrize("value", ["-1", "65"])
def test_bad_worker_count(saved, tmp_path, capsys, value):
    code = main(["render", str(tmp_path), "--video", str(tmp_path / "v.mp4"), "--workers", value])
    assert code == 2
    assert "--workers must be 0 to 64" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.mp4"))


def _decoded(path):
    import av

    with av.open(str(path)) as c:
        stream = c.streams.video[0]
        seconds = float(stream.duration * stream.time_base)
        rate = float(stream.average_rate)
        keys = []
        frames = []
        for packet in c.demux(video=0):
            if packet.size:
                keys.append((round(float(packet.pts * stream.time_base) * rate), bool(packet.is_keyframe)))
            frames += [f.to_ndarray(format="yuv420p") for f in packet.decode()]
    return frames, sorted(keys), seconds, rate


@pytest.mark.parametrize("preset", ["ultrafast", "veryfast"])  # veryfast has B-frames: dts before pts
def test_segments_encoded_in_workers_make_one_video(saved, tmp_path, monkeypatch, preset):
    from physherd.render import parallel
    from physherd.render.video import VideoFile

    monkeypatch.setattr(parallel, "SEGMENT_FRAMES", 16)
    settings = VideoSettings(speed=1.0, fps=10.0, size=(480, 270), trail=2.0, preset=preset)
    reference = FrameList()
    n = render_run(saved, reference, settings, workers=0)
    path = tmp_path / "v.mp4"
    video = VideoFile(path, settings.fps, settings.size, preset=preset)
    assert render_run(saved, video, settings, workers=2) == n == video.frames
    frames, keys, seconds, rate = _decoded(path)
    assert len(frames) == n
    assert seconds == pytest.approx(n / settings.fps) and rate == pytest.approx(settings.fps)
    # every segment starts with a keyframe, in order; with the video's length known, the
    # segments shrink towards its end to a quarter (two per worker) of the frames left, >= 10
    starts, start = [], 0
    while start < n:
        starts.append(start)
        start += min(16, max(10, math.ceil((n - start) / 4)))
    assert min(np.diff(starts)) < 16  # the test covers shrunk segments
    assert [pts for pts, key in keys if key] == starts
    assert [pts for pts, _ in keys] == list(range(n))
    for ref, got in zip(reference.frames, frames, strict=True):
        diff = np.abs(to_i420(ref).astype(int) - got.astype(int))
        assert diff.mean() < 1.5  # lossy, but the frame drawn (crf 23)
    # and the frames are in order: each is nearest to its own drawing
    k = n // 2
    same = np.abs(to_i420(reference.frames[k]).astype(int) - frames[k].astype(int)).mean()
    other = np.abs(to_i420(reference.frames[0]).astype(int) - frames[k].astype(int)).mean()
    assert same < other


def test_a_video_takes_frames_or_segments_not_both(tmp_path):
    from physherd.render.video import VideoFile, encode_segment

    video = VideoFile(tmp_path / "v.mp4", 10.0, (320, 180))
    frame = np.zeros((180, 320, 3), np.uint8)
    video.write(frame)
    with pytest.raises(RuntimeError, match="frames or segments"):
        video.write_segment(encode_segment([frame], 1, video.segments), 1)
    video.abort()


def test_history_summary_is_the_metrics_accumulators(saved):
    """The overlay's numbers, computed when a frame asks, are those the run's accumulator gives."""
    from physherd.metrics import MetricsAccumulator
    from physherd.render.history import History

    s = saved.scenario.replace({"metrics.window": [0.2, 0.7]})  # in, then out of it
    history, acc = History(s, 2.0), MetricsAccumulator(s.metrics, s.metrics_window)
    none = np.zeros((0, 2))
    seen = 0
    for k in range(len(saved)):
        inst = saved.instant(k)
        history.add(inst)
        acc.update(inst.t, inst.evaders, inst.reference, none, none)
        got, r = history.summary(), acc.result()
        for key, want in [
            ("L_mu", r["L_mu"]),
            ("L_mu_paper", r["L_mu_paper"]),
            ("escaped", r["escaped"]),
            ("chi", r["chi_final"]),
            ("error", float(np.linalg.norm(inst.evaders.mean(axis=0) - inst.reference))),
        ]:
            assert got[key] == want or (np.isnan(got[key]) and np.isnan(want)), (k, key)
        seen += r["window_samples"] > 0
    assert 0 < seen < len(saved)  # before the window, then in it


def test_a_painting_worker_imports_only_the_drawing_code(saved, tmp_path):
    """Unpickling the drawer and a planned frame, and painting it, load no model, controller or world."""
    import pickle
    import subprocess
    import sys

    from physherd.render.frame import FrameDrawer
    from physherd.render.history import History

    settings = VideoSettings(speed=1.0, fps=10.0, size=(480, 270), trail=2.0)
    drawer, history = FrameDrawer(saved.scenario, saved.evader_models, settings), History(saved.scenario, 2.0)
    for k in range(len(saved) // 2):
        history.add(saved.instant(k))
    state = drawer.plan(saved.instant(k), history)
    path = tmp_path / "job.pickle"
    path.write_bytes(pickle.dumps((drawer, state)))
    heavy = ["scipy", "physherd.scenario", "physherd.registry", "controllers.assignment", "pymunk"]
    code = (
        "import pickle, sys\n"
        "import numpy as np\n"
        "import physherd.render.parallel\n"
        f"drawer, state = pickle.loads(open({str(path)!r}, 'rb').read())\n"
        f"np.save({str(tmp_path / 'frame.npy')!r}, drawer.paint(state))\n"
        f"print(' '.join(m for m in {heavy!r} if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    assert np.array_equal(np.load(tmp_path / "frame.npy"), drawer.paint(state))
    assert drawer.panel_lines()[0].startswith(saved.scenario.herd.model)


#: md5 of all the frames of ``saved`` per camera and size, as painted at a7fdaf5 (before the
#: drawing was made cheaper): a regression test, pinned to the OpenCV build that made them.
_A7FDAF5_FRAMES = {
    ("follow", (480, 270)): "e19e520ef325b7a7389613062a491985",
    ("follow", (1280, 720)): "8a9121861bcee2893dfcd28f9cef126b",
    ("fit", (480, 270)): "a0ab8381e5744079940a8d66d31e8b06",
    ("fit", (1280, 720)): "1f20ba675c6e901df23241d740cca2a5",
}


@pytest.mark.skipif(cv2.__version__ != "5.1.0", reason="hashes of OpenCV 5.1.0's drawing")
@pytest.mark.parametrize("camera, size", sorted(_A7FDAF5_FRAMES))
def test_frames_are_those_painted_before_the_faster_drawing(saved, camera, size):
    import hashlib

    settings = VideoSettings(speed=1.0, fps=10.0, size=size, trail=2.0, camera=camera)
    sink = FrameList()
    assert render_run(saved, sink, settings, workers=0) == 61
    digest = hashlib.md5()
    for frame in sink.frames:
        digest.update(frame.tobytes())
    assert digest.hexdigest() == _A7FDAF5_FRAMES[camera, size]


@pytest.mark.parametrize("scale", [0.7, 3.3, 41.0])
def test_the_grid_is_opencvs_lines(saved, scale):
    # the grid is written as array rows and columns: the pixels of cv2.line's one-pixel lines
    from physherd.render import style
    from physherd.render.camera import Camera
    from physherd.render.frame import FrameDrawer, nice_length

    drawer = FrameDrawer(saved.scenario, saved.evader_models, VideoSettings(size=(854, 480)))
    x0, y0, vw, vh = drawer.viewport
    cam = Camera((3.25, -7.1), scale, drawer.viewport)
    img = np.zeros((480, 854, 3), np.uint8)
    drawer._draw_grid(cam, img)
    ref = np.empty_like(img)
    ref[:] = style.bgr(style.BACKGROUND)
    lo, hi = cam.to_world(np.array([x0, y0 + vh])), cam.to_world(np.array([x0 + vw, y0]))
    spacing = nice_length(80.0 * drawer.ui / scale)
    xs = np.arange(np.ceil(lo[0] / spacing), np.floor(hi[0] / spacing) + 1) * spacing
    ys = np.arange(np.ceil(lo[1] / spacing), np.floor(hi[1] / spacing) + 1) * spacing
    grid = style.bgr(style.GRID)
    for px in np.rint(cam.to_pixel(np.column_stack([xs, 0 * xs]))[:, 0]).astype(int).tolist():
        cv2.line(ref, (px, y0), (px, y0 + vh - 1), grid, 1)
    for py in np.rint(cam.to_pixel(np.column_stack([0 * ys, ys]))[:, 1]).astype(int).tolist():
        cv2.line(ref, (x0, py), (x0 + vw - 1, py), grid, 1)
    assert len(xs) > 2 and len(ys) > 2
    assert np.array_equal(img[:, :vw], ref[:, :vw])
