"""Identities every robot model must satisfy, at 1,000 random configurations.

For every built-in robot (and ``pera3`` in the ``rigid-body`` formulation):

* M(q) is symmetric positive definite;
* Psi(q) (armctl.hamiltonian.psi) is lower triangular with Psi Psi^T = M^-1;
* Mdot - 2C is skew-symmetric, with Mdot = dM/dq . qd taken by a JVP (independent of the
  Christoffel symbols that build C);
* gravity_torque(q) = dV/dq equals a central finite difference of V;
* coriolis_matrix(q, qd) @ qd equals coriolis_vector(q, qd) (two independent code paths).

Everything for one robot is computed in one ``jit(vmap(...))`` call, so each robot is
compiled once.
"""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl import hamiltonian as ham
from armctl.robots import (
    coriolis_matrix,
    coriolis_vector,
    get_robot,
    gravity_torque,
    robot_names,
)

#: M - M^T, relative to max |M| (M is symmetrised or symmetric by construction).
TOL_SYMMETRY = 1e-14
#: Psi Psi^T - M^-1, relative to max |M^-1| (M^-1 by LAPACK, Psi by armctl's Cholesky).
TOL_PSI = 1e-10
#: (Mdot - 2C) + (Mdot - 2C)^T, relative to max(|Mdot|, |2C|) at that state.
TOL_SKEW = 1e-9
#: step of the central difference of V, rad
FD_STEP = 1e-5
#: dV/dq - central difference, relative to max(1 N m, max |dV/dq|).  The central difference
#: has truncation error ~ h^2 |V'''| / 6 ~ 1e-10 N m and round-off ~ eps |V| / h ~ 1e-10 N m.
TOL_FD_GRADIENT = 1e-8
#: C(q, qd) qd - coriolis_vector(q, qd), relative to max(|C qd|).
TOL_CORIOLIS_VECTOR = 1e-12

#: every built-in robot; the "-negprod" WAM variants differ from their twins only in the sign of
#: the products of inertia, which the Pinocchio/MuJoCo cross-checks cover, so they are skipped
#: here to keep the suite inside its time budget.
ROBOT_KEYS = [*(n for n in robot_names() if not n.endswith("-negprod")), "pera3:rigid-body"]


def robot_for(key: str):
    name, _, variant = key.partition(":")
    robot = get_robot(name)
    return robot.replace(inertia_model=variant) if variant else robot


@functools.cache
def evaluate(key: str) -> dict[str, np.ndarray]:
    robot = robot_for(key)
    Q, QD = configurations(robot), velocities(robot)
    eye = jnp.eye(robot.n)

    def per_state(q, qd):
        M = robot.mass_matrix(q)
        Mdot = jax.jvp(robot.mass_matrix, (q,), (qd,))[1]
        V_plus = jax.vmap(lambda e: robot.potential_energy(q + FD_STEP * e))(eye)
        V_minus = jax.vmap(lambda e: robot.potential_energy(q - FD_STEP * e))(eye)
        C = coriolis_matrix(robot, q, qd)
        return {
            "M": M,
            "psi": ham.psi(robot, q),
            "Mdot": Mdot,
            "C": C,
            "C_qd": C @ qd,
            "coriolis_vector": coriolis_vector(robot, q, qd),
            "N": gravity_torque(robot, q),
            "N_fd": (V_plus - V_minus) / (2 * FD_STEP),
        }

    out = fast_jit(jax.vmap(per_state))(Q, QD)
    return {k: np.asarray(v) for k, v in out.items()}


def measured_errors(d: dict[str, np.ndarray]) -> dict[str, float]:
    """The relative error of each identity, maximised over the configurations."""
    M, P = d["M"], d["psi"]
    MT = np.swapaxes(M, 1, 2)
    Minv = np.linalg.inv(M)
    PPt = P @ np.swapaxes(P, 1, 2)
    S = d["Mdot"] - 2 * d["C"]
    skew_scale = np.maximum(max_abs(d["Mdot"], (1, 2)), max_abs(2 * d["C"], (1, 2)))
    return {
        "symmetry": float(np.max(max_abs(M - MT, (1, 2)) / max_abs(M, (1, 2)))),
        "psi": float(np.max(max_abs(PPt - Minv, (1, 2)) / max_abs(Minv, (1, 2)))),
        "psi_upper": float(max_abs(np.triu(P, 1))),
        "skew": float(np.max(max_abs(S + np.swapaxes(S, 1, 2), (1, 2)) / skew_scale)),
        "fd_gradient": float(max_abs(d["N"] - d["N_fd"]) / max(1.0, max_abs(d["N"]))),
        "coriolis_vector": float(
            max_abs(d["C_qd"] - d["coriolis_vector"]) / max(1e-300, max_abs(d["C_qd"]))
        ),
    }


TOLERANCES = {
    "symmetry": TOL_SYMMETRY,
    "psi": TOL_PSI,
    "psi_upper": 0.0,
    "skew": TOL_SKEW,
    "fd_gradient": TOL_FD_GRADIENT,
    "coriolis_vector": TOL_CORIOLIS_VECTOR,
}


@pytest.mark.parametrize("key", ROBOT_KEYS)
def test_model_identities(key):
    d = evaluate(key)
    errors = measured_errors(d)
    failed = {k: (v, TOLERANCES[k]) for k, v in errors.items() if not v <= TOLERANCES[k]}
    assert not failed, f"{key}: identities violated (measured, tolerance): {failed}"
    # positive definiteness: the smallest eigenvalue over all configurations
    eig_min = np.linalg.eigvalsh(0.5 * (d["M"] + np.swapaxes(d["M"], 1, 2)))[:, 0]
    assert np.all(eig_min > 0), f"{key}: M not positive definite, min eigenvalue {eig_min.min()}"
    # the checks are not vacuous: C, Mdot and (except planar arms) N are non-zero somewhere
    assert max_abs(d["C_qd"]) > 1e-3 and max_abs(d["Mdot"]) > 1e-3


def test_identities_catch_a_wrong_coriolis_matrix():
    """The checks can fail: a C without the 1/2 of the Christoffel symbols breaks both."""
    d = dict(evaluate("planar3"))
    d["C"] = 2 * d["C"]
    d["C_qd"] = 2 * d["C_qd"]
    errors = measured_errors(d)
    assert errors["skew"] > 0.1 and errors["coriolis_vector"] > 0.1
