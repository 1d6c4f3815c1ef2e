"""The reproduction report in a real browser: ``reproduce(out, only=["pera3-circle-sim"])``,
then headless Chromium opens ``index.html`` and checks every image loaded, every local
link and source resolves, nothing points off the machine, and the summary's counts are the
:class:`~armctl.report.Report`'s.

Skipped (with the reason) where Chromium, chromedriver or selenium is missing, except under
``ARMCTL_REQUIRE_BROWSER=1`` (``make test``), where a missing browser fails.
"""

import os
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from _browser import browser, missing
from _report_helpers import SCENARIO

from armctl.cli.main import main
from armctl.report import VERDICTS, Report, verdict_id


@pytest.fixture(scope="module")
def report(circle_report) -> Report:
    why = missing()
    if why:
        if os.environ.get("ARMCTL_REQUIRE_BROWSER") == "1":
            pytest.fail(f"ARMCTL_REQUIRE_BROWSER=1 but {why}")
        pytest.skip(why)
    return circle_report


def _load(driver, index: Path) -> None:
    driver.get(index.resolve().as_uri())
    driver.execute_script("return document.readyState")


def test_the_page_loads_every_image_and_resolves_every_local_reference(report, tmp_path):
    index = report.index
    with browser() as driver:
        _load(driver, index)
        images = driver.execute_script(
            "return Array.from(document.images).map(i => [i.src, i.complete, i.naturalWidth])"
        )
        refs = driver.execute_script(
            "return Array.from(document.querySelectorAll('[src], [href]'))"
            ".map(e => e.getAttribute('src') || e.getAttribute('href'))"
        )
        ids = set(driver.execute_script("return Array.from(document.querySelectorAll('[id]')).map(e => e.id)"))  # fmt: skip
        shot = tmp_path / "report.png"
        driver.save_screenshot(str(shot))
    assert len(images) >= 4  # the topic's three figures and its animation
    assert any(src.endswith(f"/{SCENARIO}.gif") for src, _, _ in images)
    assert [src for src, done, width in images if not (done and width > 0)] == []
    assert shot.stat().st_size > 10_000
    for ref in refs:
        url = urlparse(ref)
        assert url.scheme in ("", "file"), f"{ref} leaves the machine"
        if ref.startswith("#"):
            assert ref[1:] in ids, f"anchor {ref} has no target"
        else:
            assert (index.parent / unquote(url.path)).is_file(), f"{ref} does not resolve"


def test_the_summary_in_the_page_is_the_reports(report):
    with browser() as driver:
        _load(driver, report.index)
        shown = {v: driver.find_element("id", f"count-{verdict_id(v)}").text for v in VERDICTS}
        total = driver.find_element("id", "count-all").text
    assert shown == {v: str(report.counts[v]) for v in VERDICTS}
    assert int(total) == len(report.outcomes) > 0
    # the run this test made judged its claims: nothing is left "not run" or in error
    assert report.counts["agrees"] >= 1 and report.counts["error"] == 0


def test_the_command_reuses_the_finished_run_and_says_where_the_page_is(report, capsys):
    assert main(["reproduce", "--only", SCENARIO, "--out", str(report.out), "-q"]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {report.index}" in printed
    assert "0 run, 1 reused" in printed
