"""Every shipped scenario, run as shipped, gives the metrics of its baseline (``--long``).

The shortened runs are checked in the default suite, by the every-scenario test of
``tests/scenario/test_run_layer.py``; the rule of a match is in :mod:`.metrics_baseline`.
"""

import pytest

import armctl
from armctl.scenario import scenario_names
from regression.metrics_baseline import BASELINES, differences


def test_every_shipped_scenario_has_a_baseline():
    assert sorted(p.stem for p in BASELINES.glob("*.json")) == sorted(scenario_names())


@pytest.mark.long
@pytest.mark.parametrize("name", scenario_names())
def test_a_shipped_scenario_run_in_full_keeps_its_metrics(name):
    r = armctl.run(name)
    assert not differences(name, "full", r), differences(name, "full", r)
