"""Tuning an experiment scenario on the batched stand-in of its real-time loop.

The stand-in (:mod:`armctl.tuning._standin`) must be the loop: for gains (5.14) on
``pera3-circle-exp`` shortened to 1 s with the circle starting at 0.5 s (so the run crosses
a phase switch and its x_c reset), it reproduces ``run_loop`` + ``SimulatedPeraBackend``
period by period.  Then ``armctl tune`` on the same short scenario writes a tuned.toml that
loads and builds and is still an experiment scenario.
"""

import json
import tomllib

import equinox as eqx
import numpy as np
import pytest

from armctl.cli.main import main
from armctl.scenario import build, load_scenario
from armctl.scenario._run._hardware import run_experiment
from armctl.sim import stack
from armctl.tuning import run_standin, standin_from_experiment, state_step_radius

#: 1 s, the circle from 0.5 s: 200 periods, one phase switch (x_c reset) at period 100.
SHORT = ["simulation.duration=1.0", "reference.phases.2.start=0.5"]
#: Measured angles: quantised encoder counts of the same true state, so equal; this
#: tolerance (far below one count, about 8e-6 rad) only allows for round-off.
ANGLE_ATOL = 1e-9
#: Commanded counts are real numbers (the chain's polynomials): equal up to round-off of
#: the same arithmetic compiled in a different program (observed: 5e-12 counts).
COUNTS_ATOL = 1e-6
#: Controller torques and x_c, the same.
TORQUE_ATOL = 1e-9


@pytest.fixture(scope="module")
def short():
    scn = load_scenario("pera3-circle-exp", SHORT)
    return scn, build(scn)


def test_standin_reproduces_the_loop_across_a_phase_switch(short):
    scn, setup = short
    res, backend = run_experiment(scn, setup)
    assert res.mode == "run" and not res.faults and res.t.size == 200
    si = standin_from_experiment(scn, setup)
    np.testing.assert_array_equal(si.encoder_offset, backend.offset)  # same start-up draw
    assert np.flatnonzero(si.resets).tolist() == [100]
    c = setup.controller
    other = eqx.tree_at(lambda law: law.alpha, c, c.alpha * 0.5)
    out = run_standin(si, stack([c, other]))
    assert not out["fault"].any()
    # the measured arm angles are the same quantised readings, period by period
    np.testing.assert_allclose(out["q_arm"][0], res.q_arm, rtol=0, atol=ANGLE_ATOL)
    np.testing.assert_allclose(out["q"][0], res.q, rtol=0, atol=ANGLE_ATOL)
    np.testing.assert_allclose(out["counts"][0], res.counts, rtol=0, atol=COUNTS_ATOL)
    np.testing.assert_allclose(out["u"][0], res.u, rtol=0, atol=TORQUE_ATOL)
    np.testing.assert_allclose(out["x_c"][0], res.x_c, rtol=0, atol=TORQUE_ATOL)
    # the encoder counts are integers and the true end state is the backend's
    assert np.array_equal(out["encoder_counts"], np.round(out["encoder_counts"]))
    # the second member is another run (batching does not mix members)
    assert np.max(np.abs(out["u"][1] - out["u"][0])) > 0.1


@pytest.mark.long  # about 40 s of CPU (its own compiles: alpha bound, stand-in, linearisation)
def test_tune_an_experiment_scenario_writes_a_runnable_scenario(short, tmp_path):
    out = tmp_path / "t"
    argv = ["tune", "pera3-circle-exp", "--budget", "2", "--batch", "2", "--window", "0.6"]
    for s in SHORT:
        argv += ["--set", s]
    assert main([*argv, "--no-plots", "-q", "--out", str(out)]) == 0
    rec = json.loads((out / "tuning.json").read_text())
    # alpha within the bound (5.7) and within (5.14)'s own alpha, both
    assert rec["saturated_gain"] == "alpha"
    bound = np.asarray(rec["saturation_bound"])
    assert np.all(bound <= np.array([11.0, 2.0, 6.0]))
    assert np.all(np.asarray(rec["tuned_gains"]["alpha"]) <= bound)
    # (5.14) itself is infeasible here: alpha_2 = 2 above the bound, q3's x_c step -1.07
    assert rec["baseline"]["feasible"] is False
    si = standin_from_experiment(*short)
    assert state_step_radius(si, stack([short[1].controller]))[0] > 1.0
    tuned = build(load_scenario(str(out / "tuned.toml"))).controller
    assert state_step_radius(si, stack([tuned]))[0] < 1.0
    text = (out / "tuned.toml").read_text()
    data = tomllib.loads(text)
    assert data["simulation"]["mode"] == "experiment"
    setup = build(load_scenario(str(out / "tuned.toml")))
    np.testing.assert_allclose(
        np.asarray(setup.controller.alpha), rec["tuned_gains"]["alpha"], rtol=0, atol=0
    )


def test_shipped_tuned_scenario_meets_the_constraints():
    """pera3-circle-exp-tuned: the experiment scenario with (5.14) replaced by the tuned
    gains; alpha within (5.7) and (5.14)'s alpha, the x_c Euler step inside the unit circle."""
    from armctl.control import alpha_bound

    scn = load_scenario("pera3-circle-exp-tuned")
    base = load_scenario("pera3-circle-exp")
    assert scn.data["simulation"]["mode"] == "experiment"
    for section in ("plant", "reference", "hardware", "initial", "simulation"):
        assert scn.data[section] == base.data[section]
    setup = build(scn)
    c = setup.controller
    t = np.linspace(0.0, scn.data["simulation"]["duration"], 301)
    bound = np.asarray(alpha_bound(c.robot, setup.reference, t)["alpha"])
    alpha = np.asarray(c.alpha)
    assert np.all(alpha <= bound) and np.all(alpha <= np.asarray(build(base).controller.alpha))
    si = standin_from_experiment(scn, setup)
    assert state_step_radius(si, stack([c]))[0] < 1.0


#: The radius by autodiff of the law against the closed-form factor: the same arithmetic
#: up to the order of a few products.
RADIUS_RTOL = 1e-12


def test_the_state_step_radius_is_the_saturated_pbc_factor(short):
    """The loop's constraint, derived from any law's x_c_dot by autodiff, is for the
    saturated PBC the per-joint factor 1 - T_s R_c,i (alpha_i beta_i + K_c,i) of
    docs/hardware.md: (5.14) has -1.07 on q3, so radius 1.07."""
    scn, setup = short
    c = setup.controller
    si = standin_from_experiment(scn, setup)
    Ts = 1.0 / scn.data["simulation"]["rate"]
    a, b = np.asarray(c.alpha), np.asarray(c.beta)
    k, r = np.diag(np.asarray(c.Kc)), np.diag(np.asarray(c.Rc))
    factor = 1.0 - Ts * r * (a * b + k)
    half = eqx.tree_at(lambda law: law.Rc, c, c.Rc * 0.5)
    radius = state_step_radius(si, stack([c, half]))
    np.testing.assert_allclose(radius[0], np.max(np.abs(factor)), rtol=RADIUS_RTOL)
    assert radius[0] == pytest.approx(1.07, abs=0.005)
    factor_half = 1.0 - Ts * 0.5 * r * (a * b + k)
    np.testing.assert_allclose(radius[1], np.max(np.abs(factor_half)), rtol=RADIUS_RTOL)
