"""The workloads W1-W7 of ``armctl bench``, their budgets and speed targets.

armctl runs each workload through its public API (``armctl.scenario``, ``armctl.sim``,
``armctl.control``, ``armctl.robots``); the peers are the code of the other modules of
:mod:`armctl.bench.workloads`, each given the same model and gains as numbers.  Every random draw is seeded
(:data:`SEED`).  docs/performance.md describes every workload and the choices made here.
"""

import atexit
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from armctl.bench import Budget, Entry, Measured, Prepared, Skip, Workload

SEED = 8
#: the WAM URDF of the shared folder beside a source checkout (``src/armctl/bench/workloads``
#: -> ``../shared``); an installed armctl has none, and W5 gives MuJoCo armctl's own export
SHARED_WAM_URDF = (
    Path(__file__).resolve().parents[5] / "shared" / "robots" / "wam" / "wam7dof_dh.urdf"
)

#: agreement tolerances (rad unless noted); docs/performance.md says where they come from
TOL_SAME_METHOD = 1e-4  # the same fixed-step method in (q, qd) instead of armctl's (q, p)
TOL_SAME_METHOD_BATCH = 1e-3  # the same, over gain sets whose RK4 error is larger than W1's
TOL_ACCURATE = 5e-4  # solve_ivp (tight tolerances) against armctl's dopri8 5 ms run
TOL_WAM = 1e-3  # W5: 10 s of the 7-DoF closed loop, different integrators
TOL_KERNEL = 1e-8  # W6/W3: relative to the largest entry
TOL_GENERATED = 1e-9  # armctl's generated C against its JAX run (the same arithmetic)

# -- budgets ----------------------------------------------------------------------------------

#: W4's targets: (entry, what, seconds at most)
W4_TARGETS = (
    ("help", "armctl --help", 0.5),
    ("version", "armctl --version", 0.5),
    ("list", "armctl list", 0.5),
    ("armctl", "pera3-circle-sim warm, figures", 3.0),
    ("pera3_no_plots_warm", "pera3-circle-sim warm, --no-plots", 1.5),
    ("armctl_cold", "pera3-circle-sim cold, figures", 8.0),
    ("pera5_warm", "pera5-circle-sim warm", 4.0),
    ("pera5_cold", "pera5-circle-sim cold", 15.0),
    ("urdf7_warm", "7-DoF URDF saturated PBC warm", 4.0),
    ("urdf7_cold", "7-DoF URDF saturated PBC cold", 20.0),
    ("second_run", "a second armctl.run in one process", 0.3),
)
QUICK_LIMIT_S = 200.0  # no workload starts later (from the start of the suite)
RUN_ORDER = ("W1", "W2", "W3", "W6", "W7", "W8", "W4", "W5")


def budget(quick: bool) -> Budget:
    if quick:
        return Budget(
            seconds=2.0,
            min_repeats=3,
            max_repeats=15,
            min_repeats_slow=1,
            deadline=time.monotonic() + QUICK_LIMIT_S,
        )
    return Budget(seconds=15.0, min_repeats=5, max_repeats=50, min_repeats_slow=3)


# -- helpers ----------------------------------------------------------------------------------


def _max_dev(ref_name: str, relative: bool = False):
    """check(output, outputs): max |output - outputs[ref_name]| over common samples."""

    def check(out, outs):
        if ref_name not in outs:
            raise Skip(f"no {ref_name} run to compare with")
        a, b = np.asarray(out, dtype=float), np.asarray(outs[ref_name], dtype=float)
        if a.shape != b.shape and a.ndim == b.ndim and a.shape[1:] == b.shape[1:]:
            k = min(len(a), len(b))  # a trajectory one sample shorter or longer
            a, b = a[:k], b[:k]
        if a.shape != b.shape:
            raise ValueError(f"shapes differ: {a.shape} against {b.shape}")
        dev = float(np.max(np.abs(a - b))) if a.size else 0.0
        if relative:
            scale = float(np.max(np.abs(b))) if b.size else 0.0
            dev = dev / scale if scale > 1e-12 else dev
        return dev if np.isfinite(dev) else float("nan")

    return check


def _pera3_setup(solver: str = "rk4"):
    from armctl.scenario import build, load_scenario

    return build(load_scenario("pera3-circle-sim", [f"simulation.solver='{solver}'"]))


def _params(setup, alpha=None, beta=None, Kc=None, Rc=None):
    """The peers' numbers: the printed model's coefficients and the law's gains."""
    from .pera3_numpy import Pera3Params

    c, r, ref = setup.controller, setup.controller.robot, setup.reference
    names = ("m11", "m11s", "m13", "m22", "m33", "v1", "v2")
    return Pera3Params(
        *(float(getattr(r, k)) for k in names),
        alpha=np.asarray(c.alpha) if alpha is None else alpha,
        beta=np.asarray(c.beta) if beta is None else beta,
        Kc=np.diag(np.asarray(c.Kc)) if Kc is None else Kc,
        Rc=np.diag(np.asarray(c.Rc)) if Rc is None else Rc,
        radius=float(ref.radius),
        period=float(ref.period),
        length=float(ref.length),
    )


# -- W1 and the horizon curve of W7 ----------------------------------------------------------


