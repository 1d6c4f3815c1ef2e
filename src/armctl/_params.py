"""A law's or a reference's parameters, declared once on its fields.

A gain is a field of the class.  Its shape comes from its jaxtyping annotation
(``Float[Array, " n"]``: one value per joint; ``"n n"``: a matrix over the joints; ``""``: a
scalar; other dimension names: a fixed-size array not tied to the joints) and its unit,
sign, search range and one-line doc from :func:`param`::

    class MyPD(AbstractController):
        robot: AbstractRobot
        Kp: Float[Array, "n n"] = param(unit="N m/rad", positive=True, search=(1.0, 1e3),
                                        converter=as_gain_matrix, doc="stiffness K_p")
        Kd: Float[Array, "n n"] = param(unit="N m s/rad", positive=True, search=(0.1, 1e2))

Everything that needs a parameter reads this one declaration with :func:`parameters`: the
scenario file's keys and their checks, ``--set``, the tuning search space, the generated C's
gains layout and input checks, the summary, the report and the studio's controls.

A field without :func:`param` metadata is still a parameter: its kind and shape come from
its annotation (``bool``, ``int``, ``str``, ``float``, a jaxtyping array); a field with any
other annotation, or none, is *free* (its value is passed as written, and it has no search
range).  Keys of a scenario table that are not plain fields (an option that wraps the law,
a default derived from another key) are declared in the class variable ``table_params`` and
read by the class's ``from_table`` builder.
"""

import dataclasses
import typing
from collections.abc import Mapping
from typing import Any

#: The kinds of parameter: what a scenario table's value may be.
PARAM_KINDS = (
    "number",
    "vector",
    "matrix",
    "number_or_vector",
    "bool",
    "int",
    "str",
    "free",
    "phases",  # an array of tables, each another type of the same section with a start time
)

#: The metadata key under which :func:`param` stores its :class:`Param`.
METADATA_KEY = "armctl"


@dataclasses.dataclass(frozen=True)
class Param:
    """One declared parameter.

    - ``kind``: one of :data:`PARAM_KINDS` (from the annotation where a field has one).
    - ``dims``: the jaxtyping dimension names (``""``, ``"n"``, ``"n n"``, ``"3"``, ...) of an
      array parameter; ``"n"`` is the number of joints.  ``None`` for non-arrays.
    - ``unit``: its unit (``"N m/rad"``); ``""`` for a pure number or where none applies.
    - ``positive``: every entry > 0 (a matrix over the joints: symmetric positive definite).
    - ``search``: the default search range of each entry, ``(lo, hi)`` in ``unit``
      (log-uniform when ``lo > 0``).  For the parameter that a law's saturation bound
      applies to (``AbstractController.saturated_gain``) it is a fraction of the bound.
      ``search_hardware``: the range on the hardware plant, where it differs.
    - ``choices``: the allowed strings of a ``str`` parameter.
    - ``default``: the value when a table leaves it out (:data:`REQUIRED`: it must be given;
      ``None``: the builder fills it, as ``doc`` says).
    - ``static``: a structural parameter (an equinox static field): changing it changes the
      compiled program.
    - ``doc``: one line.
    - ``gain``: whether a tuner or a slider may change it; None: every numeric, non-static
      parameter is a gain; False for a setting that is a number (a target, a path's geometry).
    """

    kind: str = "free"
    dims: str | None = None
    unit: str = ""
    positive: bool = False
    search: tuple[float, float] | None = None
    search_hardware: tuple[float, float] | None = None
    choices: tuple[str, ...] = ()
    default: Any = None
    static: bool = False
    doc: str = ""
    gain: bool | None = None

    def __post_init__(self) -> None:
        if self.kind not in PARAM_KINDS:
            raise ValueError(
                f"unknown parameter kind '{self.kind}' (one of {', '.join(PARAM_KINDS)})"
            )
        if self.search is not None and not (
            len(self.search) == 2 and float(self.search[0]) < float(self.search[1])
        ):
            raise ValueError(f"search range must be (lo, hi) with lo < hi, got {self.search}")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def per_joint(self) -> bool:
        """One value per joint (``"n"``) or a matrix over the joints (``"n n"``)."""
        return self.dims is not None and "n" in self.dims.split()

    @property
    def is_gain(self) -> bool:
        """A gain: a numeric, non-structural parameter (an argument of the compiled program)
        that is not declared a setting (``gain=False``)."""
        numeric = self.kind in ("number", "vector", "matrix", "number_or_vector")
        return numeric and not self.static and self.gain is not False

    def shape(self, n: int) -> tuple[int, ...] | None:
        """The array shape for an ``n``-joint robot (None where a dimension is symbolic)."""
        if self.dims is None:
            return None
        out = []
        for d in self.dims.split():
            if d == "n":
                out.append(n)
            elif d.isdigit():
                out.append(int(d))
            else:
                return None
        return tuple(out)


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


