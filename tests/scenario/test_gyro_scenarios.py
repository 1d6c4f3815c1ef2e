"""Scenario files of thesis 001: they validate, build, and carry the thesis's numbers."""

import jax.numpy as jnp
import numpy as np
import pytest

from armctl.control import (
    JointGyroscopicControl,
    LogCoshPotential,
    PlanarPose,
    QuadraticPotential,
    TransposeJacobian,
)
from armctl.control import task_field as controller_field
from armctl.errors import ScenarioError
from armctl.references import AffineField, Circular, Rectilinear
from armctl.scenario import CONTROLLERS, REFERENCES, build, load_scenario, scenario_names
from armctl.scenario._types._task_space import path_metrics
from armctl.scenario.parts import family_of
from armctl.sim import Trajectory

GYRO_SCENARIOS = (
    "planar3-tj-initials",
    "planar3-gyro-initials",
    "planar2-gyro-kg-sweep",
    "planar2-gyro-rho-sweep",
    "planar3-gyro-circle",
    "planar3-se2-line",
    "planar2-joint-gyro",
)


def test_types_are_registered():
    assert {"transpose_jacobian", "joint_gyroscopic"} <= set(CONTROLLERS)
    assert "none" in REFERENCES
    assert set(GYRO_SCENARIOS) <= set(scenario_names())
    assert "planar2-free" not in scenario_names()  # the robot file is not a scenario


@pytest.mark.parametrize("name", GYRO_SCENARIOS)
def test_gyro_scenarios_validate_and_build(name):
    scn = load_scenario(name)
    setup = build(scn)
    assert setup.reference is None
    assert scn.description and "\n" not in scn.description
    assert setup.q0.shape == (scn.robot.n,)


def test_fig37_scenario_has_the_thesis_set_up():
    setup = build(load_scenario("planar2-gyro-kg-sweep"))
    c = setup.controller
    assert isinstance(c, TransposeJacobian) and isinstance(c.potential, LogCoshPotential)
    np.testing.assert_allclose(c.potential.target, [0.39, 0.204])
    np.testing.assert_allclose(c.potential.k, [3.0, 3.0])
    np.testing.assert_allclose(c.potential.lam, [5.0, 5.0])
    np.testing.assert_allclose(c.Cd, 0.5 * np.eye(2))
    (g,) = c.gyroscopic
    assert float(g.k) == 100.0
    assert isinstance(g.field, AffineField) and isinstance(g.field.base, Rectilinear)
    assert float(g.field.base.rho) == 100.0
    # the line starts at x(q0) = (0.21, -0.32) and ends at the target
    curve = np.asarray(g.field.curve(2))
    np.testing.assert_allclose(curve, [[0.21, -0.32], [0.39, 0.204]], atol=1e-12)
    np.testing.assert_allclose(setup.q0, [-np.pi / 2, np.pi / 2])


def test_overrides_select_the_sweep_members():
    c = build(load_scenario("planar2-gyro-kg-sweep", ["controller.gyro_gain=20"])).controller
    assert float(c.gyroscopic[0].k) == 20.0
    c = build(load_scenario("planar2-gyro-kg-sweep", ["controller.gyro_gain=0"])).controller
    assert c.gyroscopic == ()
    c = build(load_scenario("planar2-gyro-rho-sweep", ["controller.rho=3"])).controller
    assert float(c.gyroscopic[0].field.base.rho) == 3.0


def test_circle_and_pose_scenarios():
    c = build(load_scenario("planar3-gyro-circle")).controller
    f = c.gyroscopic[0].field
    assert isinstance(f.base, Circular)
    np.testing.assert_allclose(f.centre, [0.2965, -0.2995])
    assert (float(f.base.radius), float(f.base.alpha), float(f.base.beta)) == (0.18, 100.0, 5.0)
    pose = build(load_scenario("planar3-se2-line")).controller
    assert isinstance(pose.task, PlanarPose) and isinstance(pose.potential, QuadraticPotential)
    np.testing.assert_allclose(pose.potential.Kp, 8.0 * np.eye(3))
    np.testing.assert_allclose(pose.Cd, np.diag([1.0, 0.6, 0.6]))
    assert pose.gyroscopic[0].field.dim == 3 and float(pose.gyroscopic[0].k) == 200.0
    jg = build(load_scenario("planar2-joint-gyro")).controller
    assert isinstance(jg, JointGyroscopicControl)
    np.testing.assert_allclose(jg.qbar_dot, [0.2, 0.2])


ELLIPSE = """
description = "a user's path: half an ellipse from a start to a target"

[robot]
name = "planar3"

[controller]
type = "transpose_jacobian"
target = [0.30, -0.10]
Kp = [5, 5]
Cd = [0.7, 0.7, 0.7]
gyro_gain = 100
field = "ellipse"
centre = [0.30, -0.30]
semi_axes = [0.25, 0.20]
angle = 0
alpha = 50
beta = 3

[reference]
type = "none"

[initial]
q = [-1.2, 1.0, 0.4]

[simulation]
duration = 8
"""


