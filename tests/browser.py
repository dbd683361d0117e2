"""Headless Chromium for the tests: load a page, read its DOM, its console errors, a screenshot.

Uses Debian's ``chromium`` command line only (``--headless --dump-dom``,
``--screenshot``, ``--virtual-time-budget``); ``.ci/run`` installs it.  Tests
that need it are skipped with a reason where it is missing.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

__all__ = ["chromium", "dump_dom", "screenshot", "VIDEO_PROBE"]

_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


def chromium() -> str:
    """The Chromium executable; skips the calling test if there is none."""
    for name in _NAMES:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("headless Chromium not installed (apt-get install chromium)")


def _run(args: list[str], budget_ms: int, timeout: float) -> subprocess.CompletedProcess:
    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--mute-audio",
           "--no-first-run", "--autoplay-policy=no-user-gesture-required",
           "--enable-logging=stderr", "--v=0", f"--virtual-time-budget={budget_ms}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def console_errors(stderr: str) -> list[str]:
    """The page's console errors and uncaught exceptions in Chromium's ``--enable-logging`` log."""
    return [line for line in stderr.splitlines()
            if re.search(r"CONSOLE.*(Uncaught|[Ee]rror)", line)
            or ("INFO:CONSOLE" in line and "error" in line.lower())]


def dump_dom(url: str, budget_ms: int = 5000, timeout: float = 90.0) -> tuple[str, list[str]]:
    """The DOM of ``url`` after ``budget_ms`` of virtual time, and the console errors."""
    proc = _run(["--dump-dom", url], budget_ms, timeout)
    return proc.stdout, console_errors(proc.stderr)


def screenshot(url: str, path: Path, size: tuple[int, int] = (1280, 1600),
               budget_ms: int = 3000, timeout: float = 90.0) -> list[str]:
    """Write a PNG screenshot of ``url``; returns the console errors."""
    proc = _run([f"--screenshot={path}", f"--window-size={size[0]},{size[1]}",
                 "--hide-scrollbars", url], budget_ms, timeout)
    return console_errors(proc.stderr)


#: A page that loads the video named by its ``?src=`` query, seeks to 1 s, plays
#: it, and writes what it saw (duration, size, playing, advanced; or the media
#: error code) into ``<pre id="out">`` as JSON.
VIDEO_PROBE = """<!doctype html><html><body><pre id="out">pending</pre>
<video id="v" muted preload="auto"></video>
<script>
const v = document.getElementById("v"), out = document.getElementById("out");
const r = {};
const show = () => { out.textContent = JSON.stringify(r); };
v.addEventListener("loadedmetadata", () => {
  r.duration = v.duration; r.width = v.videoWidth; r.height = v.videoHeight;
  v.currentTime = Math.min(1, v.duration / 2);
});
v.addEventListener("seeked", () => {
  r.seeked = v.currentTime;
  v.play().then(() => { r.playing = true; }).catch(e => { r.play_error = String(e); show(); });
});
v.addEventListener("timeupdate", () => {
  if (r.seeked !== undefined && v.currentTime > r.seeked) { r.advanced = v.currentTime; show(); }
});
v.addEventListener("error", () => { r.error = v.error ? v.error.code : -1; show(); });
v.src = new URLSearchParams(location.search).get("src");
</script></body></html>
"""
