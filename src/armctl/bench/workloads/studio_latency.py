"""W8: the studio's slider-to-plot latency, in a real browser.

The studio serves ``pera3-circle-sim`` (20 s); headless Chromium (Debian's ``chromium``
and ``chromedriver`` through selenium, WebGL through SwiftShader) opens it and waits for the
first run (untimed: the worker's start and the compilation).  Each timed call clicks the
track of the ``alpha_1`` slider at another point (the pointer's press and release) and
waits until the joint-error chart shows the new run: the run in the worker, the answer's
transfer and the drawing in the browser are all inside it.  Once the first run is shown the
studio compiles the scenario's generated C, so every later move draws a labelled preview
(the generated C at a quarter step) and then the exact run.  Five entries on the same page:

* ``armctl``: timed inside the page, from the ``pointerup`` event to the end of the first
  animation frame in which the chart holds the new run's data, the preview's (a
  ``requestAnimationFrame`` loop reads the uPlot instance that viser registers for its
  tests, and a ``setTimeout`` from that frame marks the frame's end).  Nothing reads the
  chart's pixels.
* ``armctl: exact run drawn``: as ``armctl``, to the end of the frame that shows the exact
  run (the program ``armctl run`` uses), which follows the preview.
* ``armctl: pixels``: timed from selenium, polling the chart's pixels every 5 ms until they
  change.  Reading a freshly drawn canvas back (``toDataURL``) stalls the page for about a
  tenth of a second under SwiftShader, so this entry includes its own observer's cost.
* ``armctl: run shown, charts not yet drawn``: until the page's status line reports the
  run completed: the run and the answer's transfer without the charts' drawing.
* ``armctl: charts built anew``: as ``armctl``, after the page's charts were removed, so that
  the answer builds them again: what a run whose data leaves a chart's y range costs
  (:data:`armctl.studio._panels.KEEP_RANGE_SHARE`).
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


def _status_run(driver) -> int:
    """The number of the last run the page's status line reports completed (0 if none)."""
    import re

    found = re.findall(
        r"run (\d+): completed in", driver.execute_script("return document.body.innerText")
    )
    return max(map(int, found), default=0)


_PAGE: dict = {}


