"""Invariants on random robots and states, property-tested with hypothesis.

Random serial arms (modified DH, 2 or 3 joints, random link geometry, masses, centres of
mass and inertia tensors) and random states; each property holds to a named tolerance.
The functions are compiled once per joint count (robots are pytrees of arrays), so each
example after the first costs microseconds.
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import armctl  # noqa: F401
from armctl import hamiltonian as ph
from armctl.control import JointGyroscopic, SaturatedPBC, gravity_bound, gyroscopic_force
from armctl.references import SetPoint
from armctl.robots import DHRobot
from armctl.robots._dynamics import coriolis_matrix, jacobian, mass_matrix_derivative
from armctl.sim import Plant, simulate_batch, stack

#: relative round-off tolerances of the model identities (float64, n <= 3)
TOL_SYMMETRY = 1e-13
TOL_PSI = 1e-10
TOL_SKEW = 1e-10
TOL_WORK = 1e-12
#: storage-function increase allowed per step along a run, relative to its initial value
TOL_LYAPUNOV = 1e-8

#: no shrinking phase: a failure prints its example at once (shrinking a compiled model
#: function can take minutes); derandomized so CI sees the same examples every run
SETTINGS = settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],
)

finite = dict(allow_nan=False, allow_infinity=False)


def _rotation(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    Rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rx = np.array([[1, 0, 0], [0, cc, -sc], [0, sc, cc]])
    return Rz @ Ry @ Rx


@st.composite
def robots(draw, n=None):
    n = draw(st.sampled_from([2, 3])) if n is None else n
    u = st.floats(0.0, 1.0, **finite)
    rows, mass, com, inertia = [], [], [], []
    for _ in range(n):
        alpha = draw(st.sampled_from([0.0, np.pi / 2, -np.pi / 2]))
        rows.append([alpha, 0.5 * draw(u), 0.4 * draw(u) - 0.2, 0.0])
        mass.append(0.1 + 3.0 * draw(u))
        com.append([0.4 * draw(u) - 0.2 for _ in range(3)])
        principal = np.array([0.001 + 0.05 * draw(u) for _ in range(3)])
        # a physical tensor: each principal moment at most the sum of the other two
        principal = np.minimum(principal, 0.999 * (principal.sum() - principal))
        R = _rotation(*(2 * np.pi * draw(u) for _ in range(3)))
        inertia.append(R @ np.diag(principal) @ R.T)
    robot = DHRobot(
        name="random",
        convention="modified",
        dh=np.array(rows),
        tool=np.eye(4),
        base=np.eye(4),
        mass=np.array(mass),
        com=np.array(com),
        inertia=np.array(inertia),
        cuboid=np.zeros((n, 3)),
        joint_limits=np.tile([-np.pi, np.pi], (n, 1)),
        torque_limits=np.full(n, 1e3),
        gravity=np.array([0.0, 0.0, -9.81]),
    )
    return robot


def vectors(n, scale):
    return st.lists(st.floats(-scale, scale, **finite), min_size=n, max_size=n).map(np.array)


@eqx.filter_jit
def _model(robot, q, qd):
    M = robot.mass_matrix(q)
    Psi = ph.psi(robot, q)
    Mdot = jnp.einsum("ijk,k->ij", mass_matrix_derivative(robot, q), qd)
    C = coriolis_matrix(robot, q, qd)
    return M, Psi, jnp.linalg.inv(M), Mdot - 2 * C


@given(data=st.data())
@SETTINGS
def test_mass_matrix_psi_and_skew_symmetry(data):
    robot = data.draw(robots())
    q = data.draw(vectors(robot.n, np.pi))
    qd = data.draw(vectors(robot.n, 3.0))
    M, Psi, Minv, S = (np.asarray(x) for x in _model(robot, q, qd))
    scale = np.max(np.abs(M))
    assert np.max(np.abs(M - M.T)) <= TOL_SYMMETRY * scale
    assert np.linalg.eigvalsh(M)[0] > 0
    assert np.max(np.abs(Psi @ Psi.T - Minv)) <= TOL_PSI * np.max(np.abs(Minv))
    assert np.max(np.abs(S + S.T)) <= TOL_SKEW * max(np.max(np.abs(S)), 1e-12)


@eqx.filter_jit
def _work(robot, q, qd, p, vbar, qbar, k):
    """Each gyroscopic power and the size of its terms (the scale of its round-off)."""
    Jg = ph.gyroscopic_matrix(robot, q, p)
    brackets = ph.lie_brackets(robot, q)
    Jx = jacobian(robot, q)[:3]
    xd = Jx @ qd
    F = gyroscopic_force(k, vbar, xd)
    tau_task = Jx.T @ F
    tau_joint = JointGyroscopic(qbar_dot=qbar, kg=k).torque(0.0, q, qd)
    return {
        "J": Jg,
        "J_scale": jnp.sum(jnp.abs(p)) * jnp.max(jnp.abs(brackets)),
        "task": qd @ tau_task,
        # the round-off of F = k (vbar |xdot|^2 - xdot (xdot . vbar)) is that of its two
        # terms, not of their difference (which cancels to nothing for vbar parallel to xdot)
        "task_scale": jnp.abs(qd)
        @ jnp.abs(Jx.T)
        @ (k * (jnp.abs(vbar) * (xd @ xd) + jnp.abs(xd) * jnp.abs(xd @ vbar))),
        "joint": qd @ tau_joint,
        "joint_scale": jnp.abs(qd) @ jnp.abs(tau_joint) + k * jnp.sum(jnp.abs(qd)) ** 3,
    }


@given(data=st.data())
@SETTINGS
def test_gyroscopic_terms_do_no_work(data):
    robot = data.draw(robots(n=3))  # one joint count: the Lie brackets' compile is the cost
    n = robot.n
    q, qd, p = (data.draw(vectors(n, s)) for s in (np.pi, 2.0, 2.0))
    vbar, qbar = data.draw(vectors(3, 1.0)), data.draw(vectors(n, 1.0))
    k = data.draw(st.floats(0.1, 100.0, **finite))
    w = {key: np.asarray(v) for key, v in _work(robot, q, qd, p, vbar, qbar, k).items()}
    # J(q, p) of the PLvCC form is skew-symmetric: P^T J P = 0 for every P
    assert np.max(np.abs(w["J"] + w["J"].T)) <= TOL_SKEW * w["J_scale"]
    assert abs(w["task"]) <= TOL_WORK * w["task_scale"]
    assert abs(w["joint"]) <= TOL_WORK * w["joint_scale"]


@given(data=st.data())
@settings(
    max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
def test_saturated_pbc_storage_decreases_and_torque_stays_within_limits(data):
    """Theorem 4.3 on a matching plant: H~_d never increases; with alpha inside the bound
    (5.7) the commanded torque never exceeds the limits (a set point: gamma = 0)."""
    robot = data.draw(robots(n=2))
    g = gravity_bound(robot, samples=2000)
    robot = eqx.tree_at(lambda r: r.torque_limits, robot, jnp.asarray(2.0 * g + 1.0))
    bound = np.asarray(robot.torque_limits) - g
    B = 4
    gains = []
    for _ in range(B):
        frac = np.array([data.draw(st.floats(0.1, 0.95, **finite)) for _ in range(2)])
        beta = np.array([data.draw(st.floats(1.0, 50.0, **finite)) for _ in range(2)])
        kc = np.array([data.draw(st.floats(0.1, 10.0, **finite)) for _ in range(2)])
        rc = np.array([data.draw(st.floats(0.01, 1.0, **finite)) for _ in range(2)])
        gains.append(SaturatedPBC(robot, alpha=frac * bound, beta=beta, Kc=kc, Rc=rc))
    target = data.draw(vectors(2, 1.0))
    away = st.floats(0.2, 1.5, **finite)  # start at least 0.2 rad from the target
    sign = st.sampled_from([-1.0, 1.0])
    q0 = np.stack(
        [target + np.array([data.draw(sign) * data.draw(away) for _ in range(2)]) for _ in range(B)]
    )
    tr = simulate_batch(
        Plant(robot), stack(gains), SetPoint(q=target), q0, t1=0.4, dt=0.002, solver="dopri8"
    )
    V = np.asarray(tr.lyapunov)
    assert np.all(np.isfinite(V))
    increase = np.max(np.diff(V, axis=1), axis=1)
    assert np.all(increase <= TOL_LYAPUNOV * np.maximum(V[:, 0], 1e-12)), increase
    u = np.abs(np.asarray(tr.u))
    assert np.all(u <= np.asarray(robot.torque_limits) * (1 + 1e-9))
    assert np.max(V[:, -1] / V[:, 0]) < 1.0  # and it did decrease: not a vacuous check


def test_the_checks_can_fail():
    """A wrong Coriolis matrix breaks the skew identity; a non-gyroscopic force does work."""
    rng = np.random.default_rng(0)
    S = rng.normal(size=(3, 3))
    assert np.max(np.abs(S + S.T)) > TOL_SKEW
    qd, vbar = rng.normal(size=3), rng.normal(size=3)
    assert abs(qd @ (vbar * (qd @ qd))) > TOL_WORK * np.abs(qd) @ np.abs(vbar * (qd @ qd))
