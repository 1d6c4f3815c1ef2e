"""Variable gains beta(z), alpha(t) for Theorem 4.3 (000 section 6.2; docs/variable_gains.md).

The storage-function claims are checked by autodiff along the closed loop of the
printed PERA-3 model (plant = the controller's model):

    dH~/dt = sum_i alpha_i'(t) F_i(z_i) - (dH~/dx_c)^T R_c (dH~/dx_c) + w,
    w = s^T delta + P~^T r   (the residual of the error system (4.10), zero for a set point)
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad

from armctl.analysis._linearize import closed_loop_rhs
from armctl.control import (
    PositionMeasurement,
    SaturatedPBC,
    VariableGainPBC,
    canonical_momentum_error,
    desired_canonical_momentum,
    gamma_inverse_dynamics,
)
from armctl.control._variable_gains import (
    GAUSSIAN_MONOTONE_RATIO,
    check_authority,
)
from armctl.errors import GainError, ScenarioError
from armctl.hamiltonian import psi
from armctl.references import CircleReference, SetPoint
from armctl.robots import get_robot
from armctl.robots._dynamics import gravity_torque
from armctl.scenario import build, load_scenario
from armctl.scenario.parts import scenario_path
from armctl.sim import Plant

#: |dH~/dt - (the derived expression)| relative to the size of its terms (quadrature of F).
TOL_IDENTITY = 1e-8
#: F(z) against scipy's adaptive quadrature, relative.
TOL_SPRING = 1e-9
#: constant schedules against SaturatedPBC: u, x_c', H~ (relative; H~ is summed in another order).
TOL_REDUCTION = 1e-13
#: torque limits on the reference, N m (floating point).
TOL_TORQUE = 1e-12
GAINS_5_9 = dict(
    alpha=[11.0, 1.7, 6.0], beta=[40.0, 30.0, 30.0], Kc=[1.0, 2.0, 0.1], Rc=[0.4, 0.11, 0.5]
)


@pytest.fixture(scope="module")
def model():
    return get_robot("pera3-thesis")


def law(model, **kw):
    base = dict(
        robot=model,
        alpha=[18.77, 3.32, 7.72],
        beta=[120.0, 60.0, 60.0],
        Kc=[1.0, 2.0, 0.1],
        Rc=[0.4, 0.11, 0.5],
        beta_min=[10.0, 15.0, 5.0],
        error_scale=[0.05, 0.1, 0.3],
        torque_margin=[0.47, 0.1, 0.17],
        alpha_min=[1.0, 0.5, 1.0],
        smoothing=0.05,
        beta_shape="tanh",
        alpha_schedule="authority",
    )
    base.update(kw)
    return VariableGainPBC(**base)


def storage_terms(ctrl, reference, t, y):
    """(dH~/dt by autodiff, alpha' F term, dissipation, w) at one state y = (q, p, x_c)."""
    n = 3
    f = closed_loop_rhs(Plant(ctrl.robot), ctrl, reference)

    def H(t, y):
        return ctrl.lyapunov(y[:n], y[n : 2 * n], reference.sample(t), y[2 * n :])

    def P_err(t, y):
        return canonical_momentum_error(ctrl.robot, y[:n], y[n : 2 * n], reference.sample(t))

    fy = f(t, y)
    Hdot = jax.jvp(H, (t, y), (jnp.ones_like(t), fy))[1]
    q, x_c, ref = y[:n], y[2 * n :], reference.sample(t)
    z = q - ref.q + x_c
    s = ctrl.saturation(z, ref)
    d = s + ctrl.Kc @ x_c
    alpha_dot = jax.jvp(lambda tt: ctrl.alpha_at(reference.sample(tt)), (t,), (jnp.ones_like(t),))[
        1
    ]
    Psi = psi(ctrl.robot, q)
    delta = Psi @ jnp.linalg.solve(psi(ctrl.robot, ref.q), ref.qd) - ref.qd
    r = jax.jvp(P_err, (t, y), (jnp.ones_like(t), fy))[1] + Psi.T @ s
    w = s @ delta + P_err(t, y) @ r
    return Hdot, jnp.sum(alpha_dot * ctrl.spring(z)), d @ ctrl.Rc @ d, w


@eqx.filter_jit
def storage_terms_batch(ctrl, reference, ts, ys):
    """:func:`storage_terms` at every (t, y) pair: one compiled call."""
    return jax.vmap(storage_terms, in_axes=(None, None, 0, 0))(ctrl, reference, ts, ys)


def random_states(model, reference, k, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(k):
        t = float(rng.uniform(0.0, 15.0))
        ref = reference.sample(t)
        q = ref.q + rng.normal(scale=0.5, size=3) * rng.choice([0.01, 1.0])
        p = model.mass_matrix(q) @ (ref.qd + rng.normal(size=3))
        x_c = rng.normal(scale=0.3, size=3) * rng.choice([0.01, 1.0])
        out.append((t, jnp.concatenate([q, p, jnp.asarray(x_c)])))
    ts, ys = zip(*out)
    return jnp.asarray(ts), jnp.stack(ys)


def test_storage_derivative_identity_and_sign(model):
    """On the circle, alpha(t) from the authority, a gaussian beta(z) whose g = beta(z) z is not
    monotone (beta / beta_min = 12 > 3.24): dH~/dt = sum alpha' F - diss + w (the identity)
    and dH~/dt - w - sum alpha' F = -diss <= 0 (the sign claim) at random states."""
    ctrl, ref = law(model, beta_shape="gaussian"), CircleReference()
    terms = storage_terms_batch(ctrl, ref, *random_states(model, ref, 16, seed=1))
    Hdot, a_term, diss, w = map(np.asarray, terms)
    scale = np.abs(a_term) + diss + np.abs(w) + 1e-12
    assert np.all(np.abs(Hdot - (a_term - diss + w)) <= TOL_IDENTITY * scale)
    assert np.all(Hdot - w - a_term <= TOL_IDENTITY * scale)
    assert np.max(np.abs(a_term)) > 1e-6  # alpha(t) does vary: the alpha' term is exercised
    assert np.max(np.abs(w)) > 1e-6  # and so does the residual of (4.10) off the reference


def test_rising_alpha_can_increase_the_storage(model):
    """Where the argument breaks: on the set dH~/dx_c = 0 (no dissipation) with P~ = 0, an
    instant with alpha' > 0 gives dH~/dt = sum alpha' F + w > 0."""
    ctrl, ref = law(model, beta_shape="gaussian"), CircleReference()
    b, bmin, e0 = (np.asarray(getattr(ctrl, k)) for k in ("beta", "beta_min", "error_scale"))
    Kc = np.diag(np.asarray(ctrl.Kc))
    rng = np.random.default_rng(6)
    ts, es = jnp.asarray(rng.uniform(0.0, 15.0, 16)), rng.normal(scale=0.3, size=(16, 3))

    @jax.jit
    def alpha_and_q_d(t):
        r = ref.sample(t)
        return ctrl.alpha_at(r), r.q

    alphas, q_ds = map(np.asarray, jax.vmap(alpha_and_q_d)(ts))
    lo, hi = -alphas / Kc - 1.0, alphas / Kc + 1.0
    for _ in range(200):  # k x + alpha tanh(g(e + x)) = 0 by bisection: s + K_c x_c = 0
        mid = 0.5 * (lo + hi)
        h = Kc * mid + alphas * np.tanh(_g_numpy("gaussian", b, bmin, e0, es + mid))
        lo, hi = np.where(h > 0, lo, mid), np.where(h > 0, mid, hi)
    x_c = 0.5 * (lo + hi)
    q = jnp.asarray(q_ds + es)

    @jax.jit
    def momentum(t, q):  # P~ = 0
        return jnp.linalg.solve(psi(model, q).T, desired_canonical_momentum(model, ref.sample(t)))

    ys = jnp.concatenate([q, jax.vmap(momentum)(ts, q), jnp.asarray(x_c)], axis=1)
    Hdot, a_term, diss, w = map(np.asarray, storage_terms_batch(ctrl, ref, ts, ys))
    scale = np.abs(a_term) + np.abs(w) + 1e-12
    assert np.all(diss <= TOL_IDENTITY * scale)
    assert np.all(np.abs(Hdot - (a_term + w)) <= TOL_IDENTITY * scale)
    assert np.max(Hdot) > 1e-6 and np.min(Hdot) < -1e-6


def _field(saturation):
    """(dH/dq~, dH/dx_c) the law needs a storage H(q~, x_c) to have: (s, s + K_c x_c)."""
    Kc = jnp.diag(jnp.array([1.0, 2.0, 0.1]))

    def F(y):
        e, x_c = y[:3], y[3:]
        s = saturation(e, x_c)
        return jnp.concatenate([s, s + Kc @ x_c])

    return F


def test_beta_must_be_a_function_of_z(model):
    """A storage exists only if the field (s, s + K_c x_c) is a gradient: its Jacobian must be
    symmetric.  beta(z) passes; beta(q~) (the schedule on the position error) fails."""
    ctrl = law(model, alpha_schedule="fixed", beta=[120.0] * 3, beta_min=[10.0] * 3)
    ref = SetPoint(q=jnp.zeros(3)).sample(0.0)
    of_z = jax.jit(jax.jacfwd(_field(lambda e, x: ctrl.saturation(e + x, ref))))
    of_e = jax.jit(
        jax.jacfwd(_field(lambda e, x: ctrl.alpha * jnp.tanh(ctrl.effective_beta(e) * (e + x))))
    )
    rng = np.random.default_rng(3)
    asym_z, asym_e = 0.0, 0.0
    for _ in range(5):
        y = jnp.asarray(rng.normal(scale=0.1, size=6))
        Jz, Je = np.asarray(of_z(y)), np.asarray(of_e(y))
        asym_z = max(asym_z, np.max(np.abs(Jz - Jz.T)) / np.max(np.abs(Jz)))
        asym_e = max(asym_e, np.max(np.abs(Je - Je.T)) / np.max(np.abs(Je)))
    assert asym_z <= TOL_REDUCTION
    assert asym_e > 1e-2


def test_constant_schedules_are_theorem_4_3(model):
    """beta_min = beta, alpha fixed: u and x_c' are SaturatedPBC's bit for bit, H~ to rounding."""
    fixed = SaturatedPBC(robot=model, **GAINS_5_9)
    var = VariableGainPBC.constant(fixed)
    ref = CircleReference()

    @eqx.filter_jit
    def outputs(ctrl, ts, ys):
        def one(t, y):
            q, p, x_c, r = y[:3], y[3:6], y[6:], ref.sample(t)
            u, x_c_dot = ctrl(t, PositionMeasurement(q=q), r, x_c)
            return u, x_c_dot, ctrl.lyapunov(q, p, r, x_c)

        return jax.vmap(one)(ts, ys)

    ts, ys = random_states(model, ref, 16, seed=4)
    (u0, x0, L0), (u1, x1, L1) = outputs(fixed, ts, ys), outputs(var, ts, ys)
    assert np.array_equal(np.asarray(u0), np.asarray(u1))
    assert np.array_equal(np.asarray(x0), np.asarray(x1))
    assert np.all(np.abs(np.asarray(L0 - L1)) <= TOL_REDUCTION * np.abs(np.asarray(L0)))


def _g_numpy(shape, beta, beta_min, e0, z):
    """g(z) of the module docstring, written again in NumPy for the quadrature."""
    if shape == "tanh":
        return beta_min * z + (beta - beta_min) * e0 * np.tanh(z / e0)
    return (beta_min + (beta - beta_min) * np.exp(-((z / e0) ** 2))) * z


def test_spring_matches_adaptive_quadrature(model):
    """F_i(z) = int_0^z tanh(g_i) against scipy's quad, and dF/dz = tanh(g(z)) (s = dPhi/dz)."""
    zs = np.array([1e-4, 3e-3, 0.02, 0.3, 1.3, 4.0])
    Z = jnp.asarray(np.stack([zs, -zs, zs], axis=1))

    @eqx.filter_jit
    def spring_and_slope(ctrl):
        F = jax.vmap(ctrl.spring)(Z)
        dF = jax.vmap(jax.grad(lambda z: jnp.sum(ctrl.spring(z))))(Z)
        return F, dF, jnp.tanh(jax.vmap(ctrl.argument)(Z))

    for shape in ("tanh", "gaussian"):
        ctrl = law(model, beta_shape=shape)
        b, bmin, e0 = (np.asarray(getattr(ctrl, k)) for k in ("beta", "beta_min", "error_scale"))
        F, dF, s = map(np.asarray, spring_and_slope(ctrl))
        assert np.allclose(dF, s, rtol=TOL_SPRING, atol=0)
        for k, a in enumerate(zs):
            for i in range(3):
                args = (shape, b[i], bmin[i], e0[i])
                exact = quad(
                    lambda x, args=args: np.tanh(_g_numpy(*args, x)),
                    0,
                    a,
                    limit=400,
                    epsabs=1e-15,
                    epsrel=1e-13,
                )[0]
                assert abs(F[k, i] - exact) <= TOL_SPRING * exact


def test_gaussian_schedule_monotone_up_to_the_ratio():
    """g(z) = beta(z) z increasing iff beta / beta_min <= 1 + e^{3/2}/2 (the tanh shape: always)."""
    z = np.linspace(0.0, 1.0, 200001)
    r = GAUSSIAN_MONOTONE_RATIO

    def min_slope(shape, ratio):
        g = _g_numpy(shape, 10.0 * ratio, 10.0, 0.1, z)
        return np.min(np.diff(g))

    assert min_slope("gaussian", 0.99 * r) > 0
    assert min_slope("gaussian", 1.01 * r) < 0
    assert min_slope("tanh", 100.0) > 0


def test_alpha_of_t_respects_the_torque_limits_on_the_circle(model):
    """|dV/dq(q_d) + gamma| + alpha(t) <= tau_max - margin at every instant (|tanh| <= 1), and
    |u| <= tau_max anywhere in the tube |q - q_d| <= 0.05 rad the shipped margin is sized for."""
    setup = build(load_scenario("pera3-circle-variable-gains"))
    ctrl, ref = setup.controller, setup.reference
    tau, margin = np.asarray(model.torque_limits), np.asarray(ctrl.torque_margin)
    rng = np.random.default_rng(5)
    t = jnp.asarray(np.concatenate([np.linspace(0.0, 15.0, 3001), rng.uniform(0, 15, 2000)]))
    offsets = jnp.asarray(rng.uniform(-0.05, 0.05, size=(t.shape[0], 3)))

    bare = eqx.tree_at(lambda c: c.torque_margin, ctrl, jnp.zeros(3))

    @jax.jit
    def worst_command(t, dq):
        r = ref.sample(t)
        ff_ref = gravity_torque(model, r.q) + gamma_inverse_dynamics(model, r)
        ff_tube = gravity_torque(model, r.q + dq) + gamma_inverse_dynamics(model, r)
        a = ctrl.alpha_at(r)
        # |u| at the worst sign of tanh: on the reference, in the tube, and with no margin
        return jnp.abs(ff_ref) + a, jnp.abs(ff_tube) + a, a, jnp.abs(ff_ref) + bare.alpha_at(r)

    on_ref, in_tube, alpha, no_margin = map(np.asarray, jax.vmap(worst_command)(t, offsets))
    assert np.all(on_ref <= tau - margin + TOL_TORQUE)
    assert np.all(in_tube <= tau + TOL_TORQUE)
    # more authority than (5.8) on joints 1 and 2, where (5.7) takes the gravity of the whole box
    assert np.all(alpha[:, :2] > np.asarray(GAINS_5_9["alpha"])[:2])
    # the check is not vacuous: with no margin the command reaches the limit (to the smoothing)
    assert np.all(np.max(no_margin, axis=0) > tau - 2 * float(ctrl.smoothing))


def test_check_authority_refuses_a_margin_that_leaves_nothing(model):
    ref = CircleReference()
    t = jnp.linspace(0.0, 15.0, 301)
    low = check_authority(law(model), ref, t)
    assert np.all(low > 1.0)
    with pytest.raises(GainError, match="below alpha_min"):
        check_authority(law(model, torque_margin=[0.0, 3.0, 0.0]), ref, t)


def test_scenario_keys(tmp_path):
    setup = build(load_scenario("pera3-circle-variable-gains"))
    assert isinstance(setup.controller, VariableGainPBC)
    assert setup.controller.alpha_schedule == "authority"
    text = scenario_path("pera3-circle-variable-gains").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("beta_min =", "beta_lo ="))
    with pytest.raises(ScenarioError, match="unknown key 'beta_lo'"):
        load_scenario(str(bad))
    bad.write_text(text.replace('beta_shape = "tanh"', 'beta_shape = "cosine"'))
    with pytest.raises(ScenarioError, match="beta_shape"):
        load_scenario(str(bad))
    bad.write_text(text.replace("beta_min = [20, 15, 15]", "beta_min = [200, 15, 15]"))
    with pytest.raises(GainError, match="beta_min must be <= beta"):
        build(load_scenario(str(bad)))
