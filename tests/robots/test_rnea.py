"""The recursive (RNEA, geometric) kernels of DH robots against their autodiff definitions.

``robots/_dynamics.py`` computes C(q, qd) qd, N(q), the inverse dynamics, dT/dq and the
Jacobians of a :class:`DHRobot` by one forward pass in 3-vector arithmetic; the autodiff
forms (``_*_autodiff``) are the definitions.  Random states on every registered DH robot,
both inertia models, plus a random chain in each DH convention.
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.robots import DHRobot, get_robot, robot_names
from armctl.robots import _dynamics as D
from armctl.robots._kinematics import _dh_transform_matmul, dh_transform

#: relative agreement of two evaluations of the same quantity in float64
RTOL = 1e-10


def _close(a, b):
    scale = max(float(jnp.max(jnp.abs(b))), 1e-12)
    return float(jnp.max(jnp.abs(a - b))) <= RTOL * scale


def _random_chain(convention: str, n: int, seed: int) -> DHRobot:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, 3, 3))
    inertia = np.einsum("nij,nkj->nik", A, A) * 0.01 + 0.01 * np.eye(3)
    return DHRobot(
        name=f"random-{convention}",
        convention=convention,  # type: ignore[arg-type]
        dh=jnp.asarray(rng.uniform(-1.5, 1.5, size=(n, 4))),
        tool=jnp.asarray(dh_transform(0.3, 0.1, 0.2, 0.4, "modified")),
        base=jnp.asarray(dh_transform(-0.2, 0.05, 0.1, 0.7, "standard")),
        mass=jnp.asarray(rng.uniform(0.5, 3.0, size=n)),
        com=jnp.asarray(rng.normal(size=(n, 3)) * 0.1),
        inertia=jnp.asarray(inertia),
        cuboid=jnp.asarray(rng.uniform(0.05, 0.3, size=(n, 3))),
        joint_limits=jnp.asarray(np.tile([-3.0, 3.0], (n, 1))),
        torque_limits=jnp.ones(n) * 10.0,
        gravity=jnp.asarray(rng.normal(size=3) * 9.81),
    )


def _robots():
    out = []
    for name in robot_names():
        r = get_robot(name)
        if isinstance(r, DHRobot):
            out += [r, r.replace(inertia_model="thesis")]
        else:
            out.append(r)  # the printed PERA-3: autodiff path, and jacobian from its kinematics
    out += [_random_chain("modified", 4, 0), _random_chain("standard", 5, 1)]
    return out


ROBOTS = _robots()
#: the default suite's share (compile time): both conventions, the printed model; the rest --long
QUICK = {"wam7-rigid-body", "pera3-thesis-", "random-modified-rigid-body"}


def _id(r) -> str:
    return f"{r.name}-{getattr(r, 'inertia_model', '')}"


@eqx.filter_jit
def _pairs(robot, q, qd, qdd, tau):
    """(recursive, autodiff) pairs of every kernel at one state, in one compiled call."""
    n = robot.n
    M = robot.mass_matrix(q)
    qdd_fd = D.forward_dynamics(robot, q, qd, tau)
    p, R, J = D.tool_kinematics(robot, q)
    T = robot.tool_frame(q)
    out = [
        (D.coriolis_vector(robot, q, qd), D._coriolis_vector_autodiff(robot, q, qd)),
        (D.gravity_torque(robot, q), D._gravity_torque_autodiff(robot, q)),
        (D.inverse_dynamics(robot, q, qd, qdd), D._inverse_dynamics_autodiff(robot, q, qd, qdd)),
        (D.inertial_torque(robot, q, qd, qdd), M @ qdd + D._coriolis_vector_autodiff(robot, q, qd)),
        (
            D.kinetic_energy_gradient(robot, q, qd),
            D._kinetic_energy_gradient_autodiff(robot, q, qd),
        ),
        (D._inverse_dynamics_autodiff(robot, q, qd, qdd_fd), tau),
        (p, T[:3, 3]),
        (R, T[:3, :3]),
        (J, D._jacobian_autodiff(robot, q)),
    ]
    for frame in (None, 0, n // 2, -1):
        out.append((D.jacobian(robot, q, frame), D._jacobian_autodiff(robot, q, frame)))
    return out


@pytest.mark.parametrize(
    "robot",
    [r if _id(r) in QUICK else pytest.param(r, marks=pytest.mark.long) for r in ROBOTS],
    ids=[_id(r) for r in ROBOTS],
)
def test_recursive_kernels_equal_autodiff(robot):
    rng = np.random.default_rng(7)
    n = robot.n
    q, qd, qdd, tau = (jnp.asarray(rng.normal(size=n)) for _ in range(4))
    for k, (a, b) in enumerate(_pairs(robot, q, qd, qdd, tau)):
        assert _close(a, b), k


@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_closed_form_dh_transform_equals_the_product(convention):
    rng = np.random.default_rng(3)
    for row in rng.normal(size=(5, 4)):
        alpha, a, d, theta = (jnp.asarray(x) for x in row)
        assert _close(
            dh_transform(alpha, a, d, theta, convention),
            _dh_transform_matmul(alpha, a, d, theta, convention),
        )


def test_tolerance_can_fail():
    """A wrong model (heavier last link) is caught at RTOL."""
    r = get_robot("wam7")
    q = jnp.linspace(-1.0, 1.0, r.n)
    heavy = r.replace(mass=r.mass.at[-1].multiply(1.001))
    a, b = _pairs(heavy, q, q, q, q)[2][0], _pairs(r, q, q, q, q)[2][1]
    assert not _close(a, b)
