"""The generated C as an object and by the scenario's name for it: ``simulate(...,
backend=C_BACKEND)``, the real-time loop's ``[hardware] period = "c"`` and ``armctl codegen``."""

import json

import numpy as np
import pytest

from armctl.cli.main import main
from armctl.codegen import C_BACKEND, compiler
from armctl.errors import InputError
from armctl.scenario import build, load_scenario
from armctl.sim import simulate

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")

#: a fixed-step run in C and in JAX: the same arithmetic, up to round-off (rad)
RUN_ATOL = 1e-10


def test_simulate_with_the_c_backend_equals_jax():
    s = build(
        load_scenario("pera3-circle-sim", ["simulation.duration=1", 'simulation.solver="rk4"'])
    )
    a = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim)
    b = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim, backend=C_BACKEND)
    assert np.max(np.abs(np.asarray(a.q) - np.asarray(b.q))) < RUN_ATOL
    assert np.max(np.abs(np.asarray(a.u) - np.asarray(b.u))) < RUN_ATOL * 1e3  # N m
    with pytest.raises(
        InputError, match="backend must be 'jax' or an armctl.sim.AbstractRunBackend"
    ):
        simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim, backend="fortran")
    # a backend is an object, not a name looked up at run time
    with pytest.raises(InputError, match="pass backend=armctl.codegen.C_BACKEND"):
        simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim, backend="c")


def test_the_loop_on_the_c_period_equals_the_jax_period(tmp_path):
    runs = {}
    for period in ("jax", "c"):
        out = tmp_path / period
        code = main(["run", "pera3-spr", "--out", str(out), "-q", "--no-plots",
                     "--set", "simulation.duration=1", "--set", f'hardware.period="{period}"'])  # fmt: skip
        assert code == 0
        runs[period] = np.load(out / "trajectory.npz")
        assert (
            json.loads((out / "metrics.json").read_text())["scenario"]["hardware"]["period"]
            == period
        )
    assert np.array_equal(runs["c"]["q"], runs["jax"]["q"])  # the same encoder counts
    np.testing.assert_allclose(runs["c"]["counts"], runs["jax"]["counts"], rtol=0, atol=1e-6)


def test_armctl_codegen_writes_the_c_and_the_header(tmp_path, capsys):
    assert main(["codegen", "pera3-circle-sim", "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["armctl_pera3_circle_sim.c", "armctl_pera3_circle_sim.h"]
    assert "wrote" in capsys.readouterr().out
