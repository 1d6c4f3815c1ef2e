"""The one place that imports a user's code: a ``type`` that names a class outside armctl.

A scenario's ``[controller] type`` (or ``[reference] type``) may name

- ``"my_laws.py:EnergyShapingPD"``: a class in a Python file, the path relative to the
  scenario file's folder (the working folder for a scenario built from a dict); a file
  outside that folder's tree needs ``allow_outside`` (``--allow-outside``);
- ``"package.module:Class"``: a class of an importable module (its top-level code runs);
- a name that an installed package registers in the entry-point group
  ``armctl.controllers`` (``armctl.references``).

Importing runs the file's top-level code, the way a ``conftest.py`` or a pytest plug-in
does: that is deliberate, and only a ``type`` of these forms does it (every other value of a
scenario stays data).  ``allow_code=False`` (``--no-code``, ``ARMCTL_NO_CODE=1``) refuses every
import, for scenarios that someone else wrote.  A file is imported once per content: its
module's name carries the digest of its bytes (``__armctl_source__``), so kept programs of
its classes are keyed by the file's content.
"""

import hashlib
import importlib
import importlib.util
import inspect
import os
import re
import sys
import traceback
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from ..._safe_eval import shown
from ...errors import ScenarioError, did_you_mean
from ._entry import TypeEntry, controller_type, reference_type

#: The entry-point group of each section.
GROUPS = {"controller": "armctl.controllers", "reference": "armctl.references"}

#: The environment variable that refuses every import of user code when set to 1.
NO_CODE_ENV = "ARMCTL_NO_CODE"


@dataclass(frozen=True)
class CodePolicy:
    """Where a scenario may import code from.

    - ``base``: the scenario's folder (None: the working folder);
    - ``allow_code``: False refuses every import (``--no-code``);
    - ``allow_outside``: a ``.py`` file may lie outside ``base``'s tree.
    """

    base: Path | None = None
    allow_code: bool = True
    allow_outside: bool = False


def code_allowed(allow_code: bool | None) -> bool:
    """``allow_code``, or (None) whether ``ARMCTL_NO_CODE`` leaves imports allowed."""
    if allow_code is not None:
        return bool(allow_code)
    return os.environ.get(NO_CODE_ENV, "").strip() not in ("1", "true", "yes")


def is_code_type(name: str) -> bool:
    """Whether a ``type`` names code (``file.py:Class`` or ``module:Class``)."""
    return ":" in name


_MODULES: dict[tuple[str, str], object] = {}
_IDENT = re.compile(r"[^0-9A-Za-z_]")


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def _error_line(path: Path, err: BaseException) -> str:
    """``path:LINE: what`` for an error raised while importing ``path``."""
    if isinstance(err, SyntaxError):
        return f"{path}:{err.lineno}: syntax error: {err.msg}"
    line = None
    for frame in traceback.extract_tb(err.__traceback__):
        if Path(frame.filename).resolve() == path.resolve():
            line = frame.lineno
    head = f"{path}:{line}" if line else str(path)
    return f"{head}: importing it raised {type(err).__name__}: {shown(str(err))}"


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
    except (ValueError, OSError, RuntimeError):
        return False
    return True


def import_file(path: Path):
    """The module of a user's ``.py`` file, imported once per content of the file."""
    data = path.read_bytes()
    digest = _digest(data)
    key = (str(path.resolve()), digest)
    if key in _MODULES:
        return _MODULES[key]
    name = f"_armctl_user_{_IDENT.sub('_', path.stem)}_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ScenarioError(f"{path}: cannot be imported as a Python module")
    module = importlib.util.module_from_spec(spec)
    module.__armctl_source__ = digest  # type: ignore[attr-defined]
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException as err:
        sys.modules.pop(name, None)
        if isinstance(err, KeyboardInterrupt | SystemExit):
            raise
        raise ScenarioError(_error_line(path, err)) from None
    _MODULES[key] = module
    return module


def _import_module(name: str, where: str):
    try:
        module = importlib.import_module(name)
    except BaseException as err:
        if isinstance(err, KeyboardInterrupt | SystemExit):
            raise
        if isinstance(err, ModuleNotFoundError) and err.name == name.split(".")[0]:
            raise ScenarioError(f"{where}: no module '{shown(name)}' to import") from None
        raise ScenarioError(
            f"{where}: importing '{shown(name)}' raised {type(err).__name__}: {shown(str(err))}"
        ) from None
    source = getattr(module, "__file__", None)
    if source and not hasattr(module, "__armctl_source__"):
        try:
            module.__armctl_source__ = _digest(Path(source).read_bytes())  # type: ignore[attr-defined]
        except OSError:
            pass
    return module


