"""The inverse-free drawing method (001's transpose-Jacobian law with the gyroscopic force
(3.13) on 000's drawing task): the gyroscopic term does no work, the storage function does
not rise without contact, the marker force stays in its band on a flat canvas, and nothing
on the run path solves inverse kinematics.  One compiled batch of two runs at 500 Hz of the
default (tangent) form, and one short lap in the air of the passive form, whose energy
balance closes.  Under ``--long``: the full lemniscate and heart at 200 Hz and 1 kHz."""

import jax.numpy as jnp
import numpy as np
import pytest

import armctl.drawing._setup as setup_mod
import armctl.references._fit as fit_module
import armctl.references._ik as ik_module
from armctl.drawing import build_setup, drawing_task, energy_of, run_batch, run_drawing
from armctl.errors import ScenarioError
from armctl.references import ClosedCurveField, Lemniscate
from armctl.scenario import load, scenario_from_dict
from armctl.scenario._spec._drawing import scenario_runs

#: A lap of 2.5 s and 500 Hz sampling: 2500 samples a run, small steps for the energy checks.
PERIOD, RATE = 2.5, 500.0
GAINS = {"speed": 0.1}  # the field's speed along the curve, m/s (the lap time is the drive's)
#: The force regulator's band after it settled: target 1 N.
BAND = (0.6, 1.4)


def _no_ik(*args, **kwargs):
    raise AssertionError("inverse kinematics called on the inverse-free run path")


@pytest.fixture(scope="module")
def runs():
    with pytest.MonkeyPatch.context() as mp:
        for module, name in (
            (ik_module, "solve_ik"),
            (fit_module, "solve_ik"),
            (fit_module, "fit_shape"),
            (setup_mod, "fit_shape"),
        ):
            mp.setattr(module, name, _no_ik)
        task = drawing_task("pera3", "circle", fit="none", period=PERIOD)
        common = dict(rate=RATE, substeps=1, inverse_free=GAINS)
        air = build_setup(
            task,
            "inverse_free",
            canvas={"present_from": 1e3, "arrival": 0.0},  # never there
            force={"start": 1e3},  # the set depth held
            **common,
        )
        flat = build_setup(task, "inverse_free", 0.004, **common)
        a, f = run_batch([air, flat])
    return task, a, f


@pytest.fixture(scope="module")
def passive_air():
    task = drawing_task("pera3", "circle", fit="none", period=PERIOD)
    setup = build_setup(
        task,
        "inverse_free",
        canvas={"present_from": 1e3, "arrival": 0.0},
        force={"start": 1e3},
        rate=RATE,
        substeps=1,
        inverse_free={**GAINS, "form": "passive"},
    )
    return run_drawing(setup)


def test_the_passive_forms_energy_balance_closes_in_the_air(passive_air):
    """The passive form's storage falls by what the damping and friction took out: its
    balance closes to 1e-3 J over the free-air laps (approach from the ready pose included),
    within what the sampled-data hold explains."""
    run = passive_air
    assert np.all(run.normal_force == 0.0)
    air = energy_of(run).phase("air")
    assert air.storage_change < -1.0  # the drive's potential falls as the pen goes round (J)
    assert abs(air.residual) <= 1e-6  # the arm's own balance (one RK4 step per hold)
    assert abs(air.storage_residual) <= 1e-3
    assert abs(air.storage_residual) <= air.hold_band
    length = float(run.setup.inverse_free.field.length)
    assert run.sigma[-1] - run.sigma[0] > 0.3 * length  # it goes round the curve
    # its virtual point's damper takes energy out, never puts it in
    point = energy_of(run).run.work
    assert point["point_damping"] < 0 and point["point_potential"] == -point["point_damping"]


def test_the_gyroscopic_term_does_no_work(runs):
    _, air, flat = runs
    for run in (air, flat):
        scale = np.linalg.norm(run.qd, axis=1) * run.gyro_torque
        assert run.gyro_torque.max() > 1e-3  # the term acts...
        # ... and qdot^T tau_g = xdot^T F_g = 0 (001 (3.11)) to rounding
        assert np.max(np.abs(run.gyro_power)) <= 1e-12 * max(scale.max(), 1e-12)


def test_the_storage_does_not_rise_without_contact(runs):
    _, air, _ = runs
    assert np.all(air.normal_force == 0.0)
    V = air.storage
    dV = np.diff(V)
    drop = V[0] - V[-1]
    assert drop > 1.0  # the drive's potential falls as the pen goes round (J)
    assert dV.max() <= 1e-4 * drop  # 001 (3.10): Vdot = -qdot^T C_d qdot - ... <= 0
    # and, once on the curve, what it loses is what the damping and the plant's friction
    # took out (the approach crosses the fans outside the polygon's corners, where the
    # drive is not exactly the gradient of the arc potential)
    on = air.t >= 1.0
    dissipated = np.sum(air.dissipation[on][:-1]) / RATE
    assert V[on][0] - V[on][-1] == pytest.approx(dissipated, rel=0.01)


