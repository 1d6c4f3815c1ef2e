"""The report's runs side by side (:mod:`armctl.report._parallel`): which scenarios share a
worker (the same compiled programs, most likely) and in what order they go out.  The
workers themselves run in ``armctl reproduce`` (the long doc test)."""

from armctl.report._parallel import cost, default_jobs, family


def test_scenarios_of_one_law_and_integrator_share_a_family():
    assert family("planar3-gyro-circle") == family("planar3-gyro-circle-kg300")
    assert family("planar2-gyro-kg-sweep") == family("planar2-gyro-rho-sweep")
    # the K = 12I run takes 1 ms steps: other programs than the 5 ms pose runs
    assert family("planar3-se2-gyro-x475-k12") != family("planar3-se2-tj-vs-gyro-x475")
    assert family("pera5-circle-sim") != family("pera5-thesis-circle-sim")  # other robots


def test_the_costliest_go_first_and_the_workers_fit_the_machine():
    # a sweep of five 30 s runs outweighs one 2 s run; a drawing outweighs both
    assert cost("planar2-joint-gyro") > cost("planar3-se2-gyro-x475-k12") > 0
    assert cost("pera3-draw-heart") > cost("planar2-joint-gyro")
    assert 1 <= default_jobs() <= 4
