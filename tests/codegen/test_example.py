"""``examples/realtime_c``: builds with ``make``, runs the generated period at 1 kHz against
the generated plant for a few seconds, and runs clean under ASan + UBSan."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "realtime_c"


def _make(tmp_path, *targets, **vars):
    args = ["make", "-C", str(EXAMPLE), f"OUT={tmp_path}", f"PYTHON={sys.executable}"]
    args += [f"{k}={v}" for k, v in vars.items()] + list(targets)
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


def _sanitizer_works(tmp_path) -> bool:
    src = tmp_path / "probe.c"
    src.write_text("int main(void) { return 0; }\n")
    res = subprocess.run(
        ["cc", "-fsanitize=address,undefined", str(src), "-o", str(tmp_path / "probe")],
        capture_output=True,
    )
    if res.returncode != 0:
        return False
    return subprocess.run([str(tmp_path / "probe")], capture_output=True).returncode == 0


def _stats(out: str) -> dict[str, str]:
    return {line.split()[0]: line for line in out.splitlines() if line.strip()}


@pytest.fixture(scope="module")
def built(tmp_path_factory, needs_cc):
    import shutil

    if shutil.which("make") is None:
        pytest.skip("no make on this machine")
    out = tmp_path_factory.mktemp("realtime_c")
    res = _make(out, "all")
    assert res.returncode == 0, res.stderr
    return out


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
