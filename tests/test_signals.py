"""Ctrl-C (SIGINT) or SIGTERM half-way through `physherd run` saves a loadable, incomplete run."""

import json
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

DURATION = 60.0  # s simulated; a few seconds of wall time
DT = 0.04


def _start(out):
    """`python -m physherd run` with stderr on a pseudo-terminal, so it draws its progress bar."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "physherd",
            "run",
            "--backend",
            "kinematic",
            "--evaders",
            "12",
            "--herders",
            "3",
            "--duration",
            str(DURATION),
            "--seed",
            "2",
            "--out",
            str(out),
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=slave,
        text=True,
    )
    os.close(slave)
    return proc, master


def _read(master, timeout):
    ready, _, _ = select.select([master], [], [], timeout)
    if not ready:
        return ""
    try:
        return os.read(master, 4096).decode("utf-8", "replace")
    except OSError:  # the child closed the terminal
        return ""


def _wait_for_progress(proc, master, fraction, limit=180.0):
    """Poll the progress bar until it shows at least ``fraction`` of the run done."""
    seen, start = "", time.monotonic()
    while time.monotonic() - start < limit:
        assert proc.poll() is None, f"run ended before it was interrupted: {seen!r}"
        seen += _read(master, 0.5)
        done = [int(p) for p in re.findall(r"\]\s*(\d+)%", seen)]
        if done and done[-1] >= 100 * fraction:
            return done[-1] / 100
    pytest.fail(f"no progress to {fraction:.0%} within {limit} s: {seen[-200:]!r}")


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_half_way_saves_incomplete_trajectory(tmp_path, sig, code):
    out = tmp_path / "run"
    proc, master = _start(out)
    try:
        shown = _wait_for_progress(proc, master, 0.5)
        proc.send_signal(sig)
        stdout, _ = proc.communicate(timeout=120)
        tail = ""
        while chunk := _read(master, 0.2):
            tail += chunk
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert proc.returncode == code, tail
    name = signal.Signals(sig).name
    assert f"interrupted by {name}" in tail and "partial results saved" in tail
    assert "INCOMPLETE" in stdout

    with np.load(out / "trajectory.npz") as z:
        assert not bool(z["complete"])
        t = z["t"]
        assert (shown - 0.005) * DURATION - DT <= t[-1] < DURATION  # the bar rounds to 1%
        np.testing.assert_allclose(t, np.arange(len(t)) * DT, atol=1e-9)
        assert z["evaders"].shape == (len(t), 12, 2) and np.isfinite(z["evaders"]).all()
        assert z["herders"].shape == (len(t), 3, 2) and np.isfinite(z["herders"]).all()
        assert json.loads(str(z["scenario"]))["duration"] == DURATION
    m = json.loads((out / "metrics.json").read_text())
    assert m["complete"] is False and name in m["stop_reason"]
    assert m["steps"] == len(t) - 1
    assert not list(out.glob(".*.tmp"))
