"""``examples/realtime_c``: builds with ``make``, runs the generated period at 1 kHz against
the generated plant for a few seconds, and runs clean under ASan + UBSan."""

import subprocess

import pytest
from _codegen_helpers import make_example as _make
from _codegen_helpers import sanitizer_works as _sanitizer_works


def _stats(out: str) -> dict[str, str]:
    return {line.split()[0]: line for line in out.splitlines() if line.strip()}


@pytest.fixture(scope="module")
def built(realtime_example):
    return realtime_example


def test_example_runs_at_1khz(built):
    res = subprocess.run([str(built / "realtime"), "2", "1000"], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    stats = _stats(res.stdout)
    assert stats["periods"].startswith("periods 2000 at 1000 Hz")
    assert "refused periods 0" in stats["saturated"]
    # tracking the set-point initialisation (5.12) after 2 s, not diverging
    assert float(stats["final"].split()[-2]) < 0.05


def test_example_sanitizers_clean(built, tmp_path):
    if not _sanitizer_works(tmp_path):
        pytest.skip("the C compiler has no ASan/UBSan runtime")
    res = _make(built, "sanitize", SECONDS=1)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "ERROR: AddressSanitizer" not in res.stderr
    assert "runtime error" not in res.stderr
    assert "periods 1000 at 1000 Hz" in res.stdout


def test_example_holds_the_arm_after_a_refused_period(built):
    """A NaN reading in period 500: the period refuses it, the loop latches the hold law
    (CTL(hold)) for the remaining periods, the arm stays put and finite, and the example
    exits 1."""
    res = subprocess.run([str(built / "realtime"), "2", "1000", "500"], capture_output=True,
                         text=True)  # fmt: skip
    assert res.returncode == 1, res.stdout + res.stderr
    assert "period 500: status 1: holding the arm" in res.stderr
    stats = _stats(res.stdout)
    assert "refused periods 1, held periods 1500" in stats["saturated"]
    assert stats["final"].split()[-2] != "nan"
