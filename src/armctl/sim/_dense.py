"""A fixed-step run between its saved steps: its dense output on a finer grid.

A peak (of the torque, of an error) that falls between two 5 ms steps is missed by the
saved samples: 001 Figure 4.2's start-up torque peak lies between two of them, and reads
about 4 % low on the 5 ms grid against a 1 ms run.  :func:`dense_trajectory` evaluates the run at ``refine`` points per step
on the cubic Hermite interpolant of the steps (the state and its derivative, the closed
loop's right-hand side, at both ends of each step: diffrax's dense output for rk4), then
the controller there, so peak metrics can be read on the finer grid while the saved grid
stays what the data file holds.  The Hermite interpolant costs one right-hand side per
saved step, where taking each dopri8 step again for its own interpolant costs thirteen
(and as much compilation as the run itself).
"""

import functools

import jax
import jax.numpy as jnp
import numpy as np

from .._programs import compiled
from ..control import reset_times
from ..robots import end_effector_position, end_effector_rotation
from ._simulate import _derived_jit, closed_loop_control, reference_sample
from ._trajectory import Trajectory

#: points per saved step at which :func:`dense_trajectory` evaluates the run by default
REFINE = 5


def refine_grid(t, y, f, refine: int, hold=None):
    """Samples ``y`` (K+1, ...) at times ``t`` (K+1,) with their time derivatives ``f``,
    and ``refine - 1`` points of the cubic Hermite interpolant inside each step between
    them: times (K refine + 1,) and values (K refine + 1, ...), the saved samples kept.

    ``hold`` (K,) bool: steps whose inner points take their start's time and value (a
    jump at the step's end, which the interpolant would smear).
    """
    t, y, f = jnp.asarray(t), jnp.asarray(y), jnp.asarray(f)
    K = t.shape[0] - 1
    hold = jnp.zeros(K, dtype=bool) if hold is None else jnp.asarray(hold)
    h = jnp.diff(t)
    s = jnp.arange(1, refine, dtype=float) / refine
    lead = (1,) * (y.ndim - 1)
    w00, w10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    w01, w11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    col = [c.reshape((1, -1) + lead) for c in (w00, w10, w01, w11)]
    hh = h.reshape((-1, 1) + lead)
    a, b, da, db = y[:-1, None], y[1:, None], f[:-1, None], f[1:, None]
    inner = col[0] * a + col[1] * hh * da + col[2] * b + col[3] * hh * db
    inner = jnp.where(hold.reshape((-1, 1) + lead), jnp.broadcast_to(a, inner.shape), inner)
    inner_t = jnp.where(hold[:, None], t[:-1, None], t[:-1, None] + h[:, None] * s[None, :])

    def merge(saved, ins):  # per step: the saved sample, then its inner points; the last
        both = jnp.concatenate([saved[:-1, None], ins], axis=1)
        flat = both.reshape((both.shape[0] * both.shape[1], *saved.shape[1:]))
        return jnp.concatenate([flat, saved[-1:]])

    return merge(t, inner_t), merge(y, inner)


def _dense(plant, controller, reference, t, q, p, x, reset, refine: int):
    def control(t_, q_, p_, x_):
        return closed_loop_control(plant, controller, reference, t_, q_, p_, x_)

    def rhs(t_, q_, p_, x_):
        u, x_dot = control(t_, q_, p_, x_)
        qd, pdot = plant.dynamics(q_, p_, u)
        return qd, pdot, x_dot

    fq, fp, fx = jax.vmap(rhs)(t, q, p, x)
    # a step that ends at a phase switch (x_c jumps to 0 there) keeps its start's values
    T, Q = refine_grid(t, q, fq, refine, reset)
    _, P = refine_grid(t, p, fp, refine, reset)
    _, X = refine_grid(t, x, fx, refine, reset)
    u = jax.vmap(lambda *a: control(*a)[0])(T, Q, P, X)
    qd = jax.vmap(plant.velocity)(Q, P)
    applied = jax.vmap(plant.applied_torque)(u)
    return dict(
        t=T, q=Q, qd=qd, p=P, u=u, u_applied=applied, x_c=X, power=jnp.sum(qd * applied, -1),
        **jax.vmap(functools.partial(_geometry, plant, controller, reference))(T, Q, qd, X),
    )  # fmt: skip


#: jitted as ``equinox.filter_jit`` (python values, ``refine``, are static), its program kept
_dense_jit = compiled(_dense)


def _geometry(plant, controller, reference, t, q, qd, x):
    """What peak metrics read besides the states: the reference, the end-effector pose and
    the work checks (the storage functions and P are left to the Trajectory's derive)."""
    ref = reference_sample(reference, t)
    nan = jnp.full_like(q, jnp.nan)
    qr, qdr, qddr = (ref.q, ref.qd, ref.qdd) if ref is not None else (nan, nan, nan)
    checks = controller.work_terms
    terms = list(checks(t, q, qd, ref, x)) if checks is not None else []
    work = jnp.stack([qd @ tau for tau in terms]) if terms else jnp.zeros((0,))
    return dict(
        q_ref=qr,
        qd_ref=qdr,
        qdd_ref=qddr,
        ee=end_effector_position(plant.robot, q),
        ee_rotation=end_effector_rotation(plant.robot, q),
        work_checks=work,
    )


def dense_trajectory(
    plant, controller, reference, traj: Trajectory, *, dt: float, refine: int = REFINE
) -> Trajectory | None:
    """The run ``traj`` of :func:`~armctl.sim.simulate` (continuous mode, fixed steps of
    ``dt`` s, every step saved) at ``refine`` points per step: the saved samples and
    ``refine - 1`` points of each step's cubic Hermite interpolant between them, with the
    controller's torque there (the derived quantities on first read, as any Trajectory).

    The interpolant is third order: on Figure 4.2's run (5 ms dopri8 steps, refine 5) its
    peak torque is a 1 ms run's to 0.1 % (``tests/sim/test_dense.py``), where the saved
    grid's is 4 % low.  A
    step that ends at a phase switch keeps its start's values (x_c jumps there).  ``None``
    where the saved samples are not the integrator's steps (adaptive steps, ``save_every``
    > 1, a run of one sample): the saved grid is then all there is.
    """
    t = np.asarray(traj.t, dtype=float)
    if t.size < 2 or refine < 2 or not np.allclose(np.diff(t), dt, rtol=1e-6, atol=1e-12):
        return None
    switches = [r for r in reset_times(controller, reference) if t[0] < r <= t[-1]]
    ends = t[1:]
    reset = np.zeros(ends.shape, dtype=bool)
    for r in switches:
        reset |= np.abs(ends - r) < 1e-9 * max(1.0, abs(r))
    out = _dense_jit(
        plant, controller, reference, traj.t, traj.q, traj.p, traj.x_c, jnp.asarray(reset),
        int(refine),
    )  # fmt: skip
    return Trajectory(
        **out,
        diverged_at=jnp.asarray(np.nan),
        robot=traj.robot,
        law=traj.law,
        mode=traj.mode,
        derive=functools.partial(_derived_jit, plant, controller, reference),
    )
