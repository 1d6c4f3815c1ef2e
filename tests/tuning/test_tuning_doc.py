"""The tuner's target table in docs/tuning.md is what its generator renders from the recorded
runs (docs/img/tuning/target.json), and those runs meet the target: every method at
``--budget 64 --refine 4`` improves the scenario's own tracking cost by at least 15 %
within the torque and saturation constraints.  Running the searches again is a long test.
(The time target is measured and recorded, never asserted: speed is ``armctl bench``'s.)"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "docs" / "img" / "tuning" / "target.json"
#: A commanded torque may exceed its limit by this relative round-off (the search's own).
TORQUE_RTOL = 1e-9


def _generator():
    spec = importlib.util.spec_from_file_location(
        "make_tuning_doc", Path(__file__).with_name("make_tuning_doc.py")
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_target_table_is_rendered_from_the_recorded_runs():
    gen = _generator()
    data = json.loads(DATA.read_text())
    text = (ROOT / "docs" / "tuning.md").read_text()
    block = text.split(gen.BEGIN, 1)[1].split(gen.END, 1)[0].strip()
    assert block == gen.render(data).strip()
    assert list(data["runs"]) == list(gen.METHODS)


def test_the_recorded_runs_meet_the_target():
    gen = _generator()
    for method, r in json.loads(DATA.read_text())["runs"].items():
        assert r["status"] == "tuned" and r["best_feasible"], method
        assert r["improvement"] >= gen.IMPROVEMENT, (method, r["improvement"])
        assert r["best_cost"] <= (1 - gen.IMPROVEMENT) * r["baseline_cost"], method
        assert r["max_u_over_limit"] <= 1 + TORQUE_RTOL and r["saturated_over_bound"] <= 1


@pytest.mark.long  # three searches of 64 runs of 20 s and 4 differentiated runs: minutes
@pytest.mark.parametrize("method", ["sobol", "random", "es"])
def test_each_method_meets_the_target_again(method):
    from armctl.tuning import tune

    gen = _generator()
    result = tune(gen.SCENARIO, budget=64, refine=4, method=method, seed=0)
    rec = result.record
    assert rec["status"] == "tuned"
    assert rec["best"]["cost"] <= (1 - gen.IMPROVEMENT) * rec["baseline"]["cost"]
    # within the constraints: the winner as written, re-run
    assert np.all(np.asarray(rec["winner_run"]["max_abs_u"]) <= rec["torque_limits"])
    bound = np.asarray(rec["saturation_bound"])
    assert np.all(np.asarray(rec["tuned_gains"][rec["saturated_gain"]]) <= bound)
    # the same numbers as recorded (the search is deterministic for a seed)
    recorded = json.loads(DATA.read_text())["runs"][method]
    assert rec["best"]["cost"] == pytest.approx(recorded["best_cost"], rel=REPRODUCE_RTOL)


#: The recorded best cost, reproduced: the same program on the same instruction set gives
#: the same bits; XLA on another CPU may differ in the last digits of each run.
REPRODUCE_RTOL = 1e-9
