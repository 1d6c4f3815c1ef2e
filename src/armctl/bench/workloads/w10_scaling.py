"""W10: the first run and one control step against the number of joints.

A generated spatial chain of n joints (:func:`scaling_chain`, written as a URDF: the way a
user brings an arm), saturated PBC (000 Theorem 4.3) tracking a sinusoid in every joint, RK4
at 1 ms for 1 s (a fixed step, so every n takes the same 1,000 steps):

* ``cold``: ``armctl run CHAIN.toml --no-plots`` as a process with an empty
  ``ARMCTL_CACHE_DIR``; ``warm``: the same with the cache the cold run filled (no figures:
  with n panels per figure they would time matplotlib, not the model);
* ``armctl``: one control period of the law, compiled and called from Python as W3's is (the
  models baked in, NumPy in, one array out);
* ``pinocchio``: the same period with Pinocchio's gravity and recursive Newton-Euler (the
  rest NumPy), checked against armctl's.

A process that runs longer than :data:`PROCESS_TIMEOUT_S` is stopped and its entry skipped.
"""

import math
import os
import tempfile
from functools import cached_property
from pathlib import Path

import numpy as np

from armctl.bench import Entry, Prepared, Skip, Workload

from ._common import max_dev
from .targets import TOL_KERNEL
from .w4_first_run import StartCaches, run_process

#: the chains' joint counts
JOINTS = (2, 3, 5, 7, 12, 24, 64)
#: the law's period and the run (s)
TS = 0.001
DURATION = 1.0
#: one process's limit (s): past it the entry is skipped, with the reason.  Above what a
#: cold run linear in n from 7 joints would take at 64 (about 420 s on the 2-core machine),
#: so a run stopped here misses that target however long it would have gone on
PROCESS_TIMEOUT_S = 450.0


def scaling_chain(n: int):
    """A fixed n-joint spatial chain (standard DH, rigid-body inertia): links of 0.1 m,
    twisting by +-90 degrees in turn, masses 1 kg x 0.95^i (so that 64 links stay a few
    kilograms and the last one a few grams)."""
    from armctl.robots import robot_from_dict

    joints = []
    for i in range(n):
        m = 0.95**i
        joints.append(
            {
                "dh": [(-math.pi / 2, math.pi / 2)[i % 2], 0.03 if i % 3 == 0 else 0.0, 0.1, 0.0],
                "limits": [-math.pi, math.pi],
                "torque_limit": 100.0,
                "mass": m,
                "com": [0.01, -0.01, 0.05],
                "inertia": [m * v for v in (0.004, 0.0045, 0.003, 0.0002, -0.0001, 0.00015)],
            }
        )
    return robot_from_dict(
        {"name": f"chain{n}", "convention": "standard", "gravity": [0, 0, -9.81], "joint": joints}
    )


def _vector(values) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


def scenario_text(n: int, urdf: Path) -> str:
    """The run of chain n: saturated PBC, gains scaled by each link's mass (alpha_i = 2 m_i
    N m, so the lightest links are not driven harder than the heavy ones), a sinusoid of
    0.2 rad at 2 rad/s in every joint, from rest at q = 0."""
    m = 0.95 ** np.arange(n)
    return f"""\
description = "generated {n}-joint chain, saturated PBC tracking a sinusoid, RK4 1 ms, 1 s"
[robot]
file = "{urdf}"
[controller]
type = "saturated_pbc"
alpha = {_vector(2.0 * m)}
beta = {_vector(np.full(n, 10.0))}
Kc = {_vector(np.ones(n))}
Rc = {_vector(np.full(n, 0.5))}
[reference]
type = "sinusoid"
amplitude = {_vector(np.full(n, 0.2))}
omega = {_vector(np.full(n, 2.0))}
offset = {_vector(np.zeros(n))}
phase = {_vector(np.zeros(n))}
[initial]
q = {_vector(np.zeros(n))}
[simulation]
duration = {DURATION}
mode = "continuous"
solver = "rk4"
dt = {TS}
"""


