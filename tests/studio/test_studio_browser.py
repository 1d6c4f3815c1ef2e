"""The studio in a real browser: headless Chromium with WebGL (SwiftShader) on a running
studio.  One page is driven through the checks in order, in one test (the checks share the
page, so no other test worker may take one of them): the 3-D view is drawn; a gain's slider
moved changes the charts; "Save as scenario" writes a file whose ``armctl.run`` record
equals the one the page shows; a gain broken until the run diverges is reported and the
page goes on; no request of the page (its web workers included) left 127.0.0.1; and a
websocket without the token, or from another origin, is refused.

The run is the PERA-3 circle under the PBC of Theorem 4.2 (``pera3-circle-nonsat-sim``:
the form keeps each gain within its declared range, and the saturated law's bounded torque
did not diverge at any in-range setting tried)
shortened to 2 s with RK4 steps and the peaks on the saved grid: the properties do not
depend on the length, and the one law's program serves every run of the page (gains are
its arguments), so the compilation is paid once.  The broken gains are K_I,2 = 1000 and
R_c,2 = 2, the top of their ranges.  Skipped where Chromium,
chromedriver, selenium or viser is missing, except under ``ARMCTL_REQUIRE_BROWSER=1``
(``make test``), where that fails.
"""

import os
import time
import tomllib

import pytest
from _studio_browser import (
    browser,
    chart_signature,
    click_button,
    click_tab,
    dismiss_notices,
    exact_record,
    finished,
    missing,
    off_machine,
    requests,
    run_number,
    scene_pixels,
    slider_track,
    status,
    type_into,
    wait,
)

import armctl
from armctl.scenario.parts import VOLATILE_KEYS, scenario_path

SHORT = {"duration": 2.0, "solver": "rk4", "peak_refine": 1}
#: what differs between the page's run and the saved file's: the file's name, wall times
NAMED = ("scenario_name", "scenario_file")


def _short_copy(name: str, folder, stem: str):
    raw = tomllib.loads(scenario_path(name).read_text(encoding="utf-8"))
    raw["simulation"].update(SHORT)
    from armctl.studio._document import to_toml

    path = folder / f"{stem}.toml"
    path.write_text(to_toml(raw), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    why = missing()
    try:
        import viser  # noqa: F401
    except ImportError:
        why = why or "viser is not installed (pip install 'armctl[studio]')"
    if why:
        if os.environ.get("ARMCTL_REQUIRE_BROWSER") == "1":
            pytest.fail(f"ARMCTL_REQUIRE_BROWSER=1 but {why}")
        pytest.skip(why)
    from armctl.studio import studio

    folder = tmp_path_factory.mktemp("studio")
    circle = _short_copy("pera3-circle-nonsat-sim", folder, "circle")
    app = studio(circle, open_browser=False, block=False, folder=folder, say=lambda s: None)
    try:
        with browser() as driver:
            driver.get(app.url)
            wait("the first run", lambda: finished(driver), timeout=300)
            requests(driver)
            driver.app, driver.folder = app, folder  # type: ignore[attr-defined]
            yield driver
    finally:
        app.close()


def _the_3d_view_is_drawn(page):
    dismiss_notices(page)
    colours, dark = wait("the arm drawn", lambda: (lambda c: c if c[1] > 200 else None)(scene_pixels(page)), timeout=30)  # fmt: skip
    assert colours > 20 and dark > 200  # the ground's grid, the arm, its paths


def _a_gain_slider_moved_changes_the_charts(page):
    from selenium.webdriver.common.action_chains import ActionChains

    before = chart_signature(page, "Joint errors q - q_d")
    assert before
    n = run_number(page)
    track = slider_track(page, "KI_3 (log10)")
    page.execute_script("arguments[0].scrollIntoView({block: 'center'})", track)
    ActionChains(page).move_to_element_with_offset(
        track, -track.size["width"] // 3, 0
    ).click().perform()
    wait("the run after the slider", lambda: finished(page, n), timeout=120)
    wait("the charts to change", lambda: chart_signature(page, "Joint errors q - q_d") != before, timeout=10)  # fmt: skip
    assert "completed in" in status(page).splitlines()[-1]
    # the generated C's preview, compiled after the first run, was drawn before the run
    from armctl import codegen

    drawn = sum(s.previews for s in page.app.sessions.values())
    assert drawn == (0 if codegen.compiler() is None else 1)


def _a_saved_scenario_runs_to_the_record_the_page_shows(page):
    shown = exact_record(page)
    dest = page.folder / "saved.toml"
    type_into(page, "save as", str(dest))
    click_button(page, "Save as scenario")
    wait("the saved file", dest.exists, timeout=20)
    again = armctl.run(dest).metrics
    drop = (*VOLATILE_KEYS, *NAMED)
    assert {k: v for k, v in again.items() if k not in drop} == {
        k: v for k, v in shown.items() if k not in drop
    }
    assert again["status"] == "completed"
    click_tab(page, "Signals")


def _a_broken_gain_is_reported_as_a_divergence_and_the_page_goes_on(page):
    type_into(page, "KI_2 [N m/rad]", "1000")
    type_into(page, "Rc_2 [rad/(N m s)]", "2")
    wait("the divergence", lambda: "diverged at t =" in status(page), timeout=120)
    n = run_number(page)
    type_into(page, "Rc_2 [rad/(N m s)]", "0.11")
    wait("a run after the divergence", lambda: finished(page, n), timeout=120)
    assert "completed in" in status(page).splitlines()[-1]


def _no_request_of_the_page_left_the_machine(page):
    time.sleep(0.5)
    urls = requests(page)
    assert any(u.startswith(f"http://127.0.0.1:{page.app.port}/") for u in urls)
    assert off_machine(urls) == []
    assert page.outbound.of_the_page() == []
    # the proxy sees what a web worker of the page asks for (the DevTools log does not)
    page.execute_script(
        "new Worker(URL.createObjectURL(new Blob(["
        "'fetch(\"http://example.org/armctl-studio-check\").catch(() => 0)'],"
        " {type: 'text/javascript'})))"
    )
    wait("the worker's request at the proxy", page.outbound.of_the_page, timeout=10)
    assert page.outbound.of_the_page()[0].startswith("GET http://example.org/armctl-studio-check")


def _a_websocket_without_the_token_or_from_another_origin_is_refused(page):
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    app = page.app
    before = app.refused
    for path, origin in ((f"/{'x' * 24}", None), (f"/{app.token}", "http://example.org")):
        headers = {"Origin": origin} if origin else None
        with connect(f"ws://127.0.0.1:{app.port}{path}", subprotocols=[f"viser-v{__import__('viser').__version__}"],
                     additional_headers=headers) as ws:  # fmt: skip
            with pytest.raises(ConnectionClosed):
                ws.recv(timeout=10)
    assert app.refused == before + 2


STEPS = (
    _the_3d_view_is_drawn,
    _a_gain_slider_moved_changes_the_charts,
    _a_saved_scenario_runs_to_the_record_the_page_shows,
    _a_broken_gain_is_reported_as_a_divergence_and_the_page_goes_on,
    _no_request_of_the_page_left_the_machine,
    _a_websocket_without_the_token_or_from_another_origin_is_refused,
)


def test_the_studio_in_a_browser(page):
    """Every step on the one page, in order (module docstring)."""
    for step in STEPS:
        step(page)
        requests(page)  # read the page's log before the websocket's frames pile up
