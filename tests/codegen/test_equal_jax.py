"""The generated C equals the JAX functions it was generated from, at random states.

For every controller type x robot of the shipped scenarios: the law, the reference, the
plant's right-hand side and the real-time period (for an experiment scenario against the
safety layer's own compiled period, saturation included) at ``STATES`` random states, to
``EQUAL_RTOL`` (norm-wise relative).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _codegen_helpers import EQUAL_RTOL, STATES, rel_err

from armctl.cgen._model import measurement
from armctl.control import AbstractController
from armctl.references import JointSample

#: generation, gcc and XLA take 15-40 s for each of the larger models on 2 cores
LONG = pytest.mark.long

#: one scenario per controller type x robot that the shipped scenarios use
SCENARIOS = [
    "pera3-circle-sim",  # saturated_pbc x pera3-thesis
    "pera5-circle-sim",  # saturated_pbc x pera5
    "pera3-circle-exp",  # saturated_pbc, model pera3-thesis on the pera3 plant, counts
    "pera3-circle-nonsat-sim",  # pbc x pera3-thesis
    "pera3-circle-pdpbc-sim",  # pd_pbc x pera3-thesis
    "pera3-circle-variable-gains",  # variable_gain_pbc x pera3-thesis
    "pera3-circle-exp-nonsat",  # phased (saturated then pbc), counts
    "pera3-gravity-comp",  # gravity_compensation, counts
    pytest.param("pera5-circle-exp", marks=LONG),  # saturated_pbc with (5.47), counts
    pytest.param("planar2-gyro-kg-sweep", marks=LONG),  # transpose_jacobian x planar2
    "planar2-joint-gyro",  # joint_gyroscopic x planar2-free
    pytest.param("planar3-se2-line", marks=LONG),  # transpose_jacobian x planar3
    pytest.param("wam4-gyro-line", marks=LONG),  # transpose_jacobian x wam4
    pytest.param("wam7-gyro-pose", marks=LONG),  # transpose_jacobian x wam7
]


def _states(setup, gen, rng, K=STATES):
    n, m = gen.n, gen.m
    lim = np.asarray(setup.plant.robot.joint_limits, dtype=float)
    lo, hi = np.maximum(lim[:, 0], -3.0), np.minimum(lim[:, 1], 3.0)
    t1 = float(setup.sim["t1"])
    return dict(
        t=rng.uniform(0.0, t1, K),
        q=rng.uniform(lo, hi, (K, n)),
        qd=rng.uniform(-1.0, 1.0, (K, n)),
        p=rng.uniform(-1.0, 1.0, (K, n)),
        q_d=rng.uniform(lo, hi, (K, n)),
        qd_d=rng.uniform(-1.0, 1.0, (K, n)),
        qdd_d=rng.uniform(-2.0, 2.0, (K, n)),
        x_c=rng.uniform(-0.2, 0.2, (K, m)),
        u=rng.uniform(-5.0, 5.0, (K, n)),
    )


@pytest.mark.parametrize("name", SCENARIOS)
def test_law_reference_plant(compiled, name):
    lib, scn, setup = compiled(name)
    ctrl, ref, plant, gen = setup.controller, setup.reference, setup.plant, lib.gen
    # the run's start-up elbow-yaw reading is a gain (every law has with_arm_reading; those
    # that read nothing return themselves)
    if type(ctrl).with_arm_reading is not AbstractController.with_arm_reading:
        assert gen.n_gains == lib.gains_default.size
    s = _states(setup, gen, np.random.default_rng(0))

    def law(t, q, qd, q_d, qd_d, qdd_d, x_c):
        sample = None if ref is None else JointSample(q=q_d, qd=qd_d, qdd=qdd_d)
        return ctrl(t, measurement(ctrl, q, qd), sample, x_c)

    keys = ("t", "q", "qd", "q_d", "qd_d", "qdd_d", "x_c")
    u_j, xd_j = jax.jit(jax.vmap(law))(*(jnp.asarray(s[k]) for k in keys))
    out = [lib.law(*(s[k][i] for k in keys)) for i in range(STATES)]
    assert rel_err([o[0] for o in out], u_j) <= EQUAL_RTOL
    assert rel_err([o[1] for o in out], xd_j) <= EQUAL_RTOL

    qd_j, pdot_j = jax.jit(jax.vmap(plant.dynamics))(s["q"], s["p"], s["u"])
    rhs = [lib.plant_rhs(s["q"][i], s["p"][i], s["u"][i]) for i in range(STATES)]
    assert rel_err([r[0] for r in rhs], qd_j) <= EQUAL_RTOL
    assert rel_err([r[1] for r in rhs], pdot_j) <= EQUAL_RTOL

    if ref is not None:
        r_j = jax.jit(jax.vmap(ref.sample))(jnp.asarray(s["t"]))
        r_c = [lib.reference(t) for t in s["t"]]
        for k, field in enumerate(("q", "qd", "qdd")):
            assert rel_err([r[k] for r in r_c], getattr(r_j, field)) <= EQUAL_RTOL


def _period_simulation(lib, setup, s, Ts):
    """Non-experiment period: the law on (q, (q - q_prev)/Ts), Euler step, torque clip."""
    ctrl, ref = setup.controller, setup.reference
    gen = lib.gen

    def period(t, q, q_prev, q_d, qd_d, qdd_d, x_c):
        sample = None if ref is None else JointSample(q=q_d, qd=qd_d, qdd=qdd_d)
        u, xd = ctrl(t, measurement(ctrl, q, (q - q_prev) / Ts), sample, x_c)
        return u, x_c + Ts * xd

    q_prev = s["q"] - Ts * s["qd"]
    keys = ("q_d", "qd_d", "qdd_d", "x_c")
    u_j, x_j = jax.jit(jax.vmap(period))(s["t"], s["q"], q_prev, *(s[k] for k in keys))
    lim = gen.cmd_limits
    for i in range(STATES):
        st, u, x, cmd, mask = lib.period(
            s["t"][i], Ts, s["q"][i], q_prev[i], s["q"][i], *(s[k][i] for k in keys)
        )
        assert st == 0
        assert rel_err(u, u_j[i]) <= EQUAL_RTOL
        assert rel_err(x, x_j[i]) <= EQUAL_RTOL
        clipped = np.clip(np.asarray(u_j[i]), -lim, lim)
        assert rel_err(cmd, clipped) <= EQUAL_RTOL
        assert mask == sum(1 << k for k in np.flatnonzero(np.abs(np.asarray(u_j[i])) > lim))


def _period_experiment(lib, scn, setup, rng, K):
    """Experiment period: against SafetyLayer.compile_running's own call, saturation included."""
    from armctl.hardware import SafetyLayer, end_stops, joint_map, pera_chain

    chain = pera_chain()
    jmap = joint_map(scn.model, chain)
    rate = float(setup.sim["rate"])
    safety = SafetyLayer(chain, jmap, rate=rate, robot=scn.model)
    ctrl = setup.controller
    if hasattr(ctrl, "with_arm_reading"):  # fixes the elbow-yaw angle: the gains' default
        ctrl = ctrl.with_arm_reading(chain, np.zeros(len(chain.joints)))
    run = safety.compile_running(ctrl, setup.reference)
    # readings inside the end stops (Table 3.1; +-80 deg where a joint has none): the C
    # period refuses others, as the safety layer's end-stop check does
    stops = np.clip(end_stops(chain), -np.radians(80), np.radians(80))
    Ts = 1.0 / rate
    worst = 0.0
    for _ in range(K):
        t = rng.uniform(0.0, float(setup.sim["t1"]))
        q_arm = rng.uniform(stops[:, 0], stops[:, 1])
        q_prev = q_arm - Ts * rng.uniform(-1.0, 1.0, q_arm.shape)
        q_hold = rng.uniform(stops[:, 0], stops[:, 1])
        x_c = rng.uniform(-0.2, 0.2, lib.gen.m)
        safety.q_prev, safety.q_hold = q_prev, q_hold
        safety.saturated[:] = False
        u_j, x_j, c_j = run(t, q_arm, x_c)
        r = lib.reference(t)
        st, u, x, cmd, mask = lib.period(t, Ts, q_arm, q_prev, q_hold, *r, x_c)
        assert st == 0 and c_j is not None
        worst = max(worst, rel_err(u, u_j), rel_err(x, x_j), rel_err(cmd, c_j))
        assert mask == sum(1 << k for k in np.flatnonzero(safety.saturated))
    assert worst <= EQUAL_RTOL


