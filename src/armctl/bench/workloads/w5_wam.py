"""W5: the 7-DoF WAM pose run of 001 Figure 4.5 against MuJoCo and roboticstoolbox-python."""

import atexit
import shutil
import tempfile
from pathlib import Path

import numpy as np

from armctl.bench import Entry, Skip, Workload

from ._common import SHARED_WAM_URDF, max_dev
from .targets import TOL_WAM

WAM_SCENARIO = "wam7-gyro-pose"  # 001 Figure 4.5, shipped with armctl
WAM_SAMPLE = 0.001  # the trajectories are compared at 1 kHz


def _wam_setup(t1: float):
    """The scenario, run for ``t1`` s with its states saved at 1 kHz."""
    from armctl.scenario import build, load_scenario

    scn = load_scenario(WAM_SCENARIO, [f"simulation.duration={t1!r}"])
    every = int(round(WAM_SAMPLE / scn.data["simulation"]["dt"]))
    scn = load_scenario(
        WAM_SCENARIO, [f"simulation.duration={t1!r}", f"simulation.save_every={every}"]
    )
    return scn, build(scn)


def _armctl_wam(t1: float):
    def prepare():
        from armctl.sim import simulate

        _, s = _wam_setup(t1)

        def run():
            tr = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim)
            return np.asarray(tr.q)

        return run

    return prepare


def _wam_numbers(t1: float) -> dict:
    """The scenario's law as numbers for the peers (robot data, gains, targets, step)."""
    from armctl.robots import end_effector_position

    from .wam_law import PoseLaw

    scn, s = _wam_setup(t1)
    c, robot = s.controller, s.plant.robot
    Ko = np.asarray(c.potential.Ko)
    if not np.allclose(Ko, Ko[0, 0] * np.eye(3)):
        raise Skip("the peers' law takes K_o = k I only")
    d = scn.data["controller"]
    position_gyro, orientation_gyro = c.gyroscopic
    start = np.asarray(end_effector_position(robot, np.asarray(d["start_q"], dtype=float)))
    law = PoseLaw(
        target=np.asarray(d["target"], dtype=float),
        Rbar=np.asarray(c.potential.target_rotation, dtype=float),
        Kp=np.asarray(c.potential.position.Kp, dtype=float),
        ko_pot=float(Ko[0, 0]),
        Cd=np.asarray(c.Cd, dtype=float),
        kp_gyro=float(position_gyro.k),
        ko_gyro=float(orientation_gyro.k),
        start=start,
        rho=float(d["rho"]),
    )
    return {"law": law, "robot": robot, "q0": np.asarray(s.q0), "dt": s.sim["dt"]}


def _mujoco_wam(t1: float):
    def prepare():
        from . import wam_mujoco

        w = _wam_numbers(t1)
        if SHARED_WAM_URDF.exists():
            path, base = SHARED_WAM_URDF, (0.0, 0.0, 0.346)
        else:  # no shared/ beside the checkout: armctl's own export of the arm
            from armctl.robots import robot_to_urdf

            folder = tempfile.mkdtemp(prefix="armctl-bench-w5-")
            atexit.register(shutil.rmtree, folder, ignore_errors=True)
            path = Path(folder) / "wam7.urdf"
            path.write_text(robot_to_urdf(w["robot"].replace(tool=np.eye(4))))
            base = (0.0, 0.0, 0.0)
        model = wam_mujoco.load_model(path, w["dt"])
        every = int(round(WAM_SAMPLE / w["dt"]))
        law, q0 = w["law"], w["q0"]
        return lambda: wam_mujoco.simulate(model, law, q0, t1, base=base, every=every)[1]

    return prepare


def _rtb_wam(t1: float):
    def prepare():
        try:
            import roboticstoolbox  # noqa: F401
        except Exception as err:  # not installed, or does not import on this Python
            raise Skip(
                f"roboticstoolbox-python does not import here: {type(err).__name__}: {err}"
            ) from None
        from . import wam_rtb

        w = _wam_numbers(t1)
        robot = w["robot"]
        arm = wam_rtb.make_robot(
            np.asarray(robot.dh),
            np.asarray(robot.mass),
            np.asarray(robot.com),
            np.asarray(robot.body_inertia()),
            np.asarray(robot.tool),
        )
        law, q0 = w["law"], w["q0"]
        return lambda: wam_rtb.simulate(arm, law, q0, t1, dt=WAM_SAMPLE)[1]

    return prepare


def w5(quick: bool) -> Workload:
    t1 = 0.5 if quick else 10.0
    return Workload(
        "W5",
        f"`{WAM_SCENARIO}`, the 7-DoF WAM pose run of 001 Figure 4.5 (transpose Jacobian, "
        "K_p = 10 I, K_o = I, position and orientation gyroscopic terms k_p = 30, k_o = 10, "
        f"rho = 100), {t1:g} s, control inside the integrator, RK4 at 0.5 ms, compared at 1 kHz",
        [
            Entry("armctl", _armctl_wam(t1), kind="armctl"),
            Entry(
                "mujoco",
                _mujoco_wam(t1),
                check=max_dev("armctl"),
                tolerance=TOL_WAM,
                first_call_counts=True,
                note="MuJoCo RK4, the law in mjcb_control (called at every RK4 stage)",
            ),
            Entry(
                "roboticstoolbox",
                _rtb_wam(t1),
                check=max_dev("armctl"),
                tolerance=TOL_WAM,
                first_call_counts=True,
                note="DHRobot.fdyn, RK45 rtol 1e-7 atol 1e-9, torque callback",
            ),
        ],
        note=("--quick runs 0.5 s of the 10 s; " if quick else "")
        + "RK4 at 1 ms diverges on this arm (light wrist, C_d7 = 0.1), hence the scenario's 0.5 ms",
    )


# -- W6: dynamics kernels against Pinocchio ---------------------------------------------------
