"""The passive inverse-free form's drive: a virtual point on the curve, a state with its own
storage and its own damping.

The pull onto the curve and the drive along it are one potential of the pen's in-plane
point y and a point c(s) of the curve at the unwrapped arc length s, the controller's state,

    Phi(y, s) = (F_max / lambda) ln cosh(lambda |y - c(s)|) - f s,   lambda = k_p / F_max:

a log-cosh spring (001 (3.6), in its radial form) from the pen to the point, and the drive
f as a force that pulls the point forward along the arc.  The point has no mass; it moves
along the curve against a damper b (N s/m),

    b sdot = -dPhi/ds = f + F_max tanh(lambda d) (e . t) / d,   e = y - c(s), d = |e|,

(t the unit tangent at s) and the pen feels the spring, F_y = -grad_y Phi =
-F_max tanh(lambda d) e / d.  With V = 1/2 qdot^T M qdot + Phi + U_w + U_o,

    Vdot = qdot^T tau + grad_y Phi . ydot + (dPhi/ds) sdot + ... = -qdot^T C_d qdot
           - xdot^T D xdot - (plant friction) - b sdot^2 <= 0

(001 (3.10) with the gyroscopic force, Lemma 3.1): the drive is the gradient of a potential
that V counts, and the point's own damping b sdot^2 is dissipation, so the closed loop is
passive by construction, on the curve and away from it, at the polygon's corners as
anywhere (Phi is a function of (y, s); there is no nearest point in it).  In steady motion
the point leads the pen by the stretch at which the spring's pull along the curve is
f - b v (a few millimetres near the curve), and the pen moves at the speed where the
damping of the pen and of the point together balance f.  Where the curve turns back (the
heart's cusps) the spring pulls the point back until the pen has come round: the point
does not jump across.

In the sampled loop the point moves by forward Euler, s_k+1 = s_k - (T_s / b) dPhi/ds at
(y_k, s_k), stable for T_s k_p / b < 2 (the spring's stiffness along the curve is k_p);
the work of its damper is then -(b / T_s) (s_k+1 - s_k)^2 <= 0 exactly.

**Corners.**  Where the polygon turns sharply (the heart's cusps: the curve's tangent
reverses there) dPhi/ds jumps, and a step across the jump would use the slope of one side
for the whole step (at the cusp the error is tens of millijoules).  So a step that would
cross a corner (:attr:`~armctl.references.ClosedCurveField.corners`) ends on it, and the
point waits there until the pen has come round to within :data:`CORNER_RELEASE` of it (at
a cusp the curve's return branch runs right past the pen, and a point let go early would
leap up it and the pen cut the tip); then it moves on the side whose slope descends
(forward if dPhi/ds < 0 on the next segment, back if dPhi/ds > 0 on the previous one), or
stays, where neither does.  Every step then lies on one smooth piece of Phi, the damper's
work, (dPhi/ds) step, stays <= 0, and a point that waits does no work at all: the rule
keeps the loop passive.
"""

import jax.numpy as jnp
from jaxtyping import Array, Float

from ..references import ClosedCurveField, CurvePoint


def _log_cosh(z):
    """ln cosh z without overflow."""
    z = jnp.abs(z)
    return z + jnp.log1p(jnp.exp(-2.0 * z)) - jnp.log(2.0)


#: A point on a corner moves on once the pen is this close to the corner, m.
CORNER_RELEASE = 3e-4


def _spring(d, max_force, stiffness):
    """F_max tanh(lambda d) / d (N/m), its limit k_p at d = 0: the spring's force per metre."""
    F = jnp.asarray(max_force, dtype=float)
    lam = jnp.asarray(stiffness, dtype=float) / F
    return jnp.where(d > 0, F * jnp.tanh(lam * d) / jnp.where(d > 0, d, 1.0), F * lam)


def point_potential(
    field: ClosedCurveField, y: Float[Array, "2"], s, *, max_force, stiffness, drive
) -> tuple[Float[Array, ""], Float[Array, "2"], Float[Array, ""], CurvePoint]:
    """``(Phi, dPhi/dy, dPhi/ds, c(s))`` at the pen's point y and the point's arc length s
    (J, N, N; the curve point with its tangent and its distance from y)."""
    cp = field.at(s)
    e = jnp.asarray(y, dtype=float) - cp.point
    d = jnp.sqrt(e @ e)
    F = jnp.asarray(max_force, dtype=float)
    lam = jnp.asarray(stiffness, dtype=float) / F
    g = _spring(d, F, stiffness)
    phi = F / lam * _log_cosh(lam * d) - drive * s
    point = CurvePoint(sigma=cp.sigma, point=cp.point, tangent=cp.tangent, distance=d)
    return phi, g * e, -g * (e @ cp.tangent) - drive, point


def point_update(
    field: ClosedCurveField,
    y: Float[Array, "2"],
    s,
    *,
    max_force,
    stiffness,
    drive,
    damping,
    period,
) -> tuple[Float[Array, ""], Float[Array, "2"], Float[Array, ""], Float[Array, ""], CurvePoint]:
    """``(Phi, dPhi/dy, dPhi/ds, step, c(s))`` at (y, s): the point's next step along the
    curve (m) by forward Euler with the corners of the module docstring, and the slope
    (N) it took (its damper's work over the step is ``slope * step``)."""
    tol = 1e-9  # m: a point this close to a corner is on it (the landing is exact)
    before, vb, after, va = field.corners_around(s)
    on_b, on_a = s - before < tol, after - s < tol
    at_corner = on_b | on_a
    s_c = jnp.where(on_a, after, before)
    v = jnp.where(on_a, va, vb)
    s = jnp.where(at_corner, s_c, s)
    phi, grad, slope, cp = point_potential(
        field, y, s, max_force=max_force, stiffness=stiffness, drive=drive
    )
    # at a corner: the vertex, with the slopes of the segments on either side
    e = jnp.asarray(y, dtype=float) - field.points[v]
    g = _spring(jnp.sqrt(e @ e), max_force, stiffness)
    right = -g * (e @ field.segment_tangent(v)) - drive
    left = -g * (e @ field.segment_tangent(v - 1)) - drive
    corner_slope = jnp.where(right < 0, right, jnp.where(left > 0, left, 0.0))
    # it waits on the corner until the pen has come round to it
    corner_slope = jnp.where(e @ e <= CORNER_RELEASE**2, corner_slope, 0.0)
    slope = jnp.where(at_corner, corner_slope, slope)
    step = -period / damping * slope
    # a step ends on the next corner ahead, or on the last one behind
    _, _, ahead, _ = field.corners_around(s + tol)
    back, _, _, _ = field.corners_around(s - tol)
    step = jnp.clip(step, back - s, ahead - s)
    return phi, grad, slope, step, cp
