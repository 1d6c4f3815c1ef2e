"""Headless Chromium for the report's page: Debian's ``chromium`` driven by ``chromedriver``
through selenium, with flags that work without a network (no first run, no component or
sync traffic, a fresh profile)."""

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--window-size=1280,1600",
)


def missing() -> str:
    """Why no browser can run here ('' when one can)."""
    for path in (CHROMIUM, CHROMEDRIVER):
        if shutil.which(path) is None:
            return f"{path} is not installed (apt-get install chromium chromium-driver)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install selenium, the dev extra)"
    return ""


@contextmanager
def browser() -> Iterator[object]:
    """A headless Chromium (a selenium ``WebDriver``), closed after."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="armctl-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={profile}")
    os.environ.setdefault("SE_AVOID_STATS", "true")  # selenium sends no usage statistics
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def screenshot(page: Path, png: Path, width: int = 1280, height: int = 1600) -> None:
    """A screenshot of the top of ``page`` (an HTML file) into ``png``."""
    with browser() as driver:
        driver.set_window_size(width, height)  # type: ignore[attr-defined]
        driver.get(page.resolve().as_uri())  # type: ignore[attr-defined]
        driver.save_screenshot(str(png))  # type: ignore[attr-defined]
