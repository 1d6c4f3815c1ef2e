"""The closed-loop simulator against the claims of thesis 000 (chapter 4, section 5.2)."""

import warnings

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.control import PBC, PDPBC, JointPD, SaturatedPBC
from armctl.errors import InputError, SimulationDiverged
from armctl.references import CircleReference, PhasedReference, SetPoint
from armctl.robots import get_robot
from armctl.sim import Plant, simulate, simulate_batch, stack
from helpers import ALGEBRAIC

#: Lyapunov increase allowed between 5 ms samples of a dopri8 run (integration error level).
TOL_LYAPUNOV_INCREASE = 1e-8
#: continuous vs sampled-data at 200 Hz: max difference of joint positions after t = 1 s, rad.
TOL_SAMPLED_200HZ = 5e-3
GAINS_5_9 = dict(
    alpha=[11.0, 1.7, 6.0], beta=[40.0, 30.0, 30.0], Kc=[1.0, 2.0, 0.1], Rc=[0.4, 0.11, 0.5]
)


@pytest.fixture(scope="module")
def thesis_model():
    return get_robot("pera3-thesis")


@pytest.fixture(scope="module")
def circle_run(thesis_model):
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_9)
    return simulate(Plant(thesis_model), ctrl, CircleReference(), jnp.zeros(3), t1=20.0)


def test_saturated_pbc_lyapunov_nonincreasing(circle_run):
    L = np.asarray(circle_run.lyapunov)
    assert np.all(np.isfinite(L))
    assert np.max(np.diff(L)) <= TOL_LYAPUNOV_INCREASE
    assert L[-1] < 1e-2 * L[0]  # and it actually decays


@pytest.mark.parametrize("law", ["pbc", "pd_pbc"])
def test_other_pbc_laws_lyapunov_nonincreasing(thesis_model, law):
    if law == "pbc":
        ctrl = PBC(
            robot=thesis_model, KI=[440.0, 51.0, 180.0], Kc=[1.0, 2.0, 0.1], Rc=[0.4, 0.11, 0.5]
        )
    else:
        ctrl = PDPBC(robot=thesis_model, Kp=[100.0, 20.0, 40.0], Kd=[5.0, 2.0, 2.0])
    run = simulate(Plant(thesis_model), ctrl, CircleReference(), jnp.zeros(3), t1=10.0)
    L = np.asarray(run.lyapunov)
    assert np.max(np.diff(L)) <= TOL_LYAPUNOV_INCREASE
    err = np.abs(np.asarray(run.error))[np.asarray(run.t) > 5.0]
    assert err.max() < 0.05


GAINS_5_14 = dict(
    alpha=[11.0, 2.0, 6.0],
    beta=[400.0, 100.0, 120.0],
    Kc=[30.0, 20.0, 200.0],
    Rc=[1e-4, 1e-5, 0.45],
)


def _heavier(model, factor=1.2):
    """The printed model with every inertia and gravity coefficient scaled (heavier links)."""
    names = ("m11", "m11s", "m13", "m22", "m33", "v1", "v2")
    return eqx.tree_at(
        lambda m: tuple(getattr(m, k) for k in names),
        model,
        tuple(factor * getattr(model, k) for k in names),
    )


def test_heavier_plant_converges_with_experiment_gains(thesis_model):
    """20 % heavier links than the controller's model: with the experiment gains (5.14) the run
    converges to within 0.015 rad; the stiff beta = 400 needs a 1 ms step."""
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_14)
    run = simulate(
        Plant(_heavier(thesis_model)),
        ctrl,
        CircleReference(),
        jnp.zeros(3),
        t1=20.0,
        dt=0.001,
        solver="rk4",
        save_every=5,
    )
    t = np.asarray(run.t)
    err = np.abs(np.asarray(run.error))
    late = err[t > 10.0].max(axis=0)
    assert np.all(late < 0.015), late


def test_heavier_plant_with_simulation_gains_keeps_a_large_elbow_offset(thesis_model):
    """A finding, not a thesis claim: with (5.9) (K_c3 = 0.1) the steady error of the saturated
    law is about d / K_c for a torque mismatch d, so 20 % extra elbow gravity (~0.3 N m) pulls
    q3 about 1 rad off the circle.  The run stays bounded (no divergence)."""
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_9)
    run = simulate(
        Plant(_heavier(thesis_model)),
        ctrl,
        CircleReference(),
        jnp.zeros(3),
        t1=20.0,
        mode="sampled",
        solver="rk4",
    )
    t = np.asarray(run.t)
    late = np.abs(np.asarray(run.error))[t > 10.0].max(axis=0)
    assert late[2] > 0.5
    assert late[1] < 0.01