class _Chain:
    """Chain n's files (a URDF, its scenario) and caches, made on first use."""

    def __init__(self, n: int):
        self.n = n
        self.failed = ""  # why the cold run did not end (the warm one is not tried)

    @cached_property
    def caches(self) -> StartCaches:
        from armctl.robots import robot_to_urdf

        caches = StartCaches([])
        work = caches.work
        urdf = work / f"chain{self.n}.urdf"
        urdf.write_text(robot_to_urdf(scaling_chain(self.n)))
        toml = work / f"chain{self.n}.toml"
        toml.write_text(scenario_text(self.n, urdf))
        caches.args = ["run", str(toml), "--allow-outside", "--no-plots", "--out",
                       str(work / "out"), "--force", "--quiet"]  # fmt: skip
        return caches

    @property
    def toml(self) -> Path:
        """The scenario file (written with the URDF on first use)."""
        return Path(self.caches.args[1])

    def prepare_cold(self):
        return self.cold

    def prepare_warm(self):
        return self.warm

    def run(self, cache: Path):
        if self.failed:
            raise Skip(self.failed)
        env = dict(os.environ, ARMCTL_CACHE_DIR=str(cache), ARMCTL_RESIDENT="0")
        try:
            return run_process(self.caches.command(), env, timeout=PROCESS_TIMEOUT_S)
        except TimeoutError:
            self.failed = f"chain{self.n}: over {PROCESS_TIMEOUT_S:g} s (the warm run too)"
            raise Skip(self.failed) from None

    def cold(self):
        cache = Path(tempfile.mkdtemp(prefix="cache-", dir=self.caches.work))
        result = self.run(cache)
        self.caches.filled = cache
        return result

    def warm(self):
        if self.caches.filled is None:
            self.cold()  # not timed
        assert self.caches.filled is not None
        return self.run(self.caches.filled)

    def setup(self):
        from armctl.scenario import build, load

        return build(load(str(self.toml), allow_outside=True))


def _states(setup, k: int = 16):
    rng = np.random.default_rng(10)
    n = setup.plant.robot.n
    return [(float(t), rng.uniform(-0.5, 0.5, n), rng.normal(0.0, 0.05, n))
            for t in rng.uniform(0.0, DURATION, k)]  # fmt: skip


def _armctl_step(chain: _Chain):
    def prepare():
        import jax

        from .w3_step import control_period

        s = chain.setup()
        controller, reference = s.controller, s.reference
        f = jax.jit(lambda *a: control_period(controller, reference, *a))
        states = _states(s)
        Ts, zeros = np.float64(TS), np.zeros(chain.n)
        i = [0]

        def call():
            t, q, xc = states[i[0] % len(states)]
            i[0] += 1
            return np.asarray(f(np.float64(t), q, zeros, xc, Ts))

        def output():
            return np.array([np.asarray(f(np.float64(t), q, zeros, xc, Ts)) for t, q, xc in states])

        return Prepared(call, output)

    return prepare


def _pinocchio_step(chain: _Chain):
    def prepare():
        from armctl.robots import robot_to_urdf

        from .pinocchio_peers import PinocchioArm, SinusoidStep

        s = chain.setup()
        c, ref = s.controller, s.reference
        arm = PinocchioArm(robot_to_urdf(c.robot), np.asarray(c.robot.gravity))
        gains = (np.asarray(c.alpha), np.asarray(c.beta), np.diag(np.asarray(c.Kc)),
                 np.diag(np.asarray(c.Rc)))  # fmt: skip
        sine = (np.asarray(x) for x in (ref.amplitude, ref.omega, ref.offset, ref.phase))
        step = SinusoidStep(arm, *gains, *sine)
        states = _states(s)
        i = [0]

        def call():
            t, q, xc = states[i[0] % len(states)]
            i[0] += 1
            return step(t, q, xc, TS)

        def output():
            return np.array([np.concatenate(step(t, q, xc, TS)) for t, q, xc in states])

        return Prepared(call, output)

    return prepare


def w10(quick: bool) -> list[Workload]:
    calls = 2000 if quick else 20000
    out = []
    for n in JOINTS:
        chain = _Chain(n)
        entries = [
            Entry("armctl", _armctl_step(chain), kind="armctl", calls=calls),
            Entry(
                "pinocchio",
                _pinocchio_step(chain),
                check=max_dev("armctl", relative=True),
                tolerance=TOL_KERNEL,
                calls=calls,
                note="gravity and gamma from Pinocchio (computeGeneralizedGravity, rnea), "
                "the rest NumPy",
            ),  # fmt: skip
            Entry(
                "armctl_cold",
                chain.prepare_cold,
                kind="armctl-variant",
                first_call_counts=True,
                repeats=1,
                note="`armctl run CHAIN.toml --no-plots`, an empty ARMCTL_CACHE_DIR",
            ),  # fmt: skip
            Entry(
                "armctl_warm",
                chain.prepare_warm,
                kind="armctl-variant",
                first_call_counts=True,
                repeats=1 if quick else 3,
                note="the same with the cache the cold run filled",
            ),  # fmt: skip
        ]
        out.append(
            Workload(
                "W10",
                f"a generated {n}-joint chain (URDF): the first run cold and warm, one "
                "control period of saturated PBC",
                entries,
                size=f"n{n}",
            )
        )
    return out
