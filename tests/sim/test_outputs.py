"""What ``simulate`` keeps from the run and what a Trajectory derives on first read.

A single run saves t, q, p, x_c and evaluates u and qd at the saved states; P, the
reference, the end-effector pose, H, the Lyapunov function and the work checks are computed
from the saved states only when read.  A batched run unrolls the Runge-Kutta stages and
takes u and qd from each step's first stage.  All of it must equal evaluating everything at
the saved states (the eager ``_simulate_core``), and a batched run must equal single runs.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.control import JointPD
from armctl.references import Sinusoid
from armctl.robots import get_robot
from armctl.sim import Plant, Trajectory, simulate, simulate_batch, stack
from armctl.sim._simulate import SimConfig, _simulate_core
from armctl.sim._simulate import closed_loop_control as _control
from armctl.sim._trajectory import ARRAYS, DERIVED

#: the same quantity computed along two paths (first stage vs re-evaluation, a Python-level
#: sum vs diffrax's): round-off of float64 arithmetic on O(1-10) values
TOL_ROUNDOFF = 1e-11

T1, DT = 0.5, 0.005


@pytest.fixture(scope="module")
def setup():
    robot = get_robot("planar2")
    ctrl = JointPD(robot, Kp=[20.0, 10.0], Kd=[2.0, 1.0], gravity_compensation=True)
    ref = Sinusoid(offset=[0.2, -0.1], amplitude=[0.3, 0.2], omega=[2.0, 3.0], phase=[0.0, 0.0])
    return Plant(robot), ctrl, ref, jnp.array([0.1, 0.0])


@pytest.fixture(scope="module")
def run(setup):
    plant, ctrl, ref, q0 = setup
    return simulate(plant, ctrl, ref, q0, t1=T1, dt=DT, solver="rk4")


def _assert_close(a, b, name):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, name
    np.testing.assert_allclose(a, b, rtol=0, atol=TOL_ROUNDOFF, err_msg=name)


def test_lazy_fields_equal_eager_evaluation(setup, run):
    plant, ctrl, ref, q0 = setup
    cfg = SimConfig(t1=T1, dt=DT, solver="rk4")
    eager = _simulate_core(plant, ctrl, ref, q0, jnp.zeros(2), jnp.zeros(0), cfg)
    arrays = run.arrays()
    assert tuple(arrays) == ARRAYS  # trajectory.npz keeps its keys and order
    for name in ARRAYS:
        if name != "diverged_at":
            _assert_close(arrays[name], eager[name], name)


def test_u_and_qd_are_the_controller_and_plant_at_the_saved_states(setup, run):
    plant, ctrl, ref, _ = setup
    u = jax.vmap(lambda t, q, p, x: _control(plant, ctrl, ref, t, q, p, x)[0])(
        run.t, run.q, run.p, run.x_c
    )
    _assert_close(run.u, u, "u")
    _assert_close(run.qd, jax.vmap(plant.velocity)(run.q, run.p), "qd")
    assert not np.allclose(np.asarray(run.u), 0.0)  # the comparison is not vacuous


def test_slicing_before_the_first_read_derives_from_the_slice(setup):
    plant, ctrl, ref, q0 = setup
    fresh = simulate(plant, ctrl, ref, q0, t1=T1, dt=DT, solver="rk4")
    part = fresh.slice(30)
    assert part.energy.shape == (30,) and part.ee_rotation.shape == (30, 3, 3)
    for name in DERIVED:
        _assert_close(getattr(part, name), np.asarray(getattr(fresh, name))[:30], name)


def test_trajectory_without_derived_fields_or_a_derive_function_is_refused(run):
    kept = {k: getattr(run, k) for k in ("t", "q", "qd", "p", "u", "u_applied", "x_c", "power")}
    with pytest.raises(TypeError, match="missing P"):
        Trajectory(**kept, diverged_at=jnp.asarray(np.nan))
    again = Trajectory(**run.arrays())  # as `armctl` reads a trajectory.npz back
    _assert_close(again.energy, run.energy, "energy")


@pytest.mark.long  # one more compilation (~30 s at load 8); pytest --long
def test_euler_keeps_the_same_outputs(setup):
    """Euler has no stages to keep: u and qd are evaluated at the saved states instead."""
    plant, ctrl, ref, q0 = setup
    tr = simulate(plant, ctrl, ref, q0, t1=0.05, dt=DT, solver="euler")
    u = jax.vmap(lambda t, q, p, x: _control(plant, ctrl, ref, t, q, p, x)[0])(
        tr.t, tr.q, tr.p, tr.x_c
    )
    _assert_close(tr.u, u, "u")


@pytest.mark.long  # two more compilations (~60 s at load 8); the sampled-mode batch test in
# test_simulate.py covers the unrolled stages by default
def test_continuous_batch_matches_single_runs(setup, run):
    plant, ctrl, ref, q0 = setup
    other = JointPD(plant.robot, Kp=[5.0, 30.0], Kd=[1.0, 3.0], gravity_compensation=True)
    batch = simulate_batch(plant, stack([ctrl, other]), ref, q0, t1=T1, dt=DT, solver="rk4")
    single_other = simulate(plant, other, ref, q0, t1=T1, dt=DT, solver="rk4")
    for i, single in enumerate((run, single_other)):
        for name in ("q", "p", "u", "energy", "ee"):
            _assert_close(np.asarray(getattr(batch, name))[i], getattr(single, name), name)


_SHARDED = """
import jax
jax.config.update("jax_num_cpu_devices", 2)
import jax.numpy as jnp, numpy as np
import armctl.sim._batch as B
from armctl.control import JointPD
from armctl.references import Sinusoid
from armctl.robots import get_robot
from armctl.sim import Plant, simulate_batch, stack
assert len(jax.devices()) == 2
robot = get_robot("planar2")
ctrls = stack([JointPD(robot, Kp=[5.0 + i, 10.0], Kd=[1.0, 1.0 + i]) for i in range(5)])
ref = Sinusoid(offset=[0.2, -0.1], amplitude=[0.3, 0.2], omega=[2.0, 3.0])
kw = dict(t1=0.2, dt=0.005, solver="rk4")
sharded = simulate_batch(Plant(robot), ctrls, ref, jnp.array([0.1, 0.0]), **kw).arrays()
B._shard = lambda args, axes, size: (args, size)
plain = simulate_batch(Plant(robot), ctrls, ref, jnp.array([0.1, 0.0]), **kw).arrays()
diff = max(float(np.nanmax(np.abs(plain[k] - sharded[k]), initial=0.0)) for k in plain)
print("SHAPE", plain["q"].shape, "MAXDIFF", repr(diff))
"""


@pytest.mark.long  # a fresh process with two CPU devices and two compilations (~60 s)
def test_batch_split_over_two_devices_equals_one_device():
    """The armctl process splits a batch over the cores; padding 5 members to 6 and
    sharding must change no member's result beyond round-off (the members are independent;
    XLA may vectorise 3 members differently from 5)."""
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", _SHARDED], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr[-2000:]
    shape, diff = out.stdout.split("SHAPE", 1)[1].split("MAXDIFF")
    assert shape.strip() == "(5, 41, 2)", out.stdout
    assert float(diff) < TOL_ROUNDOFF, out.stdout
