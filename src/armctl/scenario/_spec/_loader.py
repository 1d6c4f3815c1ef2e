"""Reading, overriding and validating scenario files.

:func:`load_scenario` turns a scenario name or path (plus ``--set`` overrides)
into a :class:`Scenario`: the resolved table, every number a float, every
default filled in, every per-joint list checked against the robot.  Nothing is
simulated or compiled here.
"""

import os
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..._catalogue import raw_kind, scenario_dir, scenario_names
from ..._safe_eval import counted, shown, shown_value
from ...errors import ArmctlError, ScenarioError, did_you_mean, unknown
from ...robots import AbstractRobot, get_robot, load_robot_file
from ...sim import SOLVERS
from .._run._experiment import HARDWARE_KEYS
from .._schema import Key, Source, check_lengths, check_table, check_value, printable
from .._types._registry import CONTROLLERS, REFERENCES

TOP_KEYS: dict[str, Key] = {
    "description": Key("str", required=True, doc="one line: what the scenario shows"),
}

ROBOT_KEYS: dict[str, Key] = {
    "name": Key("str", doc="a built-in robot (armctl robots); or give 'file'"),
    "file": Key("str", doc="a robot .toml file, relative to the scenario file"),
    "model": Key("str", doc="the controller's internal model robot, if not the plant's"),
    "tip": Key("str", doc="URDF: the end-effector link (the chain runs from the root to it)"),
    "locked": Key(
        "numbers_by_name",
        doc="URDF: joints held fixed, name -> position (rad or m); their links lump into the chain",
    ),
    "inertia_check": Key(
        "str",
        default="warn",
        choices=("warn", "accept", "strict"),
        doc="URDF file: inertia tensors that break the triangle inequality warn, pass or fail",
    ),
    "mass_scale": Key(
        "number", default=1.0, positive=True, doc="scale the plant's masses and inertias"
    ),
    "base_offset": Key(
        "vector",
        doc="mount: world -> robot base, [x, y, z] m or [x, y, z, roll, pitch, yaw] (URDF rpy, rad)",
    ),
    "tool_offset": Key(
        "vector",
        doc="end-effector point after the robot's tool frame, [x, y, z] or [x, y, z, roll, pitch, yaw]",
    ),
}
PLANT_KEYS: dict[str, Key] = {
    "viscous": Key(
        "number_or_vector", default=0.0, per_joint=True, doc="viscous friction, N m s/rad"
    ),
    "coulomb": Key("number_or_vector", default=0.0, per_joint=True, doc="Coulomb friction, N m"),
    "coulomb_velocity": Key(
        "number", default=1e-3, positive=True, doc="Coulomb smoothing velocity, rad/s"
    ),
    "saturate": Key("bool", default=False, doc="clip the torque to the robot's limits"),
}
INITIAL_KEYS: dict[str, Key] = {
    "q": Key("vector", per_joint=True, doc="initial joint positions, rad (default 0)"),
    "qd": Key("vector", per_joint=True, doc="initial joint velocities, rad/s (default 0)"),
}
SIMULATION_KEYS: dict[str, Key] = {
    "duration": Key("number", required=True, positive=True, doc="length of the run, s"),
    "mode": Key(
        "str",
        default="continuous",
        choices=("continuous", "sampled", "experiment"),
        doc="experiment: the real-time loop against the simulated PERA (see [hardware])",
    ),
    "dt": Key("number", default=0.005, positive=True, doc="integrator step (continuous), s"),
    "rate": Key("number", default=200.0, positive=True, doc="controller rate (sampled), Hz"),
    "solver": Key("str", default="dopri8", choices=tuple(SOLVERS)),
    "substeps": Key("int", default=4, positive=True, doc="plant steps per sample (sampled)"),
    "adaptive": Key("bool", default=False, doc="error-controlled steps, dt the largest"),
    "rtol": Key("number", default=1e-8, positive=True),
    "atol": Key("number", default=1e-10, positive=True),
    "save_every": Key("int", default=1, positive=True, doc="keep every k-th step"),
    "peak_refine": Key(
        "int",
        default=5,
        positive=True,
        doc="continuous fixed steps: peaks read at this many points per step (1: the saved grid)",
    ),
}
#: The sections of a scenario file: whether each is required, and its fixed keys
#: (``controller`` and ``reference`` add the keys of their type from the registry).
SECTIONS: dict[str, tuple[bool, dict[str, Key]]] = {
    "robot": (True, ROBOT_KEYS),
    "plant": (False, PLANT_KEYS),
    "controller": (True, {}),
    "reference": (True, {}),
    "initial": (False, INITIAL_KEYS),
    "simulation": (True, SIMULATION_KEYS),
    "hardware": (False, HARDWARE_KEYS),
}


