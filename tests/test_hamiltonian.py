"""The port-Hamiltonian view (thesis 000 sections 2.3, 4.1): energy balance and PLvCC.

* Unforced, undamped canonical dynamics (2.17) conserve H = 1/2 p^T M^-1 p + V (2.19);
* with an input u(t), H(t) - H(0) equals the supplied energy int_0^t y^T u ds with y = qd
  (2.19), integrated as an extra state;
* the PLvCC dynamics (2.21) are the canonical dynamics in P = Psi^T p: d/dt (Psi^T p) along
  (2.17) equals Pdot of (2.21), which needs the gyroscopic J(q, p) of (2.23) with the right
  sign for the derived pera3 (J != 0) and J = 0 for the printed pera3-thesis.

Integration: diffrax Dopri8 with rtol = atol = 1e-12 over 10 s, from a random state.
"""

import diffrax
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl import hamiltonian as ham
from armctl.robots import get_robot

#: |H(t) - H(0)| / |H(0)| over the run, unforced.
TOL_ENERGY_DRIFT = 1e-8
#: |H(t) - H(0) - int y^T u| / (|H(0)| + max |int y^T u|), forced.
TOL_PASSIVITY = 1e-8
#: d/dt(Psi^T p) vs the PLvCC Pdot, relative to max |Pdot|.
TOL_PLVCC = 1e-11
RTOL = ATOL = 1e-12
T_END = 10.0
#: amplitude of the test input, N m (pera3's shoulder yaw has only 0.004 kg m^2 of inertia)
U_AMPLITUDE = 0.1


def input_torque(t, n, seed=45):
    """A random smooth input: per joint, a sum of three sines of random frequency and phase."""
    rng = np.random.default_rng(seed)
    freq = jnp.asarray(rng.uniform(0.3, 2.0, size=(3, n)))  # rad/s
    phase = jnp.asarray(rng.uniform(0.0, 2 * np.pi, size=(3, n)))
    weight = jnp.asarray([0.5, 0.3, 0.2])
    return weight @ jnp.sin(freq * t + phase)


def energy_run(robot, q0, p0, amplitude):
    """H(t_k) and the supplied energy W(t_k) = int_0^t_k qd^T u at 101 times."""

    def rhs(t, y, args):
        q, p, _ = y
        u = amplitude * input_torque(t, robot.n)
        qd, pdot = ham.canonical_dynamics(robot, q, p, u)
        return qd, pdot, qd @ u

    ts = jnp.linspace(0.0, T_END, 101)
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(rhs),
        diffrax.Dopri8(),
        0.0,
        T_END,
        1e-3,
        (q0, p0, jnp.zeros(())),
        saveat=diffrax.SaveAt(ts=ts),
        stepsize_controller=diffrax.PIDController(rtol=RTOL, atol=ATOL),
        max_steps=100_000,
    )
    q, p, W = sol.ys
    H = jax.vmap(lambda q, p: ham.hamiltonian(robot, q, p))(q, p)
    return H, W, sol.result == diffrax.RESULTS.successful


@pytest.mark.parametrize("name", ["pera3", "planar3", "pera3-thesis"])
def test_energy_conservation_and_passivity(name):
    robot = get_robot(name)
    q0 = configurations(robot, n=1, seed=40)[0]
    qd0 = velocities(robot, n=1, seed=41)[0]
    p0 = ham.momentum(robot, q0, qd0)
    # one compilation for both runs: the amplitude is traced
    run = fast_jit(lambda a: energy_run(robot, q0, p0, a), run_time_matters=True)

    H, W, ok = run(jnp.asarray(0.0))
    assert bool(ok)
    H0 = float(H[0])
    assert abs(H0) > 0.1  # a relative drift is meaningful
    drift = max_abs(H - H0) / abs(H0)
    assert drift < TOL_ENERGY_DRIFT, f"{name}: unforced energy drift {drift:.2e}"

    H, W, ok = run(jnp.asarray(U_AMPLITUDE))
    assert bool(ok)
    supplied = max_abs(W)
    assert supplied > 0.01 * abs(H0)  # the input does change the energy
    balance = max_abs(H - H0 - W) / (abs(H0) + supplied)
    assert balance < TOL_PASSIVITY, f"{name}: H(t) - H(0) - int y^T u = {balance:.2e} (relative)"


@pytest.mark.parametrize("name", ["pera3", "pera3-thesis"])
def test_plvcc_dynamics_are_the_canonical_dynamics(name):
    robot = get_robot(name)
    Q, QD = configurations(robot, n=200, seed=42), velocities(robot, n=200, seed=43)
    U = velocities(robot, n=200, seed=44)  # any torque

    def both(q, qd, u):
        p = ham.momentum(robot, q, qd)
        qdot, pdot = ham.canonical_dynamics(robot, q, p, u)
        # d/dt (Psi(q)^T p) along the canonical flow
        Psi, dPsi = jax.jvp(lambda q: ham.psi(robot, q), (q,), (qdot,))
        Pdot_chain = dPsi.T @ p + Psi.T @ pdot
        P = Psi.T @ p
        qdot_plvcc, Pdot = ham.plvcc_dynamics(robot, q, P, u)
        return qdot, qdot_plvcc, Pdot_chain, Pdot, ham.gyroscopic_matrix(robot, q, p) @ P

    qdot, qdot_plvcc, Pdot_chain, Pdot, JP = fast_jit(jax.vmap(both))(Q, QD, U)
    assert max_abs(qdot - qdot_plvcc) / max_abs(qdot) < TOL_PLVCC
    assert max_abs(Pdot_chain - Pdot) / max_abs(Pdot) < TOL_PLVCC
    # the gyroscopic term J P is what the identity hinges on for the derived model:
    # dropping it (as (4.4) does) would break it by far more than the tolerance
    if name == "pera3":
        assert max_abs(JP) / max_abs(Pdot) > 1e3 * TOL_PLVCC
    else:
        assert max_abs(JP) / max_abs(Pdot) < 1e-14
