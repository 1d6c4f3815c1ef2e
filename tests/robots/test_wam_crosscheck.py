"""The WAM descriptions against Pinocchio and MuJoCo loading Barrett's files in ../shared.

``../shared/robots/wam`` (beside the repository root) holds URDFs generated from Barrett's
published table (``wam*dof_dh.urdf`` verbatim, ``*_negprod.urdf`` with the products of inertia
negated) and MuJoCo models (``wam*dof_dh.xml``, numbers rounded to 6 significant digits).
Pinocchio and MuJoCo each load the URDFs themselves (no armctl code involved); MuJoCo also
loads its xml files.  Compared at random states within the joint stops, relative to the
largest entry of each quantity:

* M(q) (Pinocchio ``crba``, MuJoCo ``mj_fullM``), gravity dV/dq (Pinocchio
  ``computeGeneralizedGravity``, MuJoCo ``qfrc_bias`` at zero velocity) and C(q, qd) qd
  (the bias force minus gravity): to 1e-9 for the URDFs;
* the xml models: to 1e-5 (their 6-digit rounding of the principal-axis inertias, quaternions
  and positions gives about 5e-7).
"""

import functools
from pathlib import Path

import jax
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl.robots import coriolis_vector, get_robot, gravity_torque

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "robots" / "wam"
TOL_URDF = 1e-9
#: the xml files round every number to 6 significant digits
TOL_XML = 1e-5
N_STATES = 20

CASES = {  # armctl robot -> its Barrett file (without extension)
    "wam7": "wam7dof_dh",
    "wam7-negprod": "wam7dof_dh_negprod",
    "wam4": "wam4dof_dh",
    "wam4-negprod": "wam4dof_dh_negprod",
}


def _shared_file(name: str) -> Path:
    path = SHARED / name
    if not path.exists():
        pytest.skip(f"{path} not found (../shared is not beside the repository)")
    return path


def _dynamics(robot, q, qd):
    return robot.mass_matrix(q), gravity_torque(robot, q), coriolis_vector(robot, q, qd)


#: one compilation for both readings of a WAM (the robot is an argument, its name made equal)
_batched = fast_jit(jax.vmap(_dynamics, in_axes=(None, 0, 0)))


@functools.cache
def states_and_armctl(key: str):
    robot = get_robot(key)
    Q = configurations(robot, n=N_STATES, seed=70)
    QD = velocities(robot, n=N_STATES, seed=71, scale=2.0)
    same = robot.replace(name=f"wam{robot.n}", summary="")
    out = tuple(np.asarray(x) for x in _batched(same, Q, QD))
    return np.asarray(Q), np.asarray(QD), out


def relative_errors(ours, theirs) -> dict[str, float]:
    return {
        name: float(max_abs(a - b) / max_abs(b))
        for name, a, b in zip(("M", "gravity", "C qd"), ours, theirs)
    }


def pinocchio_dynamics(path: Path, Q, QD):
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    Ms, gs, cs = [], [], []
    for q, qd in zip(Q, QD):
        M = np.triu(pin.crba(model, data, q).copy())
        Ms.append(M + np.triu(M, 1).T)
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        gs.append(g)
        cs.append(pin.nonLinearEffects(model, data, q, qd).copy() - g)
    return np.array(Ms), np.array(gs), np.array(cs)


def mujoco_dynamics(path: Path, Q, QD):
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert np.allclose(model.opt.gravity, [0, 0, -9.81])
    assert not model.dof_armature.any() and not model.dof_damping.any()
    data = mujoco.MjData(model)
    Ms, gs, cs = [], [], []
    for q, qd in zip(Q, QD):
        data.qpos[:], data.qvel[:] = q, 0.0
        mujoco.mj_forward(model, data)
        M = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, M)
        g = data.qfrc_bias.copy()
        data.qvel[:] = qd
        mujoco.mj_forward(model, data)
        Ms.append(M)
        gs.append(g)
        cs.append(data.qfrc_bias.copy() - g)
    return np.array(Ms), np.array(gs), np.array(cs)


#: the negated-products readings load two more robots (a few seconds each): slow
KEYS = [k if "negprod" not in k else pytest.param(k, marks=pytest.mark.slow) for k in CASES]


@pytest.mark.parametrize("key", KEYS)
def test_matches_pinocchio_on_the_urdf(key):
    path = _shared_file(CASES[key] + ".urdf")
    Q, QD, ours = states_and_armctl(key)
    theirs = pinocchio_dynamics(path, Q, QD)
    errors = relative_errors(ours, theirs)
    assert all(v < TOL_URDF for v in errors.values()), f"{key} vs Pinocchio: {errors}"
    assert max_abs(theirs[1]) > 1.0 and max_abs(theirs[2]) > 0.1  # nothing trivially zero


@pytest.mark.parametrize("key", KEYS)
def test_matches_mujoco_on_the_urdf(key):
    path = _shared_file(CASES[key] + ".urdf")
    Q, QD, ours = states_and_armctl(key)
    errors = relative_errors(ours, mujoco_dynamics(path, Q, QD))
    assert all(v < TOL_URDF for v in errors.values()), f"{key} vs MuJoCo (URDF): {errors}"


@pytest.mark.parametrize("key", ["wam7", "wam4"])
def test_matches_mujoco_xml_to_its_rounding(key):
    path = _shared_file(CASES[key] + ".xml")
    Q, QD, ours = states_and_armctl(key)
    errors = relative_errors(ours, mujoco_dynamics(path, Q, QD))
    assert all(v < TOL_XML for v in errors.values()), f"{key} vs MuJoCo (xml): {errors}"


@pytest.mark.slow
def test_the_two_product_readings_differ_in_m_not_in_gravity():
    """The negated products change M by ~0.1-3 % and leave gravity alone (params.md)."""
    _, _, (M, g, _) = states_and_armctl("wam7")
    _, _, (M_neg, g_neg, _) = states_and_armctl("wam7-negprod")
    dM = np.linalg.norm(M - M_neg, axis=(1, 2)) / np.linalg.norm(M, axis=(1, 2))
    assert 1e-3 < np.median(dM) < 0.03
    assert max_abs(g - g_neg) < 1e-12