#: The kinds of scenario: what a run of it is (:func:`armctl.scenario.run` dispatches on it).
KINDS = ("simulation", "sampled", "experiment", "drawing")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    - ``name``: the file's stem; ``path``: the file (None for one built from a dict).
    - ``data``: the resolved table (what ``metrics.json`` echoes).
    - ``robot``: the plant's robot as described (before ``mass_scale``);
      ``model``: the controller's internal model.
    - ``kind``: one of :data:`KINDS` -- ``"simulation"`` (control inside the integrator),
      ``"sampled"`` (sampled-data, zero-order hold), ``"experiment"`` (the real-time loop
      against the simulated arm) or ``"drawing"`` (a shape on a canvas).  A ``[sweep]``
      scenario has the kind of its members.
    """

    name: str
    path: Path | None
    data: dict[str, Any]
    robot: AbstractRobot
    model: AbstractRobot
    #: for a ``[sweep]`` file: one validated scenario per swept value, and their labels
    members: tuple["Scenario", ...] = ()
    labels: tuple[str, ...] = ()
    kind: str = "simulation"

    @property
    def description(self) -> str:
        return self.data["description"]

    @property
    def is_sweep(self) -> bool:
        return bool(self.members)

    @property
    def kind_label(self) -> str:
        """``"simulation"``, ``"sweep of 5 (simulation)"``, ...: what ``armctl list`` prints."""
        if self.members:
            return f"sweep of {len(self.members)} ({self.kind})"
        return self.kind


def kind_of(data: dict[str, Any]) -> str:
    """The kind of a resolved closed-loop scenario table (see :class:`Scenario`)."""
    mode = data["simulation"]["mode"]
    return {"continuous": "simulation", "sampled": "sampled", "experiment": "experiment"}[mode]


def is_path(name_or_path: str) -> bool:
    """Whether a scenario argument is a path (ends in ``.toml`` or holds a path separator)
    rather than the name of a shipped scenario."""
    seps = {"/", os.sep} | ({os.altsep} if os.altsep else set())
    return name_or_path.endswith(".toml") or any(c in name_or_path for c in seps)


def scenario_path(name_or_path: str | Path) -> Path:
    """The file of a shipped scenario (a bare name), or the given path.

    A bare name is always a shipped scenario: a file or folder of that name in the working
    directory does not hide it.  A path is anything ending in ``.toml`` or holding a path
    separator (``./my-scenario`` for a file without the suffix).
    """
    text = str(name_or_path)
    if not text.strip():
        raise ScenarioError(
            "no scenario given (a shipped name, see 'armctl list', or a .toml file)"
        )
    if isinstance(name_or_path, Path) or is_path(text):
        p = Path(name_or_path)
        if p.is_dir():
            raise ScenarioError(f"scenario file '{text}' is a folder, not a file")
        if not p.is_file():
            raise ScenarioError(f"no scenario file '{text}'")
        return p
    if text in scenario_names():
        return scenario_dir() / f"{text}.toml"
    err = unknown("scenario", text, scenario_names())
    if Path(text).exists():
        raise type(err)(f"{err} (for the file in this folder, write ./{text})")
    raise err


_AT_LINE = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")


def read_toml(path: Path) -> tuple[dict[str, Any], str]:
    """The parsed file and its text; a syntax error names the file and line."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"cannot read scenario file {path}: {err}") from None
    try:
        return tomllib.loads(text), text
    except (RecursionError, MemoryError):
        raise ScenarioError(f"{path}: TOML nested too deeply to read") from None
    except tomllib.TOMLDecodeError as err:
        msg = str(err)
        m = _AT_LINE.search(msg)
        if m:
            msg = msg[: m.start()]
            raise ScenarioError(
                f"{path}:{m.group(1)}: TOML syntax error (column {m.group(2)}): {msg}"
            ) from None
        raise ScenarioError(f"{path}: TOML syntax error: {msg}") from None
    except ValueError:  # an integer of more than 4300 digits
        raise ScenarioError(f"{path}: a TOML value too large to read") from None