def test_sampled_data_agrees_at_200hz_and_degrades_at_low_rate(thesis_model, circle_run):
    """Zero-order hold at rate f perturbs the run by O(1/f): 200 Hz is close to the continuous
    run, halving the rate doubles the gap, at 50 Hz the loop loses the circle and at 25 Hz it
    diverges."""
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_9)
    plant, ref = Plant(thesis_model), CircleReference()
    t = np.asarray(circle_run.t)
    qc = np.asarray(circle_run.q)

    def gap(rate):
        run = simulate(
            plant, ctrl, ref, jnp.zeros(3), t1=20.0, mode="sampled", rate=rate, solver="rk4"
        )
        ts = np.asarray(run.t)
        ref_q = np.stack([np.interp(ts, t, qc[:, j]) for j in range(3)], axis=1)
        return np.abs(np.asarray(run.q) - ref_q)[ts > 1.0].max()

    g200, g100, g50 = gap(200.0), gap(100.0), gap(50.0)
    assert g200 < TOL_SAMPLED_200HZ
    assert 1.7 < g100 / g200 < 2.3  # first order in the sampling period
    assert g50 > 0.1
    with pytest.raises(SimulationDiverged):
        gap(25.0)


def test_divergence_keeps_partial_run(thesis_model):
    """A destabilising sampled loop (5 Hz, stiff gains) stops with the finite part kept."""
    ctrl = SaturatedPBC(
        robot=thesis_model,
        alpha=[11.0, 1.7, 6.0],
        beta=[400.0, 400.0, 400.0],
        Kc=[1.0, 2.0, 0.1],
        Rc=[40.0, 40.0, 40.0],
    )
    with pytest.raises(SimulationDiverged) as info:
        simulate(
            Plant(thesis_model),
            ctrl,
            CircleReference(),
            jnp.zeros(3),
            t1=20.0,
            mode="sampled",
            rate=5.0,
            solver="rk4",
        )
    part = info.value.partial
    assert part is not None and len(part) >= 1
    assert np.all(np.isfinite(np.asarray(part.q)))
    assert "diverged at t =" in str(info.value)


def test_phase_switch_resets_controller_state(thesis_model):
    ref = PhasedReference(
        phases=(SetPoint(q=[0.0, 0.0, 1.14]), CircleReference()), starts=(0.0, 5.0)
    )
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_9)
    run = simulate(Plant(thesis_model), ctrl, ref, jnp.zeros(3), t1=6.0)
    t = np.asarray(run.t)
    k = int(np.argmin(np.abs(t - 5.0)))
    assert np.allclose(np.asarray(run.x_c)[k], 0.0)
    assert np.abs(np.asarray(run.x_c)[k - 1]).max() > 1e-6


def test_batch_matches_single_runs(thesis_model):
    gains = [dict(GAINS_5_9, beta=[b, 30.0, 30.0]) for b in (20.0, 40.0, 80.0)]
    ctrls = [SaturatedPBC(robot=thesis_model, **g) for g in gains]
    plant, ref = Plant(thesis_model), CircleReference()
    kw = dict(t1=2.0, mode="sampled", rate=200.0, solver="rk4")
    batch = simulate_batch(plant, stack(ctrls), ref, jnp.zeros(3), **kw)
    assert np.asarray(batch.q).shape[0] == 3
    for i, c in enumerate(ctrls):
        single = simulate(plant, c, ref, jnp.zeros(3), **kw)
        np.testing.assert_allclose(
            np.asarray(batch.q)[i], np.asarray(single.q), rtol=0, atol=ALGEBRAIC
        )


