"""Whole fixed-step runs in generated C equal ``simulate``'s JAX runs to ``RUN_RTOL``.

Sampled-data (the law at 200 Hz, u held over 4 RK4 steps, x_c by forward Euler) and
continuous (the law at every RK4 stage), over the scenario's whole duration, and across a
phase switch (x_c reset to 0 at t = 5 s).
"""

import numpy as np
import pytest
from _codegen_helpers import RUN_RTOL, rel_err

from armctl.sim import simulate


def _check(c, traj):
    assert rel_err(c["q"], traj.q) <= RUN_RTOL
    assert rel_err(c["p"], traj.p) <= RUN_RTOL
    assert rel_err(c["u"], traj.u) <= RUN_RTOL
    if c["x_c"].size:
        assert rel_err(c["x_c"], traj.x_c) <= RUN_RTOL


def test_fixed_step_states_are_simulates(compiled):
    """codegen.fixed_step_states: every field simulate() computes, for backend="c"."""
    from armctl import codegen

    lib, _, setup = compiled("pera3-circle-sampled")
    kw = dict(t1=2.0, mode="sampled", rate=200.0, substeps=4, solver="rk4", save_every=4)
    states = codegen.fixed_step_states(
        setup.plant, setup.controller, setup.reference, setup.q0, setup.qd0, lib=lib, **kw
    )
    traj = simulate(setup.plant, setup.controller, setup.reference, setup.q0, setup.qd0, **kw)
    for k in ("t", "q", "qd", "p", "u", "u_applied", "x_c", "power"):
        assert rel_err(states[k], getattr(traj, k)) <= RUN_RTOL, k


def _sampled(lib, setup, t1, rate=200.0, substeps=4):
    traj = simulate(
        setup.plant,
        setup.controller,
        setup.reference,
        setup.q0,
        setup.qd0,
        t1=t1,
        mode="sampled",
        rate=rate,
        substeps=substeps,
        solver="rk4",
    )
    periods = int(round(t1 * rate))
    return lib.simulate_sampled(rate, substeps, periods, setup.q0, setup.qd0), traj


def _continuous(lib, setup, t1, dt=0.005):
    traj = simulate(
        setup.plant,
        setup.controller,
        setup.reference,
        setup.q0,
        setup.qd0,
        t1=t1,
        dt=dt,
        mode="continuous",
        solver="rk4",
    )
    return lib.simulate_continuous(dt, int(round(t1 / dt)), setup.q0, setup.qd0), traj


def test_sampled_run(compiled):
    """pera3-circle-sampled, its 20 s: 4000 periods, 16000 RK4 steps."""
    lib, _, setup = compiled("pera3-circle-sampled")
    c, traj = _sampled(lib, setup, float(setup.sim["t1"]))
    assert c["q"].shape == traj.q.shape == (4001, 3)
    _check(c, traj)


def test_continuous_run(compiled):
    """The PERA-3 circle (W1: 20 s, 4000 RK4 steps of 5 ms, the law at every stage)."""
    lib, _, setup = compiled("pera3-circle-sim")
    c, traj = _continuous(lib, setup, float(setup.sim["t1"]))
    assert c["q"].shape == traj.q.shape == (4001, 3)
    _check(c, traj)
    # the run tracks: a wrong sign anywhere would not stay near the circle
    assert np.max(np.abs(c["q"][-800:] - np.asarray(traj.q_ref)[-800:])) < 0.05


@pytest.mark.parametrize("mode", ["sampled", "continuous"])
def test_runs_across_phase_switch(compiled, mode):
    """Phased law and reference (switch at 5 s), the experiment's plant with friction."""
    lib, _, setup = compiled("pera3-circle-exp-nonsat")
    assert lib.gen.resets == (5.0,)
    run = _sampled if mode == "sampled" else _continuous
    c, traj = run(lib, setup, 6.0)
    k = 1000 if mode == "sampled" else 1000  # the sample at t = 5 s
    assert np.all(c["x_c"][k] == 0.0) and np.any(c["x_c"][k - 1] != 0.0)
    _check(c, traj)


def test_batch_on_threads(compiled):
    """Members with their own gains on a thread pool: each equals its own JAX run."""
    import equinox as eqx

    from armctl import codegen

    lib, _, setup = compiled("pera3-circle-sampled")
    ctrl = setup.controller
    members = [
        eqx.tree_at(lambda c: (c.alpha, c.beta), ctrl, (ctrl.alpha * s, ctrl.beta * s))
        for s in (1.0, 0.8, 0.6)
    ]
    gains = np.stack([codegen.gains_of(c) for c in members])
    q0s = np.stack([setup.q0, setup.q0 + 0.05, setup.q0 - 0.05])
    kw = dict(t1=1.0, mode="sampled", rate=200.0, substeps=4)
    batch = codegen.fixed_step_batch(lib, gains, q0s, threads=2, **kw)
    assert batch["q"].shape == (3, 201, 3)
    for i in (1, 2):
        traj = simulate(setup.plant, members[i], setup.reference, q0s[i], solver="rk4", **kw)
        assert rel_err(batch["q"][i], traj.q) <= RUN_RTOL
        assert rel_err(batch["u"][i], traj.u) <= RUN_RTOL
    assert rel_err(batch["q"][1], batch["q"][0]) > 1e-6  # the gains did reach the C runs


#: the other controller types and robots over their whole duration (RK4 at their dt), but
#: two runs that pass a stretch where the closed loop amplifies any difference (two JAX
#: evaluation orders would part there as well) are compared before it:
#: planar3-se2-line (RK4 at its 5 ms is unstable, it ships with dopri8: 1 ms) up to 3.5 s --
#: a 2e-14 difference (relative to max |p|) at 3.5 s grows to 1.4e-10 by 4.5 s and 2.5e-10
#: near 5 s, then decays to 2e-14 by 30 s; wam7-gyro-pose up to 1 s -- 1e-13 at 1.0 s grows to 1e-10 by 1.085 s and 5e-5 by
#: 2 s, then decays to 1e-6 by 10 s.
LONG_RUNS = [
    ("pera5-circle-sim", None, None),
    ("pera3-circle-nonsat-sim", None, None),
    ("pera3-circle-pdpbc-sim", None, None),
    ("pera3-circle-variable-gains", None, None),
    ("planar2-joint-gyro", None, None),
    ("planar2-gyro-kg-sweep", None, None),
    ("planar3-se2-line", 0.001, 3.5),
    ("wam4-gyro-line", None, None),
    ("wam7-gyro-pose", None, 1.0),
]


@pytest.mark.long
@pytest.mark.parametrize("name, dt, t1", LONG_RUNS, ids=[r[0] for r in LONG_RUNS])
def test_continuous_runs_of_every_law(compiled, name, dt, t1):
    lib, _, setup = compiled(name)
    dt = float(setup.sim["dt"]) if dt is None else dt
    t1 = float(setup.sim["t1"]) if t1 is None else t1
    c, traj = _continuous(lib, setup, t1, dt=dt)
    _check(c, traj)