def _armctl_pera3(solver: str = "rk4", horizon: float = 1.0):
    def prepare():
        from armctl.sim import simulate

        s = _pera3_setup(solver)
        sim = {**s.sim, "t1": s.sim["t1"] * horizon}

        def run():
            tr = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **sim)
            return np.asarray(tr.q)

        return run

    return prepare


def _numpy_rk4(horizon: float = 1.0):
    def prepare():
        from .pera3_numpy import simulate_rk4

        s = _pera3_setup("rk4")
        p, q0, t1, dt = _params(s), s.q0, s.sim["t1"] * horizon, s.sim["dt"]
        return lambda: simulate_rk4(p, q0, t1, dt)[1][:, :3]

    return prepare


def _solve_ivp():
    def prepare():
        from .pera3_numpy import simulate_solve_ivp

        s = _pera3_setup("rk4")
        p, q0, t1, dt = _params(s), s.q0, s.sim["t1"], s.sim["dt"]
        return lambda: simulate_solve_ivp(p, q0, t1, dt)[1][:, :3]

    return prepare


def _armctl_c_pera3():
    def prepare():
        from armctl import codegen

        s = _pera3_setup("rk4")
        lib = codegen.load("pera3-circle-sim")
        steps = int(round(s.sim["t1"] / s.sim["dt"]))
        return lambda: lib.simulate_continuous(s.sim["dt"], steps, s.q0, s.qd0)["q"]

    return prepare


def _c_reference():
    def prepare():
        from . import pera3_c

        s = _pera3_setup("rk4")
        lib, p = pera3_c.load(), pera3_c.params_array(_params(s))
        return lambda: pera3_c.simulate_rk4(lib, p, s.q0, s.sim["t1"], s.sim["dt"])

    return prepare


def w1() -> Workload:
    return Workload(
        "W1",
        "pera3-circle-sim, one run: saturated PBC on the printed PERA-3 model, 20 s, "
        "5 ms RK4 steps, control inside the integrator",
        [
            Entry("armctl", _armctl_pera3("rk4"), kind="armctl"),
            Entry(
                "armctl_dopri8",
                _armctl_pera3("dopri8"),
                kind="armctl-variant",
                note="the scenario as shipped: fixed-step dopri8 (Simulink ode8), 5 ms",
            ),
            Entry(
                "armctl_c",
                _armctl_c_pera3(),
                check=_max_dev("armctl"),
                tolerance=TOL_GENERATED,
                kind="armctl-variant",
                note="armctl.codegen: the same run as generated C (simulate_continuous), ctypes",
            ),
            Entry(
                "c_reference",
                _c_reference(),
                check=_max_dev("armctl"),
                tolerance=TOL_SAME_METHOD,
                first_call_counts=True,
                note="armctl/bench/workloads/pera3_c.c: the loop written by hand in C, cc -O2",
            ),
            Entry(
                "numpy_rk4",
                _numpy_rk4(),
                check=_max_dev("armctl"),
                tolerance=TOL_SAME_METHOD,
                first_call_counts=True,
                note="q(t) against armctl's RK4 run",
            ),
            Entry(
                "scipy_solve_ivp",
                _solve_ivp(),
                check=_max_dev("armctl_dopri8"),
                tolerance=TOL_ACCURATE,
                first_call_counts=True,
                note="DOP853, rtol 1e-8, atol 1e-10; q(t) against armctl's dopri8 run",
            ),
        ],
        note="RK4 at 5 ms differs from the accurate solution by about 1e-2 rad on this loop "
        "(beta = 40); solve_ivp is therefore checked against armctl's dopri8 run",
    )


def w7_horizons(quick: bool) -> list[Workload]:
    out = []
    for k in (1, 10) if quick else (1, 10, 100):
        entries = [
            Entry("armctl", _armctl_pera3("rk4", k), kind="armctl", repeats=1 if k == 100 else None)
        ]
        if k == 1 or not quick:
            entries.append(
                Entry(
                    "numpy_rk4",
                    _numpy_rk4(k),
                    check=_max_dev("armctl"),
                    tolerance=TOL_SAME_METHOD,
                    first_call_counts=True,
                    repeats=1 if k == 100 else None,
                )
            )
        out.append(
            Workload(
                "W7",
                f"W1's horizon x{k} ({20 * k} s, {4000 * k} RK4 steps)",
                entries,
                size=f"horizon_x{k}",
            )
        )
    return out


# -- W2 and the batch curve of W7 -------------------------------------------------------------


def _gain_sets(setup, B: int):
    """B seeded gain sets around (5.8)/(5.9): alpha below the saturation bound."""
    c = setup.controller
    rng = np.random.default_rng(SEED)
    alpha = np.asarray(c.alpha) * rng.uniform(0.6, 1.0, (B, 3))
    beta = np.asarray(c.beta) * rng.uniform(0.5, 1.0, (B, 3))  # stiffer loops need a finer step
    Kc = np.diag(np.asarray(c.Kc)) * rng.uniform(0.5, 1.5, (B, 3))
    Rc = np.diag(np.asarray(c.Rc)) * rng.uniform(0.5, 1.5, (B, 3))
    return alpha, beta, Kc, Rc


