"""Arms from URDF under armctl's controllers: a prismatic-joint arm and the stock Panda run PBC."""

import math
import re

import jax.numpy as jnp
import numpy as np
import pytest
from _corpus import package_root
from test_urdf_chain import PRISMATIC_URDF

from armctl.control import SaturatedPBC
from armctl.errors import InputError
from armctl.references import SetPoint
from armctl.robots import (
    check_reachable,
    gravity_torque,
    joint_friction,
    load_urdf,
    reach_radius,
    require_reachable,
    robot_from_urdf,
)
from armctl.sim import Plant, simulate

#: storage-function increase allowed between samples (integration error of an RK4 run at 5 ms), J
TOL_STORAGE_INCREASE = 1e-9


def run_saturated_pbc(robot, q_d, q0, t1):
    viscous, coulomb = joint_friction(robot)
    plant = Plant(robot, viscous=viscous, coulomb=coulomb, saturate=True)
    n = robot.n
    # alpha below the effort limits minus gravity, so the command never saturates
    ctrl = SaturatedPBC(
        robot=robot, alpha=np.full(n, 2.0), beta=np.full(n, 20.0), Kc=np.eye(n), Rc=np.eye(n) * 0.5
    )
    run = simulate(
        plant, ctrl, SetPoint(jnp.asarray(q_d)), jnp.asarray(q0), t1=t1, dt=0.005, solver="rk4"
    )
    return run


def test_prismatic_arm_runs_saturated_pbc():
    robot = robot_from_urdf(PRISMATIC_URDF, "slide.urdf")
    q_d = np.array([0.1, 0.3, -0.4])
    run = run_saturated_pbc(robot, q_d, np.array([0.0, 0.0, 0.0]), t1=2.0)
    assert np.isnan(float(run.diverged_at))
    L = np.asarray(run.lyapunov)
    assert np.max(np.diff(L)) <= TOL_STORAGE_INCREASE
    assert L[-1] < 0.5 * L[0]
    # the slide carries the whole arm's weight: 5.3 kg * 9.81 m/s^2 at q = 0
    assert float(gravity_torque(robot, jnp.zeros(3))[0]) == pytest.approx(5.3 * 9.81)


@pytest.mark.long  # the scenario-file test below runs the same law on the same arm
def test_stock_panda_runs_saturated_pbc():
    root = package_root()
    if root is None:
        pytest.skip("example-robot-data is not installed")
    robot = load_urdf(root / "panda_description/urdf/panda.urdf", tip="panda_hand", check=False)
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    run = run_saturated_pbc(robot, q0 + 0.1, q0, t1=1.0)
    assert np.isnan(float(run.diverged_at))
    L = np.asarray(run.lyapunov)
    assert np.max(np.diff(L)) <= TOL_STORAGE_INCREASE and L[-1] < L[0]


def test_reach_bound_refuses_a_far_target_and_keeps_reachable_ones():
    robot = robot_from_urdf(PRISMATIC_URDF, "slide.urdf", check=False)
    centre, radius = reach_radius(robot)
    assert np.allclose(centre, [0.0, 0.0, 0.3])
    # sliding 0.4 m, then 0.05 + 0.1 (offset) + 0.4 + 0.3 m of links, plus the carriage offset
    rng = np.random.default_rng(0)
    lo, hi = np.asarray(robot.joint_limits).T
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    tips = np.array([np.asarray(robot.tool_frame(q))[:3, 3] for q in rng.uniform(lo, hi, (200, 3))])
    assert check_reachable(robot, tips).ok  # sound: no reachable point is refused
    far = centre + np.array([radius + 0.25, 0.0, 0.0])
    r = check_reachable(robot, np.vstack([tips[:3], far]))
    assert not r.ok and r.index == 3 and r.margin == pytest.approx(-0.25)
    with pytest.raises(InputError, match=r"point 3 .* beyond its reach of .* by 0\.25 m"):
        require_reachable(robot, np.vstack([tips[:3], far]))


