"""WAM pose scenarios (thesis 001 §3.5, §4.3-4.5): the scenario keys for 3-D pose
tasks build the laws (4.11), (4.12) corrected and (4.13)/(4.16), refuse mistakes with one line,
start where the thesis prints, do no gyroscopic work along a run and reach the target pose.

The full-horizon reaches are long runs (``slow``); the default suite runs one short closed
loop of the full law (4.16) on the 7-DoF WAM for the work and storage-function checks.
"""

from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import fast_jit
from armctl.analysis import axis_tilt_deg, rotation_angle_deg
from armctl.control import OrientationGyroscopic, Pose3D, PosePotential, TaskGyroscopic
from armctl.errors import ArmctlError, GainError, ScenarioError
from armctl.scenario import build, load_scenario, scenario_from_dict, scenario_names
from armctl.scenario._types._task_space import path_metrics
from armctl.sim import Trajectory
from armctl.sim._simulate import SimConfig, _simulate_core

WAM7 = ("wam7-tj-pose", "wam7-tj-axis", "wam7-gyro-pose", "wam7-gyro-axis")
WAM4 = ("wam4-gyro-line", "wam4-gyro-line-fig312")
Q0 = [-3.11, 2.28, -1.44, 2.18, -0.91, 1.27, 2.10]
#: the thesis prints x(t0) = (-0.30, 0.30, -0.30) m, R(t0) = I to two digits (001 section 4.3)
X0_PRINTED, X0_DIGITS = np.array([-0.30, 0.30, -0.30]), 0.005
#: the assumed 4-DoF lab frame puts x(t0) this close to the printed (-0.358, 0.019, 0.288) m
X0_WAM4_PRINTED, X0_WAM4_TOL = np.array([-0.358, 0.019, 0.288]), 0.035
#: the closed-loop checks run this long (the scenarios run 8-10 s)
SHORT_HORIZON_S = 5.0
#: by then: position within 2 cm (2 % of the 0.96 m reach), orientation within 3 deg
REACH_SHORT_M, REACH_SHORT_DEG = 0.02, 3.0
#: and the storage function has fallen below this fraction of its start
STORAGE_FALL = 1e-3
#: max |qdot^T tau_g| along a run relative to max|u| max|qdot|: float64 round-off, with room
WORK_RUN_TOL = 1e-12
#: |qdot^T tau_g| relative to |qdot| |tau_g| along a run: float64 round-off
WORK_REL_TOL = 1e-12
#: storage-function increase allowed per saved step (rk4 integration error; V ~ 5 J)
LYAPUNOV_STEP_TOL = 1e-9
SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "robots" / "wam"


def test_the_scenarios_are_shipped():
    assert set(WAM7 + WAM4) <= set(scenario_names())


@pytest.mark.parametrize("name", WAM7)
def test_wam7_scenarios_build_the_thesis_laws(name):
    scn = load_scenario(name)
    c = build(scn).controller
    assert isinstance(c.task, Pose3D) and isinstance(c.potential, PosePotential)
    np.testing.assert_allclose(c.potential.position.target, [-0.5, -0.5, 0.2])
    np.testing.assert_allclose(c.Cd, np.diag([2.5, 2.5, 0.5, 0.5, 0.1, 0.1, 0.1]))
    if name.endswith("pose"):
        np.testing.assert_allclose(c.potential.target_rotation, np.eye(3), atol=1e-15)
        np.testing.assert_allclose(c.potential.Ko, np.eye(3))
    else:
        np.testing.assert_allclose(c.potential.target_axis, [0, 0, 1])
        assert c.potential.axis == 2 and float(c.potential.gamma) == 1.0
    if "gyro" in name:
        pos, ori = c.gyroscopic
        assert isinstance(pos, TaskGyroscopic) and float(pos.k) == 30.0
        assert isinstance(ori, OrientationGyroscopic) and float(ori.k) == 10.0
        assert (ori.target_rotation is None) == name.endswith("axis")
        # the line runs from x(t0) to the target
        curve = np.asarray(pos.field.curve(2))
        x0 = np.asarray(scn.robot.tool_frame(jnp.asarray(Q0)))[:3, 3]
        np.testing.assert_allclose(curve, [x0, [-0.5, -0.5, 0.2]], atol=1e-12)
    else:
        assert c.gyroscopic == ()