#: up to this batch the controllers are built one by one and stacked (``armctl.sim.stack``, as a
#: user sweeping gains does); above it, building and validating each would take minutes
#: (5-20 ms per controller here), so one validated controller is tiled and its gains set
STACK_LIMIT = 1024


def _batched_controllers(setup, B: int):
    import equinox as eqx
    import jax
    import jax.numpy as jnp

    from armctl.control import SaturatedPBC
    from armctl.sim import stack

    alpha, beta, Kc, Rc = _gain_sets(setup, B)
    c0 = setup.controller
    if B <= STACK_LIMIT:
        return stack(
            [
                SaturatedPBC(
                    c0.robot,
                    alpha=jnp.asarray(alpha[i]),
                    beta=jnp.asarray(beta[i]),
                    Kc=jnp.asarray(Kc[i]),
                    Rc=jnp.asarray(Rc[i]),
                )
                for i in range(B)
            ]
        )
    if not all(np.all(g > 0) for g in (alpha, beta, Kc, Rc)):  # what the constructor checks
        raise ValueError("gain sets must be positive")
    arrays = eqx.filter(c0, eqx.is_array)
    tiled = jax.tree_util.tree_map(lambda a: jnp.broadcast_to(a, (B, *a.shape)), arrays)
    ctrls = eqx.combine(tiled, eqx.filter(c0, eqx.is_array, inverse=True))
    diag = jax.vmap(jnp.diag)
    return eqx.tree_at(
        lambda c: (c.alpha, c.beta, c.Kc, c.Rc),
        ctrls,
        (jnp.asarray(alpha), jnp.asarray(beta), diag(jnp.asarray(Kc)), diag(jnp.asarray(Rc))),
    )


def _armctl_batch(B: int, save_every: int):
    def prepare():
        from armctl.sim import simulate_batch

        s = _pera3_setup("rk4")
        ctrls = _batched_controllers(s, B)
        kw = dict(t1=s.sim["t1"], dt=s.sim["dt"], solver="rk4", save_every=save_every)

        def run():
            tr = simulate_batch(s.plant, ctrls, s.reference, s.q0, **kw)
            return np.asarray(tr.q)

        return run

    return prepare


def _numpy_batch(B: int, save_every: int):
    def prepare():
        from .pera3_numpy import simulate_batch_rk4

        s = _pera3_setup("rk4")
        alpha, beta, Kc, Rc = _gain_sets(s, B)
        p = _params(s, alpha, beta, Kc, Rc)
        q0, t1, dt = s.q0, s.sim["t1"], s.sim["dt"]
        return lambda: simulate_batch_rk4(p, q0, t1, dt, save_every)[1]

    return prepare


W2_BATCH, W2_BATCH_QUICK, W2_SAVE_EVERY = 1024, 256, 20
W7_SAVE_EVERY = 400


#: from this batch on one call is the sample: its compilation is about 1 % of it, and a call
#: takes minutes (65,536 runs: 824 s at load 5 on the 2-core machine)
ONE_CALL_BATCH = 16384


def _batch_entries(B: int, save_every: int, numpy_peer: bool) -> list[Entry]:
    huge = B >= ONE_CALL_BATCH
    entries = [
        Entry(
            "armctl",
            _armctl_batch(B, save_every),
            kind="armctl",
            per=B,
            first_call_counts=huge,
            repeats=1 if huge else None,
            note="one call, compilation included" if huge else "",
        )
    ]
    if numpy_peer:
        entries.append(
            Entry(
                "numpy_rk4_vectorized",
                _numpy_batch(B, save_every),
                check=_max_dev("armctl"),
                tolerance=TOL_SAME_METHOD_BATCH,
                per=B,
                first_call_counts=True,
                note="RK4 vectorised over the batch with NumPy arrays (B, 3)",
            )
        )
    return entries


def w2(quick: bool) -> Workload:
    B = W2_BATCH_QUICK if quick else W2_BATCH
    return Workload(
        "W2",
        f"W1 with {B} seeded gain sets in one batch (simulate_batch, vmap); "
        f"states saved every {W2_SAVE_EVERY} steps (0.1 s)",
        _batch_entries(B, W2_SAVE_EVERY, True),
        note=f"--quick batches {B} of the {W2_BATCH} gain sets" if quick else "",
    )


def w7_batches(quick: bool) -> list[Workload]:
    sizes = (1, 64) if quick else (1, 16, 256, 4096, 65536)
    top_numpy = 1024 if quick else 4096
    return [
        Workload(
            "W7",
            f"W2 with a batch of {B} (states saved every {W7_SAVE_EVERY} steps, 2 s)",
            _batch_entries(B, W7_SAVE_EVERY, B <= top_numpy),
            size=f"batch_{B}",
        )
        for B in sizes
    ]


# -- W3: one control step of the saturated PBC on PERA-5 with the online gamma -------------


def _pera5_setup():
    from armctl.scenario import build, load_scenario

    return build(load_scenario("pera5-circle-sim"))


def _pera5_states(setup, k: int = 64):
    """k seeded states near the reference: (t, q, x_c)."""
    import jax

    rng = np.random.default_rng(SEED)
    ts = rng.uniform(0.0, 15.0, k)
    qd = np.asarray(jax.vmap(setup.reference.position)(ts))
    return [
        (float(t), q + 0.05 * rng.normal(size=5), 0.01 * rng.normal(size=5)) for t, q in zip(ts, qd)
    ]


