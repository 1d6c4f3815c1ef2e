"""W3: one control step of the saturated PBC on PERA-5 with the online gamma."""

import numpy as np

from armctl.bench import Entry, Prepared, Workload

from ._common import max_dev, pera5_setup, pera5_states
from .targets import TOL_KERNEL

TS_PERA = 0.005


def control_period(controller, reference, t, q, qd, x_c, Ts):
    """One sampled-data period's controller (:func:`armctl.sim.control_step`): (u, x_c next)
    as one output array."""
    import jax.numpy as jnp

    from armctl.control import PositionMeasurement, StateMeasurement
    from armctl.sim import control_step

    if controller.measurement is StateMeasurement:
        meas = StateMeasurement(q=q, qd=qd)
    else:
        meas = PositionMeasurement(q=q)
    u, x_c_next = control_step(controller, t, meas, reference.sample(t), x_c, Ts)
    return jnp.concatenate([u, x_c_next])


def _armctl_step():
    def prepare():
        import jax

        s = pera5_setup()
        controller, reference = s.controller, s.reference
        # as SafetyLayer.compile_running builds the loop's period: the models baked into the
        # compiled function as constants, NumPy in, one array out
        f = jax.jit(lambda *a: control_period(controller, reference, *a))
        states = pera5_states(s)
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

        s = pera5_setup()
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
        for t, q, xc in pera5_states(s):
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

        s = pera5_setup()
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
        states = pera5_states(s)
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
                check=max_dev("armctl", relative=True),
                tolerance=TOL_KERNEL,
                calls=calls,
                kind="armctl-variant",
                note="armctl.codegen: the generated period (reference sample + period), ctypes",
            ),
            Entry(
                "pinocchio",
                _pinocchio_step(),
                check=max_dev("armctl", relative=True),
                tolerance=TOL_KERNEL,
                calls=calls,
                note="gravity and gamma from Pinocchio (computeGeneralizedGravity, rnea), "
                "the rest NumPy",
            ),
        ],
    )


# -- W4: time to the first result: whole processes, cold and warm, and a second run --------
