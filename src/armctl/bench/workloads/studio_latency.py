"""W8: the studio's slider-to-plot latency, in a real browser.

The studio serves ``pera3-circle-sim`` (20 s); headless Chromium (Debian's ``chromium``
and ``chromedriver`` through selenium, WebGL through SwiftShader) opens it and waits for the
first run (untimed: the worker's start and the compilation).  Each timed call clicks the
track of the ``alpha_1`` slider at another point (the pointer's press and release) and
waits, polling every 5 ms, until the joint-error chart's pixels change: the time from the
release to the updated chart on the screen, with the run, the answer's transfer and the
drawing in the browser all inside it.
"""

import os
import shutil
import tempfile
import time

from armctl.bench import Entry, Measured, Prepared, Skip, Workload

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
FLAGS = ("--headless=new", "--no-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--window-size=1600,1000")  # fmt: skip
CHART = "Joint errors q - q_d"
#: the points of the alpha_1 slider's track clicked in turn (fractions of its width)
POINTS = (0.55, 0.75)


def _signature(driver) -> str:
    return driver.execute_script(
        "for (const p of document.querySelectorAll('.uplot')) {"
        "  const t = p.querySelector('.u-title');"
        "  if (t && t.textContent === arguments[0]) return p.querySelector('canvas').toDataURL();"
        "} return '';",
        CHART,
    )


def _track(driver, label: str):
    for lab in driver.find_elements("css selector", "label"):
        if lab.text.strip() == label:
            el = driver.find_element("id", lab.get_attribute("for"))
            return el.find_element("css selector", ".mantine-Slider-track")
    raise Skip(f"the studio shows no slider {label!r}")


def _wait(check, timeout: float, every: float = 0.005):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = check()
        if v:
            return v
        time.sleep(every)
    raise TimeoutError("the studio did not answer")


def _studio_entry() -> Entry:
    def prepare():
        for path in (CHROMIUM, CHROMEDRIVER):
            if shutil.which(path) is None:
                raise Skip(f"{path} is not installed (apt-get install chromium chromium-driver)")
        try:
            from selenium import webdriver
            from selenium.webdriver.chrome.service import Service
            from selenium.webdriver.common.action_chains import ActionChains
        except ImportError:
            raise Skip("selenium is not installed (the bench extra)") from None
        try:
            from armctl.studio import studio
        except ImportError:
            raise Skip("the studio is not installed (the studio extra)") from None
        import atexit

        folder = tempfile.mkdtemp(prefix="armctl-bench-studio-")
        app = studio("pera3-circle-sim", open_browser=False, block=False, folder=folder,
                     say=lambda s: None)  # fmt: skip
        opts = webdriver.ChromeOptions()
        opts.binary_location = CHROMIUM
        for flag in FLAGS:
            opts.add_argument(flag)
        opts.add_argument(f"--user-data-dir={tempfile.mkdtemp(prefix='armctl-bench-chromium-')}")
        os.environ.setdefault("SE_AVOID_STATS", "true")
        driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)

        def close():
            driver.quit()
            app.close()

        atexit.register(close)
        driver.get(app.url)
        _wait(lambda: "completed in" in driver.execute_script("return document.body.innerText"),
              timeout=600, every=0.2)  # fmt: skip
        track = _track(driver, "alpha_1 (log10)")
        driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", track)
        turn = [0]

        def once():
            before = _signature(driver)
            x = POINTS[turn[0] % len(POINTS)] - 0.5
            turn[0] += 1
            chain = ActionChains(driver).move_to_element_with_offset(
                track, int(x * track.size["width"]), 0
            )
            chain.click_and_hold().perform()
            ActionChains(driver).release().perform()
            t0 = time.perf_counter()
            _wait(lambda: _signature(driver) != before, timeout=60)
            return Measured(value=None, seconds=time.perf_counter() - t0)

        once()  # a first move: the worker's spare process starts after its first answer
        time.sleep(3.0)
        return Prepared(fn=once)

    return Entry("armctl", prepare, kind="armctl", repeats=12)


def w8() -> Workload:
    return Workload(
        "W8",
        "studio: slider released to the updated chart in the browser, pera3-circle-sim (20 s), warm",
        [_studio_entry()],
    )
