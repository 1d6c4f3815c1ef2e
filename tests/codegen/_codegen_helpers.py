"""Named tolerances and the error measure of the generated-C tests."""

import subprocess
import sys
from pathlib import Path

import numpy as np

#: generated C against the JAX function at one state: max |c - j| <= EQUAL_RTOL max |j|
EQUAL_RTOL = 1e-12
#: a whole fixed-step run in C against the JAX run (same norm-wise relative measure)
RUN_RTOL = 1e-10
#: random states per comparison
STATES = 1000


def rel_err(c, j) -> float:
    """Norm-wise relative difference max |c - j| / max |j| (the difference when j = 0)."""
    c, j = np.asarray(c, dtype=float), np.asarray(j, dtype=float)
    if not j.size:
        return 0.0
    scale = float(np.max(np.abs(j)))
    diff = float(np.max(np.abs(c - j)))
    return diff / scale if scale > 0 else diff


EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "realtime_c"


def make_example(out, *targets, **vars):
    """``make`` in ``examples/realtime_c`` with ``OUT=out`` and this Python."""
    args = ["make", "-C", str(EXAMPLE), f"OUT={out}", f"PYTHON={sys.executable}"]
    args += [f"{k}={v}" for k, v in vars.items()] + list(targets)
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


def sanitizer_works(tmp_path) -> bool:
    """Whether ``cc -fsanitize=address,undefined`` builds a program that runs."""
    src = tmp_path / "probe.c"
    src.write_text("int main(void) { return 0; }\n")
    res = subprocess.run(
        ["cc", "-fsanitize=address,undefined", str(src), "-o", str(tmp_path / "probe")],
        capture_output=True,
    )
    if res.returncode != 0:
        return False
    return subprocess.run([str(tmp_path / "probe")], capture_output=True).returncode == 0
