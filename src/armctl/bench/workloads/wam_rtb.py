"""Peer: roboticstoolbox-python integrating the WAM with ``fdyn`` and a torque callback.

The arm is an rtb ``DHRobot`` of ``RevoluteDH`` links with Barrett's standard DH rows and
inertial data (motor inertia and friction zero), the tool the wrist centre; the callback
evaluates the pose law from ``fkine``, ``jacob0`` and ``gravload``, and ``fdyn`` integrates
with SciPy's RK45 (its default) at tolerances tight enough to agree with the other runs.
"""

import numpy as np

from .wam_law import PoseLaw


def make_robot(dh, mass, com, inertia, tool):
    """``dh`` rows (alpha, a, d, offset), per-body mass, CoM (n, 3), tensor about CoM (n, 3, 3)."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    links = [
        rtb.RevoluteDH(
            d=float(d),
            a=float(a),
            alpha=float(alpha),
            offset=float(off),
            m=float(m),
            r=np.asarray(r, dtype=float),
            I=np.asarray(I, dtype=float),
            Jm=0.0,
            G=1.0,
            B=0.0,
            Tc=[0.0, 0.0],
        )
        for (alpha, a, d, off), m, r, I in zip(dh, mass, com, inertia)
    ]
    return rtb.DHRobot(
        links, name="wam7", tool=SE3(np.asarray(tool, dtype=float)), gravity=[0, 0, -9.81]
    )


def simulate(robot, law: PoseLaw, q0, t1: float, dt: float, rtol=1e-7, atol=1e-9):
    """``robot.fdyn`` from rest at q0; the result sampled every ``dt``."""

    def torque(robot, t, q, qd):
        T = robot.fkine(q)
        J = robot.jacob0(q)
        return law.torque(T.t, T.R, J[:3], J[3:], qd, robot.gravload(q))

    out = robot.fdyn(
        t1,
        np.asarray(q0, dtype=float),
        torque,
        dt=dt,
        solver="RK45",
        solver_args={"rtol": rtol, "atol": atol},
    )
    return np.asarray(out.t), np.asarray(out.q)