TS_PERA = 0.005


def _control_step(controller, reference, t, q, qd, x_c, Ts):
    """One controller evaluation and the Euler step of x_c, one output array (u, x_c)."""
    import jax.numpy as jnp

    from armctl.control import PositionMeasurement, StateMeasurement

    if controller.measurement is StateMeasurement:
        meas = StateMeasurement(q=q, qd=qd)
    else:
        meas = PositionMeasurement(q=q)
    u, x_c_dot = controller(t, meas, reference.sample(t), x_c)
    return jnp.concatenate([u, x_c + Ts * x_c_dot])


def _armctl_step():
    def prepare():
        import jax

        s = _pera5_setup()
        controller, reference = s.controller, s.reference
        # as SafetyLayer.compile_running builds the loop's period: the models baked into the
        # compiled function as constants, NumPy in, one array out
        f = jax.jit(lambda *a: _control_step(controller, reference, *a))
        states = _pera5_states(s)
        Ts = np.float64(TS_PERA)
        zeros = np.zeros(5)
        i = [0]

        def call():
            t, q, xc = states[i[0] % len(states)]
            i[0] += 1
            return np.asarray(f(np.float64(t), q, zeros, xc, Ts))

        def output():
            return np.array([np.asarray(f(np.float64(t), q, zeros, xc, Ts)) for t, q, xc in states])

        return Prepared(call, output)

    return prepare


def _c_step():
    def prepare():
        import ctypes

        from armctl import codegen

        s = _pera5_setup()
        lib = codegen.load("pera5-circle-sim")
        D = ctypes.POINTER(ctypes.c_double)
        n = 5
        ref, out, cmd = np.zeros(3 * n), np.zeros(2 * n), np.zeros(n)
        gains = np.ascontiguousarray(lib.gains_default)
        r0, r1, r2 = (ref[k * n :].ctypes.data_as(D) for k in range(3))
        u, x = out[:n].ctypes.data_as(D), out[n:].ctypes.data_as(D)
        g, c = gains.ctypes.data_as(D), cmd.ctypes.data_as(D)
        mask = ctypes.c_ulong(0)
        pm = ctypes.byref(mask)
        states = []
        for t, q, xc in _pera5_states(s):
            q, xc = np.ascontiguousarray(q), np.ascontiguousarray(xc)
            states.append((t, q.ctypes.data_as(D), xc.ctypes.data_as(D), q, xc))  # keep memory
        sample, period = lib.fn["reference"], lib.fn["period"]
        i = [0]

        def step(t, q, xc):
            sample(t, r0, r1, r2)
            period(t, TS_PERA, q, q, q, r0, r1, r2, xc, g, u, x, c, pm)
            return out

        def call():
            t, q, xc = states[i[0] % len(states)][:3]
            i[0] += 1
            return step(t, q, xc)

        def output():
            return np.array([step(*st[:3]).copy() for st in states])

        return Prepared(call, output)

    return prepare


def _pinocchio_step():
    def prepare():
        from armctl.robots import robot_to_urdf

        from .pinocchio_peers import Pera5Step, PinocchioArm

        s = _pera5_setup()
        c, ref = s.controller, s.reference
        arm = PinocchioArm(robot_to_urdf(c.robot), np.asarray(c.robot.gravity))
        step = Pera5Step(
            arm,
            np.asarray(c.alpha),
            np.asarray(c.beta),
            np.diag(np.asarray(c.Kc)),
            np.diag(np.asarray(c.Rc)),
            ref.radius,
            ref.period,
            ref.length,
        )
        states = _pera5_states(s)
        i = [0]

        def call():
            t, q, xc = states[i[0] % len(states)]
            i[0] += 1
            return step(t, q, xc, TS_PERA)

        def output():
            return np.array([np.concatenate(step(t, q, xc, TS_PERA)) for t, q, xc in states])

        return Prepared(call, output)

    return prepare


def w3(quick: bool) -> Workload:
    calls = 3000 if quick else 30000
    return Workload(
        "W3",
        "one control step of SaturatedPBC on PERA-5 with the online gamma (pera5-circle-sim "
        "gains), compiled and called from Python as armctl.hardware.run_loop calls its period "
        "(models baked in as constants, NumPy in, one array out); per-call latency",
        [
            Entry("armctl", _armctl_step(), kind="armctl", calls=calls),
            Entry(
                "armctl_c",
                _c_step(),
                check=_max_dev("armctl", relative=True),
                tolerance=TOL_KERNEL,
                calls=calls,
                kind="armctl-variant",
                note="armctl.codegen: the generated period (reference sample + period), ctypes",
            ),
            Entry(
                "pinocchio",
                _pinocchio_step(),
                check=_max_dev("armctl", relative=True),
                tolerance=TOL_KERNEL,
                calls=calls,
                note="gravity and gamma from Pinocchio (computeGeneralizedGravity, rnea), "
                "the rest NumPy",
            ),
        ],
    )


# -- W4: time to the first result: whole processes, cold and warm, and a second run --------


def _armctl_command() -> list[str]:
    script = Path(sys.executable).with_name("armctl")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", "armctl.cli.main"]


