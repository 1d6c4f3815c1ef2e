"""The one registry of a scenario's types, and its one lookup.

``CONTROLLERS`` and ``REFERENCES`` map a ``type`` to a :class:`~._entry.TypeEntry`: the
shipped ones (:mod:`._builtin`), and those registered through the deprecated
:func:`register_controller` / :func:`register_reference`.  :func:`lookup` finds a ``type`` in
them, then as code (``file.py:Class``, ``package.module:Class``, :mod:`._plugins`), then among
the names installed packages register; built-in and user entries are the same kind of object,
made from their classes by the same functions.
"""

import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from ..._params import REQUIRED, Param
from ...errors import unknown
from .._schema import Key, Source
from ._builtin import BUILTIN_CONTROLLERS, BUILTIN_REFERENCES
from ._entry import SECTIONS, TypeEntry
from ._plugins import CodePolicy, entry_point_names, entry_point_type, is_code_type, load_code_type
from ._task_space import FAMILIES, Family

Table = dict[str, Any]

#: ``[controller] type`` -> entry: the shipped types and the registered ones.
CONTROLLERS: dict[str, TypeEntry] = dict(BUILTIN_CONTROLLERS)
#: ``[reference] type`` -> entry.
REFERENCES: dict[str, TypeEntry] = dict(BUILTIN_REFERENCES)


def registry(section: str) -> dict[str, TypeEntry]:
    """The named entries of ``section`` (``controller`` or ``reference``)."""
    if section not in SECTIONS:
        raise ValueError(f"no section '{section}' names a type")
    return CONTROLLERS if section == "controller" else REFERENCES


def lookup(section: str, name: str, where: str, policy: CodePolicy | None = None) -> TypeEntry:
    """The entry of ``[section] type = name``: a registered name, code
    (:func:`~._plugins.load_code_type`), or a name an installed package registers.  An unknown
    name is one :class:`~armctl.errors.ScenarioError` naming the choices."""
    policy = CodePolicy() if policy is None else policy
    named = registry(section)
    if name in named:
        return named[name]
    if is_code_type(name):
        return load_code_type(section, name, where, policy)
    found = entry_point_type(section, name, where, policy)
    if found is not None:
        return found
    from ..._safe_eval import shown
    from ...errors import ScenarioError

    choices = [*named, *entry_point_names(section)]
    raise ScenarioError(
        f"{where}: {unknown(f'{section} type', shown(name), choices)} "
        "(or 'file.py:Class' / 'package.module:Class' for your own)"
    )


def family_of(entry: TypeEntry) -> Family | None:
    """The metric family of a law (its ``report`` class variable), or None."""
    if entry.legacy is not None and entry.legacy.report is not None:
        legacy = entry.legacy
        return Family(report=legacy.report, figure=legacy.figure, comparison=legacy.comparison)
    return None if entry.report is None else FAMILIES[entry.report]


# ------------------------------------------------------------ the deprecated interface


@dataclass(frozen=True)
class ControllerType:
    """Deprecated: a controller given as a build function and its keys.

    Declare the gains on the law's fields instead and name the class in the scenario
    (``type = "my_laws.py:MyLaw"``); :func:`register_controller` turns this into an entry of
    the registry for one more release.  ``build(model, table)``, ``keys``
    (:class:`~armctl.scenario.Key`), ``doc``, ``saturated`` (the law has an ``alpha`` the
    saturation bound applies to), ``nested``, ``report``, ``figure``, ``comparison``: as the
    entries of earlier releases.
    """

    build: Callable[[Any, Table], Any]
    keys: Mapping[str, Key]
    doc: str
    saturated: bool = False
    nested: Callable[[Table, tuple, Source, int | None, str], Table] | None = None
    report: Callable[..., dict[str, Any]] | None = None
    figure: Callable[..., tuple[str, Any]] | None = None
    comparison: Callable[..., tuple[str, Any]] | None = None


@dataclass(frozen=True)
class ReferenceType:
    """Deprecated: a reference given as ``build(n, table)`` and its keys (see
    :class:`ControllerType`)."""

    build: Callable[[int, Table], Any]
    keys: Mapping[str, Key]
    doc: str
    period: Callable[[Table], float | None] = lambda table: None
    nested: Callable[[Table, tuple, Source, int | None, str], Table] | None = None
    report: Any = None
    figure: Any = None
    comparison: Any = None
    saturated: bool = False


def _param_of(key: Key) -> Param:
    kind = {"any": "free", "tables": "free", "numbers_by_name": "free"}.get(key.kind, key.kind)
    dims = None
    if kind in ("vector", "number_or_vector"):
        dims = "n" if key.per_joint else "m"
    elif kind == "matrix":
        dims = "n n" if key.per_joint else "m m"
    elif kind == "number":
        dims = ""
    return Param(
        kind,
        dims=dims,
        positive=key.positive,
        choices=key.choices,
        default=REQUIRED if key.required else key.default,
        doc=key.doc,
    )


def _register(section: str, name: str, legacy: Any) -> None:
    named = registry(section)
    if name in named:
        raise ValueError(f"{section} type '{name}' is already registered")
    warnings.warn(
        f"register_{section}() is deprecated: declare the law's gains on its fields and name "
        f"its class in the scenario (type = 'my_laws.py:MyLaw')",
        DeprecationWarning,
        stacklevel=3,
    )
    if section == "controller":
        make = legacy.build
    else:

        def make(robot, table, build=legacy.build):
            return build(robot.n, table)

    named[name] = TypeEntry(
        name=name,
        section=section,
        cls=None,
        params={k: _param_of(v) for k, v in legacy.keys.items()},
        doc=legacy.doc,
        origin="register_" + section,
        make=make,
        legacy=legacy,
    )


def register_controller(name: str, entry: ControllerType) -> None:
    """Deprecated: add a controller type given as a :class:`ControllerType` (refuses to
    replace an existing one).  Name the law's class in the scenario instead."""
    _register("controller", name, entry)


def register_reference(name: str, entry: ReferenceType) -> None:
    """Deprecated: add a reference type given as a :class:`ReferenceType`."""
    _register("reference", name, entry)