@pytest.mark.parametrize("name", SCENARIOS)
def test_period(compiled, name):
    lib, scn, setup = compiled(name)
    rng = np.random.default_rng(1)
    if setup.sim.get("mode") == "experiment":
        _period_experiment(lib, scn, setup, rng, STATES)
    else:
        _period_simulation(lib, setup, _states(setup, lib.gen, rng), 1.0 / 200.0)


def test_period_refuses_non_finite(compiled):
    lib, _, setup = compiled("pera3-circle-sim")
    n, m = lib.gen.n, lib.gen.m
    z = np.zeros(n)
    good = lib.period(0.0, 0.005, z, z, z, z, z, z, np.zeros(m))
    assert good[0] == 0
    bad_q = z.copy()
    bad_q[1] = np.nan
    st, u, x, cmd, mask = lib.period(0.0, 0.005, bad_q, z, z, z, z, z, np.zeros(m))
    assert st == 1  # ARMCTL_NONFINITE_INPUT, nothing written
    assert not np.any(u) and not np.any(cmd)
    # q_hold may be NULL where there are no held joints (NQ == N)
    import ctypes

    D = ctypes.POINTER(ctypes.c_double)
    bufs = [np.full(n, 0.1), z, *(z.copy() for _ in range(3)), np.zeros(m)]
    outs = [np.zeros(n), np.zeros(m), np.zeros(n)]
    args = [a.ctypes.data_as(D) for a in bufs]
    st = lib.fn["period"](
        0.0,
        0.005,
        args[0],
        args[1],
        None,
        *args[2:],
        lib.gains_default.ctypes.data_as(D),
        *(o.ctypes.data_as(D) for o in outs),
        None,
    )
    assert st == 0 and np.any(outs[0])
    huge = lib.gains_default.copy()
    huge[:] = 1e308  # alpha tanh(beta z) * Rc overflows to inf
    st = lib.period(0.0, 0.005, z + 0.1, z, z, z, z, z, np.zeros(m) + 1e300, gains=huge)[0]
    assert st == 2  # ARMCTL_NONFINITE_OUTPUT