def _run_process(cmd: list[str], env: dict[str, str]) -> Measured:
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            err.seek(0)
            tail = err.read().decode(errors="replace").strip().splitlines()
            raise RuntimeError(f"exit {proc.returncode}: {tail[-1] if tail else ''}")
    return Measured(value=None, seconds=wall, peak_rss_mb=usage.ru_maxrss / 1024.0)


#: W4's 7-DoF URDF arm: the stock Panda of example-robot-data to its hand (fingers locked),
#: saturated PBC to a set point.  ``{urdf}`` is the wheel's file.
PANDA_SCENARIO = """\
description = "stock Panda to panda_hand, saturated PBC to a set point"
[robot]
file = "{urdf}"
tip = "panda_hand"
locked = {{ panda_finger_joint1 = 0.02 }}
[plant]
saturate = true
[controller]
type = "saturated_pbc"
alpha = [2, 2, 2, 2, 2, 2, 2]
beta = [20, 20, 20, 20, 20, 20, 20]
Kc = [1, 1, 1, 1, 1, 1, 1]
Rc = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
[reference]
type = "setpoint"
q = [0.1, -0.2, 0.1, -1.9, 0.1, 1.9, 0.9]
[initial]
q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
[simulation]
duration = 5
"""


def _panda_urdf() -> Path:
    import sysconfig

    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
    urdf = root / "robots/panda_description/urdf/panda.urdf"
    if not urdf.is_file():
        raise Skip("example-robot-data is not installed (pip install example-robot-data)")
    return urdf


class _StartCaches:
    """One W4 command's folders: each cold run gets an empty cache; the last one filled
    serves the warm runs."""

    def __init__(self, args: list[str]):
        self.work = Path(tempfile.mkdtemp(prefix="armctl-bench-w4-"))
        atexit.register(shutil.rmtree, self.work, ignore_errors=True)
        self.args = args
        self.filled: Path | None = None

    def command(self) -> list[str]:
        return [*_armctl_command(), *self.args]

    def run(self, cache: Path) -> Measured:
        env = dict(os.environ, ARMCTL_CACHE_DIR=str(cache))
        return _run_process(self.command(), env)

    def cold(self) -> Measured:
        cache = Path(tempfile.mkdtemp(prefix="cache-", dir=self.work))
        result = self.run(cache)
        if self.filled is not None:
            shutil.rmtree(self.filled, ignore_errors=True)
        self.filled = cache
        return result

    def warm(self) -> Measured:
        if self.filled is None:
            self.cold()
        assert self.filled is not None
        return self.run(self.filled)


def _run_args(scenario: str, *flags: str) -> Callable[[Path], list[str]]:
    def args(work: Path) -> list[str]:
        return ["run", scenario, "--out", str(work / "out"), "--force", *flags]

    return args


def _panda_args(work: Path) -> list[str]:
    path = work / "panda7-sat-pbc.toml"
    path.write_text(PANDA_SCENARIO.format(urdf=_panda_urdf()))
    return ["run", str(path), "--allow-outside", "--out", str(work / "out"), "--force"]


#: W4's commands: name -> (arguments, what it is); each is timed cold and warm.
W4_COMMANDS: dict[str, tuple[Callable[[Path], list[str]], str]] = {
    "pera3": (_run_args("pera3-circle-sim"), "`armctl run pera3-circle-sim` with its figures"),
    "pera3_no_plots": (
        _run_args("pera3-circle-sim", "--no-plots"),
        "`armctl run pera3-circle-sim --no-plots`",
    ),
    "pera5": (_run_args("pera5-circle-sim"), "`armctl run pera5-circle-sim` with its figures"),
    "urdf7": (_panda_args, "a 7-DoF URDF arm (Panda), saturated PBC, 5 s, with its figures"),
}
#: W4's start-up commands (nothing computed): timed warm only.
W4_STARTUP = {"help": ["--help"], "version": ["--version"], "list": ["list"]}


def _second_run():
    """``armctl.run`` of pera3-circle-sim again in the same process with other gains."""
    import armctl

    armctl.run("pera3-circle-sim")  # the first run: traces and compiles (not timed)
    calls = {"k": 0}

    def run():
        calls["k"] += 1
        alpha = [11.0 * (1 + 1e-3 * calls["k"]), 1.7, 6.0]  # new gains, same structure
        r = armctl.run("pera3-circle-sim", overrides=[f"controller.alpha={alpha}"])
        return np.asarray(r.trajectory.q)

    return run


