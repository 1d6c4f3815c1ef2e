"""000 section 5.3.8 (Figures 5.34-5.36) on the thesis's printed Appendix G model:
``pera5-thesis-circle-sim``, its claims file, and the contrast with ``pera5-circle-sim``.

The default tests load and build the scenario and check, on a 0.2 s run, that every claim of
``src/armctl/report/claims/000-5.3.8-pera5.toml`` names a metric the run's record holds.  The
full 20 s runs and the claims' verdicts are a ``long`` test (``pytest --long``).
"""

import math
import tomllib
from importlib import resources

import numpy as np
import pytest

import armctl
from armctl.robots import PrintedPera5
from armctl.scenario import build, load_scenario, scenario_names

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
OPS = {"approx", "<=", ">=", "<", ">", "argmax", "none"}
#: as tests/scenario/test_run_layer.py shortens a simulation (the same compiled programs)
SHORT = ["simulation.duration=0.2", 'simulation.solver="rk4"']


def claims() -> dict:
    path = resources.files("armctl") / "report" / "claims" / CLAIMS
    return tomllib.loads(path.read_text())


def metric(record: dict, path: str):
    """The value at a dotted path of a record (an integer part indexes a list)."""
    value = record
    for part in path.split("."):
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


def verdict(claim: dict, record: dict) -> str:
    """The report's verdict: agrees / differs (known cause) / differs (unexplained) / shown."""
    got, check = metric(record, claim["metric"]), claim["check"]
    op = check["op"]
    if op == "none":
        return "shown"
    if op == "argmax":
        ok = int(np.nanargmax(np.asarray(got, dtype=float))) == check["value"]
    elif op == "approx":
        ok = math.isclose(
            got, check["value"], rel_tol=check.get("rtol", 0), abs_tol=check.get("atol", 0)
        )
    else:
        ok = {"<=": got <= check["value"], ">=": got >= check["value"], "<": got < check["value"], ">": got > check["value"]}[op]  # fmt: skip
    if ok:
        return "agrees"
    return "differs (known cause)" if claim["explanation"] else "differs (unexplained)"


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


def test_claims_file_is_well_formed():
    c = claims()
    assert c["thesis"] == "000" and set(c["scenarios"]) <= set(scenario_names())
    ids = [k["id"] for k in c["claim"]]
    assert len(ids) == len(set(ids))
    for k in c["claim"]:
        assert set(k) == CLAIM_KEYS, k["id"]
        assert k["scenario"] in c["scenarios"] and k["check"]["op"] in OPS, k["id"]
    assert all(f.split("/")[0] in c["scenarios"] for f in c["figures"])


def test_short_run_record_holds_every_claimed_metric():
    r = armctl.run("pera5-thesis-circle-sim", overrides=SHORT)
    assert r.metrics["robot"] == "pera5-thesis" and r.metrics["status"] == "completed"
    for k in claims()["claim"]:
        metric(r.metrics, k["metric"])  # a missing key or index raises (0.2 s: unsettled, null)
    assert len(r.metrics["excursion"]) == len(r.metrics["overshoot_time"]) == 5


#: measured by armctl (20 s, dopri8, 5 ms); integration is deterministic to ~1e-10
TOL_PIN = 2e-3


@pytest.mark.long
def test_section_5_3_8_on_both_models():
    records = {n: armctl.run(n).metrics for n in claims()["scenarios"]}
    got = {k["id"]: verdict(k, records[k["scenario"]]) for k in claims()["claim"]}
    contrast = "000-5.3.8-derived-q3-overshoot-largest"
    assert got.pop(contrast) == "differs (known cause)"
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