#: The default of a parameter that must be given.
REQUIRED: Any = _Required()


def param(
    *,
    unit: str = "",
    positive: bool = False,
    search: tuple[float, float] | None = None,
    search_hardware: tuple[float, float] | None = None,
    choices: tuple[str, ...] = (),
    doc: str = "",
    converter: Any = None,
    static: bool = False,
    default: Any = dataclasses.MISSING,
) -> Any:
    """A field of a law or reference with its declaration (an ``equinox.field``).

    The kind and shape are read from the field's annotation by :func:`parameters`.
    """
    import equinox as eqx

    meta = Param(
        unit=unit,
        positive=positive,
        search=None if search is None else (float(search[0]), float(search[1])),
        search_hardware=None
        if search_hardware is None
        else (float(search_hardware[0]), float(search_hardware[1])),
        choices=tuple(choices),
        doc=doc,
    )
    kwargs: dict[str, Any] = {"metadata": {METADATA_KEY: meta}, "static": static}
    if converter is not None:
        kwargs["converter"] = converter
    if default is not dataclasses.MISSING:
        kwargs["default"] = default
    return eqx.field(**kwargs)


def _from_annotation(annotation: Any) -> tuple[str, str | None]:
    """``(kind, dims)`` of a field's annotation."""
    dims = getattr(annotation, "dim_str", None)
    if isinstance(dims, str) and hasattr(annotation, "dtypes"):
        names = dims.split()
        kind = {0: "number", 1: "vector", 2: "matrix"}.get(len(names), "free")
        return kind, " ".join(names)
    if annotation is bool:
        return "bool", None
    if annotation is int:
        return "int", None
    if annotation is float:  # a Python float, kept as one (not an array leaf)
        return "number", None
    if annotation is str:
        return "str", None
    if typing.get_origin(annotation) is typing.Literal:
        return "str", None
    return "free", None


def _hints(cls: type) -> dict[str, Any]:
    try:
        return typing.get_type_hints(cls)
    except Exception:  # an annotation that does not resolve: read the raw ones
        return {f.name: f.type for f in dataclasses.fields(cls)}


#: Fields that are not parameters: the law's internal model, given by the scenario's robot.
NOT_PARAMETERS = ("robot",)


def field_parameters(cls: type) -> dict[str, Param]:
    """The declared parameters of ``cls``'s fields, in field order (``robot`` left out)."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not an equinox module or dataclass")
    hints = _hints(cls)
    out: dict[str, Param] = {}
    for f in dataclasses.fields(cls):
        if f.name in NOT_PARAMETERS or not f.init:
            continue
        declared = f.metadata.get(METADATA_KEY)
        kind, dims = _from_annotation(hints.get(f.name, f.type))
        choices: tuple[str, ...] = ()
        annotation = hints.get(f.name)
        if typing.get_origin(annotation) is typing.Literal:
            choices = tuple(str(a) for a in typing.get_args(annotation))
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = REQUIRED
        base = declared if isinstance(declared, Param) else Param()
        out[f.name] = dataclasses.replace(
            base,
            kind=kind,
            dims=dims,
            choices=base.choices or choices,
            default=default,
            static=bool(f.metadata.get("static", False)),
        )
    return out


def parameters(cls: type) -> dict[str, Param]:
    """Every parameter a scenario table may give ``cls``: its fields' (:func:`field_parameters`)
    and its ``table_params`` (keys read by its ``from_table`` builder), the latter winning."""
    extra: Mapping[str, Param] = cls.table_params  # type: ignore[attr-defined]
    built = set(cls.built_fields)  # type: ignore[attr-defined]
    out = {k: v for k, v in field_parameters(cls).items() if k not in built}
    out.update(extra)
    return out
