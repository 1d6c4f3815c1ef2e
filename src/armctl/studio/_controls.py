"""The studio's controls: one per editable entry of a scenario, read from the law's declaration.

:func:`law_parameters` is the one place that reads a law's declared parameters (its fields'
:func:`armctl.control.param` metadata through :func:`armctl.control.parameters`, and the
registry's keys for the table keys that a law's builder reads); everything else here works
on the :class:`Control` objects it leads to.

A gain that is a vector or a matrix over the joints gets one control per joint (a matrix
written as its diagonal); a full matrix written as rows is one text control holding the
rows.  The range of a numeric control is the declared search range (log-scaled when its
lower end is positive), widened to hold the scenario's own value; for the gain that a
saturation bound applies to (``saturated_gain``) the declared range is a fraction of the
bound, and the range reaches a quarter past it, so the slider can pass the bound, with a
warning (:func:`bound_warning`).
"""

import math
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


def law_parameters(setup: Any, scn: Any) -> tuple[dict[str, Any], str | None]:
    """The declared parameters of the scenario's law by ``[controller]`` key, and the name of
    its saturated gain (or None).

    Read from :func:`armctl.control.parameters` of the built law's class (and of a law it
    wraps, such as the elbow-yaw correction's ``inner``), with the registry's keys for the
    keys that only the law's table builder reads.  The one place the studio reads a law's
    declaration.
    """
    from ..control import Param, parameters
    from ..scenario import CONTROLLERS

    laws = [setup.controller]
    inner = getattr(setup.controller, "inner", None)
    if inner is not None:
        laws.append(inner)
    declared: dict[str, Any] = {}
    saturated = None
    for law in reversed(laws):
        try:
            declared.update(parameters(type(law)))
        except (TypeError, AttributeError):  # not a dataclass law: only the registry's keys
            pass
        saturated = saturated or type(law).saturated_gain
    keys = CONTROLLERS[scn.data["controller"]["type"]].keys
    out: dict[str, Any] = {}
    for name, key in keys.items():
        p = declared.get(name)
        if p is None:
            kind = {"tables": "free", "numbers_by_name": "free"}.get(key.kind, key.kind)
            dims = "n" if key.per_joint and kind == "vector" else None
            p = Param(kind, dims=dims, positive=key.positive, choices=key.choices, doc=key.doc)
        out[name] = p
    return out, saturated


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


def gain_controls(
    setup: Any, scn: Any, raw: dict[str, Any], bounds: list[float] | None = None
) -> list[Control]:
    """The controls of the law's parameters (``[controller]``), in declaration order.

    ``raw``: the scenario table as written (its ``[controller]`` values are shown);
    ``bounds``: the saturation bound per joint, where known.
    """
    params, saturated = law_parameters(setup, scn)
    table = raw.get("controller", {})
    resolved = scn.data["controller"]
    out: list[Control] = []
    for name, p in params.items():
        if name == "type":
            continue
        value = table.get(name, resolved.get(name))
        label = name
        if p.kind == "bool":
            out.append(Control("controller", name, None, label, "bool", doc=p.doc, static=p.static))
            continue
        if p.kind == "str" or p.choices:
            out.append(
                Control(
                    "controller",
                    name,
                    None,
                    label,
                    "choice",
                    doc=p.doc,
                    static=True,
                    choices=tuple(p.choices),
                )  # fmt: skip
            )
            continue
        entries = _entries(value)
        numeric = p.kind in ("number", "vector", "matrix", "number_or_vector", "int")
        if not numeric or entries is None:
            if value is not None and p.kind != "free":
                out.append(
                    Control(
                        "controller",
                        name,
                        None,
                        label,
                        "text",
                        unit=p.unit,
                        doc=p.doc,
                        static=p.static,
                        positive=p.positive,
                    )  # fmt: skip
                )
            continue
        per = name == saturated and bounds is not None
        for i, v in enumerate(entries):
            b = float(bounds[i]) if per and bounds is not None and i < len(bounds) else None
            lo, hi, log = _range(p, [v], b)
            index = None if isinstance(value, int | float) else i
            out.append(
                Control(
                    "controller",
                    name,
                    index,
                    label if index is None else f"{label}_{i + 1}",
                    "int" if p.kind == "int" else "number",
                    unit=p.unit,
                    doc=p.doc,
                    lo=lo,
                    hi=hi,
                    log=log,
                    positive=p.positive,
                    static=p.static,
                    bound=b,
                )
            )
    return out


def setting_controls(scn: Any) -> list[Control]:
    """The reference's numbers, the initial state and the duration (slow controls: each
    may change the compiled program or the saturation bound)."""
    from ..scenario import REFERENCES

    out: list[Control] = []
    ref = scn.data["reference"]
    for name, key in REFERENCES[ref["type"]].keys.items():
        value = ref.get(name)
        if key.kind == "bool":
            out.append(Control("reference", name, None, name, "bool", doc=key.doc, static=True))
        elif key.kind == "number" and isinstance(value, int | float):
            lo, hi, log = _range(_Undeclared(), [float(value)], None)
            if key.positive:
                lo = max(lo, 0.0)
            out.append(
                Control(
                    "reference",
                    name,
                    None,
                    name,
                    "number",
                    doc=key.doc,
                    lo=lo,
                    hi=hi,
                    log=log,
                    positive=key.positive,
                    static=True,
                )  # fmt: skip
            )
        elif key.kind in ("vector", "number_or_vector") and _entries(value):
            out.append(Control("reference", name, None, name, "text", doc=key.doc, static=True))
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


class _Undeclared:
    search = None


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