_BARE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.+\-/]*$")


def parse_override(text: str) -> tuple[tuple[str | int, ...], Any]:
    """``"controller.alpha=[11, 2, 6]"`` -> (("controller", "alpha"), [11, 2, 6]).

    The value is read as a TOML value; a bare word that is not one (``sampled``,
    ``pera3``) is taken as a string.  A numeric path part indexes an array of
    tables, counting from 1 (``reference.phases.2.q``).
    """
    if "=" not in text:
        raise ScenarioError(f"--set '{shown(text)}': expected section.key=value")
    lhs, rhs = text.split("=", 1)
    parts = [p.strip() for p in lhs.strip().split(".")]
    if len(parts) < 1 or any(not p for p in parts):
        raise ScenarioError(f"--set '{shown(text)}': expected section.key=value")
    path = tuple(int(p) - 1 if p.isdigit() else p for p in parts)
    if any(isinstance(p, int) and p < 0 for p in path):
        raise ScenarioError(f"--set '{shown(text)}': array positions count from 1")
    rhs = rhs.strip()
    try:
        value = tomllib.loads(f"v = {rhs}")["v"]
    except (RecursionError, MemoryError):
        raise ScenarioError(f"--set {shown(lhs.strip())}: the value is nested too deeply") from None
    except tomllib.TOMLDecodeError:
        if not _BARE.match(rhs):
            raise ScenarioError(
                f"--set {shown(lhs.strip())}: cannot read '{shown(rhs)}' as a TOML value "
                "(quote a string, write lists as [1, 2, 3])"
            ) from None
        value = rhs
    except ValueError:  # an integer of more than 4300 digits
        raise ScenarioError(f"--set {shown(lhs.strip())}: the value is too large to read") from None
    return path, value


def apply_overrides(
    raw: dict[str, Any], overrides: Iterable[str]
) -> tuple[dict[str, Any], set[tuple[str | int, ...]]]:
    """A copy of ``raw`` with each ``section.key=value`` set; and the paths set."""
    import copy

    data = copy.deepcopy(raw)
    paths: set[tuple[str | int, ...]] = set()
    for text in overrides:
        path, value = parse_override(text)
        node: Any = data
        for i, p in enumerate(path[:-1]):
            container = path[:i] if isinstance(p, int) else path[: i + 1]
            where = ".".join(str(x + 1) if isinstance(x, int) else x for x in container)
            if isinstance(p, int):
                if not isinstance(node, list) or p >= len(node):
                    raise ScenarioError(
                        f"--set {shown(text.split('=')[0])}: no entry {p + 1} in {shown(where)}"
                    )
                node = node[p]
            else:
                if not isinstance(node, dict):
                    raise ScenarioError(
                        f"--set {shown(text.split('=')[0])}: {shown(where)} is not a table"
                    )
                node = node.setdefault(p, {})
        last = path[-1]
        if isinstance(last, int) or not isinstance(node, dict):
            raise ScenarioError(f"--set {shown(text.split('=')[0])}: expected section.key=value")
        node[last] = value
        paths.add(path)
    return data, paths


def _typed_section(
    raw: dict[str, Any], section: str, registry: Mapping[str, Any], src: Source
) -> dict[str, Any]:
    table = raw[section]
    if not isinstance(table, dict):
        return check_table(table, {}, (section,), src)  # raises "expected a table"
    if "type" not in table:
        raise ScenarioError(
            f"{src.where((section,), table=True)}: missing required key 'type' "
            f"(one of {', '.join(registry)})"
        )
    kind = check_value(
        Key("str", choices=tuple(registry)), table["type"], src.where((section, "type"))
    )
    entry = registry[kind]
    keys = {"type": Key("str", required=True), **entry.keys}
    out = check_table(table, keys, (section,), src)
    nested = getattr(entry, "nested", None)
    return nested(out, (section,), src, None, "") if nested else out