def _class_of(module, cls_name: str, origin: str, where: str) -> type:
    cls = module.__dict__.get(cls_name)
    if not isinstance(cls, type):
        classes = sorted(k for k, v in module.__dict__.items() if isinstance(v, type))
        raise ScenarioError(
            f"{where}: {origin} has no class '{shown(cls_name)}'{did_you_mean(cls_name, classes)}"
        )
    return cls


def _entry_of(section: str, cls: type, name: str, origin: str, where: str) -> TypeEntry:
    base = (
        "armctl.control.AbstractController"
        if section == "controller"
        else ("armctl.references.AbstractJointReference")
    )
    try:
        entry = (controller_type if section == "controller" else reference_type)(
            cls, name=name, origin=origin
        )
    except TypeError:
        raise ScenarioError(
            f"{where}: '{cls.__name__}' in {origin} is not a {section} (a {base} subclass)"
        ) from None
    if inspect.isabstract(cls):
        missing = ", ".join(sorted(cls.__abstractmethods__))  # type: ignore[attr-defined]
        raise ScenarioError(f"{where}: '{cls.__name__}' in {origin} does not define {missing}")
    if section == "controller" and not hasattr(cls, "measurement"):
        raise ScenarioError(
            f"{where}: '{cls.__name__}' in {origin} declares no 'measurement' class variable "
            "(PositionMeasurement or StateMeasurement)"
        )
    return entry


def load_code_type(section: str, spec: str, where: str, policy: CodePolicy) -> TypeEntry:
    """The entry of a ``type`` that names code (see the module docstring)."""
    if not policy.allow_code:
        raise ScenarioError(
            f"{where}: '{shown(spec)}' imports code, which --no-code ({NO_CODE_ENV}=1) refuses"
        )
    target, _, cls_name = spec.rpartition(":")
    if not target or not cls_name.isidentifier():
        raise ScenarioError(
            f"{where}: '{shown(spec)}' must be 'file.py:Class' or 'package.module:Class'"
        )
    if target.endswith(".py") or "/" in target or os.sep in target:
        folder = policy.base if policy.base is not None else Path.cwd()
        path = Path(target)
        if not path.is_absolute():
            path = folder / path
        if not policy.allow_outside and not _inside(path, folder):
            raise ScenarioError(
                f"{where}: '{shown(target)}' is not under the scenario's folder; a scenario may "
                "import only files under its own folder (allow_outside=True, --allow-outside on "
                "the command line, permits others)"
            )
        if not path.is_file():
            raise ScenarioError(f"{where}: no Python file '{shown(target)}'")
        module = import_file(path)
        origin = str(path)
    else:
        module = _import_module(target, where)
        origin = target
    cls = _class_of(module, cls_name, origin, where)
    return _entry_of(section, cls, spec, origin, where)


def entry_point_type(section: str, name: str, where: str, policy: CodePolicy) -> TypeEntry | None:
    """The entry an installed package registers as ``name`` (entry-point group
    :data:`GROUPS`), or None where none does."""
    found = [ep for ep in metadata.entry_points(group=GROUPS[section]) if ep.name == name]
    if not found:
        return None
    if not policy.allow_code:
        raise ScenarioError(
            f"{where}: '{shown(name)}' is registered by an installed package ({found[0].value}); "
            f"loading it imports code, which --no-code ({NO_CODE_ENV}=1) refuses"
        )
    try:
        cls = found[0].load()
    except BaseException as err:
        if isinstance(err, KeyboardInterrupt | SystemExit):
            raise
        raise ScenarioError(
            f"{where}: loading '{shown(name)}' ({found[0].value}) raised "
            f"{type(err).__name__}: {shown(str(err))}"
        ) from None
    return _entry_of(section, cls, name, found[0].value, where)


def entry_point_names(section: str) -> list[str]:
    """The names installed packages register for ``section``."""
    return sorted(ep.name for ep in metadata.entry_points(group=GROUPS[section]))
