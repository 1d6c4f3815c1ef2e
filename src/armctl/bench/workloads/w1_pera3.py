"""W1 (pera3-circle-sim, one run) and W7's horizons: armctl, generated C, hand-written C, NumPy, SciPy."""

import numpy as np

from armctl.bench import Entry, Workload

from ._common import max_dev, pera3_params, pera3_setup
from .targets import TOL_ACCURATE, TOL_GENERATED, TOL_SAME_METHOD


def _armctl_pera3(solver: str = "rk4", horizon: float = 1.0):
    def prepare():
        from armctl.sim import simulate

        s = pera3_setup(solver)
        sim = {**s.sim, "t1": s.sim["t1"] * horizon}

        def run():
            tr = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **sim)
            return np.asarray(tr.q)

        return run

    return prepare


def _numpy_rk4(horizon: float = 1.0):
    def prepare():
        from .pera3_numpy import simulate_rk4

        s = pera3_setup("rk4")
        p, q0, t1, dt = pera3_params(s), s.q0, s.sim["t1"] * horizon, s.sim["dt"]
        return lambda: simulate_rk4(p, q0, t1, dt)[1][:, :3]

    return prepare


def _solve_ivp():
    def prepare():
        from .pera3_numpy import simulate_solve_ivp

        s = pera3_setup("rk4")
        p, q0, t1, dt = pera3_params(s), s.q0, s.sim["t1"], s.sim["dt"]
        return lambda: simulate_solve_ivp(p, q0, t1, dt)[1][:, :3]

    return prepare


def _armctl_c_pera3():
    def prepare():
        from armctl import codegen

        s = pera3_setup("rk4")
        lib = codegen.load("pera3-circle-sim")
        steps = int(round(s.sim["t1"] / s.sim["dt"]))
        return lambda: lib.simulate_continuous(s.sim["dt"], steps, s.q0, s.qd0)["q"]

    return prepare


def _c_reference():
    def prepare():
        from . import pera3_c

        s = pera3_setup("rk4")
        lib, p = pera3_c.load(), pera3_c.params_array(pera3_params(s))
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
                check=max_dev("armctl"),
                tolerance=TOL_GENERATED,
                kind="armctl-variant",
                note="armctl.codegen: the same run as generated C (simulate_continuous), ctypes",
            ),
            Entry(
                "c_reference",
                _c_reference(),
                check=max_dev("armctl"),
                tolerance=TOL_SAME_METHOD,
                first_call_counts=True,
                note="armctl/bench/workloads/pera3_c.c: the loop written by hand in C, cc -O2",
            ),
            Entry(
                "numpy_rk4",
                _numpy_rk4(),
                check=max_dev("armctl"),
                tolerance=TOL_SAME_METHOD,
                first_call_counts=True,
                note="q(t) against armctl's RK4 run",
            ),
            Entry(
                "scipy_solve_ivp",
                _solve_ivp(),
                check=max_dev("armctl_dopri8"),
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
                    check=max_dev("armctl"),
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
