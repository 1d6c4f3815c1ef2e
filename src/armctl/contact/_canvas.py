"""The canvas: a compliant plane the marker presses on, and the marker holder's spring.

:class:`Canvas` is the whiteboard of 000 section 5.3.5: a plane (a
:class:`~armctl.references.CanvasFrame`, possibly misplaced by ``offset`` metres along its
normal, the disturbance the thesis could not avoid), with a penalty contact law (normal
stiffness and damping, zero force when apart) and Coulomb friction regularised near zero
slip speed.

:class:`MarkerHolder` is the holder of Figure 5.15: the marker slides along its own axis in
the holder and "a spring was added between the marker and the gripper" (L1501).  The marker
is massless; its free tip sticks out ``extension`` metres past the robot's tool point
along the marker axis; the spring (``stiffness``, ``preload``) compresses by up to
``travel`` metres, after which the marker sits on its end stop and the holder is rigid.

Neither the whiteboard's nor the spring's numbers are in the thesis; the defaults are
assumptions, chosen to be plausible for a felt marker on a whiteboard and a soft holder
spring, and so that a canvas misplaced by a few millimetres either loses the marker or
bottoms it out, the two failures of section 5.3.5 (see ``docs/drawing.md``).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._types import as_float
from ..errors import InputError
from ..references import CanvasFrame


def _positive(value, name: str, what: str, allow_zero: bool = False) -> None:
    if isinstance(value, jax.core.Tracer):
        return
    v = float(np.asarray(value))
    ok = v >= 0 if allow_zero else v > 0
    if not (np.isfinite(v) and ok):
        sign = "non-negative" if allow_zero else "positive"
        raise InputError(f"{what}: '{name}' must be a finite {sign} number, got {value!r}")


class Canvas(eqx.Module):
    """A compliant plane.

    **Fields:**

    - ``frame``: the plane where it is meant to be (normal into the board);
    - ``offset``: how far it actually is from there along the normal, m (> 0: farther from
      the arm); a traced array, so runs at several offsets share one compilation;
    - ``stiffness`` k_c (N/m) and ``damping`` b_c (N s/m) of the penalty normal force
      ``F_n = max(0, k_c d + b_c d_dot)`` for a tip ``d`` metres behind the surface;
    - ``friction`` mu (Coulomb coefficient) and ``slip_velocity`` (m/s): the tangential
      force is ``-mu F_n v_t / sqrt(|v_t|^2 + slip_velocity^2)``, Coulomb above a few
      ``slip_velocity`` and viscous-like below (no stick-slip state);
    - ``tilt``: (a, b) rad, the surface turned about the frame's u axis by a and then about
      its v axis by b (a misplaced orientation; the thesis found the drawing "could be
      greatly improved by altering the orientation of the canvas", section 5.3.7);
    - ``present_from``: time (s) from which the canvas is in place (the thesis measured the
      sensors' undisturbed means during the first circle, (5.25), without it);
    - ``arrival`` (s) and ``approach`` (m): the canvas is brought in along its normal from
      ``approach`` metres behind its place over the ``arrival`` seconds before
      ``present_from`` (0: it appears at once), as a person places a board.
    """

    frame: CanvasFrame = eqx.field(default_factory=CanvasFrame)
    offset: Float[Array, ""] = eqx.field(default=0.0, converter=as_float)
    stiffness: Float[Array, ""] = eqx.field(default=2.0e4, converter=as_float)
    damping: Float[Array, ""] = eqx.field(default=30.0, converter=as_float)
    friction: Float[Array, ""] = eqx.field(default=0.3, converter=as_float)
    slip_velocity: Float[Array, ""] = eqx.field(default=1.0e-3, converter=as_float)
    tilt: Float[Array, "2"] = eqx.field(default=(0.0, 0.0), converter=as_float)
    present_from: Float[Array, ""] = eqx.field(default=0.0, converter=as_float)
    arrival: Float[Array, ""] = eqx.field(default=0.0, converter=as_float)
    approach: Float[Array, ""] = eqx.field(default=0.02, converter=as_float)

    def __check_init__(self):
        _positive(self.arrival, "arrival", "canvas", allow_zero=True)
        _positive(self.approach, "approach", "canvas", allow_zero=True)
        if self.tilt.shape != (2,):
            raise InputError("canvas: 'tilt' must be two angles (about u, about v), rad")
        _positive(self.stiffness, "stiffness", "canvas")
        _positive(self.damping, "damping", "canvas", allow_zero=True)
        _positive(self.friction, "friction", "canvas", allow_zero=True)
        _positive(self.slip_velocity, "slip_velocity", "canvas")
        if not isinstance(self.offset, jax.core.Tracer) and not np.isfinite(float(self.offset)):
            raise InputError("canvas: 'offset' must be a finite number of metres")

    @property
    def normal(self) -> Float[Array, "3"]:
        """The actual surface's unit normal (into the board), after ``tilt``."""
        a, b = self.tilt[0], self.tilt[1]
        f = self.frame
        return jnp.cos(a) * (jnp.cos(b) * f.normal + jnp.sin(b) * f.u_axis) - jnp.sin(a) * f.v_axis

    @property
    def point(self) -> Float[Array, "3"]:
        """A point of the actual surface: the frame's origin moved by ``offset``."""
        return self.frame.origin + self.offset * self.frame.normal

    def present(self, t) -> Array:
        """Whether the canvas is there (in place or arriving) at time t."""
        return jnp.asarray(t) >= self.present_from - self.arrival

    def offset_at(self, t) -> Float[Array, ""]:
        """The offset at time t: ``offset`` plus what is left of the approach."""
        left = jnp.clip(
            (self.present_from - jnp.asarray(t)) / jnp.maximum(self.arrival, 1e-12), 0.0, 1.0
        )
        return self.offset + jnp.where(self.arrival > 0, left, 0.0) * self.approach

    def depth(self, p: Float[Array, "... 3"], t=None) -> Float[Array, "..."]:
        """How far the points ``p`` are behind the actual surface (at time t), m (< 0: in front)."""
        off = self.offset if t is None else self.offset_at(t)
        point = self.frame.origin + off * self.frame.normal
        return (jnp.asarray(p) - point) @ self.normal


class MarkerHolder(eqx.Module):
    """The marker, its holder and the spring between them (000 section 5.3.5, Figure 5.15).

    **Fields:**

    - ``axis``: the marker's direction in the tool frame (unit; default the tool's x axis,
      along the PERA's lower arm and hand, so the marker points where the arm points);
    - ``extension``: how far the free (uncompressed) tip sticks out past the tool point
      along ``axis``, m;
    - ``stiffness`` k_s (N/m), ``preload`` (N) and ``travel`` (m) of the holder spring;
    - ``ink_threshold``: the normal force above which the marker leaves ink, N.
    """

    axis: Float[Array, "3"] = eqx.field(default=(1.0, 0.0, 0.0), converter=as_float)
    extension: Float[Array, ""] = eqx.field(default=4.0e-3, converter=as_float)
    stiffness: Float[Array, ""] = eqx.field(default=300.0, converter=as_float)
    preload: Float[Array, ""] = eqx.field(default=0.0, converter=as_float)
    travel: Float[Array, ""] = eqx.field(default=5.0e-3, converter=as_float)
    ink_threshold: Float[Array, ""] = eqx.field(default=0.2, converter=as_float)

    def __check_init__(self):
        if self.axis.shape != (3,):
            raise InputError("marker: 'axis' must be 3 numbers (a direction in the tool frame)")
        if (
            not isinstance(self.axis, jax.core.Tracer)
            and abs(float(jnp.linalg.norm(self.axis)) - 1) > 1e-9
        ):
            raise InputError("marker: 'axis' must be a unit vector")
        _positive(self.stiffness, "stiffness", "marker")
        _positive(self.preload, "preload", "marker", allow_zero=True)
        _positive(self.travel, "travel", "marker", allow_zero=True)
        _positive(self.ink_threshold, "ink_threshold", "marker", allow_zero=True)
        if not isinstance(self.extension, jax.core.Tracer) and not np.isfinite(
            float(self.extension)
        ):
            raise InputError("marker: 'extension' must be a finite number of metres")

    @property
    def max_spring_force(self) -> Float[Array, ""]:
        """The spring force at the end stop, N: beyond it the canvas's stiffness takes over."""
        return self.preload + self.stiffness * self.travel