def resolve(raw: dict[str, Any], src: Source) -> dict[str, Any]:
    """Keys, types and required entries of a whole scenario (no robot needed)."""
    allowed = [*TOP_KEYS, *SECTIONS, "sweep"]
    for name in raw:
        if name not in allowed:
            what = "section" if isinstance(raw[name], dict) else "key"
            raise ScenarioError(
                f"{src.where((name,), table=isinstance(raw[name], dict))}: unknown {what} "
                f"'{printable(name)}'{did_you_mean(name, allowed)}; allowed: {', '.join(allowed)}"
            )
    out = check_table({k: raw[k] for k in TOP_KEYS if k in raw}, TOP_KEYS, (), src)
    if "\n" in out["description"].strip():
        raise ScenarioError(f"{src.where(('description',))}: must be one line")
    out["description"] = out["description"].strip()
    check_printable(out["description"], src.where(("description",)))
    for section, (required, keys) in SECTIONS.items():
        if section not in raw:
            if required:
                raise ScenarioError(f"{src.file}: missing required section [{section}]")
            out[section] = check_table({}, keys, (section,), src)
            continue
        if section == "controller":
            out[section] = _typed_section(raw, section, CONTROLLERS, src)
        elif section == "reference":
            out[section] = _typed_section(raw, section, REFERENCES, src)
        else:
            out[section] = check_table(raw[section], keys, (section,), src)
    robot = out["robot"]
    if ("name" in robot) == ("file" in robot):
        raise ScenarioError(
            f"{src.where(('robot',), table=True)}: give exactly one of 'name' "
            "(a built-in robot) or 'file' (a robot .toml file)"
        )
    sim = out["simulation"]
    if "hardware" in raw and sim["mode"] != "experiment":
        raise ScenarioError(
            f"{src.where(('hardware',), table=True)}: [hardware] applies to mode 'experiment' "
            f"only, not '{sim['mode']}'"
        )
    if sim["mode"] != "continuous" and sim["adaptive"]:
        raise ScenarioError(
            f"{src.where(('simulation', 'adaptive'))}: adaptive steps apply to mode "
            "'continuous' only (sampled and experiment runs use 'substeps' fixed steps "
            "per sample)"
        )
    check_phase_starts(out, src)
    from ...sim import ADAPTIVE

    if sim["adaptive"] and sim["solver"] not in ADAPTIVE:
        raise ScenarioError(
            f"{src.where(('simulation', 'solver'))}: '{sim['solver']}' has no error "
            f"estimate for adaptive steps; use one of {', '.join(ADAPTIVE)}"
        )
    return out


def check_printable(text: str, where: str) -> None:
    """A string printed to the terminal holds no control characters (escape codes, CR)."""
    bad = sorted({c for c in text if not c.isprintable()})
    if bad:
        codes = ", ".join(ascii(c) for c in bad)
        raise ScenarioError(f"{where}: must be printable text, got the control characters {codes}")


def check_phase_starts(data: dict[str, Any], src: Source) -> None:
    """Every phase of a ``phased`` controller or reference starts before the run ends."""
    duration = data["simulation"]["duration"]
    for section in ("controller", "reference"):
        table = data[section]
        if table.get("type") != "phased":
            continue
        for i, phase in enumerate(table["phases"]):
            if phase["start"] >= duration:
                raise ScenarioError(
                    f"{src.where((section, 'phases', i, 'start'))}: the phase starts at "
                    f"{phase['start']:g} s, not before the end of the run ([simulation] "
                    f"duration = {duration:g} s)"
                )