def _page():
    """The studio on ``pera3-circle-sim`` open in headless Chromium, started once for both
    entries: ``(driver, track)``, the first run done and one slider move made."""
    if _PAGE:
        return _PAGE["driver"], _PAGE["track"]
    for path in (CHROMIUM, CHROMEDRIVER):
        if shutil.which(path) is None:
            raise Skip(f"{path} is not installed (apt-get install chromium chromium-driver)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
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
        _PAGE.clear()
        app.close()  # first: the studio disconnects the page itself (see Studio.close)
        driver.quit()

    # closed by the workload after its entries; at exit only if the bench stopped before
    atexit.register(lambda: _PAGE and close())
    _PAGE["close"] = close
    driver.get(app.url)
    _wait(lambda: "completed in" in driver.execute_script("return document.body.innerText"),
          timeout=600, every=0.2)  # fmt: skip
    track = _track(driver, "alpha_1 (log10)")
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", track)
    _PAGE.update(driver=driver, track=track, turn=0, app=app, runs=_status_run(driver))
    # a first move: the worker's spare process starts after its first answer, and the
    # generated C of the scenario is compiled (the move's exact run waits for it)
    _move(until="status")
    _move(until="status")
    time.sleep(3.0)
    return driver, track


#: run in the page before a move: the time of the pointer's release, and of the end of each
#: frame in which the chart (its uPlot instance, or that instance's data) is new: the
#: preview's and then the exact run's (one change where there is no preview)
_WATCH = """
const title = arguments[0];
function chart() {
  for (const tp of Object.values(window.__viserTestpoints.uplots || {})) {
    const t = tp.chart.root.querySelector('.u-title');
    if (t && t.textContent === title) return tp.chart;
  }
  return null;
}
const w = window.__armctlW8 = {up: 0, shown: 0, changes: []};
let c0 = chart(), d0 = c0 && c0.data;
const start = performance.now();
document.addEventListener('pointerup', () => { w.up = performance.now(); },
                          {capture: true, once: true});
function frame() {
  const c = chart();
  if (c && (c !== c0 || c.data !== d0) && w.up) {
    c0 = c; d0 = c.data;
    setTimeout(() => { const t = performance.now(); w.changes.push(t); w.shown = w.shown || t; }, 0);
  }
  if (w.changes.length < 2 && performance.now() - start < 20000) requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
"""


def _shown(driver) -> float:
    """Seconds from the release to the first frame showing a new chart, by the page's
    clock."""
    w = driver.execute_script("return window.__armctlW8")
    return (w["shown"] - w["up"]) / 1000.0 if w and w["shown"] and w["up"] else 0.0


def _exact_shown(driver, run: int) -> float:
    """Seconds from the release to the frame showing the exact run's chart (the last
    change once the status line reports run ``run`` completed)."""
    _wait(lambda: _status_run(driver) >= run, timeout=60, every=0.05)
    time.sleep(0.3)  # the status and the chart are one update: its frame follows at once
    w = driver.execute_script("return window.__armctlW8")
    _PAGE["previews"] = _PAGE.get("previews", 0) + (len(w["changes"]) > 1)
    return (w["changes"][-1] - w["up"]) / 1000.0


def _move(until: str) -> float:
    """Release the slider at its next point; seconds until the page showed the new chart
    (``page``), the chart's pixels changed (``chart``) or the status line reports the run
    completed (``status``)."""
    from selenium.webdriver.common.action_chains import ActionChains

    driver, track = _PAGE["driver"], _PAGE["track"]
    # untimed: the previous move's exact run is drawn (a move's run follows its preview),
    # so that no earlier answer lands inside this move's time
    _wait(lambda: _status_run(driver) >= _PAGE["runs"], timeout=60, every=0.05)
    time.sleep(0.2)
    if until in ("page", "exact"):
        driver.execute_script(_WATCH, CHART)
    chart = _signature(driver)
    x = POINTS[_PAGE["turn"] % len(POINTS)] - 0.5
    _PAGE["turn"] += 1
    _PAGE["runs"] += 1  # one release, one run (the settle above times out otherwise)
    run = _PAGE["runs"]
    chain = ActionChains(driver).move_to_element_with_offset(track, int(x * track.size["width"]), 0)
    chain.click_and_hold().perform()
    ActionChains(driver).release().perform()
    t0 = time.perf_counter()
    if until == "page":
        # polled gently: a script run in the page takes the page's own thread
        return _wait(lambda: _shown(driver), timeout=60, every=0.05)
    if until == "exact":
        return _exact_shown(driver, run)
    if until == "chart":
        _wait(lambda: _signature(driver) != chart, timeout=60)
    else:
        _wait(lambda: _status_run(driver) >= run, timeout=60)
    return time.perf_counter() - t0


def _charts_anew() -> None:
    """Remove the page's charts (untimed): the next run's answer builds them again, as a run
    whose data leaves a chart's y range does."""
    for session in list(_PAGE["app"].sessions.values()):
        for handle in session.plots.values():
            handle.remove()
        session.plots.clear()
    time.sleep(1.0)


def _studio_entry(until: str) -> Entry:
    def prepare():
        _page()
        if until == "anew":
            return Prepared(
                fn=lambda: Measured(value=None, seconds=(_charts_anew(), _move("page"))[1])
            )
        return Prepared(fn=lambda: Measured(value=None, seconds=_move(until)))

    if until == "anew":
        return Entry("armctl: charts built anew", prepare, kind="armctl-variant", repeats=6)

    if until == "page":
        return Entry("armctl", prepare, kind="armctl", repeats=12)
    if until == "exact":
        return Entry("armctl: exact run drawn", prepare, kind="armctl-variant", repeats=12)
    if until == "chart":
        return Entry("armctl: pixels", prepare, kind="armctl-variant", repeats=12)
    return Entry("armctl: run shown, charts not yet drawn", prepare, kind="armctl-variant",
                 repeats=12)  # fmt: skip


def w8() -> Workload:
    return Workload(
        "W8",
        "studio: slider released to the updated chart in the browser, pera3-circle-sim (20 s), warm",
        [_studio_entry(u) for u in ("page", "exact", "chart", "status", "anew")],
        close=lambda: _PAGE and _PAGE["close"](),
    )
