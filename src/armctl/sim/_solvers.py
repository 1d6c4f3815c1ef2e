"""Integrators by name, all diffrax solvers.

``rk4`` is the classical 4th-order Runge-Kutta method, declared as a diffrax
Butcher tableau (diffrax ships no classical RK4); it is for fixed steps only.
``dopri8`` is the Dormand-Prince 8(7) pair that Simulink's ``ode8`` uses
(000 Appendix E: fixed step 5 ms).
"""

from collections.abc import Callable
from typing import ClassVar

import diffrax
import numpy as np
from diffrax._local_interpolation import ThirdOrderHermitePolynomialInterpolation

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