def test_the_marker_force_stays_in_its_band_on_a_flat_canvas(runs):
    _, _, flat = runs
    settled = flat.t >= float(flat.setup.canvas.present_from) + 0.8
    F = flat.axial_force[settled]
    assert np.all((F >= BAND[0]) & (F <= BAND[1])), (F.min(), F.max())
    assert flat.s.max() > 0.003  # the set depth went out to find the canvas 4 mm too far


def test_the_pen_goes_round_the_curve(runs):
    task, air, _ = runs
    L = float(task.shape.length())
    assert air.sigma[-1] - air.sigma[0] > 0.5 * L
    assert np.all(np.diff(air.sigma) > -1e-3)  # the arc point never runs back


def test_a_scenario_of_the_inverse_free_method_solves_no_ik(monkeypatch):
    for module, name in ((ik_module, "solve_ik"), (setup_mod, "fit_shape")):
        monkeypatch.setattr(module, name, _no_ik)
    raw = {
        "description": "x",
        "robot": {"name": "pera5"},
        "shape": {"type": "heart"},
        "drawing": {"methods": ["inverse_free"], "offsets": [-0.004, 0.0]},
    }
    task, setups = scenario_runs(scenario_from_dict(raw, name="if"))
    assert task.fit is None and len(setups) == 2
    assert setups[0][2].inverse_free.link == 3  # PERA-5: the wrist centre
    # a shipped scenario (its [fit] says fourier) run with the inverse-free method alone
    task, setups = scenario_runs(load("pera3-draw-heart", ['drawing.methods=["inverse_free"]']))
    assert task.fit is None and [m for m, _, _ in setups] == ["inverse_free"] * 3


@pytest.mark.parametrize(
    "table, message",
    [
        ({"stifness": 1.0}, "did you mean 'stiffness'"),
        ({"joint_damping": [1.0, 2.0]}, "expected 3 numbers"),
        ({"stiffness": -1.0}, "must be positive"),
    ],
)
def test_bad_inverse_free_keys_are_refused(table, message):
    raw = {
        "description": "x",
        "robot": {"name": "pera3"},
        "shape": {"type": "circle"},
        "drawing": {"methods": ["inverse_free"]},
        "inverse_free": table,
    }
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(raw, name="bad")


def test_a_joint_reference_method_needs_a_fit():
    task = drawing_task("pera3", "circle", fit="none")
    with pytest.raises(Exception, match="needs inverse kinematics"):
        build_setup(task, "plain")


def test_the_arc_point_stays_on_its_branch_through_the_crossing():
    """At the lemniscate's crossing both branches are at distance 0: the windowed search
    keeps the branch the pen is on, the global one may not."""
    shape = Lemniscate()
    field = ClosedCurveField.from_shape(shape, samples=800)
    pts = np.asarray(field.points)
    centre = np.asarray(shape.center)
    i_cross = int(np.argmin(np.linalg.norm(pts - centre, axis=1)))
    sigma = float(field.cumulative[i_cross - 3])  # just before the crossing on one branch
    before = np.asarray(field.track(jnp.asarray(pts[i_cross - 3]), sigma).tangent)
    p = field.track(jnp.asarray(centre), sigma)
    assert float(p.sigma) == pytest.approx(float(field.cumulative[i_cross]), abs=2e-3)
    assert float(np.dot(np.asarray(p.tangent), before)) > 0.9  # the same direction


def _full_lap(shape: str, rate: float, form: str):
    scn = load(f"pera3-draw-{shape}", ['drawing.methods=["inverse_free"]', "drawing.offsets=[0.0]",
                                       f"simulation.rate={rate:g}", f'inverse_free.form="{form}"'])  # fmt: skip
    _, setups = scenario_runs(scn)
    return run_drawing(setups[0][2])


@pytest.mark.long
@pytest.mark.parametrize("shape", ["lemniscate", "heart"])
@pytest.mark.parametrize("rate", [200.0, 1000.0])
def test_the_passive_form_closes_its_balance_on_the_full_drawing(shape, rate):
    """The shipped lemniscate and heart, drawn by the passive form at 200 Hz and 1 kHz: the
    storage balance of the air lap and of the drawing lap closes to what the sampled-data
    hold explains (its second-order share and the held gyroscopic work, to within 5 % of the
    hold's band and 0.1 mJ), it shrinks with the period, and the lemniscate's air lap closes
    to 1e-3 J at 1 kHz; the tangent form's air lap on the lemniscate does not close (its
    drive in the corners' fans)."""
    rec = energy_of(_full_lap(shape, rate, "passive"))
    for name in ("air", "drawing"):
        p = rec.phase(name)
        assert abs(p.residual) <= 1e-5, (name, p.residual)
        explained = p.hold_error + p.work["gyroscopic"]
        assert abs(p.storage_residual - explained) <= 0.05 * p.hold_band + 1e-4, (name, p)
    assert abs(rec.run.work["gyroscopic"]) <= rec.run.workless_bound["gyroscopic"]
    if rate == 1000.0 and shape == "lemniscate":
        assert abs(rec.phase("air").storage_residual) <= 1e-3
    if shape == "lemniscate" and rate == 200.0:
        tangent = energy_of(_full_lap(shape, rate, "tangent")).phase("air")
        assert tangent.storage_residual > 100 * tangent.hold_band
