"""The search space of a law's gains, read from the law's declaration.

Every numeric, non-static field of the controller's class that a scenario table may set
(:func:`armctl.control.parameters`) is a candidate axis.  Its range is, in this order:

* the one given to :func:`armctl.tuning.tune` (``ranges``, ``--range NAME=LO:HI``);
* ``search_hardware`` on an experiment scenario (the hardware plant), where declared;
* ``search``, where declared.

A field declared with :func:`armctl.control.param` but no range is held at the scenario's
value; a field without a declaration has no range, so the tuner asks for one (or for
``hold``).  For the law's saturated gain (``AbstractController.saturated_gain``) the range
is a fraction of the saturation bound (000 eq 5.7), per joint.

Coordinates: one per entry (a matrix gain's diagonal: the scenario files' convention, a
list of n values is the n x n diagonal), mapped from the unit cube log-uniformly when the
range's lower end is positive and uniformly otherwise.  Candidates are set on the
scenario's controller with :func:`equinox.tree_at`, so its other fields, static ones and
its model stay as built.
"""

import dataclasses
import math
from collections.abc import Collection, Mapping, Sequence
from types import ModuleType
from typing import Any, Literal

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .._params import METADATA_KEY, Param, field_parameters
from ..control import AbstractController, parameters
from ..errors import GainError, InputError

#: One candidate: the searched entries of each parameter (a matrix gain's diagonal).
Gains = dict[str, np.ndarray]
#: Search ranges by parameter name, ``(lo, hi)`` in its unit (a fraction of the bound for
#: the saturated gain).
Ranges = Mapping[str, tuple[float, float]]


@dataclasses.dataclass(frozen=True)
class Axis:
    """One searched parameter: ``lo``, ``hi`` per entry in its unit; ``log``: log-uniform."""

    name: str
    shape: Literal["number", "vector", "matrix"]
    lo: np.ndarray
    hi: np.ndarray
    log: bool
    positive: bool
    saturated: bool
    unit: str

    @property
    def size(self) -> int:
        return int(self.lo.size)

    def values(self, x, xp: ModuleType = np):
        """The parameter's entries at unit coordinates ``x`` (..., size); ``xp``: the array
        module (``numpy``, or ``jax.numpy`` where it is differentiated)."""
        lo, hi = xp.asarray(self.lo), xp.asarray(self.hi)
        if self.log:
            return 10.0 ** (xp.log10(lo) + x * (xp.log10(hi) - xp.log10(lo)))
        return lo + x * (hi - lo)

    def unit_of(self, v: np.ndarray) -> np.ndarray:
        """The unit coordinates of entries ``v`` (outside [0, 1] where ``v`` is outside)."""
        v = np.asarray(v, dtype=float).reshape(-1)
        if self.log:
            with np.errstate(divide="ignore", invalid="ignore"):
                lv = np.where(v > 0, np.log10(np.where(v > 0, v, 1.0)), -np.inf)
            a, b = np.log10(self.lo), np.log10(self.hi)
            return (lv - a) / (b - a)
        return (v - self.lo) / (self.hi - self.lo)

    def record(self) -> dict[str, Any]:
        return {"lo": self.lo, "hi": self.hi, "scale": "log" if self.log else "linear",
                "unit": self.unit, "saturated": self.saturated}  # fmt: skip


