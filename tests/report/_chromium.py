"""Open a local HTML file in headless Chromium through the DevTools protocol and report what a
reader would meet: console errors, images that did not load, resources fetched, a screenshot."""

import base64
import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

INSTALL_HINT = ("headless Chromium not found: install Debian's package with "
                "`apt-get install -y chromium` (an optional system dependency, see the README)")


def chromium_binary():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@dataclass
class PageCheck:
    errors: list  # console errors, uncaught exceptions, failed loads (text)
    broken_images: list  # src of <img> that did not decode
    n_images: int
    resources: list  # URLs the page fetched
    screenshot: bytes  # PNG


def _flags(profile):
    return ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run",
            "--disable-default-apps", "--remote-allow-origins=*", "--remote-debugging-port=0",
            f"--user-data-dir={profile}", "--window-size=1200,1600", "about:blank"]


def check_page(path, timeout=60.0):
    """Load ``path`` and collect a :class:`PageCheck` (raises TimeoutError past ``timeout`` s)."""
    import websocket  # websocket-client

    deadline = time.monotonic() + timeout
    # chromium's helper processes can still write to the profile while it is removed: the whole
    # process group is stopped, and what is left behind does not fail the check
    with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as profile:
        proc = subprocess.Popen([chromium_binary(), *_flags(profile)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            port_file = Path(profile) / "DevToolsActivePort"
            while not port_file.exists() or not port_file.read_text().strip():
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise TimeoutError("chromium did not open its DevTools port")
                time.sleep(0.1)
            port = int(port_file.read_text().split()[0])
            target = _page_target(port, deadline)
            ws = websocket.create_connection(target["webSocketDebuggerUrl"], timeout=timeout,
                                             suppress_origin=True)
            try:
                return _inspect(ws, Path(path).resolve().as_uri(), deadline)
            finally:
                ws.close()
        finally:
            _stop(proc)


def _stop(proc):
    """Stop chromium, then every helper process left in its session."""
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)


def _page_target(port, deadline):
    """The page target of the DevTools endpoint (retried: the port file can appear before the
    endpoint answers)."""
    while True:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                pages = [t for t in json.load(r) if t["type"] == "page"]
            if pages:
                return pages[0]
        except OSError:
            pass
        if time.monotonic() > deadline:
            raise TimeoutError("chromium's DevTools endpoint did not answer")
        time.sleep(0.2)


def _inspect(ws, url, deadline):
    ids = iter(range(1, 10**6))
    errors = []

    def note(msg):
        method, p = msg.get("method"), msg.get("params", {})
        if method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            errors.append("console: " + " ".join(str(a.get("value", a.get("description", "")))
                                                  for a in p.get("args", [])))
        elif method == "Runtime.exceptionThrown":
            errors.append("exception: " + p["exceptionDetails"].get("text", ""))
        elif method == "Log.entryAdded" and p["entry"].get("level") == "error":
            errors.append(f"log: {p['entry'].get('text', '')} {p['entry'].get('url', '')}")

    def call(method, wait_event=None, **params):
        i = next(ids)
        ws.send(json.dumps({"id": i, "method": method, "params": params}))
        result, seen = None, wait_event is None
        while result is None or not seen:
            if time.monotonic() > deadline:
                raise TimeoutError(f"no answer to {method}")
            msg = json.loads(ws.recv())
            note(msg)
            if msg.get("id") == i:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                result = msg["result"]
            if msg.get("method") == wait_event:
                seen = True
        return result

    for domain in ("Runtime", "Log", "Page"):
        call(f"{domain}.enable")
    call("Page.navigate", wait_event="Page.loadEventFired", url=url)

    def js(expr):
        return call("Runtime.evaluate", expression=expr, awaitPromise=True,
                    returnByValue=True)["result"].get("value")

    js("new Promise(r => setTimeout(r, 200))")  # let late console messages arrive
    broken = js("Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
                ".map(i => i.getAttribute('src'))")
    n_images = js("document.images.length")
    resources = js("performance.getEntriesByType('resource').map(e => e.name)")
    height = js("Math.min(document.documentElement.scrollHeight, 4000)")
    shot = call("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                clip={"x": 0, "y": 0, "width": 1200, "height": height, "scale": 1})
    return PageCheck(errors, broken, n_images, resources, base64.b64decode(shot["data"]))


def is_blank(png):
    """True when the screenshot is (nearly) one colour."""
    from PIL import Image, ImageStat

    img = Image.open(io.BytesIO(png)).convert("L")
    dark = sum(img.histogram()[:200]) / (img.width * img.height)  # ink: pixels darker than 200
    return ImageStat.Stat(img).stddev[0] < 5.0 or dark < 0.005