def _inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` (links followed) lies under ``folder``; looks at no file's content."""
    try:
        path.resolve().relative_to(folder.resolve())
    except (ValueError, OSError, RuntimeError):  # elsewhere, or a link loop
        return False
    return True


def _is_file(path: Path) -> bool:
    """``path.is_file()``, False for a name the system cannot look up (too long, NUL)."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def _urdf_only(table: dict[str, Any], src: Source) -> None:
    """``tip`` and ``locked`` choose a URDF file's chain: refused for any other robot."""
    for k in ("tip", "locked"):
        if k in table:
            raise ScenarioError(
                f"{src.where(('robot', k))}: '{k}' applies to URDF files "
                '([robot] file = "arm.urdf")'
            )


def _load_robot(
    table: dict[str, Any], key: str, base: Path | None, src: Source, allow_outside: bool = False
) -> AbstractRobot:
    where = src.where(("robot", key))
    try:
        if key == "file":
            p = Path(table["file"])
            if not p.is_absolute() and base is not None:
                p = base / p
            folder = Path.cwd() if base is None else base
            if not allow_outside and not _inside(p, folder):
                raise ScenarioError(
                    f"{where}: '{shown(table['file'])}' is not under the scenario's folder; a "
                    "scenario may name only files under its own folder (allow_outside=True, "
                    "--allow-outside on the command line, permits others)"
                )
            if not _is_file(p):
                raise ScenarioError(f"{where}: no robot file '{shown(table['file'])}'")
            if p.suffix.lower() == ".urdf":
                from ...robots import load_urdf

                return load_urdf(
                    p,
                    tip=table.get("tip"),
                    locked=table.get("locked"),
                    inertia_check=table["inertia_check"],
                )
            _urdf_only(table, src)
            return load_robot_file(p)
        if key == "name":
            _urdf_only(table, src)
        return get_robot(table[key])
    except ScenarioError:
        raise
    except ArmctlError as err:
        raise ScenarioError(f"{where}: {err}") from None


def _mounted(robot: AbstractRobot, table: dict[str, Any], src: Source) -> AbstractRobot:
    """The robot with ``base_offset`` before its base and ``tool_offset`` after its tool."""
    import jax.numpy as jnp

    from ...control import pose_matrix
    from ...robots import ChainRobot, DHRobot

    changes = {}
    for key in ("base_offset", "tool_offset"):
        if key not in table:
            continue
        v, where = table[key], src.where(("robot", key))
        if len(v) not in (3, 6):
            raise ScenarioError(
                f"{where}: expected [x, y, z] or [x, y, z, roll, pitch, yaw], got {counted(len(v), 'number')}"
            )
        if not isinstance(robot, DHRobot | ChainRobot):
            raise ScenarioError(
                f"{where}: robot '{robot.name}' has no base and tool frames to offset"
            )
        T = pose_matrix(v[:3], v[3:] if len(v) == 6 else (0.0, 0.0, 0.0))
        changes["base" if key == "base_offset" else "tool"] = (
            T @ robot.base if key == "base_offset" else robot.tool @ T
        )
    if not changes or not isinstance(robot, DHRobot | ChainRobot):
        return robot
    return robot.replace(**{k: jnp.asarray(v) for k, v in changes.items()})


def json_key(table: dict[str, Any]) -> str:
    """A table as one string that is equal for equal tables (a cache key)."""
    import json

    return json.dumps(table, sort_keys=True, default=repr)


def check_robot(data: dict[str, Any], base: Path | None, src: Source, allow_outside: bool = False,
                robots: dict[str, Any] | None = None):  # fmt: skip
    """The plant and model robots; per-joint lengths checked; per-joint defaults filled.

    ``[robot] file`` must lie under ``base`` (the scenario's folder; the current folder for
    a scenario without a file) unless ``allow_outside``.  ``robots``: the robots already
    built for earlier ``[robot]`` tables (a sweep's members build each distinct one once).
    """
    rt = data["robot"]
    key = json_key(rt)
    if robots is not None and key in robots:
        robot, model = robots[key]
    else:
        robot = _load_robot(rt, "file" if "file" in rt else "name", base, src, allow_outside)
        model = _load_robot(rt, "model", base, src) if "model" in rt else robot
        robot = _mounted(robot, rt, src)
        model = _mounted(model, rt, src) if "model" in rt else robot
        if robots is not None:
            robots[key] = (robot, model)
    n = robot.n
    if model.n != n:
        raise ScenarioError(
            f"{src.where(('robot', 'model'))}: the model '{model.name}' has {model.n} joints, "
            f"the robot '{robot.name}' {n}"
        )
    for section, (_, keys) in SECTIONS.items():
        table = data[section]
        if section in ("controller", "reference"):
            registry = CONTROLLERS if section == "controller" else REFERENCES
            entry = registry[table["type"]]
            keys = dict(entry.keys)
            nested = getattr(entry, "nested", None)
            if nested:
                nested(table, (section,), src, n, robot.name)
        check_lengths(table, keys, n, robot.name, (section,), src)
    data["initial"].setdefault("q", [0.0] * n)
    data["initial"].setdefault("qd", [0.0] * n)
    return robot, model


SWEEP_KEYS = ("set", "values", "labels", "panels")


def _sweep_target(target: Any, where: str) -> tuple[str, str]:
    if not isinstance(target, str) or target.count(".") != 1:
        raise ScenarioError(
            f"{where}: 'set' must be a string 'section.key' (or a list of them), "
            f"got {shown_value(target)}"
        )
    section, key = target.split(".")
    if section not in SECTIONS:
        raise ScenarioError(
            f"{where}: 'set' names no section '{section}'{did_you_mean(section, SECTIONS)}"
        )
    return section, key


def _sweep(raw: Any, src: Source) -> tuple[list[tuple[str, str]], list[Any], list[str], Any]:
    """``[sweep]``: ``set = "section.key"``, ``values = [...]``, optional ``labels``.

    ``set`` may be a list of keys: then each value is a list with one entry per key (the
    keys vary together, e.g. a start ``initial.q`` and the line's ``controller.start_q``).
    ``panels`` (optional, one of the keys): the runs' figure gets one panel per distinct
    value of that key, side by side.  Returns the keys, the values (one list per member,
    one entry per key), the labels and the panels key (or None).
    """
    where = src.where(("sweep",), table=True)
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: [sweep] must be a table")
    for key in raw:
        if key not in SWEEP_KEYS:
            raise ScenarioError(
                f"{where}: unknown key '{key}'{did_you_mean(key, SWEEP_KEYS)}; "
                f"allowed: {', '.join(SWEEP_KEYS)}"
            )
    target = raw.get("set")
    several = isinstance(target, list)
    names: list[Any] = list(target) if isinstance(target, list) else [target]
    if several and not target:
        raise ScenarioError(f"{where}: 'set' must name at least one 'section.key'")
    keys = [_sweep_target(t, where) for t in names]
    values = raw.get("values")
    if not isinstance(values, list) or not values:
        raise ScenarioError(f"{where}: 'values' must be a non-empty list")
    if several:
        for v in values:
            if not isinstance(v, list) or len(v) != len(keys):
                raise ScenarioError(
                    f"{where}: with {len(keys)} keys in 'set' each value must be a list of "
                    f"{len(keys)} entries (one per key), got {shown_value(v)}"
                )
    per_member = [list(v) if several else [v] for v in values]
    last = keys[-1][1]
    labels = raw.get("labels", [f"{last}={v[-1]}" for v in per_member])
    if not isinstance(labels, list) or len(labels) != len(values):
        raise ScenarioError(f"{where}: 'labels' must have one string per value")
    for label in labels:
        check_printable(str(label), f"{where} labels")
    panels = raw.get("panels")
    if panels is not None and panels not in names:
        raise ScenarioError(
            f"{where}: 'panels' must be one of the keys of 'set' ({', '.join(names)}), "
            f"got {shown_value(panels)}"
        )
    return keys, per_member, [str(x) for x in labels], panels


#: The deepest nesting of tables and lists a scenario may have, levels.
MAX_NESTING = 32


def check_nesting(raw: Any, where: str) -> None:
    """Tables and lists nested at most :data:`MAX_NESTING` deep (no recursion), and every
    key a string (as TOML's are)."""
    stack = [(raw, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_NESTING:
            raise ScenarioError(f"{where}: tables or lists nested deeper than {MAX_NESTING}")
        if isinstance(node, dict):
            for key in node:
                if not isinstance(key, str):
                    raise ScenarioError(f"{where}: a key must be a string, got {shown_value(key)}")
            stack.extend((v, depth + 1) for v in node.values())
        elif isinstance(node, list | tuple):
            stack.extend((v, depth + 1) for v in node)


def scenario_from_dict(
    raw: dict[str, Any],
    name: str = "scenario",
    path: Path | None = None,
    text: str = "",
    overrides: Iterable[str] = (),
    *,
    allow_outside: bool = False,
    limits: Mapping[str, float] | None = None,
) -> Scenario:
    """Validate a scenario given as a dict (as parsed from TOML).

    A ``[sweep]`` table makes it a family of runs: each value of ``values`` is set at
    ``set`` (``"section.key"``) and validated as its own scenario (``members``); a sweep of
    more values than the ``members`` limit (:data:`~armctl.scenario.LIMITS`, or
    ``limits``) is refused before any member is made, and each distinct robot is built once.
    ``allow_outside``: ``[robot] file`` may name a file outside the scenario's folder.
    """
    from ._limits import check_members

    where = str(path) if path else name
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: expected a table of sections, got {type(raw).__name__}")
    check_nesting(raw, where)
    data, paths = apply_overrides(raw, overrides)
    check_nesting(data, where)
    src = Source(file=str(path) if path else name, text=text, overrides=paths)
    if raw_kind(data) == "drawing":
        return _drawing_scenario(data, name, path, src)
    sweep = data.pop("sweep", None)
    resolved = resolve(data, src)
    robot, model = check_robot(resolved, path.parent if path else None, src, allow_outside)
    kind = kind_of(resolved)
    if sweep is None:
        return Scenario(name=name, path=path, data=resolved, robot=robot, model=model, kind=kind)
    keys, values, labels, panels = _sweep(sweep, src)
    check_members(len(values), src.where(("sweep",), table=True), limits)
    members = []
    import copy

    robots: dict[str, Any] = {json_key(resolved["robot"]): (robot, model)}
    for value, label in zip(values, labels):
        one = copy.deepcopy(data)
        for (section, key), v in zip(keys, value):
            one.setdefault(section, {})[key] = v
        try:
            r = resolve(one, src)
            rb, md = check_robot(r, path.parent if path else None, src, allow_outside, robots)
        except ScenarioError as err:
            raise ScenarioError(f"[sweep] member '{label}': {err}") from None
        members.append(
            Scenario(name=f"{name}[{label}]", path=path, data=r, robot=rb, model=md, kind=kind)
        )
    resolved["sweep"] = {
        "set": sweep["set"],
        "values": sweep["values"],
        "labels": labels,
        **({"panels": panels} if panels is not None else {}),
    }
    return Scenario(
        name=name,
        path=path,
        data=resolved,
        robot=robot,
        model=model,
        members=tuple(members),
        labels=tuple(labels),
        kind=kind,
    )


def _drawing_scenario(data: dict[str, Any], name: str, path: Path | None, src: Source) -> Scenario:
    """A scenario of kind ``"drawing"`` (a ``[shape]`` table; :mod:`._drawing`)."""
    from ._drawing import resolve_drawing

    if "sweep" in data:
        raise ScenarioError(
            f"{src.where(('sweep',), table=True)}: a drawing scenario sweeps with "
            "[drawing] methods and offsets, not [sweep]"
        )
    resolved = resolve_drawing(data, src)
    robot = get_robot(resolved["robot"]["name"])
    return Scenario(name=name, path=path, data=resolved, robot=robot, model=robot, kind="drawing")


def load_scenario(
    name_or_path: str | Path,
    overrides: Iterable[str] = (),
    *,
    allow_outside: bool = False,
    limits: Mapping[str, float] | None = None,
) -> Scenario:
    """A shipped scenario by name, or a scenario file, validated (with ``--set`` overrides).

    Every kind loads here (:data:`KINDS`): a file with a ``[shape]`` table is a drawing.
    The files a scenario names (``[robot] file``) must lie under its own folder unless
    ``allow_outside``; the refusal says nothing about the other path.
    """
    path = scenario_path(name_or_path)
    raw, text = read_toml(path)
    return scenario_from_dict(raw, name=path.stem, path=path, text=text, overrides=overrides,
                              allow_outside=allow_outside, limits=limits)  # fmt: skip
