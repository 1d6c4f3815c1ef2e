"""Integrators by name, all diffrax solvers.

``rk4`` is the classical 4th-order Runge-Kutta method, declared as a diffrax
Butcher tableau (diffrax ships no classical RK4); it is for fixed steps only.
``dopri8`` is the Dormand-Prince 8(7) pair that Simulink's ``ode8`` uses
(000 Appendix E: fixed step 5 ms).
"""

from collections.abc import Callable
from typing import ClassVar

import diffrax
import jax
import jax.numpy as jnp
import numpy as np
from diffrax._local_interpolation import ThirdOrderHermitePolynomialInterpolation
from jaxtyping import ArrayLike, Float

from ..errors import unknown

_rk4_tableau = diffrax.ButcherTableau(
    a_lower=(np.array([0.5]), np.array([0.0, 0.5]), np.array([0.0, 0.0, 1.0])),
    b_sol=np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6]),
    # embedded midpoint rule; only meaningful as an error estimate, rk4 is fixed-step here
    b_error=np.array([1 / 6, 1 / 3 - 1.0, 1 / 3, 1 / 6]),
    c=np.array([0.5, 0.5, 1.0]),
)


class RK4(diffrax.AbstractERK):
    """Classical 4th-order Runge-Kutta (fixed step)."""

    tableau: ClassVar[diffrax.ButcherTableau] = _rk4_tableau
    interpolation_cls: ClassVar[Callable[..., ThirdOrderHermitePolynomialInterpolation]] = (
        ThirdOrderHermitePolynomialInterpolation.from_k
    )

    def order(self, terms):
        del terms
        return 4


SOLVERS: dict[str, Callable[[], diffrax.AbstractSolver]] = {
    "euler": diffrax.Euler,
    "heun": diffrax.Heun,
    "rk4": RK4,
    "tsit5": diffrax.Tsit5,
    "dopri5": diffrax.Dopri5,
    "dopri8": diffrax.Dopri8,
}
ADAPTIVE = ("heun", "tsit5", "dopri5", "dopri8")


def get_solver(name: str) -> diffrax.AbstractSolver:
    """A diffrax solver by name (see :data:`SOLVERS`)."""
    if name not in SOLVERS:
        raise unknown("solver", name, SOLVERS)
    return SOLVERS[name]()


def fixed_step_scan(
    term, solver, t0: Float[ArrayLike, ""], dt: float, nsteps: int, y0, args=None, save_every: int = 1,
    report=None, report_every: int = 0,
):  # fmt: skip
    """Integrate ``nsteps`` fixed steps with a diffrax solver's own ``step``, in one ``lax.scan``.

    For fixed steps this avoids ``diffeqsolve``'s adaptive while-loop, checkpointing
    and dense-output machinery: one step is traced once and XLA fuses it.  Returns the
    states after every ``save_every``-th step (shape (nsteps // save_every, ...)).
    ``report(t)``, when given, is called on the host with the time reached every
    ``report_every`` saved blocks (progress of a long run; the numbers are unchanged).
    """
    state = solver.init(term, t0, t0 + dt, y0, args)

    def one(carry, k):
        y, st = carry
        t = t0 + k * dt
        y1, _, _, st1, _ = solver.step(term, t, t + dt, y, args, st, made_jump=False)
        return (y1, st1), None

    def block(carry, j):
        ks = j * save_every + jnp.arange(save_every, dtype=float)
        carry, _ = jax.lax.scan(one, carry, ks)
        if report is not None and report_every > 0:
            t_done = t0 + (j + 1.0) * save_every * dt
            jax.lax.cond(j % report_every == 0, lambda x: jax.debug.callback(report, x),
                         lambda x: None, t_done)  # fmt: skip
        return carry, carry[0]

    nblocks = nsteps // save_every
    (y, _), ys = jax.lax.scan(block, (y0, state), jnp.arange(nblocks, dtype=float))
    return y, ys
