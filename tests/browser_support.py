"""What the browser tests share: headless Chromium driven by Playwright, a local web server, and
a watch on each page for console errors, failed loads and requests that leave this machine.

Playwright drives the system's Chromium (Debian's package at /usr/bin/chromium); it never
downloads a browser. Without Chromium the browser tests skip and say how to install it; under
CI=true they fail instead, so a CI run cannot pass without having run them.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import os
import shutil
import socket
import threading
import time
import urllib.request
from pathlib import Path
from urllib.parse import urlparse

import pytest

REPO = Path(__file__).resolve().parent.parent
ARTIFACTS = REPO / "test-artifacts"  # screenshots for people to look at (git-ignored)

# Flags that let Chromium run headless as root on a machine with no network and no GPU.
CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
INSTALL_HINT = (
    "install Chromium to run the browser tests: `apt-get install chromium` (Debian/Ubuntu), "
    "and `pip install -r requirements-dev.txt` for Playwright"
)


def in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() in {"true", "1", "yes"}


def chromium_path() -> str | None:
    for candidate in (os.environ.get("CHROMIUM"), shutil.which("chromium"), "/usr/bin/chromium"):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return candidate
    return None


def require_browser() -> str:
    """The path of Chromium; skips the test (fails it under CI=true) when it or Playwright is missing."""
    problem = None
    try:
        import playwright.sync_api  # noqa: F401 (only whether it imports)
    except ImportError:
        problem = "Playwright is not installed"
    path = chromium_path()
    if path is None:
        problem = "Chromium is not installed"
    if problem:
        message = f"{problem}: {INSTALL_HINT}."
        if in_ci():
            pytest.fail(f"{message} (CI=true, so this fails instead of skipping)")
        pytest.skip(message)
    return path


@contextlib.contextmanager
def chromium():
    """A headless Chromium (Playwright Browser) with a new empty profile."""
    path = require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=path, headless=True, args=CHROMIUM_FLAGS)
        try:
            yield browser
        finally:
            browser.close()


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass


def wait_for_jupyter(server, url: str, token: str, log_path: Path, timeout: float = 90) -> None:
    """Wait until the Jupyter server started as ``server`` answers; fail with its log if it dies or never does."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(f"{url}api/status?token={token}", timeout=5) as response:
                if response.status == 200:
                    return
        except OSError:
            pass
        if server.poll() is not None or time.monotonic() > deadline:
            pytest.fail("JupyterLab did not start:\n" + Path(log_path).read_text()[-4000:])
        time.sleep(0.5)


@contextlib.contextmanager
def serve_directory(root: Path):
    """Serve a folder on 127.0.0.1 at a free port; yields the base URL (ending in /)."""
    handler = functools.partial(_QuietHandler, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_port}/"
    finally:
        server.shutdown()
        server.server_close()


class PageWatch:
    """Records what goes wrong on a page: console errors, script errors, failed or outside requests.

    Requests to any host but 127.0.0.1 are blocked and recorded: the site and JupyterLab must
    work with no network (a school's network may block outside sites, and tests must not go out).
    """

    def __init__(self, page, ignore_console: tuple[str, ...] = ()):
        self.problems: list[str] = []
        self.ignore_console = ignore_console
        page.route("**/*", self._route)
        page.on("console", self._console)
        page.on("pageerror", lambda error: self.problems.append(f"script error: {error}"))
        page.on("requestfailed", self._failed)
        page.on("response", self._response)

    def _route(self, route):
        host = urlparse(route.request.url).hostname
        if route.request.url.startswith("data:") or host in {"127.0.0.1", "localhost"}:
            route.continue_()
        else:
            self.problems.append(f"request to another host: {route.request.url}")
            route.abort()

    def _console(self, message):
        if message.type == "error" and not any(text in message.text for text in self.ignore_console):
            where = message.location.get("url", "") if message.location else ""
            self.problems.append(f"console error: {message.text} ({where})")

    def _failed(self, request):
        if not request.url.startswith("data:"):
            failure = request.failure or ""
            if "ERR_ABORTED" not in failure:  # aborted by us (recorded above) or by a navigation
                self.problems.append(f"failed to load {request.url}: {failure}")

    def _response(self, response):
        if response.status >= 400:
            self.problems.append(f"HTTP {response.status} for {response.url}")


# In the page: every <img> that is not decoded (naturalWidth 0), by src (data: URLs shortened).
UNDECODED_IMAGES_JS = """
() => Array.from(document.images)
  .filter(img => !(img.complete && img.naturalWidth > 0))
  .map(img => img.src.startsWith('data:') ? img.src.slice(0, 40) + '...' : img.src)
"""
