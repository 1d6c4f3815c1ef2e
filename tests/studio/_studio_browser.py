"""Headless Chromium for the studio: the report test's browser with WebGL through SwiftShader
(``--disable-gpu`` would leave the 3-D view without a context) and the page's requests
recorded, plus helpers that read the page.

Two records: the DevTools performance log holds the page's own requests (with their
URLs), but not those of its web workers (viser's client talks to the server from one);
and every request that is not for the loopback goes through :class:`Outbound`, a proxy
on 127.0.0.1 that notes its first line and refuses it, workers included.  Chromium itself
asks a few of its own services even with its background networking switched off
(:data:`BROWSER_SERVICES`); those are not the page's.
"""

import io
import json
import os
import shutil
import socket
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlparse

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "report"))
from _browser import CHROMEDRIVER, CHROMIUM, missing  # noqa: E402

__all__ = ["missing"]

FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--disable-features=AutofillServerCommunication,OptimizationHints,"
    "OptimizationGuideModelDownloading,OptimizationHintsFetching,MediaRouter,Translate,"
    "NetworkTimeServiceQuerying",
    "--disable-default-apps",
    "--no-pings",
    "--disable-domain-reliability",
    "--disable-client-side-phishing-detection",
    "--no-default-browser-check",
)
#: hosts that Chromium asks by itself (its start page's search engine, its component
#: updater and its downloads, its sign-in), whatever page it shows: not requests of the page
BROWSER_SERVICES = (
    "start.duckduckgo.com",
    "update.googleapis.com",
    "accounts.google.com",
    "clients2.google.com",
    "content-autofill.googleapis.com",
    "optimizationguide-pa.googleapis.com",
    "redirector.gvt1.com",
)


class Outbound:
    """A proxy on 127.0.0.1 for every request that would leave the machine: it notes each
    request's first line (``CONNECT host:443 ...`` or ``GET http://host/...``) in
    :attr:`seen` and answers 403; a connection that closes before its first byte carries
    no request and is only counted (:attr:`unused`).  Chromium sends loopback requests past it."""

    def __init__(self) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.port = self.sock.getsockname()[1]
        self.seen: list[str] = []
        #: connections closed before they sent a byte (no request in them)
        self.unused = 0
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            with conn:
                conn.settimeout(5.0)
                line = "(unread)"
                try:
                    data = conn.recv(4096)
                    if not data:
                        # Chromium opens spare connections to its proxy ahead of need
                        # and closes them unused: no bytes, so no request left
                        self.unused += 1
                        continue
                    line = data.split(b"\r\n", 1)[0].decode("latin-1")
                    conn.sendall(b"HTTP/1.1 403 Forbidden\r\nContent-Length: 0\r\n\r\n")
                except OSError:
                    pass
                self.seen.append(line)

    def close(self) -> None:
        self.sock.close()

    def of_the_page(self) -> list[str]:
        """The requests seen, less those of :data:`BROWSER_SERVICES`."""
        out = []
        for line in self.seen:
            target = line.split(" ")[1] if " " in line else line
            host = urlparse(target if "://" in target else f"//{target}").hostname
            if host not in BROWSER_SERVICES:
                out.append(line)
        return out


@contextmanager
def browser(width: int = 1600, height: int = 1000) -> Iterator[object]:
    """A headless Chromium with WebGL (a selenium ``WebDriver``) recording its requests:
    ``driver.outbound`` is its :class:`Outbound`."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="armctl-studio-chromium-")
    outbound = Outbound()
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--proxy-server=http://127.0.0.1:{outbound.port}")
    opts.add_argument(f"--window-size={width},{height}")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    os.environ.setdefault("SE_AVOID_STATS", "true")
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.requests = []  # type: ignore[attr-defined]
    driver.outbound = outbound  # type: ignore[attr-defined]
    try:
        yield driver
    finally:
        driver.quit()
        outbound.close()
        shutil.rmtree(profile, ignore_errors=True)


def requests(driver) -> list[str]:
    """Every URL the page has asked for (``driver.requests``, with those since the last
    call added).  chromedriver hands its performance log out in batches, the oldest first,
    so the log is read until it is empty; the tests read it after each of them as well,
    before the websocket's frames pile up."""
    while True:
        entries = driver.get_log("performance")
        if not entries:
            return driver.requests
        for entry in entries:
            m = json.loads(entry["message"])["message"]
            p = m.get("params", {})
            if m["method"] == "Network.requestWillBeSent":
                driver.requests.append(p["request"]["url"])
            elif m["method"] == "Network.webSocketCreated":
                driver.requests.append(p["url"])


