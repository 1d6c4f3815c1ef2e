"""000 section 5.3.8 (Figures 5.34-5.36) on the thesis's printed Appendix G model:
``pera5-thesis-circle-sim``, its claims file, and the contrast with ``pera5-circle-sim``.

The default tests load and build the scenario and check that every claim of
``src/armctl/report/claims/000-5.3.8-pera5.toml`` names a metric a simulation's record holds
(a 0.2 s run of the scenario is in tests/scenario/test_run_layer.py).  The full 20 s runs and
the claims' verdicts are a ``long`` test (``pytest --long``).
"""

import tomllib
from importlib import resources

import jax.numpy as jnp
import numpy as np
import pytest

import armctl
from armctl.analysis import summary
from armctl.report import claims_dir, judge, read_topic
from armctl.robots import PrintedPera5, get_robot
from armctl.scenario import build, load_scenario, scenario_names
from armctl.sim import Trajectory

CLAIMS = "000-5.3.8-pera5.toml"
CLAIM_KEYS = {
    "id",
    "where",
    "statement",
    "thesis_value",
    "scenario",
    "metric",
    "unit",
    "check",
    "explanation",
}
#: the keys a claim may add: the computation that backs its cause
OPTIONAL_KEYS = {"cause"}
OPS = {"approx", "<=", ">=", "<", ">", "argmax", "none"}


def claims() -> dict:
    path = resources.files("armctl") / "report" / "claims" / CLAIMS
    return tomllib.loads(path.read_text())


def metric(record: dict, path: str):
    """The value at a dotted path of a record (an integer part indexes a list)."""
    value = record
    for part in path.split("."):
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


def verdicts(records: dict[str, dict]) -> dict[str, str]:
    """The report's verdict of each claim of the topic on the records by scenario."""
    topic = read_topic(claims_dir() / CLAIMS)
    return {c.id: judge(c, records[c.scenario], records=records).verdict for c in topic.claims}


def test_scenario_is_the_derived_run_on_the_printed_model():
    thesis, derived = load_scenario("pera5-thesis-circle-sim"), load_scenario("pera5-circle-sim")
    assert thesis.data["robot"]["name"] == "pera5-thesis"
    assert derived.data["robot"]["name"] == "pera5"
    same = ("controller", "reference", "initial", "simulation", "plant")
    assert {k: thesis.data[k] for k in same} == {k: derived.data[k] for k in same}
    assert "Appendix G" in thesis.data["description"]
    assert "derived" in derived.data["description"]
    setup = build(thesis)
    assert isinstance(setup.plant.robot, PrintedPera5)
    np.testing.assert_array_equal(setup.controller.alpha, [11.0, 2.0, 6.0, 0.85, 0.85])  # (5.44)


def test_mass_scale_scales_the_printed_model():
    scaled = build(load_scenario("pera5-thesis-circle-sim", ["robot.mass_scale=1.2"]))
    robot, base = scaled.plant.robot, get_robot("pera5-thesis")
    q = jnp.array([0.1, 0.4, 1.3, 0.3, -0.2])
    np.testing.assert_allclose(robot.mass_matrix(q), 1.2 * base.mass_matrix(q), rtol=1e-14)
    assert float(robot.potential_energy(q)) == pytest.approx(1.2 * float(base.potential_energy(q)))


def test_claims_file_is_well_formed():
    c = claims()
    assert c["thesis"] == "000" and set(c["scenarios"]) <= set(scenario_names())
    ids = [k["id"] for k in c["claim"]]
    assert len(ids) == len(set(ids))
    for k in c["claim"]:
        assert CLAIM_KEYS <= set(k) <= CLAIM_KEYS | OPTIONAL_KEYS, k["id"]
        assert k["scenario"] in c["scenarios"] and k["check"]["op"] in OPS, k["id"]
    assert all(f.split("/")[0] in c["scenarios"] for f in c["figures"])


def five_joint_trajectory() -> Trajectory:
    """A made-up 5-joint run (joints 3 and 4 start off their references and overshoot)."""
    t = np.linspace(0.0, 2.0, 41)
    k = t.size
    e = np.zeros((k, 5))
    e[:, 2] = -np.cos(6 * t) * np.exp(-4 * t)
    e[:, 3] = np.cos(9 * t) * np.exp(-5 * t)
    z, a = jnp.zeros((k, 5)), jnp.asarray
    return Trajectory(
        t=a(t), q=a(e), qd=z, p=z, P=z, u=z, u_applied=z, x_c=jnp.zeros((k, 0)), q_ref=z,
        qd_ref=z, qdd_ref=z, ee=jnp.zeros((k, 3)), ee_rotation=jnp.zeros((k, 3, 3)),
        energy=jnp.zeros(k), lyapunov=a(np.exp(-t)), power=jnp.zeros(k),
        work_checks=jnp.zeros((k, 0)), diverged_at=a(np.nan),
    )  # fmt: skip


def test_every_claimed_metric_is_in_the_run_record():
    """A simulation's record holds :func:`armctl.analysis.summary` (``run_record``); every
    claim's path resolves in it, to a number for the judged ones.  (The shipped scenario's
    own short run is in tests/scenario/test_run_layer.py; the full runs in the long test.)"""
    record = summary(five_joint_trajectory())
    for k in claims()["claim"]:
        value = metric(record, k["metric"])  # a missing key or index raises
        if k["check"]["op"] != "none":
            assert np.all(np.isfinite(np.asarray(value, dtype=float))), k["id"]
    got = verdicts({n: record for n in claims()["scenarios"]})
    assert "error" not in got.values() and "not run" not in got.values(), got
    assert len(record["excursion"]) == len(record["overshoot_time"]) == 5


#: measured by armctl (20 s, dopri8, 5 ms); integration is deterministic to ~1e-10
TOL_PIN = 2e-3


@pytest.mark.long
def test_section_5_3_8_on_both_models():
    records = {n: armctl.run(n).metrics for n in claims()["scenarios"]}
    got = verdicts(records)
    contrast = "000-5.3.8-derived-q3-overshoot-largest"
    assert got.pop(contrast) == "differs (known cause)"  # backed by the printed model's run
    assert set(got.values()) <= {"agrees", "shown"}, got
    thesis, derived = records["pera5-thesis-circle-sim"], records["pera5-circle-sim"]
    # the printed model: settles at 0.855 s; q3 strays furthest, 0.279 rad at 0.155 s
    assert thesis["settle_time"] == pytest.approx(0.855, abs=TOL_PIN)
    np.testing.assert_allclose(
        thesis["excursion"], [0.0998, 0.0564, 0.2792, 0.1254, 0.0041], atol=TOL_PIN
    )
    assert thesis["overshoot_time"][2] == pytest.approx(0.155, abs=TOL_PIN)
    # the derived model: the wrist pitch q4 swings 1.049 rad past its reference at 0.115 s
    assert derived["settle_time"] == pytest.approx(0.54, abs=TOL_PIN)
    assert int(np.argmax(derived["excursion"])) == 3
    assert derived["overshoot"][3] == pytest.approx(1.049, abs=TOL_PIN)
