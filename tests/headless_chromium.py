"""Screenshots of a live web page in headless Chromium, driven over the DevTools protocol.

Chromium's one-shot ``--screenshot`` fires when its virtual time budget runs out, which can be
before a page that streams its scene over a websocket has drawn it (viser fades the scene in
once connected). Here the page loads in real time and is captured every ``PERIOD`` seconds
until ``ready(image)`` holds or ``DEADLINE`` passes; the last capture is returned either way,
so the caller's assertions decide.
"""

from __future__ import annotations

import base64
import io
import json
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request
from collections.abc import Callable

import numpy as np
from PIL import Image
from websockets.sync.client import connect

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PERIOD, DEADLINE = 1.0, 90.0
"""[s] Time between captures, and the longest wait for the page to be ready."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _page_socket(port: int, deadline: float) -> str:
    """The DevTools websocket URL of the browser's first page."""
    while True:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as r:
                pages = [t for t in json.load(r) if t["type"] == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
        except OSError:
            pass
        if time.monotonic() > deadline:
            raise TimeoutError("Chromium's DevTools endpoint did not come up")
        time.sleep(0.2)


def screenshot(url: str, ready: Callable[[np.ndarray], bool], size=(1200, 800)) -> np.ndarray:
    """Load ``url`` and return an RGB capture (H, W, 3) int, the first for which ``ready`` holds."""
    assert CHROMIUM is not None, "needs Debian's chromium (.ci/run installs it)"
    port, deadline = _free_port(), time.monotonic() + DEADLINE
    with tempfile.TemporaryDirectory() as profile:
        browser = subprocess.Popen(
            [
                CHROMIUM,
                "--headless=new",
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                f"--window-size={size[0]},{size[1]}",
                f"--remote-debugging-port={port}",
                f"--user-data-dir={profile}",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            with connect(_page_socket(port, deadline), max_size=None) as ws:
                calls = iter(range(1, 1_000_000))

                def call(method: str, **params) -> dict:
                    n = next(calls)
                    ws.send(json.dumps({"id": n, "method": method, "params": params}))
                    while True:
                        reply = json.loads(ws.recv(timeout=max(1.0, deadline - time.monotonic())))
                        if reply.get("id") == n:
                            return reply["result"]

                call("Page.navigate", url=url)
                while True:
                    time.sleep(PERIOD)
                    png = base64.b64decode(call("Page.captureScreenshot", format="png")["data"])
                    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
                    if ready(image) or time.monotonic() > deadline:
                        return image
        finally:
            browser.terminate()
            browser.wait(timeout=10)
