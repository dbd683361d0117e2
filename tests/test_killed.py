"""Killed processes leave nothing behind: SIGKILL during `run --stream`, SIGTERM during
`render --video`, SIGKILL of a parallel sweep (`--jobs 2`), each followed by the next command.

Every process is a real `python -m physherd` child with a small scenario, so each
test takes a few seconds.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from physherd.cli import main
from physherd.runner import run_to_folder
from physherd.scenario import Scenario
from tests.test_sweep import run_folders, stamps, wait_for_runs

PHYSHERD = [sys.executable, "-m", "physherd"]


def _wait(predicate, proc, timeout=60.0):
    """Poll ``predicate()`` until true while ``proc`` runs; True if it came true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if predicate():
            return True
        time.sleep(0.02)
    return False


def _open_files_under(pid, folder):
    """The files in ``folder`` that process ``pid`` holds open (their link texts); not the
    folder itself, which the run lists for a moment (``remove_leftovers``) before its spool."""
    out = []
    inside = str(folder) + os.sep
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith(inside):
            out.append(target)
    return out


def test_sigkill_during_a_streamed_run_leaves_no_spool(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [
            *PHYSHERD,
            "run",
            "--backend",
            "kinematic",
            "--evaders",
            "10",
            "--duration",
            "400",
            "--stream",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    try:
        # the spool is open (an unnamed file in the folder) while the run records into it
        assert _wait(lambda: out.is_dir() and _open_files_under(proc.pid, out), proc), (
            "the run never opened its spool"
        )
        held = _open_files_under(proc.pid, out)
        assert all("(deleted)" in t or "/#" in t for t in held), held  # no name in the folder
        assert sorted(p.name for p in out.iterdir()) == []  # nothing visible mid-run
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert sorted(p.name for p in out.iterdir()) == []  # the kill left nothing
    assert (
        main(
            [
                "run",
                "--backend",
                "kinematic",
                "--evaders",
                "10",
                "--duration",
                "2",
                "--stream",
                "--quiet",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json", "trajectory.npz"]


def test_sigterm_during_render_video_leaves_no_partial_video(tmp_path):
    run = tmp_path / "run"
    run_to_folder(Scenario().replace({"backend": "kinematic", "herd.count": 10, "duration": 40.0}), run)
    video = tmp_path / "v.mp4"
    proc = subprocess.Popen(
        [*PHYSHERD, "render", str(run), "--video", str(video), "--speed", "1"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        partial = lambda: list(tmp_path.glob(".v.*.partial.mp4"))  # noqa: E731
        assert _wait(lambda: partial() and partial()[0].stat().st_size > 0, proc), (
            "the render never started writing"
        )
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, err
    assert err.strip() == "physherd render: terminated"
    assert not partial() and not video.exists()


@pytest.mark.parametrize(
    ("engine", "evaders"),
    # the batched engine runs each (m, n, T) group at once and writes its runs together, so
    # its second group must take long after the first (m = 1000: about 4x m = 20) for the
    # kill to land mid-sweep; the loop writes run by run
    [("loop", "20,30"), ("batch", "20,1000")],
)
def test_killed_parallel_sweep_leaves_no_worker_folder_and_resumes(tmp_path, engine, evaders):
    out = tmp_path / "sweep"
    grid = [
        "--models",
        "inverse,mix",
        "--evaders",
        evaders,
        "--herders",
        "3",
        "--seeds",
        "0-1",
        "--duration",
        "6",
        "--backend",
        "kinematic",
        "--engine",
        engine,
    ]
    proc = subprocess.Popen([*PHYSHERD, "sweep", *grid, "--jobs", "2", "--out", str(out), "--quiet"])
    wait_for_runs(proc, out, 1)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    hidden = lambda: [p.name for p in out.iterdir() if p.name.startswith(".")]  # noqa: E731
    # the orphaned workers get SIGTERM from the kernel and remove their folders as they exit
    deadline = time.monotonic() + 5.0
    while hidden() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert hidden() == [], f"the workers left {hidden()}"
    finished = stamps(out)
    assert 1 <= len(finished) < 8
    assert main(["sweep", *grid, "--jobs", "2", "--out", str(out), "--quiet"]) == 0
    assert len(run_folders(out)) == 8
    assert {k: v for k, v in stamps(out).items() if k in finished} == finished
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []


def test_a_batched_runs_folder_is_the_one_a_stopped_worker_removes(tmp_path, monkeypatch):
    # the batched sweep writes each run of a group into its hidden folder after the group ran;
    # a worker told to exit meanwhile (SIGTERM: discard_current_run, then os._exit) must find it
    from physherd import batch_sweep, sweep

    seen = {}

    def stopped_while_writing(task, tmp, complete, metrics, error):
        seen["marked"] = sweep._CURRENT["tmp"] == tmp and (tmp / "metrics.json").is_file()
        sweep.discard_current_run()
        seen["removed"] = not tmp.exists()
        return sweep.RunOutcome(task.name, False, metrics, "stopped")

    monkeypatch.setattr(batch_sweep, "commit_run", stopped_while_writing)
    task = sweep.RunTask("r", str(tmp_path), Scenario().to_dict())
    outcome = batch_sweep._write(task, Scenario(), {"complete": True})
    assert seen == {"marked": True, "removed": True} and not outcome.ok
    assert list(tmp_path.iterdir()) == [] and sweep._CURRENT["tmp"] is None