@dataclasses.dataclass(frozen=True)
class Space:
    """The searched parameters of one law, in field order; the unit cube of ``dim``."""

    law: str
    axes: tuple[Axis, ...]

    @property
    def dim(self) -> int:
        return sum(a.size for a in self.axes)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    @property
    def saturated(self) -> Axis | None:
        return next((a for a in self.axes if a.saturated), None)

    def _slices(self):
        start = 0
        for a in self.axes:
            yield a, slice(start, start + a.size)
            start += a.size

    def gains_at(self, u, xp: ModuleType = np) -> dict[str, Any]:
        """The gains at one point ``u`` (dim,) of the cube, by ``xp`` (see :meth:`Axis.values`)."""
        out = {}
        for a, s in self._slices():
            v = a.values(u[s], xp)
            out[a.name] = v.reshape(()) if a.shape == "number" else v
        return out

    def from_unit(self, u: np.ndarray) -> list[Gains]:
        """Points of the unit cube (k, dim), clipped into it, as candidates."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        return [self.gains_at(row) for row in u]

    def to_unit(self, gains: Mapping[str, np.ndarray]) -> np.ndarray:
        """The point of the cube of ``gains`` (outside [0, 1] where they are outside)."""
        return np.concatenate([a.unit_of(gains[a.name]) for a in self.axes])

    def read(self, controller: AbstractController) -> Gains:
        """The searched entries of ``controller``'s gains (a matrix gain's diagonal)."""
        out = {}
        for a in self.axes:
            v = np.asarray(getattr(controller, a.name), dtype=float)
            out[a.name] = np.diag(v).copy() if a.shape == "matrix" else v.copy()
        return out

    def apply(self, controller: AbstractController, gains: Mapping[str, Any]):
        """``controller`` with ``gains`` set (a matrix gain as the diagonal matrix of its
        entries), its other fields unchanged: :func:`equinox.tree_at`, so traced values work."""
        values = []
        for a in self.axes:
            v = jnp.asarray(gains[a.name], dtype=float)
            values.append(jnp.diag(v) if a.shape == "matrix" else v)
        names = self.names
        return eqx.tree_at(lambda c: [getattr(c, k) for k in names], controller, values)

    def record(self) -> dict[str, dict[str, Any]]:
        return {a.name: a.record() for a in self.axes}


def law_accepts(controller: AbstractController) -> bool:
    """Whether the law's own checks (each class's ``__check_init__``, as at construction)
    accept ``controller``, a candidate set by :meth:`Space.apply`."""
    try:
        for kls in type(controller).__mro__:
            check = vars(kls).get("__check_init__")
            if check is not None:
                check(controller)
    except (GainError, InputError):
        return False
    return True


def _declared(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls) if METADATA_KEY in f.metadata}


def _shape(kind: str, value: Any) -> Literal["number", "vector", "matrix"] | None:
    """How a field's value is searched: one number, its entries, its diagonal; None: not."""
    a = np.asarray(value) if isinstance(value, int | float | np.ndarray | jnp.ndarray) else None
    if a is None or a.dtype.kind != "f":
        return None
    if kind == "matrix" and a.ndim == 2 and a.shape[0] == a.shape[1]:
        return "matrix"
    if a.ndim == 0:
        return "number"
    return "vector" if a.ndim == 1 else None


def tunable(controller: AbstractController) -> dict[str, Param]:
    """The fields of ``controller`` a search may set: numeric, not static, keys of a
    scenario table, and not filled by the law's builder."""
    cls = type(controller)
    keys = parameters(cls)
    out = {}
    for name, p in field_parameters(cls).items():
        if p.static or name not in keys or p.kind not in ("number", "vector", "matrix", "free"):
            continue
        if _shape(p.kind, getattr(controller, name)) is not None:
            out[name] = p
    return out


def _checked_range(law: str, name: str, p: Param, rng: Sequence[float], fraction: bool):
    lo, hi = (float(x) for x in rng)
    where = f"tune: {law}.{name}"
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"{where}: the range {lo:g}:{hi:g} must be finite with LO < HI")
    if fraction and not (0 < lo and hi <= 1):
        raise InputError(
            f"{where}: the range of the saturated gain is a fraction of the saturation bound "
            f"(000 eq 5.7), within (0, 1]; got {lo:g}:{hi:g}"
        )
    if p.positive and lo <= 0:
        raise InputError(f"{where} is declared positive: its range must start above 0, got {lo:g}")
    return lo, hi