@pytest.mark.parametrize("name", WAM7)
def test_wam7_start_is_the_printed_pose(name):
    """Wrist centre with frame 7's axes: x(t0) and R(t0) = I as printed (to two digits)."""
    scn = load_scenario(name)
    T = np.asarray(scn.robot.tool_frame(jnp.asarray(scn.data["initial"]["q"])))
    assert np.max(np.abs(T[:3, 3] - X0_PRINTED)) < X0_DIGITS
    assert np.max(np.abs(T[:3, :3] - np.eye(3))) < 2 * X0_DIGITS
    assert scn.model is scn.robot


@pytest.mark.parametrize("name", WAM4)
def test_wam4_sweep_and_assumed_lab_frame(name):
    scn = load_scenario(name)
    assert [m.data["controller"]["gyro_gain"] for m in scn.members] == [0, 10, 30, 50, 100]
    x0 = np.asarray(scn.robot.tool_frame(jnp.asarray([0, 0.52 * np.pi, 0, 0.72 * np.pi])))[:3, 3]
    assert np.linalg.norm(x0 - X0_WAM4_PRINTED) < X0_WAM4_TOL
    c = build(scn.members[3]).controller
    assert float(c.gyroscopic[0].k) == 50.0 and float(c.gyroscopic[0].field.base.rho) == 50.0
    np.testing.assert_allclose(c.potential.k, [15, 15, 15])
    np.testing.assert_allclose(c.potential.lam, [40, 40, 40])


# ---------------------------------------------------------------- one-line errors


def _scenario(controller=None, robot=None):
    c = {
        "type": "transpose_jacobian",
        "task": "position3d",
        "orientation": "full",
        "target": [-0.5, -0.5, 0.2],
        "target_rpy": [0, 0, 0],
        "Kp": [10, 10, 10],
        "Cd": [1.0] * 7,
    }
    c.update(controller or {})
    c = {k: v for k, v in c.items() if v is not None}
    return {
        "description": "test",
        "robot": robot or {"name": "wam7"},
        "controller": c,
        "reference": {"type": "none"},
        "simulation": {"duration": 1.0},
    }


