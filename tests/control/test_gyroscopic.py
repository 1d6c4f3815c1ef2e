"""Transpose-Jacobian control and gyroscopic force shaping against thesis 001 (ch. 3, 4.1, App. A).

Unit checks at random states (no simulation), then two batched closed-loop runs on the
planar 2-link arm of Table 3.1: the k_p^g sweep of Figure 3.7(a) and the k_g sweep of
Appendix A (Table A.1).  Each batch is compiled once (``simulate_batch``).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.analysis import (
    Segment,
    direction_error_deg,
    final_distance,
    max_path_deviation,
    oscillation_band_deg,
    reach_time,
)
from armctl.control import (
    JointGyroscopic,
    JointGyroscopicControl,
    LogCoshPotential,
    PlanarPose,
    PlanarPosition,
    Position3D,
    QuadraticPotential,
    TaskGyroscopic,
    TransposeJacobian,
    WithGyroscopic,
    gyroscopic_force,
)
from armctl.control._measurement import StateMeasurement
from armctl.errors import GainError
from armctl.references import circle_field, rectilinear_field
from armctl.robots import get_robot, jacobian
from armctl.sim import Plant, simulate_batch, stack
from helpers import ALGEBRAIC, FD, ROUNDOFF, printed

#: |qdot^T tau_g| allowed, relative to the size |qdot| |J| k |vbar| |xdot|^2 of the two parts
#: of F that cancel in qdot^T J^T F: float64 rounding (eps = 2.2e-16) of a few dozen terms.
WORK_RTOL = 1e-13
#: |qdot^T tau_g| allowed in a recorded run, W (torques of a few N m, speeds of a few rad/s).
WORK_ATOL_RUN = 1e-12
#: central finite differences in float64 with step 1e-6: truncation + rounding error.
FD_STEP = 1e-6
FD_TOL = dict(rtol=1e-7, atol=FD)
#: storage-function increase allowed between 10 ms samples of an RK4 run (integration error).
TOL_LYAPUNOV_INCREASE = 1e-6

# Figure 3.7(a), 001 section 3.3
Q0_FIG37 = (-np.pi / 2, np.pi / 2)
XBAR_FIG37 = (0.39, 0.204)
K_SWEEP = (0.0, 20.0, 60.0, 100.0)


@pytest.fixture(scope="module")
def planar2():
    return get_robot("planar2")


@pytest.fixture(scope="module")
def planar3():
    return get_robot("planar3")


def _rand(seed, shape, scale=1.0):
    return scale * np.random.default_rng(seed).standard_normal(shape)


def _controller_torque(ctrl, q, qd):
    return ctrl(0.0, StateMeasurement(q=jnp.asarray(q), qd=jnp.asarray(qd)), None, ctrl.init())[0]


# ---------------------------------------------------------------- the force itself


@pytest.mark.parametrize("m", [2, 3, 6])
def test_gyroscopic_force_does_no_work_in_any_dimension(m):
    V, X = _rand(1, (200, m)), _rand(2, (200, m), 3.0)
    F = jax.vmap(lambda v, x: gyroscopic_force(7.0, v, x))(V, X)
    scale = 7.0 * np.linalg.norm(V, axis=1) * np.linalg.norm(X, axis=1) ** 3
    _assert_no_work(X, F, scale)


def test_gyroscopic_force_is_the_cross_product_form_in_3d():
    """F = k xdot x (vbar x xdot) (001 (3.13)); the printed matrix order is its negative."""
    V, X = _rand(3, (50, 3)), _rand(4, (50, 3))
    F = jax.vmap(lambda v, x: gyroscopic_force(2.5, v, x))(V, X)
    cross = 2.5 * np.cross(X, np.cross(V, X))
    np.testing.assert_allclose(F, cross, rtol=ALGEBRAIC, atol=ALGEBRAIC)
    # the worked example of the notes: xdot = e1, vbar = e2 -> F = +e2 (toward vbar)
    np.testing.assert_allclose(
        gyroscopic_force(1.0, jnp.array([0.0, 1, 0]), jnp.array([1.0, 0, 0])), [0, 1, 0]
    )


def test_gyroscopic_force_pulls_toward_the_desired_velocity():
    """F . vbar = k (|vbar|^2 |xdot|^2 - (vbar . xdot)^2) >= 0 (Cauchy-Schwarz)."""
    V, X = _rand(5, (100, 2)), _rand(6, (100, 2))
    F = np.asarray(jax.vmap(lambda v, x: gyroscopic_force(3.0, v, x))(V, X))
    along = np.sum(F * V, axis=1)
    expect = 3.0 * (np.sum(V * V, 1) * np.sum(X * X, 1) - np.sum(V * X, 1) ** 2)
    np.testing.assert_allclose(along, expect, rtol=ALGEBRAIC, atol=ALGEBRAIC)
    assert np.all(along >= -1e-12)


# ---------------------------------------------------------------- joint torques at random states


def _assert_no_work(qd, tau, scale):
    """|qd . tau| <= WORK_RTOL * scale, scale the size of the terms that cancel."""
    work = np.abs(np.sum(np.asarray(qd) * np.asarray(tau), axis=-1))
    scale = np.asarray(scale)
    assert np.all(work <= WORK_RTOL * scale), np.max(work / scale)
    assert np.max(np.abs(np.asarray(tau))) > 0  # the torques were not all zero


def _task_term_check(robot, term, task, n, seed):
    Q, QD = _rand(seed, (300, n), 2.0), _rand(seed + 1, (300, n), 2.0)

    @jax.jit
    def one(q, qd):
        x, J = task.value_and_jacobian(robot, q)
        xdot = J @ qd
        # each of F's two parts, k vbar |xdot|^2 and k xdot (xdot . vbar), has this size
        part = term.k * jnp.linalg.norm(term.field(x)) * (xdot @ xdot)
        return term.torque(0.0, q, qd), jnp.linalg.norm(qd) * jnp.linalg.norm(J, 2) * part

    tau, scale = jax.vmap(one)(Q, QD)
    _assert_no_work(QD, tau, scale)


def test_task_gyroscopic_torque_does_no_work_planar2(planar2):
    f = rectilinear_field((0.21, -0.32), XBAR_FIG37, 100.0)
    _task_term_check(planar2, TaskGyroscopic(planar2, f, 100.0), PlanarPosition(), 2, 7)


def test_pose_gyroscopic_torque_does_no_work_planar3(planar3):
    """SE(2) task h = (x1, x2, theta) with the 3-D field of (3.16) (001 (4.5))."""
    f = rectilinear_field((0.475, -0.095, 0.0), (0.0475, 0.3, 0.0), 100.0)
    term = TaskGyroscopic(planar3, f, 200.0, task=PlanarPose())
    _task_term_check(planar3, term, PlanarPose(), 3, 9)


def test_circle_gyroscopic_torque_does_no_work_planar3(planar3):
    f = circle_field((0.2965, -0.2995), 0.18, 100.0, 5.0)
    _task_term_check(planar3, TaskGyroscopic(planar3, f, 100.0), PlanarPosition(), 3, 11)


def test_joint_gyroscopic_torque_does_no_work():
    qbar = jnp.array([1.0, -0.5, 0.3])
    term = JointGyroscopic(qbar_dot=qbar, kg=4.0)
    Q, QD = _rand(13, (300, 3)), _rand(14, (300, 3), 2.0)
    tau = jax.jit(jax.vmap(lambda q, qd: term.torque(0.0, q, qd)))(Q, QD)
    scale = 4.0 * np.linalg.norm(qbar) * np.linalg.norm(QD, axis=1) ** 3
    _assert_no_work(QD, tau, scale)


def test_work_terms_report_every_gyroscopic_torque(planar3):
    """TransposeJacobian and WithGyroscopic expose each tau_g, and u contains them."""
    f_line = rectilinear_field((0.3, -0.4), (0.38, -0.14), 100.0)
    f_circ = circle_field((0.30, -0.30), 0.18, 100.0, 5.0)
    g1, g2 = TaskGyroscopic(planar3, f_line, 50.0), TaskGyroscopic(planar3, f_circ, 30.0)
    pot = QuadraticPotential((0.38, -0.14), 5.0)
    tj = TransposeJacobian(planar3, pot, 0.7)
    tjg = TransposeJacobian(planar3, pot, 0.7, gyroscopic=(g1, g2))
    wrapped = WithGyroscopic(tj, (g1, g2))
    q, qd = jnp.array([-1.2, 0.9, 0.5]), jnp.array([0.4, -0.8, 1.1])
    assert tj.work_terms is None  # nothing gyroscopic to check
    for ctrl in (tjg, wrapped):

        @jax.jit
        def parts(q, qd, ctrl=ctrl):
            terms = ctrl.work_terms(0.0, q, qd, None, ctrl.init())
            return (
                terms,
                (g1.torque(0.0, q, qd), g2.torque(0.0, q, qd)),
                _controller_torque(ctrl, q, qd),
                _controller_torque(tj, q, qd),
            )

        terms, direct, u, u_base = parts(q, qd)
        assert len(terms) == 2
        np.testing.assert_allclose(terms[0], direct[0], rtol=ALGEBRAIC, atol=ROUNDOFF)
        np.testing.assert_allclose(terms[1], direct[1], rtol=ALGEBRAIC, atol=ROUNDOFF)
        np.testing.assert_allclose(u, u_base + terms[0] + terms[1], rtol=ALGEBRAIC)


# ---------------------------------------------------------------- potentials and the TJ law


@pytest.mark.parametrize("kind", ["quadratic", "logcosh"])
def test_potential_gradient_matches_finite_differences(kind):
    target = np.array([0.39, 0.204])
    pot = (
        QuadraticPotential(target, [[3.0, 0.5], [0.5, 2.0]])
        if kind == "quadratic"
        else LogCoshPotential(target, [3.0, 2.0], [5.0, 8.0])
    )
    for x in _rand(13, (20, 2), 0.3):
        fd = [(pot(x + FD_STEP * e) - pot(x - FD_STEP * e)) / (2 * FD_STEP) for e in np.eye(2)]
        np.testing.assert_allclose(pot.gradient(x), fd, **FD_TOL)


def test_logcosh_potential_matches_the_tanh_law_and_its_linear_limit():
    """-dU/dx = K_p tanh(lambda (xbar - x)) (3.7); U ~ k |e|_1 - m (k/lambda) ln 2 far away."""
    target, k, lam = np.array([0.39, 0.204]), np.array([3.0, 3.0]), 5.0
    pot = LogCoshPotential(target, k, lam)
    for x in _rand(14, (20, 2), 0.5):
        np.testing.assert_allclose(
            -pot.gradient(x), k * np.tanh(lam * (target - x)), rtol=ALGEBRAIC, atol=ROUNDOFF
        )
    far = target + np.array([40.0, -30.0])
    np.testing.assert_allclose(pot(far), 3.0 * 70.0 - 2 * (3.0 / lam) * np.log(2.0), rtol=ALGEBRAIC)
    assert pot(target) == 0.0


def test_potentials_refuse_bad_gains():
    with pytest.raises(GainError):
        QuadraticPotential([0.0, 0.0], [1.0, -1.0])
    with pytest.raises(GainError):
        LogCoshPotential([0.0, 0.0], 3.0, 0.0)
    with pytest.raises(GainError):
        QuadraticPotential([0.0, 0.0], np.eye(3))


def _fd_grad(f, q):
    """Central finite differences of a scalar function of q."""
    return np.array(
        [(f(q + FD_STEP * d) - f(q - FD_STEP * d)) / (2 * FD_STEP) for d in np.eye(len(q))]
    )


def test_transpose_jacobian_torque_is_the_thesis_law(planar2):
    """(3.2): J^T K_p (xbar - x) - C_d qd; (3.7): J^T K_p tanh(.) - C_d qd; = -grad_q U by FD."""
    xbar = np.array([0.39, 0.204])
    quad = TransposeJacobian(planar2, QuadraticPotential(xbar, 3.0), 0.5)
    logc = TransposeJacobian(planar2, LogCoshPotential(xbar, 3.0, 5.0), 0.5)

    @jax.jit
    @jax.vmap
    def laws(q, qd):
        J = jacobian(planar2, q)[:2]
        e = xbar - PlanarPosition()(planar2, q)
        return (
            _controller_torque(quad, q, qd),
            J.T @ (3.0 * e) - 0.5 * qd,
            _controller_torque(logc, q, qd),
            J.T @ (3.0 * jnp.tanh(5.0 * e)) - 0.5 * qd,
        )

    Q, QD = _rand(15, (50, 2)), _rand(16, (50, 2))
    got_q, want_q, got_l, want_l = laws(Q, QD)
    np.testing.assert_allclose(got_q, want_q, rtol=ALGEBRAIC, atol=ALGEBRAIC)
    np.testing.assert_allclose(got_l, want_l, rtol=ALGEBRAIC, atol=ALGEBRAIC)
    U = jax.jit(lambda q: quad.task_potential(q))
    for q, tau in zip(Q[:5], jax.jit(jax.vmap(lambda q: quad.potential_torque(q)))(Q[:5])):
        np.testing.assert_allclose(tau, -_fd_grad(U, q), **FD_TOL)


def test_pose_transpose_jacobian_matches_finite_differences(planar3):
    """Pose task on the 3-DoF arm: quadratic APE on h = (x1, x2, theta) (001 (4.5))."""
    pose = TransposeJacobian(
        planar3, QuadraticPotential((0.0475, 0.3, 0.0), 8.0), [1.0, 0.6, 0.6], task=PlanarPose()
    )
    U = jax.jit(lambda q: pose.task_potential(q))
    tau = jax.jit(lambda q: _controller_torque(pose, q, jnp.zeros(3)))
    for q in _rand(17, (5, 3)):
        np.testing.assert_allclose(tau(q), -_fd_grad(U, q), **FD_TOL)


def test_task_maps_are_the_thesis_kinematics(planar3):
    """h(q) of (4.3) with l = (0.32, 0.21, 0.21) and the last Jacobian row (1, 1, 1) of (4.4)."""
    l1, l2, l3 = 0.32, 0.21, 0.21
    task = PlanarPose()
    Q = _rand(18, (20, 3), 1.2)
    h, J, p3 = jax.jit(
        jax.vmap(lambda q: (task(planar3, q), task.jacobian(planar3, q), Position3D()(planar3, q)))
    )(Q)
    a1, a2, a3 = Q[:, 0], Q[:, 0] + Q[:, 1], Q.sum(axis=1)
    want = np.stack(
        [
            l1 * np.cos(a1) + l2 * np.cos(a2) + l3 * np.cos(a3),
            l1 * np.sin(a1) + l2 * np.sin(a2) + l3 * np.sin(a3),
            np.arctan2(np.sin(a3), np.cos(a3)),
        ],
        axis=1,
    )
    np.testing.assert_allclose(h, want, atol=ALGEBRAIC)
    np.testing.assert_allclose(np.asarray(J)[:, 2], 1.0, atol=ALGEBRAIC)
    np.testing.assert_allclose(np.asarray(p3)[:, :2], want[:, :2], atol=ALGEBRAIC)
    # Fig 4.2 start: FK(-pi/3, 2pi/3, -pi/3) = (0.475, -0.0953, 0)
    np.testing.assert_allclose(
        task(planar3, [-np.pi / 3, 2 * np.pi / 3, -np.pi / 3]),
        [0.475, -0.0953, 0.0],
        atol=printed(4),
    )
    # theta stays continuous around its centre: no wrap near pi when centred there
    near_pi = PlanarPose(theta_center=np.pi)
    assert float(near_pi(planar3, [np.pi, 0.0, 0.05])[2]) == pytest.approx(np.pi + 0.05)


def test_joint_gyroscopic_control_is_a1(planar2):
    ctrl = JointGyroscopicControl(planar2, qbar_dot=[1.0, 1.0], kg=2.0)
    q, qd = jnp.array([0.3, -0.7]), jnp.array([0.4, 1.3])
    qb = np.array([1.0, 1.0])
    expect = (
        2.0 * (np.outer(qb, qd) - np.outer(qd, qb)) @ np.asarray(qd)
    )  # N = 0 for the horizontal arm
    np.testing.assert_allclose(
        _controller_torque(ctrl, q, qd), expect, rtol=ALGEBRAIC, atol=ROUNDOFF
    )


# ---------------------------------------------------------------- closed loop
# One test per batched run: under pytest-xdist a module fixture is built once per worker
# that needs it, and each batch costs a ~20 s compile.


@pytest.mark.long  # a ~20 s batch compile plus the runs: pytest --long; numbers in docs/reproduction.md
def test_fig37a_k_sweep(planar2):
    """Figure 3.7(a): tanh APE K_p = 3I, C_d = 0.5I, lambda = 5, rho = 100, k in {0, 20, 60, 100}.

    * the start is the thesis's x(t0) = (0.21, -0.32) m;
    * gyroscopic forces straighten the path: the max deviation from the segment falls
      monotonically with k, over the whole run and on the approach (L622);
    * the reach converges (Theorem 3.2) and the storage function never increases;
    * the recorded q_dot^T tau_g is zero to rounding at every sample.
    """
    x0 = np.asarray(PlanarPosition()(planar2, jnp.asarray(Q0_FIG37)))
    np.testing.assert_allclose(x0, [0.21, -0.32], atol=ALGEBRAIC)
    field = rectilinear_field(x0, XBAR_FIG37, 100.0)
    pot = LogCoshPotential(XBAR_FIG37, 3.0, 5.0)
    ctrls = stack(
        [
            TransposeJacobian(planar2, pot, 0.5, gyroscopic=TaskGyroscopic(planar2, field, k))
            for k in K_SWEEP
        ]
    )
    run = simulate_batch(
        Plant(planar2), ctrls, None, jnp.asarray(Q0_FIG37), t1=10.0, dt=0.01, solver="rk4"
    )
    # straighter with k
    seg = Segment(x0, XBAR_FIG37)
    dev = np.asarray(max_path_deviation(run.ee, seg))
    assert np.all(np.diff(dev) < 0), dev
    assert dev[-1] < 0.5 * dev[0], dev
    t = np.asarray(run.t[0])
    dist = np.linalg.norm(np.asarray(run.ee)[..., :2] - XBAR_FIG37, axis=-1)
    arrive = [t[np.argmax(d < 0.05)] for d in dist]  # first time within 5 cm of the target
    approach = np.array([float(max_path_deviation(e, seg, t, a)) for e, a in zip(run.ee, arrive)])
    assert np.all(np.diff(approach) < 0), approach
    assert approach[-1] < 0.01 < approach[0], approach  # k = 100: on the line to 1 cm
    # the reach converges
    assert np.all(np.isnan(np.asarray(run.diverged_at)))
    assert np.all(np.asarray(final_distance(run.ee, XBAR_FIG37)) < 0.005)
    assert np.all(np.isfinite(np.asarray(reach_time(run.t, run.ee, XBAR_FIG37, 0.015))))
    L = np.asarray(run.lyapunov)
    assert np.max(np.diff(L, axis=1)) <= TOL_LYAPUNOV_INCREASE
    assert np.all(L[:, -1] < 1e-2 * L[:, 0])
    # no work
    w = np.asarray(run.work_checks)
    assert w.shape == (len(K_SWEEP), len(t), 1)
    assert np.max(np.abs(w)) <= WORK_ATOL_RUN
    assert np.all(w[0] == 0.0)  # k = 0


#: Table A.1 of 001: theta oscillation bounds after 20 s (deg) for k_g = 0.5, 1, 2, 4, 20.
KG_SWEEP = (0.5, 1.0, 2.0, 4.0, 20.0)
TABLE_A1 = ((-20.02, 13.65), (-9.14, 7.66), (-4.38, 4.02), (-2.14, 2.05), (-0.42, 0.42))
#: The thesis does not state the set-up of Figure A.2.  qbar_dot = (0.2, 0.2) rad/s with
#: qdot(0) = (1, 0) rad/s from q(0) = 0 reproduces every bound of Table A.1 to 0.06 deg
#: (the band scales as 1 / (k_g |qbar_dot|), and is insensitive to q(0), |qdot(0)|).
QBAR_DOT_A = (0.2, 0.2)
QD0_A = (1.0, 0.0)
TOL_TABLE_A1_DEG = 0.1
#: RK4 at 5 ms: energy drift of the horizontal arm over 30 s, relative, for k_g <= 4 (the
#: k_g = 20 member turns the velocity at ~200 /s and drifts 1e-3; its band is unaffected).
TOL_ENERGY_A = 1e-5


def test_appendix_a_kg_sweep(planar2):
    """Appendix A, (A.1) for k_g in {0.5, 1, 2, 4, 20} (Table A.1).

    * after 20 s theta oscillates about 0 in a band that narrows as 1/k_g;
    * the bands are those of Table A.1 (with the set-up above);
    * kinetic energy is conserved and q_dot^T tau_g = 0 at every sample.
    """
    # the horizontal arm's joints turn freely; widen the description's +-2 pi limits so the
    # divergence check does not stop 30 s of continuous rotation
    arm = planar2.replace(joint_limits=jnp.array([[-1e3, 1e3]] * 2))
    ctrls = stack([JointGyroscopicControl(arm, QBAR_DOT_A, kg) for kg in KG_SWEEP])
    run = simulate_batch(
        Plant(arm), ctrls, None, jnp.zeros(2), jnp.asarray(QD0_A), t1=30.0, dt=0.005, solver="rk4"
    )
    theta = direction_error_deg(run.qd, np.asarray(QBAR_DOT_A))
    np.testing.assert_allclose(np.asarray(theta)[:, 0], -45.0, atol=ALGEBRAIC)  # initial error
    lo, hi = (np.asarray(a) for a in oscillation_band_deg(run.t, theta, after=20.0))
    width = hi - lo
    assert np.all(np.diff(width) < 0), width
    assert np.all(lo < 0) and np.all(hi > 0)  # it oscillates about the desired direction
    prod = np.asarray(KG_SWEEP) * width
    assert np.ptp(prod) < 0.1 * np.mean(prod), prod  # ~ 1/k_g
    np.testing.assert_allclose(np.stack([lo, hi], 1), TABLE_A1, atol=TOL_TABLE_A1_DEG)
    # energy and work
    E = np.asarray(run.energy)[:4]
    assert np.max(np.abs(E - E[:, :1])) < TOL_ENERGY_A * E[0, 0]
    assert np.max(np.abs(np.asarray(run.work_checks))) <= WORK_ATOL_RUN
    assert np.all(np.isnan(np.asarray(run.diverged_at)))