def w4() -> Workload:
    states: dict[str, _StartCaches] = {}

    def state(name: str) -> _StartCaches:
        if name not in states:
            caches = _StartCaches([])
            caches.args = W4_COMMANDS[name][0](caches.work)
            states[name] = caches
        return states[name]

    def cold(name: str):
        return lambda: state(name).cold

    def warm(name: str):
        def prepare():
            s = state(name)
            if s.filled is None:
                s.cold()  # fill a cache first (not timed)
            return s.warm

        return prepare

    def startup(args: list[str]):
        def prepare():
            env = dict(os.environ)
            return lambda: _run_process([*_armctl_command(), *args], env)

        return prepare

    entries = []
    for name, (_, what) in W4_COMMANDS.items():
        # "armctl" and "armctl_cold" keep the names of earlier records (pera3, figures)
        warm_name = "armctl" if name == "pera3" else f"{name}_warm"
        cold_name = "armctl_cold" if name == "pera3" else f"{name}_cold"
        entries.append(Entry(cold_name, cold(name), kind="armctl-variant",
                             first_call_counts=True, note=f"{what}, cold: a new, empty "
                             "ARMCTL_CACHE_DIR every run"))  # fmt: skip
        entries.append(Entry(warm_name, warm(name), kind="armctl" if name == "pera3"
                             else "armctl-variant", first_call_counts=True,
                             note=f"{what}, warm: the caches a cold run filled"))  # fmt: skip
    for name, args in W4_STARTUP.items():
        entries.append(Entry(name, startup(args), kind="armctl-variant", first_call_counts=True,
                             note=f"`armctl {' '.join(args)}` as a process"))  # fmt: skip
    entries.append(Entry("second_run", _second_run, kind="armctl-variant",
                         note="`armctl.run('pera3-circle-sim')` again in one process, other "
                         "alpha (same structure): no figures"))  # fmt: skip
    return Workload(
        "W4",
        "time to the first result: `armctl run` of pera3-circle-sim (with and without "
        "figures), pera5-circle-sim and a 7-DoF URDF arm as processes, cold (empty "
        "ARMCTL_CACHE_DIR) and warm (the caches a cold run filled); `armctl --help`, "
        "`--version`, `list`; a second `armctl.run` in one process",
        entries,
    )


# -- W5: the 7-DoF WAM pose run of the orientation issue --------------------------------------

WAM_SCENARIO = "wam7-gyro-pose"  # 001 Figure 4.5, shipped with armctl
WAM_SAMPLE = 0.001  # the trajectories are compared at 1 kHz


def _wam_setup(t1: float):
    """The scenario, run for ``t1`` s with its states saved at 1 kHz."""
    from armctl.scenario import build, load_scenario

    scn = load_scenario(WAM_SCENARIO, [f"simulation.duration={t1!r}"])
    every = int(round(WAM_SAMPLE / scn.data["simulation"]["dt"]))
    scn = load_scenario(
        WAM_SCENARIO, [f"simulation.duration={t1!r}", f"simulation.save_every={every}"]
    )
    return scn, build(scn)


def _armctl_wam(t1: float):
    def prepare():
        from armctl.sim import simulate

        _, s = _wam_setup(t1)

        def run():
            tr = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim)
            return np.asarray(tr.q)

        return run

    return prepare


def _wam_numbers(t1: float) -> dict:
    """The scenario's law as numbers for the peers (robot data, gains, targets, step)."""
    from armctl.robots import end_effector_position

    from .wam_law import PoseLaw

    scn, s = _wam_setup(t1)
    c, robot = s.controller, s.plant.robot
    Ko = np.asarray(c.potential.Ko)
    if not np.allclose(Ko, Ko[0, 0] * np.eye(3)):
        raise Skip("the peers' law takes K_o = k I only")
    d = scn.data["controller"]
    position_gyro, orientation_gyro = c.gyroscopic
    start = np.asarray(end_effector_position(robot, np.asarray(d["start_q"], dtype=float)))
    law = PoseLaw(
        target=np.asarray(d["target"], dtype=float),
        Rbar=np.asarray(c.potential.target_rotation, dtype=float),
        Kp=np.asarray(c.potential.position.Kp, dtype=float),
        ko_pot=float(Ko[0, 0]),
        Cd=np.asarray(c.Cd, dtype=float),
        kp_gyro=float(position_gyro.k),
        ko_gyro=float(orientation_gyro.k),
        start=start,
        rho=float(d["rho"]),
    )
    return {"law": law, "robot": robot, "q0": np.asarray(s.q0), "dt": s.sim["dt"]}


def _mujoco_wam(t1: float):
    def prepare():
        from . import wam_mujoco

        w = _wam_numbers(t1)
        if SHARED_WAM_URDF.exists():
            path, base = SHARED_WAM_URDF, (0.0, 0.0, 0.346)
        else:  # no shared/ beside the checkout: armctl's own export of the arm
            from armctl.robots import robot_to_urdf

            folder = tempfile.mkdtemp(prefix="armctl-bench-w5-")
            atexit.register(shutil.rmtree, folder, ignore_errors=True)
            path = Path(folder) / "wam7.urdf"
            path.write_text(robot_to_urdf(w["robot"].replace(tool=np.eye(4))))
            base = (0.0, 0.0, 0.0)
        model = wam_mujoco.load_model(path, w["dt"])
        every = int(round(WAM_SAMPLE / w["dt"]))
        law, q0 = w["law"], w["q0"]
        return lambda: wam_mujoco.simulate(model, law, q0, t1, base=base, every=every)[1]

    return prepare


