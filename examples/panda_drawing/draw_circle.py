"""The stock Franka Panda (a URDF as written, 7 joints) draws a circle on an upright canvas by
the inverse-free method: thesis 001's transpose-Jacobian law with the gyroscopic force (3.13)
and the single-axis orientation potential (4.23), in armctl's 200 Hz drawing loop.  No
inverse kinematics: the arm starts at rest from a hand-picked pose and is pulled onto the
curve during the first lap; the canvas arrives at 15 s and the second lap is judged.

    .venv/bin/python examples/panda_drawing/draw_circle.py

Needs the ``example-robot-data`` wheel (armctl's dev extra).  The joint-reference methods
(plain, heuristic, force) need the PERA set-ups of :func:`armctl.drawing.drawing_task` and
are not run here.
"""

import sys
import sysconfig
from pathlib import Path

import jax.numpy as jnp
import numpy as np

import armctl  # noqa: F401  (float64)
from armctl.contact import Canvas, MarkerHolder
from armctl.control import SaturatedPBC
from armctl.drawing import (
    DrawingSetup,
    InverseFreeParams,
    drawing_metrics,
    run_drawing,
    run_ink,
)
from armctl.references import CanvasFrame, Circle, ClosedCurveField, SetPoint
from armctl.robots import load_urdf
from armctl.sim import Plant

#: The hand-picked start: elbow bent, hand in front of the base (rad).
READY = (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)
#: The marker along the hand's z axis, the canvas 1 cm in front of the start's tool point.
MARKER_AXIS = (0.0, 0.0, 1.0)


def panda_urdf() -> Path:
    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
    path = root / "panda_description/urdf/panda.urdf"
    if not path.is_file():
        raise SystemExit("needs the example-robot-data wheel: pip install 'armctl[dev]'")
    return path


def setup() -> tuple[DrawingSetup, Circle]:
    robot = load_urdf(panda_urdf(), tip="panda_hand", check=False)
    n = robot.n
    q0 = jnp.asarray(READY)
    x0 = robot.tool_frame(q0)[:3, 3]
    frame = CanvasFrame(origin=(float(x0[0]) + 0.01, 0.0, 0.0), normal=(1.0, 0.0, 0.0))
    shape = Circle(radius=0.1, center=(0.0, float(x0[2]) - 0.1), canvas=frame, period=15.0)
    law = InverseFreeParams(
        field=ClosedCurveField.from_shape(shape, speed=0.06, convergence=5.0),
        frame=frame,
        stiffness=800.0,
        drive=3.0,
        gyroscopic=300.0,
        normal_stiffness=800.0,
        task_damping=20.0,
        joint_damping=jnp.full(n, 0.5),
        orientation=4.0,
    )
    # the loop holds a joint-space law too (unused by the inverse-free method)
    hold = SaturatedPBC(
        robot=robot, alpha=np.full(n, 2.0), beta=np.full(n, 20.0), Kc=np.eye(n), Rc=0.5 * np.eye(n)
    )
    s = DrawingSetup(
        plant=Plant(robot, viscous=np.full(n, 0.5)),
        controller=hold,
        reference=SetPoint(q0),
        q0=q0,
        qd0=jnp.zeros(n),
        canvas=Canvas(frame=frame, present_from=15.0, arrival=1.0),
        marker=MarkerHolder(axis=MARKER_AXIS),
        method=3,
        inverse_free=law,
        duration=30.0,
        substeps=2,
    )
    return s, shape


def main() -> dict:
    s, shape = setup()
    run = run_drawing(s)
    ink = run_ink(run).window(15.0, 30.0)
    m = drawing_metrics(ink, np.asarray(shape.points(2000)))
    m["gyro_power_max_w"] = float(np.max(np.abs(run.gyro_power)))
    m["torque_peak_ratio_max"] = float(
        np.max(np.max(np.abs(run.u), axis=0) / np.asarray(s.plant.robot.torque_limits))
    )
    return m


if __name__ == "__main__":
    m = main()
    for key in ("coverage", "chamfer_m", "force_mean_n", "force_std_n", "force_max_n",
                "gyro_power_max_w", "torque_peak_ratio_max"):  # fmt: skip
        print(f"{key:24s} {m[key]:.4g}")
    sys.exit(0)