def off_machine(urls: list[str]) -> list[str]:
    """The URLs that would leave 127.0.0.1 (data:, blob: and the browser's own chrome://
    pages stay inside the browser)."""
    out = []
    for u in urls:
        p = urlparse(u)
        if p.scheme in ("data", "blob", "chrome", "about", "devtools", "chrome-extension"):
            continue
        if p.hostname != "127.0.0.1":
            out.append(u)
    return out


def wait(what: str, check: Callable[[], object], timeout: float = 240.0, every: float = 0.05):
    """``check()``'s first true value, polled; fails naming ``what`` after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = check()
        if v:
            return v
        time.sleep(every)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


def text(driver) -> str:
    return driver.execute_script("return document.body.innerText")


def status(driver) -> str:
    """The status line: the lines starting with 'run N:'."""
    return "\n".join(line for line in text(driver).splitlines() if line.startswith("run "))


def run_number(driver) -> int:
    import re

    m = re.findall(r"run (\d+): (?:completed|\S*⚠|refused)", status(driver))
    return int(m[-1]) if m else 0


def finished(driver, after: int = 0) -> bool:
    s = status(driver)
    return run_number(driver) > after and ("completed in" in s or "diverged" in s or "⚠" in s)


def dismiss_notices(driver) -> None:
    """Close viser's notifications (the software-WebGL notice) so they hide nothing."""
    driver.execute_script(
        "document.querySelectorAll('.mantine-Notification-closeButton, "
        "button.mantine-CloseButton-root').forEach(b => b.click())"
    )


def chart_signature(driver, title: str) -> str:
    """The pixels of the chart titled ``title`` (its canvas as a data URL)."""
    return driver.execute_script(
        "for (const p of document.querySelectorAll('.uplot')) {"
        "  const t = p.querySelector('.u-title');"
        "  if (t && t.textContent === arguments[0]) return p.querySelector('canvas').toDataURL();"
        "} return '';",
        title,
    )


def scene_pixels(driver) -> tuple[int, int]:
    """(distinct colours, pixels darker than the background) of the 3-D view; ``(0, 0)``
    while the page replaces its canvases (a chart made anew as the first run arrives)."""
    from PIL import Image
    from selenium.common.exceptions import StaleElementReferenceException

    try:
        canvas = max(
            driver.find_elements("css selector", "canvas"),
            key=lambda c: c.size["width"] * c.size["height"],
        )
        shot = canvas.screenshot_as_png
    except StaleElementReferenceException:
        return 0, 0
    png = Image.open(io.BytesIO(shot)).convert("RGB")
    colours = png.getcolors(maxcolors=1 << 20) or []
    dark = sum(n for n, (r, g, b) in colours if r + g + b < 3 * 120)
    return len(colours), dark


def input_of(driver, label: str):
    """The input element whose label reads ``label``."""
    for lab in driver.find_elements("css selector", "label"):
        if lab.text.strip() == label:
            found = driver.find_elements("id", lab.get_attribute("for") or "-")
            if found:
                return found[0]
            return lab.find_element("xpath", "./ancestor::*[.//input][1]//input")
    raise AssertionError(f"no control labelled {label!r}")


def type_into(driver, label: str, value: str) -> None:
    from selenium.webdriver.common.keys import Keys

    el = input_of(driver, label)
    el.click()
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(value)
    el.send_keys(Keys.TAB)


def click_button(driver, label: str) -> None:
    for b in driver.find_elements("css selector", "button"):
        if b.text.strip() == label:
            driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", b)
            b.click()
            return
    raise AssertionError(f"no button {label!r}")


def slider_track(driver, label: str):
    """The track of the slider labelled ``label``."""
    el = input_of(driver, label)  # the slider's root carries the id
    return el.find_element("css selector", ".mantine-Slider-track")


def exact_record(driver) -> dict:
    """The run's record as the page holds it (the 'Exact record' block of the Metrics tab)."""
    click_tab(driver, "Metrics")
    texts = driver.execute_script(
        "return Array.from(document.querySelectorAll('pre code, pre')).map(e => e.textContent)"
    )
    for t in texts:
        t = t.strip()
        if t.startswith("{") and '"scenario_name"' in t:
            return json.loads(t)
    raise AssertionError("the page shows no record")


def click_tab(driver, label: str) -> None:
    for b in driver.find_elements("css selector", "[role=tab]"):
        if b.text.strip() == label:
            b.click()
            return
    raise AssertionError(f"no tab {label!r}")