def _rtb_wam(t1: float):
    def prepare():
        try:
            import roboticstoolbox  # noqa: F401
        except Exception as err:  # not installed, or does not import on this Python
            raise Skip(
                f"roboticstoolbox-python does not import here: {type(err).__name__}: {err}"
            ) from None
        from . import wam_rtb

        w = _wam_numbers(t1)
        robot = w["robot"]
        arm = wam_rtb.make_robot(
            np.asarray(robot.dh),
            np.asarray(robot.mass),
            np.asarray(robot.com),
            np.asarray(robot.body_inertia()),
            np.asarray(robot.tool),
        )
        law, q0 = w["law"], w["q0"]
        return lambda: wam_rtb.simulate(arm, law, q0, t1, dt=WAM_SAMPLE)[1]

    return prepare


def w5(quick: bool) -> Workload:
    t1 = 0.5 if quick else 10.0
    return Workload(
        "W5",
        f"`{WAM_SCENARIO}`, the 7-DoF WAM pose run of 001 Figure 4.5 (transpose Jacobian, "
        "K_p = 10 I, K_o = I, position and orientation gyroscopic terms k_p = 30, k_o = 10, "
        f"rho = 100), {t1:g} s, control inside the integrator, RK4 at 0.5 ms, compared at 1 kHz",
        [
            Entry("armctl", _armctl_wam(t1), kind="armctl"),
            Entry(
                "mujoco",
                _mujoco_wam(t1),
                check=_max_dev("armctl"),
                tolerance=TOL_WAM,
                first_call_counts=True,
                note="MuJoCo RK4, the law in mjcb_control (called at every RK4 stage)",
            ),
            Entry(
                "roboticstoolbox",
                _rtb_wam(t1),
                check=_max_dev("armctl"),
                tolerance=TOL_WAM,
                first_call_counts=True,
                note="DHRobot.fdyn, RK45 rtol 1e-7 atol 1e-9, torque callback",
            ),
        ],
        note=("--quick runs 0.5 s of the 10 s; " if quick else "")
        + "RK4 at 1 ms diverges on this arm (light wrist, C_d7 = 0.1), hence the scenario's 0.5 ms",
    )


# -- W6: dynamics kernels against Pinocchio ---------------------------------------------------


def synthetic_chain(n: int = 12):
    """A seeded-free, fixed n-joint spatial chain (standard DH, rigid-body inertia)."""
    from armctl.robots import robot_from_dict

    joints = []
    for i in range(n):
        m = 3.0 * 0.85**i
        d = 0.12 - 0.005 * i
        joints.append(
            {
                "dh": [(-math.pi / 2, math.pi / 2)[i % 2], 0.04 if i % 3 == 0 else 0.0, d, 0.0],
                "limits": [-math.pi, math.pi],
                "torque_limit": 100.0,
                "mass": m,
                "com": [0.01, -0.02, 0.5 * d],
                "inertia": [m * v for v in (0.004, 0.0045, 0.003, 0.0002, -0.0001, 0.00015)],
            }
        )
    return robot_from_dict(
        {"name": f"synth{n}", "convention": "standard", "gravity": [0, 0, -9.81], "joint": joints}
    )


def _robot(name: str):
    if name == "synth12":
        return synthetic_chain(12)
    from armctl.robots import get_robot

    return get_robot(name)


def _states(robot, B: int):
    rng = np.random.default_rng(SEED)
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    return rng.uniform(lo, hi, (B, robot.n)), rng.normal(size=(B, robot.n))


def _armctl_kernel(name: str, kernel: str, batched: bool, B: int):
    def prepare():
        import jax
        import jax.numpy as jnp

        from armctl.robots import coriolis_vector, gravity_torque, jacobian

        robot = _robot(name)
        f = {
            "M": lambda q, qd: robot.mass_matrix(q),
            "gravity": lambda q, qd: gravity_torque(robot, q),
            "Cqd": lambda q, qd: coriolis_vector(robot, q, qd),
            "J": lambda q, qd: jacobian(robot, q),
        }[kernel]
        Q, QD = _states(robot, B)
        if batched:
            g = jax.jit(jax.vmap(f))
            Qj, QDj = jnp.asarray(Q), jnp.asarray(QD)
            return lambda: np.asarray(g(Qj, QDj))
        g1 = jax.jit(f)
        q, qd = Q[0], QD[0]
        return Prepared(
            lambda: np.asarray(g1(q, qd)),
            lambda: np.array([np.asarray(g1(a, b)) for a, b in zip(Q, QD)]),
        )

    return prepare


def _pinocchio_kernel(name: str, kernel: str, batched: bool, B: int):
    def prepare():
        from armctl.robots import robot_to_urdf

        from .pinocchio_peers import PinocchioArm

        robot = _robot(name)
        arm = PinocchioArm(robot_to_urdf(robot), np.asarray(robot.gravity))
        Q, QD = _states(robot, B)
        many = arm.batched(kernel)
        if batched:
            return lambda: many(Q, QD)
        one = arm.kernel(kernel)
        q, qd = Q[0], QD[0]
        return Prepared(lambda: one(q, qd), lambda: many(Q, QD))

    return prepare