#: agreement of the pH forms of the prismatic arm, relative to the largest entry
TOL_PH = 1e-10


def test_port_hamiltonian_form_of_a_prismatic_arm():
    """Canonical (2.15) and PLvCC (2.21) dynamics of a slide + two revolute joints agree, and
    -dH/dq by the recursive pass is the autodiff gradient of H."""
    import jax

    from armctl import hamiltonian as ham

    robot = robot_from_urdf(PRISMATIC_URDF, "slide.urdf", check=False)
    rng = np.random.default_rng(5)
    q, qd, u = (jnp.asarray(rng.normal(size=3) * 0.5) for _ in range(3))

    def both(q, qd, u):
        p = ham.momentum(robot, q, qd)
        qdot, pdot = ham.canonical_dynamics(robot, q, p, u)
        minus_dH = -jax.grad(lambda q_: ham.hamiltonian(robot, q_, p))(q) + u
        Psi, dPsi = jax.jvp(lambda q_: ham.psi(robot, q_), (q,), (qdot,))
        P = Psi.T @ p
        qdot_plvcc, Pdot = ham.plvcc_dynamics(robot, q, P, u)
        return qdot, qdot_plvcc, pdot, minus_dH, dPsi.T @ p + Psi.T @ pdot, Pdot

    qdot, qdot_plvcc, pdot, minus_dH, Pdot_chain, Pdot = jax.jit(both)(q, qd, u)
    for a, b in ((qdot, qdot_plvcc), (pdot, minus_dH), (Pdot_chain, Pdot)):
        assert float(jnp.max(jnp.abs(a - b))) < TOL_PH * float(jnp.max(jnp.abs(b)))


def test_stock_panda_runs_a_scenario_file(tmp_path):
    """A scenario names the stock panda.urdf, its tip and a finger position; saturated PBC runs."""
    import armctl
    from armctl.scenario import load_scenario

    root = package_root()
    if root is None:
        pytest.skip("example-robot-data is not installed")
    urdf = root / "panda_description/urdf/panda.urdf"
    q0 = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
    path = tmp_path / "panda.toml"
    path.write_text(
        'description = "stock Panda, fingers locked open, saturated PBC to a set point"\n'
        f'[robot]\nfile = "{urdf}"\ntip = "panda_hand"\n'
        "locked = { panda_finger_joint1 = 0.02 }\n"
        "[plant]\nsaturate = true\n"
        '[controller]\ntype = "saturated_pbc"\nalpha = [2, 2, 2, 2, 2, 2, 2]\n'
        "beta = [20, 20, 20, 20, 20, 20, 20]\nKc = [1, 1, 1, 1, 1, 1, 1]\n"
        "Rc = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]\n"
        f'[reference]\ntype = "setpoint"\nq = {[q + 0.1 for q in q0]}\n'
        f"[initial]\nq = {q0}\n"
        '[simulation]\nduration = 0.5\nsolver = "rk4"\ndt = 0.005\n'
    )
    scn = load_scenario(path, allow_outside=True)  # the wheel's file, outside tmp_path
    assert scn.robot.n == 7 and scn.robot.tip_link == "panda_hand"
    result = armctl.run(scn).check()
    text = result.summary()
    assert re.search(r"\bnan\b|\binf\b", text, flags=re.IGNORECASE) is None, text
    m = result.metrics
    assert m["status"] == "completed" and m["lyapunov_nonincreasing"] is True
    assert m["lyapunov_final"] < m["lyapunov_initial"]
    # the whole run's window; the [1, T] and [5, T] windows lie past a 0.5 s run (null)
    errors = m["max_abs_error"]["[0, T]"]
    assert len(errors) == 7 and all(math.isfinite(v) for v in errors)
    L = np.asarray(result.trajectory.lyapunov)
    assert np.all(np.isfinite(L)) and np.max(np.diff(L)) <= TOL_STORAGE_INCREASE
