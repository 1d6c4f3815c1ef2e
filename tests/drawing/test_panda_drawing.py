"""The stock Panda draws a circle by the inverse-free method (examples/panda_drawing): a
7-joint URDF arm in the drawing loop, no inverse kinematics.  A long test (a 7-joint loop
compiles for about half a minute)."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "panda_drawing" / "draw_circle.py"


@pytest.mark.long
def test_the_panda_draws_the_circle_without_inverse_kinematics():
    pytest.importorskip("cmeel")
    spec = importlib.util.spec_from_file_location("draw_circle", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    m = module.main()
    assert m["coverage"] > 0.95 and m["chamfer_m"] < 1e-3
    assert m["force_mean_n"] == pytest.approx(1.0, abs=0.2)  # the [force] target
    assert m["gyro_power_max_w"] < 1e-9
    assert m["torque_peak_ratio_max"] < 1.0