def w6(quick: bool) -> list[Workload]:
    robots = ("wam7", "synth12") if quick else ("planar2", "pera3", "pera5", "wam7", "synth12")
    B = 256 if quick else 1000
    calls = 200 if quick else 3000
    out = []
    for name in robots:
        for kernel in ("M", "gravity", "Cqd", "J"):
            for batched in (False, True):
                mode = "batched" if batched else "single"
                per = B if batched else 1
                kw = dict(
                    calls=0 if batched else calls,
                    per=per,
                    repeats=(10 if quick else 30) if batched else None,
                )
                out.append(
                    Workload(
                        "W6",
                        f"{kernel} of {name}, {'vmapped over ' + str(B) + ' states' if batched else 'one state'}",
                        [
                            Entry(
                                "armctl",
                                _armctl_kernel(name, kernel, batched, B),
                                kind="armctl",
                                **kw,
                            ),
                            Entry(
                                "pinocchio",
                                _pinocchio_kernel(name, kernel, batched, B),
                                check=_max_dev("armctl", relative=True),
                                tolerance=TOL_KERNEL,
                                **kw,
                            ),
                        ],
                        size=f"{name}:{kernel}:{mode}",
                    )
                )
    return out


# -- the suite and its targets ----------------------------------------------------------------


def workloads(quick: bool, keys) -> list[Workload]:
    """The workloads of ``keys`` in order (W7's sizes after the others)."""
    make = {
        "W1": lambda: [w1()],
        "W2": lambda: [w2(quick)],
        "W3": lambda: [w3(quick)],
        "W4": lambda: [w4()],
        "W5": lambda: [w5(quick)],
        "W6": lambda: w6(quick),
        "W7": lambda: w7_horizons(quick) + w7_batches(quick),
        "W8": lambda: [_w8()],
    }
    # the costliest (W4's processes, W5's compilation of the 7-DoF law) last, so that a
    # --quick run past its time budget still has the others
    order = [k for k in RUN_ORDER if k in keys]
    out: list[Workload] = []
    for k in order:
        out += make[k]()
    return out


def _w8() -> Workload:
    from armctl.bench.workloads.studio_latency import w8

    return w8()


def _get(results, key, name, field="median_s", size=None):
    rec = results.get(key, {}).get(name)
    if rec is None:
        return None
    if size is not None:
        rec = rec.get(size)
        if rec is None:
            return None
    return rec.get(field)


def _target(workload, text, value, ok):
    unit = "s" if text.endswith((" s", " us")) else "ratio"
    met = None if value is None else bool(ok(value))
    return {"workload": workload, "target": text, "value": value, "unit": unit, "met": met}


def targets(results) -> list[dict]:
    """The speed targets of docs/performance.md, evaluated on this run's numbers (ratios of medians)."""
    out = []
    out.append(
        _target(
            "W8",
            "studio slider to chart <= 0.5 s",
            _get(results, "W8", "armctl"),
            lambda v: v <= 0.5,
        )  # fmt: skip
    )
    for peer in ("numpy_rk4", "scipy_solve_ivp"):
        r = _get(results, "W1", peer, "ratio_to_armctl")
        out.append(_target("W1", f"{peer} / armctl >= 50", r, lambda v: v >= 50))
    w1a, per = _get(results, "W1", "armctl"), _get(results, "W2", "armctl", "per_run_s")
    out.append(
        _target(
            "W2",
            "W1 armctl / W2 armctl per run >= 20",
            None if not (w1a and per) else w1a / per,
            lambda v: v >= 20,
        )
    )
    out.append(
        _target("W3", "armctl median < 50 us", _get(results, "W3", "armctl"), lambda v: v < 50e-6)
    )
    out.append(
        _target(
            "W3",
            "armctl p99 < 200 us",
            _get(results, "W3", "armctl", "p99_s"),
            lambda v: v < 200e-6,
        )
    )
    out.append(
        _target(
            "W3",
            "armctl_c median <= 10 us",
            _get(results, "W3", "armctl_c"),
            lambda v: v <= 10e-6,
        )
    )
    out.append(
        _target(
            "W3",
            "armctl_c p99 <= 30 us",
            _get(results, "W3", "armctl_c", "p99_s"),
            lambda v: v <= 30e-6,
        )
    )
    c1, cref = _get(results, "W1", "armctl_c"), _get(results, "W1", "c_reference")
    out.append(
        _target(
            "W1",
            "armctl_c / c_reference <= 2",
            None if not (c1 and cref) else c1 / cref,
            lambda v: v <= 2.0,
        )
    )
    for entry, what, limit in W4_TARGETS:
        out.append(_target("W4", f"{what} <= {limit:g} s", _get(results, "W4", entry),
                           lambda v, limit=limit: v <= limit))  # fmt: skip
    out.append(
        _target(
            "W5",
            "roboticstoolbox / armctl >= 10",
            _get(results, "W5", "roboticstoolbox", "ratio_to_armctl"),
            lambda v: v >= 10,
        )
    )
    out.append(
        _target(
            "W5",
            "mujoco / armctl > 1",
            _get(results, "W5", "mujoco", "ratio_to_armctl"),
            lambda v: v > 1,
        )
    )
    sizes = [s for s in results.get("W6", {}).get("armctl", {}) if s.endswith(":batched")]
    for s in sizes:
        a = _get(results, "W6", "armctl", "per_run_s", s)
        p = _get(results, "W6", "pinocchio", "per_run_s", s)
        out.append(
            _target(
                "W6",
                f"{s}: armctl / pinocchio per evaluation <= 3",
                None if not (a and p) else a / p,
                lambda v: v <= 3,
            )
        )
    return out
