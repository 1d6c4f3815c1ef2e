"""Each input check of the generated entry points, with the status the header lists for it;
the hold entry point is the safety layer's hold law (``fuzz_entry_points.c`` fuzzes them).

Fails without the checks: a period of -1 s or angles of 1e15 rad were ``ARMCTL_OK``, a
negative gain drove the law, runs with zero substeps or a negative step returned OK."""

import re

import numpy as np
import pytest

from armctl.codegen import STATUS, StatusError

CODE = {v: k for k, v in STATUS.items()}
OK, NONFINITE_IN = CODE["ARMCTL_OK"], CODE["ARMCTL_NONFINITE_INPUT"]
BAD_PERIOD, BAD_COUNT = CODE["ARMCTL_BAD_PERIOD"], CODE["ARMCTL_BAD_COUNT"]
OUT_OF_RANGE, BAD_GAIN = CODE["ARMCTL_OUT_OF_RANGE"], CODE["ARMCTL_BAD_GAIN"]
JUMP = CODE["ARMCTL_ENCODER_JUMP"]


def _period(lib, q, Ts=0.005, gains=None, q_prev=None):
    n, m = lib.gen.n, lib.gen.m
    z = np.zeros(n)
    q = np.asarray(q, dtype=float)
    prev = q if q_prev is None else q_prev
    return lib.period(0.0, Ts, q, prev, q, z, z, z, np.zeros(m), gains=gains)[0]


@pytest.mark.parametrize(
    ("Ts", "status"),
    [(0.005, OK), (1.0, OK), (-1.0, BAD_PERIOD), (0.0, BAD_PERIOD), (1.5, BAD_PERIOD),
     (float("nan"), NONFINITE_IN), (float("inf"), NONFINITE_IN)],
)  # fmt: skip
def test_period_refuses_a_period_outside_0_1(compiled, Ts, status):
    lib, _, _ = compiled("pera3-circle-sim")
    assert _period(lib, [0.1, 0.2, 0.3], Ts) == status


@pytest.mark.parametrize("angle", [1e15, -1e308, 20.0])
def test_period_refuses_angles_beyond_the_range(compiled, angle):
    """Beyond the limits + ARMCTL_ANGLE_MARGIN (1 rad): the law would drive every command
    full-scale; the period refuses and writes nothing."""
    lib, _, setup = compiled("pera3-circle-sim")
    hi = float(np.asarray(setup.plant.robot.joint_limits)[0, 1])
    assert _period(lib, [hi + 0.99, 0.0, 0.0]) == OK
    assert _period(lib, [angle, 0.0, 0.0]) == OUT_OF_RANGE
    assert _period(lib, [0.0, 0.0, 0.0], q_prev=np.array([angle, 0.0, 0.0])) == OUT_OF_RANGE
    header = lib.gen.h.read_text()
    assert "#define ARMCTL_ANGLE_MARGIN 1.0" in header


def test_a_gain_declared_positive_must_be_positive(compiled):
    lib, _, _ = compiled("pera3-circle-sim")  # saturated PBC: alpha, beta, Kc, Rc
    header = lib.gen.h.read_text()
    assert re.search(r"Gains declared positive \(ARMCTL_BAD_GAIN\): alpha, beta, Kc, Rc", header)
    layout = {g.name: g for g in lib.gen.gains}
    for name, index in (("alpha", 0), ("beta", 1), ("Kc", 0), ("Rc", 8)):
        g = lib.gains_default.copy()
        g[layout[name].offset + index] = -g[layout[name].offset + index] - 1.0
        assert _period(lib, [0.1, 0.2, 0.3], gains=g) == BAD_GAIN, name
        with pytest.raises(StatusError, match="ARMCTL_BAD_GAIN"):
            lib.law(0.0, *(np.zeros(3) for _ in range(5)), np.zeros(lib.gen.m), gains=g)
    off = lib.gains_default.copy()
    off[layout["Kc"].offset + 1] = -5.0  # an off-diagonal entry: not checked (only the diagonal)
    assert _period(lib, [0.1, 0.2, 0.3], gains=off) == OK


def test_joint_pd_gains_may_be_negative(compiled):
    """Joint PD's declaration does not say positive: negative Kp, Kd are its user's choice."""
    lib, _, _ = compiled("pera3-gravity-comp")  # a PERA experiment: no gains to check
    assert "#define ARMCTL_PERA3_GRAVITY_COMP_NPOSITIVE 0" in lib.gen.h.read_text()


