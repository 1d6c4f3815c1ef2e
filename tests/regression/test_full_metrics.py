"""Every shipped scenario, run as shipped, gives the metrics of its baseline (``--long``).

The shortened runs are checked in the default suite, by the every-scenario test of
``tests/scenario/test_run_layer.py``; the rule of a match is in :mod:`.metrics_baseline`.
"""

import pytest

import armctl
from armctl.scenario import scenario_names
from regression.metrics_baseline import (
    BASELINES,
    LEMNISCATE_RTOL,
    ROUNDOFF_ATOL,
    _differences,
    differences,
    record_of,
)


def test_every_shipped_scenario_has_a_baseline():
    assert sorted(p.stem for p in BASELINES.glob("*.json")) == sorted(scenario_names())


@pytest.mark.long
@pytest.mark.parametrize("name", scenario_names())
def test_a_shipped_scenario_run_in_full_keeps_its_metrics(name):
    r = armctl.run(name)
    assert not differences(name, "full", r), differences(name, "full", r)


@pytest.mark.long
def test_the_full_lemniscate_amplifies_one_ulp_by_less_than_its_tolerance():
    """The cause of :data:`LEMNISCATE_RTOL`: one ulp more viscous friction on joint 3 moves
    the full drawing's metrics beyond round-off (1e-9) and within the tolerance."""
    name = "pera3-draw-lemniscate"
    a = record_of(armctl.run(name))
    b = record_of(armctl.run(name, overrides=["plant.viscous=[10, 1, 1.0000000000000002]"]))
    beyond: list[str] = []
    _differences(a, b, name, 1e-9, ROUNDOFF_ATOL, beyond)
    within: list[str] = []
    _differences(a, b, name, LEMNISCATE_RTOL, ROUNDOFF_ATOL, within)
    assert beyond and not within
