"""One sampled-data period: measure -> control -> hold -> step the plant.

A digital controller runs once per period T_s: it reads the sensors at t_k = k T_s, computes
u_k and its state's rate, and the actuators hold u_k until t_{k+1} (zero-order hold) while
the plant moves; the controller state takes one forward-Euler step, as a real-time
implementation does::

    u_k, x_c,k+1 = control_step(controller, t_k, measurement_k, reference_k, x_c,k, T_s)
    q_k+1, p_k+1 = hold_step(dynamics, solver, t_k, T_s, substeps, q_k, p_k, u_k)

Every sampled-data loop in armctl is built from these two functions: ``simulate``'s
sampled mode, the drawing loop (the contact torque in ``dynamics``), the simulated
hardware backend (counts turned into torques before the hold) and the batched stand-in of
the real-time loop used for tuning.
"""

from collections.abc import Callable

import diffrax
import jax
import jax.numpy as jnp

from ._solvers import fixed_step_scan, get_solver


def control_step(controller, t, measurement, reference_sample, x_c, Ts):
    """The controller at one sample: ``(u, x_c + T_s x_c_dot)`` (N m; the next state)."""
    u, x_c_dot = controller(t, measurement, reference_sample, x_c)
    return u, x_c + Ts * x_c_dot


def hold_step(
    dynamics: Callable, solver: str, t, Ts, substeps: int, q, p, u
) -> tuple[jnp.ndarray, jnp.ndarray]:
    """(q, p) one period ``Ts`` later with the torque ``u`` held: ``substeps`` fixed steps
    of ``solver`` of ``dynamics(t, q, p, u) -> (qd, pdot)``."""
    term = diffrax.ODETerm(lambda t_, y, u_: dynamics(t_, y[0], y[1], u_))
    (q1, p1), _ = fixed_step_scan(
        term, get_solver(solver), t, Ts / substeps, substeps, (q, p), args=u
    )
    return q1, p1


def hold_step_work(
    dynamics: Callable, solver: str, t, Ts, substeps: int, q, p, u
) -> tuple[jnp.ndarray, jnp.ndarray, jnp.ndarray]:
    """:func:`hold_step` that also integrates powers over the hold: ``dynamics(t, q, p, u)
    -> (qd, pdot, power)`` with ``power`` (m,) in W; returns ``(q1, p1, w)``, ``w`` (m,) the
    work of each power over the period, J, from the same solver stages as (q, p) (the
    plant's friction and the canvas's work for :func:`armctl.sim.energy_record`)."""

    def rhs(t_, y, u_):
        qd, pdot, power = dynamics(t_, y[0], y[1], u_)
        return qd, pdot, power

    w0 = jnp.zeros(jax.eval_shape(lambda: dynamics(t, q, p, u)[2]).shape)
    term = diffrax.ODETerm(rhs)
    (q1, p1, w), _ = fixed_step_scan(
        term, get_solver(solver), t, Ts / substeps, substeps, (q, p, w0), args=u
    )
    return q1, p1, w


def plant_dynamics(plant) -> Callable:
    """``dynamics(t, q, p, u)`` of a :class:`~armctl.sim.Plant` (time-invariant)."""
    return lambda t, q, p, u: plant.dynamics(q, p, u)
