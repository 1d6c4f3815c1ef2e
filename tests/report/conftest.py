"""One cheap report shared by the tests of this folder: ``pera3-circle-sim`` alone (the
000 §5.2 topic, one 20 s simulation), made once per session."""

import pytest
from _report_helpers import SCENARIO

from armctl.report import Report, reproduce


@pytest.fixture(scope="session")
def circle_report(tmp_path_factory) -> Report:
    return reproduce(tmp_path_factory.mktemp("report") / "r", only=[SCENARIO])