def test_a_user_defines_an_ellipse_without_python(tmp_path):
    p = tmp_path / "ellipse.toml"
    p.write_text(ELLIPSE)
    scn = load_scenario(str(p))
    c = build(scn).controller
    field = c.gyroscopic[0].field
    pts = np.asarray(field.curve(100))
    np.testing.assert_allclose(
        ((pts[:, 0] - 0.30) / 0.25) ** 2 + ((pts[:, 1] + 0.30) / 0.20) ** 2, 1.0, atol=1e-12
    )
    assert controller_field(scn.model, scn.data["controller"]) is not None


GYRO = 'Cd = [0.7, 0.7, 0.7]\ngyro_gain = 100\nfield = "{}"'


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("Cd = [0.7, 0.7, 0.7]", GYRO.format("line"), "needs 'start'"),
        ("Cd = [0.7, 0.7, 0.7]", GYRO.format("circle"), "needs 'centre', 'radius'"),
        ("Cd = [0.7, 0.7, 0.7]", "Cd = [0.7, 0.7, 0.7]\ngyro_gain = 100", "needs a 'field'"),
        ("target = [0.30, 0.30]", "target = [0.30, 0.30, 0.0]", "'target' must have 2 entries"),
        ('potential = "quadratic"', 'potential = "logcosh"', "needs 'lambda'"),
    ],
)
def test_path_mistakes_are_one_clear_error(tmp_path, old, new, message):
    from armctl.scenario.parts import scenario_path

    text = scenario_path("planar3-tj-initials").read_text()
    assert old in text
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new))
    with pytest.raises(ScenarioError, match=message) as info:
        build(load_scenario(str(p)))
    assert "bad.toml" in str(info.value) and "\n" not in str(info.value)


def test_path_metrics_of_a_hand_made_run():
    """metrics.json keys of the task-space runs on a trajectory whose answers are known."""
    scn = load_scenario("planar3-gyro-circle")
    k = 50
    t = np.linspace(0, 1, k)
    ang = np.linspace(-1.2, 1.1, k)
    r = 0.18 + 0.01 * np.sin(np.linspace(0, np.pi, k))  # 1 cm bulge at the middle
    ee = np.stack([0.2965 + r * np.cos(ang), -0.2995 + r * np.sin(ang), np.zeros(k)], 1)
    u = np.zeros((k, 3))
    u[10, 1] = -2.84
    z = np.zeros((k, 3))
    traj = Trajectory(
        t=t, q=z, qd=z, p=z, P=z, u=u, u_applied=u, x_c=np.zeros((k, 0)), q_ref=z, qd_ref=z,
        qdd_ref=z, ee=ee, ee_rotation=np.broadcast_to(np.eye(3), (k, 3, 3)), energy=t,
        lyapunov=t, power=t, work_checks=np.zeros((k, 1)), diverged_at=jnp.asarray(np.nan),
    )  # fmt: skip
    m = path_metrics(scn.model, scn.data["controller"], traj)
    assert m["max_path_deviation_m"] == pytest.approx(0.01, abs=1e-4)
    assert m["max_abs_torque"] == 2.84
    assert m["final_distance_m"] == pytest.approx(np.hypot(ee[-1, 0] - 0.38, ee[-1, 1] + 0.14))
    assert m["max_abs_work_check"] == 0.0
    assert "max_orientation_error_deg" not in m
    pose = load_scenario("planar3-se2-line")
    m = path_metrics(pose.model, pose.data["controller"], traj)
    assert m["max_orientation_error_deg"] == 0.0


def test_the_controller_type_reports_its_own_metrics():
    def report(scn, traj):
        family = family_of(scn.controller_type)
        return None if family is None else family.report(scn.model, scn.data["controller"], traj)

    k = 40
    t = np.linspace(0, 30, k)
    ang = np.radians(np.where(t >= 20, 3.0 * np.sin(t), 45.0))  # qd at +-3 deg of (1, 1) late
    qd = np.stack([np.cos(np.pi / 4 + ang), np.sin(np.pi / 4 + ang)], 1)
    z = np.zeros((k, 2))
    traj = Trajectory(
        t=t, q=z, qd=qd, p=z, P=z, u=z, u_applied=z, x_c=np.zeros((k, 0)), q_ref=z, qd_ref=z,
        qdd_ref=z, ee=np.zeros((k, 3)), ee_rotation=np.broadcast_to(np.eye(3), (k, 3, 3)),
        energy=t, lyapunov=t, power=t, work_checks=np.zeros((k, 1)),
        diverged_at=jnp.asarray(np.nan),
    )  # fmt: skip
    m = report(load_scenario("planar2-joint-gyro"), traj)
    late = 3.0 * np.sin(t[t >= 20])
    assert m["theta_min_deg"] == pytest.approx(late.min()) and m["theta_max_deg"] == pytest.approx(
        late.max()
    )
    assert report(load_scenario("pera3-circle-sim"), traj) is None
