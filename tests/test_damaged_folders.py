"""Run folders and paths are not trusted: metrics.json's schema, report's video, path lengths, start-up signals."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from physherd.errors import ConfigError
from physherd.io import NAME_MAX, PATH_MAX, atomic_write, check_path
from physherd.report import _video_file
from physherd.saved_metrics import SCHEMA, check_metrics

GOOD = {
    "L_mu": 0.5,
    "L_sigma": None,
    "success": None,
    "escaped": 0,
    "window": [0.16, 0.4],
    "chi_final": 1,
    "goal_time": None,
    "complete": False,
    "chi_t": [0.0, 1.0],
    "backend": "kinematic",
    "physics_max_penetration": "not in the schema: left alone",
}


def test_a_valid_metrics_file_passes_and_absent_keys_are_not_required():
    assert check_metrics(dict(GOOD), "m.json", duration=0.4) == GOOD
    assert check_metrics({}, "m.json") == {}
    assert {"L_mu", "window", "success", "chi_final", "steps"} <= set(SCHEMA)


@pytest.mark.parametrize(
    ("key", "value", "why"),
    [
        ("L_mu", "big", "L_mu must be a finite number, got 'big'"),
        ("L_mu", True, "L_mu must be a finite number, got True"),
        ("L_sigma", -1.0, "L_sigma must be >= 0, got -1.0"),
        ("escaped", 1.5, "escaped must be a whole number >= 0"),
        ("escaped", -1, "escaped must be a whole number >= 0"),
        ("success", "blue", "success must be green, yellow, red or null"),
        ("chi_final", 1.01, "chi_final must be a number in [0, 1] or null"),
        ("complete", 1, "complete must be true or false"),
        ("chi_t", [0.0, "x"], "chi_t must be a list of finite numbers"),
        ("backend", 3, "backend must be a string"),
        ("window", [0.3, 0.1], "window must satisfy 0 <= start < end <= the run's duration 0.4 s"),
        ("window", [-0.1, 0.2], "window must satisfy 0 <= start"),
        ("window", [0.1, 0.5], "window must satisfy 0 <= start < end <= the run's duration 0.4 s"),
        ("window", [1e308, -1e308], "window must satisfy"),
        ("window", [0.1], "window must be two finite times"),
    ],
)
def test_a_wrong_value_is_one_line_naming_the_key(key, value, why):
    with pytest.raises(ConfigError) as info:
        check_metrics({**GOOD, key: value}, "run/metrics.json", duration=0.4)
    assert str(info.value).startswith(f"run/metrics.json: {why}")
    assert "\n" not in str(info.value)


def test_path_lengths_at_and_beyond_the_limits():
    assert check_path("a" * NAME_MAX) == Path("a" * NAME_MAX)
    with pytest.raises(ConfigError, match="256 bytes long, more than a file name may have \\(255\\)"):
        check_path("a" * (NAME_MAX + 1), "--out")
    with pytest.raises(ConfigError, match="256 bytes long"):
        check_path("é" * 128)  # 2 bytes each in UTF-8: the limit is in bytes
    ok = "/".join(["d" * 100] * 41)[: PATH_MAX - 1]
    assert len(ok) == PATH_MAX - 1 and check_path(ok)
    with pytest.raises(
        ConfigError, match=f"{PATH_MAX} bytes long, more than a path may have \\({PATH_MAX - 1}\\)"
    ):
        check_path(ok + "d")


def test_a_file_with_the_longest_name_is_written_atomically(tmp_path):
    target = tmp_path / ("n" * NAME_MAX)  # its temporary file's name is cut to fit
    atomic_write(target, lambda fh: fh.write(b"x"))
    assert target.read_bytes() == b"x" and os.listdir(tmp_path) == [target.name]


def test_only_a_regular_mp4_file_is_a_video(tmp_path):
    good = tmp_path / "v.mp4"
    good.write_bytes(b"\x00\x00\x00\x18ftypisom\x00\x00\x02\x00")
    assert _video_file(good) == good
    (tmp_path / "short.mp4").write_bytes(b"\x00\x00")
    os.mkfifo(tmp_path / "fifo.mp4")
    (tmp_path / "dir.mp4").mkdir()
    os.symlink("gone", tmp_path / "link.mp4")
    for name, why in (
        ("short.mp4", "not an MP4 video"),
        ("fifo.mp4", "not a video file (a FIFO)"),
        ("dir.mp4", "not a video file (a folder)"),
        ("link.mp4", "No such file or directory"),
    ):
        with pytest.raises(
            ConfigError, match="^--video .*" + name + ": " + why.replace("(", "\\(").replace(")", "\\)")
        ):
            _video_file(tmp_path / name, "--video")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_as_soon_as_the_video_file_exists_leaves_nothing_hidden(tmp_path, sig):
    """A real ``python -m physherd run --video`` signalled the moment its temporary video appears."""
    cmd = [sys.executable, "-m", "physherd", "run", "--backend", "kinematic", "--evaders", "5"]
    cmd += ["--duration", "4", "--quiet", "--out", "out", "--video", "v.mp4"]
    # a disposition of SIG_IGN survives exec, and the video is written after the simulation's
    # own handlers are gone: give the run Ctrl-C as a terminal would, whatever an earlier test
    # or library left ignored in this process (the run then ignored SIGINT and exited 0)
    proc = subprocess.Popen(
        cmd,
        cwd=tmp_path,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while not any(p.name.startswith(".v.") for p in tmp_path.iterdir()):
        assert proc.poll() is None and time.monotonic() < deadline, "the temporary video never appeared"
        time.sleep(0.001)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    assert len(err.strip().splitlines()) <= 1 and "Traceback" not in err
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".") or p.suffix == ".mp4"]
