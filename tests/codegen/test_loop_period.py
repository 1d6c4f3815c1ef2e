"""The Python real-time loop on the compiled period equals the loop on the JAX period.

``run_loop`` builds its period with ``SafetyLayer.compile_running``; here that is replaced
by :class:`armctl.codegen.CompiledPeriod` (the hook the loop needs, see docs/realtime.md)
and the experiment (its first 6 s: 1,200 periods against the simulated PERA, across the
phase switch at 5 s) is run twice.
"""

import numpy as np
from _codegen_helpers import RUN_RTOL, rel_err

from armctl import codegen
from armctl.hardware import SafetyLayer
from armctl.scenario._run._hardware import run_experiment


def test_loop_on_compiled_period(compiled, monkeypatch):
    from armctl.scenario import build, load_scenario

    lib = compiled("pera3-circle-exp")[0]  # the duration is no part of the compiled code
    scn = load_scenario("pera3-circle-exp", ["simulation.duration=6"])
    setup = build(scn)
    jax_run, _ = run_experiment(scn, setup)
    factory = codegen.compiled_running(lib)
    monkeypatch.setattr(
        SafetyLayer, "compile_running", lambda self, controller, reference: factory(self)
    )
    c_run, _ = run_experiment(scn, setup)
    assert c_run.t.size == jax_run.t.size == 1200
    assert rel_err(c_run.u, jax_run.u) <= RUN_RTOL
    assert rel_err(c_run.x_c, jax_run.x_c) <= RUN_RTOL
    assert rel_err(c_run.counts, jax_run.counts) <= RUN_RTOL
    assert np.array_equal(c_run.q, jax_run.q)  # the same encoder counts every period
    assert [f.kind for f in c_run.faults] == [f.kind for f in jax_run.faults]
    assert c_run.mode == jax_run.mode == "run"