def test_runs_refuse_bad_counts_and_steps(compiled):
    lib, _, _ = compiled("pera3-circle-sim")
    q0 = np.array([0.1, 0.2, 0.3])
    checks = [
        (lambda: lib.simulate_sampled(200.0, 0, 3, q0), "ARMCTL_BAD_COUNT"),
        (lambda: lib.simulate_sampled(200.0, 2, 0, q0), "ARMCTL_BAD_COUNT"),
        (lambda: lib.simulate_sampled(-200.0, 2, 3, q0), "ARMCTL_BAD_PERIOD"),
        (lambda: lib.simulate_sampled(0.5, 2, 3, q0), "ARMCTL_BAD_PERIOD"),  # Ts = 2 s
        (lambda: lib.simulate_continuous(-0.01, 3, q0), "ARMCTL_BAD_PERIOD"),
        (lambda: lib.simulate_continuous(0.0, 3, q0), "ARMCTL_BAD_PERIOD"),
        (lambda: lib.simulate_continuous(0.01, 0, q0), "ARMCTL_BAD_COUNT"),
        (lambda: lib.simulate_continuous(0.01, 3, q0 + 1e6), "ARMCTL_OUT_OF_RANGE"),
        (lambda: lib.plant_step(-0.001, 3, np.zeros(3), q0, np.zeros(3)), "ARMCTL_BAD_PERIOD"),
        (lambda: lib.plant_step(0.001, 0, np.zeros(3), q0, np.zeros(3)), "ARMCTL_BAD_COUNT"),
        (lambda: lib.plant_rhs(q0 * np.nan, np.zeros(3), np.zeros(3)), "ARMCTL_NONFINITE_INPUT"),
        (lambda: lib.reference(float("inf")), "ARMCTL_NONFINITE_INPUT"),
    ]
    for run, code in checks:
        with pytest.raises(StatusError, match=code):
            run()
    out = lib.simulate_sampled(200.0, 2, 3, q0)
    assert out["q"].shape == (4, 3) and np.isfinite(out["q"]).all()


def test_a_run_that_leaves_the_range_is_not_ok(compiled):
    """The simulation calls a run diverged where a joint leaves its limits by 1 rad; so do
    the C runs (rows up to then are written)."""
    lib, _, _ = compiled("pera3-circle-sim")
    huge = lib.gains_default * 1e6
    with pytest.raises(StatusError, match="ARMCTL_OUT_OF_RANGE|ARMCTL_NONFINITE_OUTPUT"):
        lib.simulate_continuous(0.01, 200, np.array([0.1, 0.2, 0.3]), gains=huge)


def test_experiment_period_has_the_safety_layers_checks(compiled):
    """A PERA experiment's period refuses a reading beyond an end stop (by more than the
    safety layer's tolerance) and an encoder jump (faster than its largest speed)."""
    from armctl.hardware import SafetyLayer, end_stops, joint_map, pera_chain

    lib, scn, setup = compiled("pera3-circle-exp")
    chain = pera_chain()
    safety = SafetyLayer(chain, joint_map(scn.model, chain), rate=float(setup.sim["rate"]))
    stops = np.clip(end_stops(chain), -1.0, 1.0)
    q = 0.5 * (stops[:, 0] + stops[:, 1])
    Ts = safety.Ts
    assert _period(lib, q, Ts) == OK
    far = q.copy()
    i = int(np.flatnonzero(np.isfinite(end_stops(chain)[:, 1]))[0])
    far[i] = end_stops(chain)[i, 1] + 2 * safety.tol
    assert _period(lib, far, Ts, q_prev=far) == OUT_OF_RANGE
    jump = q.copy()
    jump[i] += 1.5 * safety.max_step
    assert _period(lib, jump, Ts, q_prev=q) == JUMP
    jump[i] = q[i] + 0.5 * safety.max_step
    assert _period(lib, jump, Ts, q_prev=q) == OK


def test_hold_is_the_safety_layers_hold_law(compiled):
    """``hold``: the counts SafetyLayer.command writes in hold mode (Table 3.8 PD towards the
    hold angles, the model's gravity on the controlled joints, the gripper's command)."""
    from armctl.hardware import Reading, SafetyLayer, end_stops, joint_map, pera_chain

    lib, scn, setup = compiled("pera3-circle-exp")
    chain = pera_chain()
    safety = SafetyLayer(chain, joint_map(scn.model, chain), rate=float(setup.sim["rate"]),
                         robot=scn.model)  # fmt: skip
    rng = np.random.default_rng(3)
    stops = np.clip(end_stops(chain), -1.2, 1.2)
    for _ in range(20):
        q = rng.uniform(stops[:, 0], stops[:, 1])
        q_prev = q - safety.Ts * rng.uniform(-0.5, 0.5, q.shape)
        q_hold = rng.uniform(stops[:, 0], stops[:, 1])
        safety.mode, safety.q_hold, safety.q_prev = "hold", q_hold, q_prev
        want = safety.command(0.0, Reading(0.0, np.zeros(len(chain.motors)), q))
        got = lib.hold(safety.Ts, q, q_prev, q_hold)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-6)
