"""The studio's preview: a run of the edited scenario in its generated C, drawn while the
exact run is computed.

A warm run of the 20 s PERA-3 circle takes 0.2-0.3 s in JAX (dopri8, 4,000 steps) and a few
milliseconds in the generated C of the same closed loop (:mod:`armctl.cgen`).  The page
draws the C run first, labelled as a preview, and replaces it with the exact run (the
program ``armctl run`` uses, whose record the page shows) when that arrives.  The preview
integrates with fixed RK4 steps: at the scenario's step where the scenario's solver is
RK4 (then it equals the exact run to round-off), at a quarter of it otherwise (dopri8 at
5 ms and RK4 at 1.25 ms differ by about 5e-5 rad on the saturated PERA-3 circle, where the
torque's saturation limits either method's order).  It is never claimed equal to the exact
run, and no metric is computed from it.

The compiled loop is kept per structure (robot, plant, reference, law and its static
settings): the law's gains are the C function's argument, so a new gain reuses it.
"""

import hashlib
import pickle
from collections import OrderedDict
from typing import Any, final

import numpy as np

from ..errors import ArmctlError
from ..sim import AbstractRunBackend

#: RK4 steps of the preview per step of a scenario integrated with another solver
REFINE = 4
#: compiled loops kept in the worker (one per structure)
KEPT = 8

_LIBRARIES: "OrderedDict[str, Any]" = OrderedDict()


class NoPreview(ArmctlError):
    """The scenario has no preview (its kind, an adaptive solver, or a law or reference
    that the generated C does not cover)."""


def _structure_key(plant, controller, reference, mode: str) -> str:
    """The compiled loop's key: everything but the law's gains, by value."""
    import equinox as eqx
    import jax

    from ..robots import AbstractRobot

    spec = jax.tree_util.tree_map(
        lambda x: False if isinstance(x, AbstractRobot) else eqx.is_inexact_array(x),
        controller,
        is_leaf=lambda x: isinstance(x, AbstractRobot),
    )
    gains, static = eqx.partition(controller, spec)
    shapes = [np.shape(g) for g in jax.tree_util.tree_leaves(gains)]
    try:
        blob = pickle.dumps((plant, reference, static, shapes, mode))
    except Exception as err:  # noqa: BLE001  (a local function in a user's law or reference)
        raise NoPreview(f"the loop cannot be keyed ({type(err).__name__})") from None
    return hashlib.sha256(blob).hexdigest()


class NotCompiled(ArmctlError):
    """The structure's loop is not compiled yet (and the preview was asked not to wait)."""


def library(plant, controller, reference, mode: str, compile: bool = True):
    """The compiled closed loop of this structure, generated and compiled on first use
    (a few seconds), or :class:`NotCompiled` with ``compile=False``."""
    from ..cgen import compile_run

    key = _structure_key(plant, controller, reference, mode)
    lib = _LIBRARIES.get(key)
    if lib is None:
        if not compile:
            raise NotCompiled("the generated C of this structure is not compiled yet")
        lib = compile_run(plant, controller, reference, mode=mode)
        _LIBRARIES[key] = lib
        while len(_LIBRARIES) > KEPT:
            _LIBRARIES.popitem(last=False)
    _LIBRARIES.move_to_end(key)
    return lib


def refine_for(sim: dict[str, Any]) -> int:
    """RK4 steps of the preview per step of the scenario (see the module docstring)."""
    if sim.get("adaptive"):
        raise NoPreview("an adaptive solver's steps are not the preview's")
    return 1 if sim.get("solver") == "rk4" else REFINE


def _velocities(plant, q, p):
    import jax

    return jax.vmap(plant.velocity)(q, p)


_VELOCITY: list = []


def _velocity(plant, q, p):
    """q̇ at every sample, one program per plant structure (kept by ``filter_jit``)."""
    if not _VELOCITY:
        import equinox as eqx

        _VELOCITY.append(eqx.filter_jit(_velocities))
    return _VELOCITY[0](plant, q, p)


@final
class PreviewBackend(AbstractRunBackend):
    """``simulate``'s states from the compiled loop ``lib`` with ``refine`` RK4 steps per
    step of the run (continuous mode) or per plant step (sampled mode); q̇ from p by the
    plant's own velocity, on the saved samples only."""

    def __init__(self, lib, refine: int) -> None:
        self.lib, self.refine = lib, int(refine)

    def states(self, plant, controller, reference, q0, qd0, *, t1, dt, mode, rate, substeps,
               solver, save_every, x_c0) -> dict[str, Any]:  # fmt: skip
        from ..cgen import gains_of

        k, lib = self.refine, self.lib
        gains = gains_of(controller)
        q0, qd0 = np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float)
        x_c0 = np.asarray(x_c0, dtype=float)
        if mode == "continuous":
            steps = int(round(t1 / dt))
            out = lib.simulate_continuous(dt / k, steps * k, q0, qd0, x_c0, gains)
            rows = slice(None, None, k * int(save_every))
            t = np.arange(steps + 1) * dt
            t[-1] = t1
        else:
            K = int(round(t1 * rate))
            out = lib.simulate_sampled(rate, substeps * k, K, q0, qd0, x_c0, gains)
            rows = slice(None, None, int(save_every))
            t = np.arange(K + 1) / rate
        q, p, u, x_c = (np.asarray(out[name])[rows] for name in ("q", "p", "u", "x_c"))
        qd = np.asarray(_velocity(plant, q, p))
        lim = np.asarray(plant.robot.torque_limits, dtype=float)
        u_applied = np.clip(u, -lim, lim) if plant.saturate else u.copy()
        return dict(t=t[:: int(save_every)], q=q, qd=qd, p=p, u=u, u_applied=u_applied,
                    x_c=x_c, power=np.sum(qd * u_applied, axis=-1))  # fmt: skip
