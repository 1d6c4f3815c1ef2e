"""The compiled period in the Python real-time loop.

:class:`CompiledPeriod` is a drop-in for the callable that
:meth:`armctl.hardware.SafetyLayer.compile_running` returns, ``run(t, q_arm, x_c) ->
(u, x_c_next, counts | None)``, computed by the generated C period (reference sample,
law, x_c step, hold law, gripper, torque -> counts, finiteness checks and saturation in
one C call each) instead of a JAX call.  It keeps the safety layer's state as the JAX
period does: the previous reading (``q_prev``) for the backward difference, the hold
targets (``q_hold``), and the saturation log (one ``"saturation"`` fault at the onset on
each motor; its detail gives the command after clipping, the C period does not return
the unclipped value).
"""

import ctypes

import numpy as np

from ..errors import InputError
from ._compile import Compiled

_D = ctypes.POINTER(ctypes.c_double)


class CompiledPeriod:
    """``run(t, q_arm, x_c)`` of a :class:`~armctl.hardware.SafetyLayer` by generated C.

    **Arguments:** ``lib``: the compiled experiment scenario (:func:`armctl.codegen.load`);
    ``safety``: the loop's safety layer (its rate, hold targets and fault log);
    ``gains``: default the scenario's.
    """

    def __init__(self, lib: Compiled, safety, gains=None):
        g = lib.gen
        if not g.counts:
            raise InputError("codegen: the loop's period needs an experiment scenario (counts)")
        if g.n_q != len(safety.chain.joints) or g.n_cmd != len(safety.chain.motors):
            raise InputError("codegen: the compiled period is for another actuation chain")
        self.lib, self.safety = lib, safety
        self.Ts = float(safety.Ts)
        self.gains = np.ascontiguousarray(
            lib.gains_default if gains is None else np.asarray(gains, dtype=float)
        )
        n, m = g.n, g.m
        self.ref = [np.zeros(n) for _ in range(3)]
        self.u, self.x, self.cmd = np.zeros(n), np.zeros(max(m, 1)), np.zeros(g.n_cmd)
        self.mask = ctypes.c_ulong(0)
        self.m = m
        self._sample, self._period = lib.fn["reference"], lib.fn["period"]
        self._ref_p = [a.ctypes.data_as(_D) for a in self.ref]
        self._out_p = [a.ctypes.data_as(_D) for a in (self.u, self.x, self.cmd)]
        self._g = self.gains.ctypes.data_as(_D)

    def __call__(self, t, q_arm, x_c):
        s = self.safety
        q_arm = np.ascontiguousarray(q_arm, dtype=float)
        prev = q_arm if s.q_prev is None else np.ascontiguousarray(s.q_prev, dtype=float)
        hold = np.ascontiguousarray(s.q_hold, dtype=float)
        x_in = np.ascontiguousarray(x_c, dtype=float)
        if x_in.size == 0:
            x_in = np.zeros(1)
        status = self._sample(float(t), *self._ref_p)
        status = status or self._period(
            float(t),
            self.Ts,
            q_arm.ctypes.data_as(_D),
            prev.ctypes.data_as(_D),
            hold.ctypes.data_as(_D),
            *self._ref_p,
            x_in.ctypes.data_as(_D),
            self._g,
            *self._out_p,
            ctypes.byref(self.mask),
        )
        s.q_prev = q_arm
        m = self.m
        if status != 0:  # any refusal, nothing written: the caller latches "controller_nan"
            return np.full_like(self.u, np.nan), np.full(m, np.nan), None
        self._log_saturation(t, int(self.mask.value))
        return self.u.copy(), self.x[:m].copy(), self.cmd.copy()

    def _log_saturation(self, t, mask: int) -> None:
        """The onset log of :meth:`SafetyLayer.saturate`, from the C period's bit mask."""
        s = self.safety
        over = np.array([(mask >> i) & 1 for i in range(self.cmd.size)], dtype=bool)
        if over.any():
            s.saturated_samples += 1
        onset = np.flatnonzero(over & ~s.saturated)
        if onset.size:
            s.log(
                t,
                "saturation",
                ", ".join(
                    f"{s.chain.motor_names[i]} commanded beyond its limit "
                    f"(clipped to {self.cmd[i]:.0f} counts, limit +-{s.limits[i]:.0f})"
                    for i in onset
                ),
            )
        s.saturated = over


def compiled_running(lib: Compiled, gains=None):
    """``compile_running(safety, controller, reference) -> run`` by the compiled period:
    the factory the real-time loop needs to run on generated C (controller and reference
    are already compiled in ``lib``)."""

    def factory(safety, controller=None, reference=None):
        return CompiledPeriod(lib, safety, gains)

    return factory