@pytest.mark.parametrize(
    "q0, qd0, words",
    [
        (np.zeros(3), np.zeros((3, 3)), "qd0 must have the shape of q0"),
        (np.zeros((2, 3)), np.zeros(3), "qd0 must have the shape of q0"),
        (np.zeros((1, 2, 3)), None, "q0 must have shape"),
        (np.zeros((2, 3)), None, "3 stacked controllers but 2 initial states"),
    ],
)
def test_batch_shapes_are_one_line_errors(thesis_model, q0, qd0, words):
    ctrls = stack([SaturatedPBC(robot=thesis_model, **GAINS_5_9)] * 3)
    with pytest.raises(InputError, match=words):
        simulate_batch(Plant(thesis_model), ctrls, CircleReference(), q0, qd0, t1=0.1)


def test_velocity_controller_refused_on_position_only_plant(thesis_model):
    ctrl = PDPBC(robot=thesis_model, Kp=[10.0, 10.0, 10.0], Kd=[1.0, 1.0, 1.0])
    with pytest.raises(InputError, match="needs joint velocities"):
        simulate(
            Plant(thesis_model, sensors="position"), ctrl, CircleReference(), jnp.zeros(3), t1=1.0
        )


def test_position_controller_never_sees_velocity(thesis_model):
    seen = []

    class Spy(SaturatedPBC):
        def __call__(self, t, measurement, reference, x_c):
            seen.append(type(measurement).__name__)
            assert not hasattr(measurement, "qd")
            return super().__call__(t, measurement, reference, x_c)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ctrl = Spy(robot=thesis_model, **GAINS_5_9)
    simulate(
        Plant(thesis_model),
        ctrl,
        CircleReference(),
        jnp.zeros(3),
        t1=0.02,
        mode="sampled",
        solver="rk4",
    )
    assert seen and set(seen) == {"PositionMeasurement"}


def test_bad_initial_state_is_refused(thesis_model):
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_9)
    with pytest.raises(InputError, match="NaN"):
        simulate(
            Plant(thesis_model), ctrl, CircleReference(), jnp.array([0.0, jnp.nan, 0.0]), t1=1.0
        )
    with pytest.raises(InputError, match="3 entries"):
        simulate(Plant(thesis_model), ctrl, CircleReference(), jnp.zeros(2), t1=1.0)


def test_joint_pd_baseline_holds_setpoint(thesis_model):
    pd = JointPD(
        robot=thesis_model, Kp=[4.0, 40.0, 10.0], Kd=[0.5, 0.5, 1.0], gravity_compensation=True
    )
    run = simulate(
        Plant(thesis_model, viscous=0.05),
        pd,
        SetPoint(q=[0.1, 0.1, 1.0]),
        jnp.zeros(3),
        t1=10.0,
        solver="rk4",
    )
    err = np.abs(np.asarray(run.error))[-1]
    assert err.max() < 1e-3
    assert isinstance(eqx.filter(pd, eqx.is_array), JointPD)


#: adaptive dopri5 (rtol 1e-9) against fixed-step dopri8 at 1 ms: max joint difference, rad.
TOL_ADAPTIVE_VS_FINE = 1e-8


@pytest.mark.long  # two 20 s runs with tight tolerances (~35 s): pytest --long
def test_adaptive_solver_agrees_with_fixed_step(thesis_model):
    """Error-controlled steps agree with a fine fixed step; the Appendix E set-up (dopri8 at
    5 ms) carries an integration error of ~6e-5 rad in the start-up transient."""
    ctrl = SaturatedPBC(robot=thesis_model, **GAINS_5_9)
    plant, ref = Plant(thesis_model), CircleReference()
    fine = simulate(plant, ctrl, ref, jnp.zeros(3), t1=2.0, dt=0.001, save_every=5)
    adaptive = simulate(
        plant,
        ctrl,
        ref,
        jnp.zeros(3),
        t1=2.0,
        solver="dopri5",
        adaptive=True,
        rtol=1e-9,
        atol=1e-11,
    )
    np.testing.assert_allclose(np.asarray(adaptive.t), np.asarray(fine.t), rtol=0, atol=ALGEBRAIC)
    assert np.abs(np.asarray(adaptive.q) - np.asarray(fine.q)).max() < TOL_ADAPTIVE_VS_FINE
    thesis_setup = simulate(plant, ctrl, ref, jnp.zeros(3), t1=2.0)
    err = np.abs(np.asarray(thesis_setup.q) - np.asarray(fine.q)).max()
    assert 1e-5 < err < 1e-4
    with pytest.raises(InputError, match="no error estimate"):
        simulate(plant, ctrl, ref, jnp.zeros(3), t1=1.0, solver="rk4", adaptive=True)