def _selected(controller: AbstractController, ranges: Ranges, hold: Collection[str],
              hardware: bool) -> list[tuple[str, Param, float, float]]:  # fmt: skip
    """The searched parameters of ``controller`` and their checked ranges (see
    :func:`declared_space`), in field order."""
    cls = type(controller)
    law = cls.__name__
    params = tunable(controller)
    for name in [*ranges, *hold]:
        if name not in params:
            raise InputError(
                f"tune: {law} has no tunable parameter '{name}'; choose from {', '.join(params)}"
            )
    declared = _declared(cls)
    out, missing = [], []
    for name, p in params.items():
        if name in hold:
            continue
        rng = ranges.get(name) or (p.search_hardware if hardware else None) or p.search
        if rng is None:
            if name not in declared:
                missing.append(name)
            continue
        lo, hi = _checked_range(law, name, p, rng, name == cls.saturated_gain)
        out.append((name, p, lo, hi))
    if missing:
        first = missing[0]
        raise InputError(
            f"tune: {law} declares no search range for {', '.join(missing)}; give one with "
            f"--range {first}=LO:HI (tune(..., ranges=...)) or keep it with --hold {first}"
        )
    if not out:
        raise InputError(
            f"tune: {law} declares no search range for any of its parameters "
            f"({', '.join(params) or 'none'}); give one with --range NAME=LO:HI"
        )
    return out


def check_ranges(controller: AbstractController, ranges: Ranges | None = None,
                 hold: Collection[str] = (), hardware: bool = False) -> None:  # fmt: skip
    """Refuse, in one line, what :func:`declared_space` would refuse before it needs the
    saturation bound: a name that is not a tunable parameter, a bad range, an undeclared
    gain with no range given."""
    _selected(controller, dict(ranges or {}), hold, hardware)


def declared_space(
    controller: AbstractController,
    *,
    bound: np.ndarray | None = None,
    ranges: Ranges | None = None,
    hold: Collection[str] = (),
    hardware: bool = False,
) -> Space:
    """The search space of ``controller``'s law (see the module text).

    ``bound``: the saturation bound of the law's saturated gain (N m per joint; required
    where the law has one); ``ranges`` override declared ranges and add undeclared ones;
    ``hold``: parameters kept at the scenario's value; ``hardware``: prefer
    ``search_hardware``.  Refuses, in one line, a name that is not a tunable parameter, a
    bad range, and an undeclared gain with no range given (:func:`check_ranges`)."""
    cls = type(controller)
    axes = []
    for name, p, lo, hi in _selected(controller, dict(ranges or {}), hold, hardware):
        saturated = name == cls.saturated_gain
        value = np.asarray(getattr(controller, name), dtype=float)
        shape = _shape(p.kind, value)
        assert shape is not None
        size = value.shape[0] if value.ndim else 1
        lo_v, hi_v = np.full(size, lo), np.full(size, hi)
        if saturated:
            if bound is None:
                raise InputError(f"tune: {cls.__name__}.{name} needs its saturation bound")
            b = np.asarray(bound, dtype=float).reshape(-1)
            if not np.all(b > 0):
                raise InputError(
                    f"tune: the saturation bound on {name} is not positive "
                    f"({np.round(b, 4).tolist()}): gravity and feed-forward already use the "
                    "whole torque limit"
                )
            lo_v, hi_v = lo * b, hi * b
        axes.append(Axis(name, shape, lo_v, hi_v, bool(lo > 0), p.positive, saturated, p.unit))
    return Space(law=cls.__name__, axes=tuple(axes))


def parse_ranges(texts: Sequence[str]) -> dict[str, tuple[float, float]]:
    """``["NAME=LO:HI", ...]`` (``--range``) as ``{NAME: (LO, HI)}``; one line for a bad one."""
    out: dict[str, tuple[float, float]] = {}
    for text in texts:
        name, eq, rest = text.partition("=")
        lo, colon, hi = rest.partition(":")
        try:
            if not (eq and colon and name.strip()):
                raise ValueError
            out[name.strip()] = (float(lo), float(hi))
        except ValueError:
            raise InputError(f"--range '{text}': expected NAME=LO:HI (e.g. K=1:1000)") from None
    return out
