"""The studio's controls: one per editable entry of a scenario, read from the law's declaration.

The controls of the law are built from the scenario's registry entry
(``scn.controller_type.params``: each parameter's :class:`armctl.control.Param`, declared on
the class's fields with :func:`armctl.control.param`, or read from their annotations), the
same declaration that the scenario file's keys, ``--set`` and the tuner read; a shipped law
and a user's own law (``type = "my_laws.py:MyLaw"``) are read alike.  Those of the
reference likewise (``scn.reference_type.params``).

A gain that is a vector or a matrix over the joints gets one control per joint (a matrix
written as its diagonal); a full matrix written as rows is one text control holding the
rows.  The range of a numeric control is the declared search range (log-scaled when its
lower end is positive), widened to hold the scenario's own value; for the gain that a
saturation bound applies to (``saturated_gain``) the declared range is a fraction of the
bound, and the range reaches a quarter past it, so the slider can pass the bound, with a
warning (:func:`bound_warning`).
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

#: how far past the saturation bound the slider of the saturated gain reaches (a fraction)
PAST_BOUND = 0.25
#: the range of a number with no declared range: this factor either side of its value
UNDECLARED_SPAN = 10.0


@dataclass(frozen=True)
class Control:
    """One editable entry of the scenario.

    - ``section``, ``key``, ``index``: where the value lives in the scenario table
      (``index``: the entry of a per-joint list, ``None`` for the whole value).
    - ``kind``: ``"number"`` (a slider and a number field), ``"int"``, ``"bool"``,
      ``"choice"`` or ``"text"`` (a TOML value, such as a full matrix).
    - ``lo``, ``hi``: the allowed range of a number (inclusive), in ``unit``; ``log``: the
      slider moves in log10.
    - ``positive``: > 0 is required; ``static``: changing it changes the compiled program
      (a slow control, applied on release); ``bound``: the saturation bound of this entry,
      where one applies (N m).
    """

    section: str
    key: str
    index: int | None
    label: str
    kind: str
    unit: str = ""
    doc: str = ""
    lo: float | None = None
    hi: float | None = None
    log: bool = False
    positive: bool = False
    static: bool = False
    choices: tuple[str, ...] = ()
    bound: float | None = None
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def name(self) -> str:
        """``section.key`` or ``section.key.i`` (1-based entry), as ``--set`` writes it."""
        tail = "" if self.index is None else f".{self.index + 1}"
        return f"{self.section}.{self.key}{tail}"


def _range(p: Any, values: list[float], bound: float | None) -> tuple[float, float, bool]:
    """(lo, hi, log) of a number control holding ``values`` (the scenario's entries)."""
    finite = [v for v in values if math.isfinite(v)]
    if p.search is not None:
        lo, hi = float(p.search[0]), float(p.search[1])
        if bound is not None and bound > 0:
            lo, hi = lo * bound, bound * (1.0 + PAST_BOUND)
    elif finite and min(finite) > 0:
        lo, hi = min(finite) / UNDECLARED_SPAN, max(finite) * UNDECLARED_SPAN
    elif finite:
        m = max(abs(v) for v in finite) or 1.0
        lo, hi = -UNDECLARED_SPAN * m, UNDECLARED_SPAN * m
    else:
        lo, hi = 0.0, 1.0
    if finite:
        lo, hi = min(lo, *finite), max(hi, *finite)
    log = lo > 0 and hi / lo > 20.0
    return lo, hi, log


def _entries(value: Any) -> list[float] | None:
    """The numbers of a number or a flat list; None for anything else (rows, strings)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        return [float(value)]
    if (
        isinstance(value, list)
        and value
        and all(isinstance(x, int | float) and not isinstance(x, bool) for x in value)
    ):
        return [float(x) for x in value]
    return None


#: the kinds of parameter that choose the program's structure (a Python value, not an array
#: the compiled program takes): a new value compiles a new program
STRUCTURAL_KINDS = ("bool", "str", "int")


def param_controls(
    section: str,
    params: Mapping[str, Any],
    raw: dict[str, Any],
    resolved: dict[str, Any],
    saturated: str | None = None,
    bounds: list[float] | None = None,
    slow: bool = False,
) -> list[Control]:
    """The controls of a section's declared parameters (``params``: name -> ``Param``), in
    declaration order.

    ``raw``, ``resolved``: the scenario table as written and as resolved (a value written is
    shown, else its default); ``saturated``: the parameter the saturation bound applies to,
    ``bounds`` the bound per joint where known; ``slow``: every control is a slow one (the
    reference: a new value may move the saturation bound).  A parameter that is a table of
    phases, or free (no declared kind), or has no value, gets no control.
    """
    table = raw.get(section, {})
    values = resolved.get(section, {})
    out: list[Control] = []
    for name, p in params.items():
        value = table.get(name, values.get(name))
        static = slow or p.static or p.kind in STRUCTURAL_KINDS
        common = {"unit": p.unit, "doc": p.doc, "static": static, "positive": p.positive}
        if p.kind == "bool":
            out.append(Control(section, name, None, name, "bool", **common))
            continue
        if p.kind == "str" or p.choices:
            if value is not None or p.choices:
                out.append(Control(section, name, None, name, "choice", **common,
                                   choices=tuple(p.choices)))  # fmt: skip
            continue
        numeric = p.kind in ("number", "vector", "matrix", "number_or_vector", "int")
        entries = _entries(value)
        if not numeric or value is None:
            continue
        if entries is None:  # a full matrix written as rows: one text control
            out.append(Control(section, name, None, name, "text", **common))
            continue
        per = name == saturated and bounds is not None
        for i, v in enumerate(entries):
            b = float(bounds[i]) if per and bounds is not None and i < len(bounds) else None
            lo, hi, log = _range(p, [v], b)
            index = None if isinstance(value, int | float) else i
            out.append(Control(section, name, index, name if index is None else f"{name}_{i + 1}",
                               "int" if p.kind == "int" else "number", **common, lo=lo, hi=hi,
                               log=log, bound=b))  # fmt: skip
    return out


def gain_controls(
    scn: Any, raw: dict[str, Any], bounds: list[float] | None = None
) -> list[Control]:
    """The controls of the law's parameters (``[controller]``): its registry entry's
    declared parameters (``scn.controller_type.params``), the saturated gain's entries
    with their bound (``bounds``, per joint, where known)."""
    entry = scn.controller_type
    return param_controls("controller", entry.params, raw, scn.data, entry.saturated_gain, bounds)


def setting_controls(scn: Any, raw: dict[str, Any]) -> list[Control]:
    """The reference's parameters, the initial state and the duration (slow controls: each
    may change the compiled program or the saturation bound)."""
    out = param_controls("reference", scn.reference_type.params, raw, scn.data, slow=True)
    limits = [tuple(map(float, r)) for r in _joint_limits(scn)]
    for which, doc in (("q", "initial joint positions, rad"), ("qd", "initial velocities, rad/s")):
        for i, v in enumerate(scn.data["initial"][which]):
            if which == "q" and i < len(limits):
                lo, hi = limits[i]
            else:
                lo, hi = -10.0, 10.0
            lo, hi = min(lo, v), max(hi, v)
            out.append(
                Control(
                    "initial",
                    which,
                    i,
                    f"{which}0_{i + 1}",
                    "number",
                    unit="rad" if which == "q" else "rad/s",
                    doc=doc,
                    lo=lo,
                    hi=hi,
                    static=True,
                )  # fmt: skip
            )
    duration = float(scn.data["simulation"]["duration"])
    out.append(
        Control(
            "simulation",
            "duration",
            None,
            "duration",
            "number",
            unit="s",
            doc="length of the run, s (a new length compiles a new program)",
            lo=min(0.05, duration),
            hi=max(120.0, duration),
            positive=True,
            static=True,
        )  # fmt: skip
    )
    return out


def _joint_limits(scn: Any) -> list:
    import numpy as np

    return np.asarray(scn.robot.joint_limits, dtype=float).tolist()


def check_number(control: Control, value: Any) -> str:
    """Why ``value`` is refused for ``control`` ('' when it is accepted)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        return f"{control.label}: '{value}' is not a number"
    if not math.isfinite(x):
        return f"{control.label}: {value} is not finite"
    if control.kind == "int" and x != int(x):
        return f"{control.label}: {value} is not a whole number"
    if control.positive and x <= 0:
        return f"{control.label}: must be > 0, got {x:g}"
    if control.lo is not None and control.hi is not None and not (control.lo <= x <= control.hi):
        unit = f" {control.unit}" if control.unit else ""
        return (
            f"{control.label}: {x:g} is outside its range [{control.lo:.4g}, {control.hi:.4g}]"
            f"{unit}"
        )
    return ""


def bound_warning(control: Control, value: float) -> str:
    """The warning of a saturated gain's entry past its bound ('' within it)."""
    if control.bound is None or value <= control.bound:
        return ""
    return (
        f"{control.label} = {value:.4g} > {control.bound:.4g} N m, its saturation bound "
        "(000 eq 5.7): the commanded torque can exceed the torque limit"
    )
