"""Headless Chromium for the tests: load a page, read its DOM, its errors, a screenshot.

Uses Debian's ``chromium`` (``.ci/run`` installs it): its command line
(``--headless --dump-dom --virtual-time-budget``) for DOMs, and the DevTools
protocol over ``--remote-debugging-pipe`` (file descriptors 3 and 4, no
network port) for console errors, uncaught exceptions, failed loads and
screenshots.  Tests that need Chromium are skipped with a reason where it is
missing.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import time
from pathlib import Path

import pytest

__all__ = ["chromium", "dump_dom", "load_page", "VIDEO_PROBE"]

_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


def chromium() -> str:
    """The Chromium executable; skips the calling test if there is none."""
    for name in _NAMES:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("headless Chromium not installed (apt-get install chromium)")


_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--mute-audio",
    "--no-first-run",
    "--autoplay-policy=no-user-gesture-required",
    "--hide-scrollbars",
]


def dump_dom(url: str, budget_ms: int = 5000, timeout: float = 90.0) -> str:
    """The DOM of ``url`` after ``budget_ms`` of virtual time."""
    cmd = [chromium(), *_FLAGS, f"--virtual-time-budget={budget_ms}", "--dump-dom", url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False).stdout


class _Pipe:
    """The DevTools protocol over Chromium's ``--remote-debugging-pipe`` (NUL-separated JSON)."""

    def __init__(self, size: tuple[int, int]) -> None:
        to_r, self.to_w = os.pipe()
        self.from_r, from_w = os.pipe()

        def child_fds() -> None:  # Chromium reads commands on fd 3, writes on fd 4
            a, b = os.dup(to_r), os.dup(from_w)  # above 4, so that dup2 never aliases
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            [
                chromium(),
                *_FLAGS,
                f"--window-size={size[0]},{size[1]}",
                "--remote-debugging-pipe",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            close_fds=False,
            preexec_fn=child_fds,
        )
        os.close(to_r)
        os.close(from_w)
        self.buf = b""
        self.events: list[dict] = []
        self.next_id = 0

    def send(
        self,
        method: str,
        params: dict | None = None,
        session: str | None = None,
        timeout: float = 60.0,
    ) -> dict:
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            for m in self.read(deadline - time.monotonic()):
                if m.get("id") == self.next_id:
                    if "error" in m:
                        raise RuntimeError(f"{method}: {m['error']}")
                    return m["result"]
            if time.monotonic() > deadline:
                raise TimeoutError(method)

    def read(self, wait: float) -> list[dict]:
        """Messages that arrive within ``wait`` seconds (events are also kept in ``events``)."""
        ready, _, _ = select.select([self.from_r], [], [], max(wait, 0.0))
        if ready:
            self.buf += os.read(self.from_r, 1 << 20)
        *done, self.buf = self.buf.split(b"\0")
        msgs = [json.loads(d) for d in done if d]
        self.events += [m for m in msgs if "method" in m]
        return msgs

    def close(self) -> None:
        self.proc.kill()
        self.proc.wait()
        os.close(self.to_w)
        os.close(self.from_r)


def _errors(events: list[dict]) -> list[str]:
    out = []
    for ev in events:
        p = ev.get("params", {})
        if ev["method"] == "Runtime.exceptionThrown":
            out.append(
                p["exceptionDetails"].get("exception", {}).get("description")
                or p["exceptionDetails"].get("text", "exception")
            )
        elif ev["method"] == "Runtime.consoleAPICalled" and p.get("type") == "error":
            out.append(" ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
        elif ev["method"] == "Log.entryAdded" and p["entry"].get("level") == "error":
            out.append(f"{p['entry'].get('text')} {p['entry'].get('url', '')}")
    return out


def load_page(
    url: str,
    screenshot: Path | None = None,
    size: tuple[int, int] = (1400, 1000),
    settle: float = 2.0,
) -> list[str]:
    """Load ``url``; returns its console errors, uncaught exceptions and failed loads.

    With ``screenshot``, writes a PNG of the whole page there.
    """
    pipe = _Pipe(size)
    try:
        target = pipe.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = pipe.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Page"):
            pipe.send(f"{domain}.enable", session=session)
        pipe.send("Page.navigate", {"url": url}, session=session)
        deadline = time.monotonic() + 60.0
        while not any(e["method"] == "Page.loadEventFired" for e in pipe.events):
            pipe.read(1.0)
            if time.monotonic() > deadline:
                raise TimeoutError(f"{url} did not load")
        end = time.monotonic() + settle
        while time.monotonic() < end:
            pipe.read(end - time.monotonic())
        if screenshot is not None:
            shot = pipe.send(
                "Page.captureScreenshot",
                {"format": "png", "captureBeyondViewport": True},
                session=session,
            )
            Path(screenshot).write_bytes(base64.b64decode(shot["data"]))
        return _errors(pipe.events)
    finally:
        pipe.close()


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