BAD = [
    ({"target_rpy": None}, "needs one of 'target_rpy', 'target_rotation'"),
    ({"target_rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "needs one of"),
    ({"target_rpy": None, "target_rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}, "not a rotation"),
    ({"target_rpy": None, "target_rotation": [[1, 0, 0], [0, 1, 0]]}, "3x3"),
    ({"target_rpy": [0, 0]}, "expected 3 numbers, got 2"),
    ({"orientation": "axis", "target_rpy": None}, "needs 'target_axis'"),
    ({"orientation": "axis", "target_rpy": None, "target_axis": [0, 0, 0]}, "non-zero"),
    (
        {"orientation": "axis", "target_axis": [0, 0, 1]},
        "'target_rpy' is a key of orientation 'full'",
    ),
    ({"gamma": 2.0}, "'gamma' is a key of orientation 'axis'"),
    ({"task": "position", "target": [0.1, 0.2]}, "needs task = 'position3d'"),
    ({"orientation": "none", "target_rpy": None, "orientation_gyro_gain": 5}, "needs orientation"),
    ({"orientation": "sideways"}, "'sideways' is not one of none, full, axis"),
    ({"body_axis": "w"}, "'w' is not one of x, y, z"),
    ({"Ko": [1, 2]}, "Ko: expected 3 numbers (the diagonal) or a 3x3 matrix, got 2"),
]


@pytest.mark.parametrize(("change", "message"), BAD)
def test_pose_keys_refuse_mistakes_in_one_line(change, message):
    with pytest.raises(ScenarioError) as info:
        build(scenario_from_dict(_scenario(change)))
    text = str(info.value)
    assert message in text and "\n" not in text


def test_non_spd_orientation_gain_is_a_gain_error():
    with pytest.raises(GainError, match="Ko"):
        build(scenario_from_dict(_scenario({"Ko": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]})))


@pytest.mark.parametrize(
    ("robot", "message"),
    [
        ({"name": "wam7", "tool_offset": [0, 0]}, "expected [x, y, z] or [x, y, z, roll"),
        ({"name": "pera3-thesis", "base_offset": [0, 0, 1]}, "no base and tool frames"),
    ],
)
def test_robot_offsets_refuse_mistakes_in_one_line(robot, message):
    n = 3 if robot["name"].startswith("pera") else 7
    with pytest.raises(ArmctlError) as info:
        scenario_from_dict(_scenario({"Cd": [1.0] * n}, robot=robot))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_offsets_compose_with_the_robot_frames():
    scn = scenario_from_dict(
        _scenario(
            robot={
                "name": "wam7",
                "base_offset": [1, 2, 3, 0, 0, "pi/2"],
                "tool_offset": [0, 0, 0.1],
            }
        )
    )
    base = get_wam7()
    q = jnp.asarray(Q0)
    T0, T1 = np.asarray(base.tool_frame(q)), np.asarray(scn.robot.tool_frame(q))
    Rz = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    np.testing.assert_allclose(
        T1[:3, 3], Rz @ (T0[:3, 3] + 0.1 * T0[:3, 2]) + [1, 2, 3], atol=1e-12
    )


def get_wam7():
    from armctl.robots import get_robot

    return get_robot("wam7")


def test_a_urdf_arm_in_a_scenario_file(tmp_path):
    """[robot] file = a URDF (relative to the scenario), a pose target, no Python."""
    urdf = SHARED / "wam7dof_dh.urdf"
    if not urdf.is_file():
        pytest.skip("../shared/robots/wam is not beside the repository")
    text = (tmp_path / "arm.urdf").write_text(urdf.read_text())
    del text
    toml = tmp_path / "pose.toml"
    toml.write_text(
        'description = "URDF WAM, pose task"\n'
        '[robot]\nfile = "arm.urdf"\ntool_offset = [0, 0, -0.0609]\n'
        '[controller]\ntype = "transpose_jacobian"\ntask = "position3d"\norientation = "axis"\n'
        "target = [-0.5, -0.5, 0.546]\ntarget_axis = [0, 0, 1]\nKp = [10, 10, 10]\n"
        "Cd = [2.5, 2.5, 0.5, 0.5, 0.1, 0.1, 0.1]\n"
        '[reference]\ntype = "none"\n[simulation]\nduration = 1\n'
    )
    scn = load_scenario(str(toml))
    c = build(scn).controller
    assert isinstance(c.potential, PosePotential) and scn.robot.n == 7
    # the URDF's base sits 0.346 m below frame 0: positions shift, nothing else
    q = jnp.asarray(Q0)
    d = np.asarray(scn.robot.tool_frame(q)) - np.asarray(
        load_scenario("wam7-tj-axis").robot.tool_frame(q)
    )
    np.testing.assert_allclose(d[:3, 3], [0, 0, 0.346], atol=1e-12)
    np.testing.assert_allclose(d[:3, :3], 0, atol=1e-12)


# ---------------------------------------------------------------- closed loop


def _run(scn, duration: float, long: bool = False) -> Trajectory:
    """The scenario's own plant, law and step, for ``duration`` s, compiled quickly
    (``long``: keep LLVM's optimisation, for full-horizon runs)."""
    setup = build(scn)
    sim = dict(setup.sim)
    cfg = SimConfig(
        t1=duration,
        dt=sim["dt"],
        mode=sim["mode"],
        rate=sim["rate"],
        substeps=sim["substeps"],
        solver=sim["solver"],
        adaptive=sim["adaptive"],
        rtol=sim["rtol"],
        atol=sim["atol"],
        save_every=sim["save_every"],
        divergence_margin=1.0,
    )
    n = scn.robot.n
    core = fast_jit(
        lambda q0: _simulate_core(
            setup.plant, setup.controller, None, q0, jnp.zeros(n), jnp.zeros(0), cfg
        ),
        run_time_matters=long,
    )
    out = core(jnp.asarray(setup.q0))
    return Trajectory(**out, diverged_at=jnp.asarray(np.nan))


@pytest.mark.parametrize("name", ["wam7-gyro-pose", "wam7-gyro-axis"])
def test_scenario_gyroscopic_terms_do_no_work(name):
    """Each gyroscopic term the scenario builds (position (4.19), orientation (4.21)) has
    q_dot^T tau_g = 0 to round-off at random states within the joint stops (Theorem 4.3)."""
    from _dynamics_helpers import configurations, velocities

    scn = load_scenario(name)
    c = build(scn).controller
    Q = configurations(scn.model, n=16, seed=70)
    QD = velocities(scn.model, n=16, seed=71, scale=1.5)

    def work(q, qd):
        taus = c.work_terms(0.0, q, qd, None, None)
        return (
            jnp.stack([qd @ t for t in taus]),
            jnp.stack([jnp.linalg.norm(qd) * jnp.linalg.norm(t) for t in taus]),
        )

    w, scale = (np.asarray(x) for x in fast_jit(jax.vmap(work))(Q, QD))
    assert w.shape == (16, 2)
    assert np.min(scale) > 1e-6  # the terms act
    assert np.all(np.abs(w) <= WORK_REL_TOL * scale)


def _reached(scn, tr):
    c = scn.data["controller"]
    ee, R = np.asarray(tr.ee), np.asarray(tr.ee_rotation)
    pos = float(np.linalg.norm(ee[-1] - np.asarray(c["target"])))
    if c["orientation"] == "full":
        ori = float(rotation_angle_deg(R[-1], np.eye(3)))
    elif c["orientation"] == "axis":
        ori = float(axis_tilt_deg(R[-1], np.asarray(c["target_axis"])))
    else:
        ori = 0.0
    return pos, ori


#: the WAM-7 runs cost 30-80 s each on 2 cores (7 joints, 5000-10000 rk4 steps, a compile
#: each): run with --long; the default suite keeps the 4-DoF case
_LONG = {"wam7-gyro-pose", "wam7-gyro-axis", "wam7-tj-pose", "wam7-tj-axis"}


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.long) if n in _LONG else n for n in [*WAM7, WAM4[0]]]
)
def test_reach_converges_toward_the_target_pose(name):
    """Each scenario's own plant, law and step over SHORT_HORIZON_S (half the scenarios'
    horizon, to keep the suite short): the end effector is within REACH_SHORT_M of the target,
    the orientation error (angle or tilt) within REACH_SHORT_DEG, the storage function
    V = 1/2 q_dot^T M q_dot + U never rises and has fallen below STORAGE_FALL of V(t0), and
    every gyroscopic term's recorded q_dot^T tau_g is round-off.  (Over the full 10 s the
    runs end within 1 mm and 0.1 deg: docs/reproduction.md.)  The 4-DoF sweep runs its k = 50
    member (the thesis's "works well for both cases")."""
    scn = load_scenario(name)
    if scn.members:
        scn = scn.members[3]
    tr = _run(scn, SHORT_HORIZON_S, long=True)
    assert np.all(np.isfinite(np.asarray(tr.q)))
    pos, ori = _reached(scn, tr)
    m = path_metrics(scn.model, scn.data["controller"], tr)  # what metrics.json records
    assert abs(m["final_distance_m"] - pos) < 1e-12
    key = {"full": "final_orientation_error_deg", "axis": "final_tilt_deg"}.get(
        scn.data["controller"]["orientation"]
    )
    assert key is None or abs(m[key] - ori) < 1e-9
    assert pos < REACH_SHORT_M, pos
    assert ori < REACH_SHORT_DEG, ori
    V = np.asarray(tr.lyapunov)
    assert np.max(np.diff(V)) <= LYAPUNOV_STEP_TOL
    assert V[-1] < STORAGE_FALL * V[0]
    w = np.asarray(tr.work_checks)
    if "gyro" in name:
        assert w.shape[1] == (2 if name.startswith("wam7") else 1)
        scale = np.max(np.abs(np.asarray(tr.u))) * np.max(np.abs(np.asarray(tr.qd)))
        assert np.max(np.abs(w)) <= WORK_RUN_TOL * scale
