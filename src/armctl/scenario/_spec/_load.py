"""Loading a scenario: from a name, a path or a dict to a validated :class:`Scenario`.

:func:`load_scenario` turns a scenario name or path (plus ``--set`` overrides) into a
:class:`Scenario`: the resolved table, every number a float, every default filled in, every
per-joint list checked against the robot.  The kind is decided once, here, from the parsed
file (:func:`armctl._catalogue.raw_kind`, then ``[simulation] mode``), and every kind is
validated by the same loop over its sections (:func:`check_sections`, :data:`SECTIONS`).
Nothing is simulated or compiled here.
"""

import copy
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from ..._catalogue import raw_kind
from ...errors import ScenarioError, did_you_mean
from .._schema import Key, Source, check_table, check_value, printable
from .._types import CodePolicy, TypeEntry, code_allowed, lookup
from ._drawing import check_drawing, shape_keys
from ._keys import SECTIONS, SIMULATION_KEYS, TOP_KEYS
from ._limits import check_members
from ._overrides import apply_overrides
from ._read import read_toml, scenario_path
from ._robot_table import RobotCache, check_robot
from ._scenario import Scenario
from ._sweep_expansion import sweep_spec
from ._text import check_nesting, check_printable

#: ``[simulation] mode`` -> the kind of a closed-loop scenario.
MODE_KINDS = {"continuous": "simulation", "sampled": "sampled", "experiment": "experiment"}


class TypeLookup:
    """The typed sections' entries of one load, found once each (by the registry's
    :func:`~armctl.scenario._types.lookup`), and the user code they came from."""

    def __init__(self, policy: CodePolicy):
        self.policy = policy
        self.found: dict[tuple[str, str], TypeEntry] = {}

    def __call__(self, section: str) -> Callable[[str, str], TypeEntry]:
        def find(name: str, where: str) -> TypeEntry:
            key = (section, name)
            if key not in self.found:
                self.found[key] = lookup(section, name, where, self.policy)
            return self.found[key]

        return find

    @property
    def code(self) -> tuple[str, ...]:
        return tuple(sorted({e.origin for e in self.found.values() if e.origin != "armctl"}))


def decide_kind(raw: dict[str, Any], src: Source) -> str:
    """The kind of a parsed scenario: ``drawing`` for one with a drawing table, else from
    its ``[simulation] mode`` (checked here, so that a wrong one is named first)."""
    kind = raw_kind(raw)
    if kind == "drawing":
        return kind
    sim = raw.get("simulation")
    if isinstance(sim, dict) and "mode" in sim:
        mode = check_value(SIMULATION_KEYS["mode"], sim["mode"], src.where(("simulation", "mode")))
        return MODE_KINDS[mode]
    return "simulation"


def _typed(
    raw: dict[str, Any], section: str, typed: str, src: Source, types: TypeLookup
) -> tuple[dict[str, Any], TypeEntry | None]:
    """A section whose keys come from the entry its ``type`` names."""
    table = raw[section]
    if not isinstance(table, dict):
        return check_table(table, {}, (section,), src), None  # raises "expected a table"
    if "type" not in table:
        raise ScenarioError(f"{src.where((section,), table=True)}: missing required key 'type'")
    where = src.where((section, "type"))
    name = check_value(Key("str"), table["type"], where)
    if typed == "shape":
        from ._drawing import COMMON_SHAPE_KEYS

        kind = check_value(COMMON_SHAPE_KEYS["type"], name, where)
        return check_table(table, shape_keys(kind), (section,), src), None
    find = types(typed)
    entry = find(name, where)
    return entry.check(table, (section,), src, find), entry


def check_sections(
    raw: dict[str, Any], kind: str, src: Source, types: TypeLookup
) -> tuple[dict[str, Any], dict[str, TypeEntry]]:
    """Every section of a ``kind`` scenario checked against :data:`SECTIONS`: unknown
    sections and keys, required ones, types; defaults filled.  Returns the resolved table
    and the entries of its typed sections."""
    sections = SECTIONS[kind]
    allowed = [*TOP_KEYS, *sections, *(() if kind == "drawing" else ("sweep",))]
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
    entries: dict[str, TypeEntry] = {}
    for section, spec in sections.items():
        if section not in raw:
            if spec.required:
                raise ScenarioError(f"{src.file}: missing required section [{section}]")
            out[section] = check_table({}, spec.keys or {}, (section,), src)
        elif spec.typed is not None:
            out[section], entry = _typed(raw, section, spec.typed, src, types)
            if entry is not None:
                entries[section] = entry
        else:
            out[section] = check_table(raw[section], spec.keys or {}, (section,), src)
    return out, entries


def check_closed_loop(raw: dict[str, Any], out: dict[str, Any], src: Source) -> None:
    """What a closed-loop scenario's sections must hold together."""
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


def check_phase_starts(data: dict[str, Any], src: Source) -> None:
    """Every phase of a phased controller or reference starts before the run ends."""
    duration = data["simulation"]["duration"]
    for section in ("controller", "reference"):
        for i, phase in enumerate(data[section].get("phases") or ()):
            if isinstance(phase, dict) and phase.get("start", 0.0) >= duration:
                raise ScenarioError(
                    f"{src.where((section, 'phases', i, 'start'))}: the phase starts at "
                    f"{phase['start']:g} s, not before the end of the run ([simulation] "
                    f"duration = {duration:g} s)"
                )


def resolve(
    raw: dict[str, Any], src: Source, types: TypeLookup | None = None, kind: str | None = None
) -> dict[str, Any]:
    """Keys, types and required entries of a whole scenario (no robot needed)."""
    types = TypeLookup(CodePolicy()) if types is None else types
    kind = decide_kind(raw, src) if kind is None else kind
    out, _ = check_sections(raw, kind, src, types)
    if kind == "drawing":
        check_drawing(out, src)
    else:
        check_closed_loop(raw, out, src)
    return out


def _drawing_scenario(data: dict[str, Any], name: str, path: Path | None, src: Source) -> Scenario:
    """A scenario of kind ``"drawing"`` (a ``[shape]`` table; :mod:`._drawing`)."""
    from ...robots import get_robot

    if "sweep" in data:
        raise ScenarioError(
            f"{src.where(('sweep',), table=True)}: a drawing scenario sweeps with "
            "[drawing] methods and offsets, not [sweep]"
        )
    resolved = resolve(data, src, kind="drawing")
    robot = get_robot(resolved["robot"]["name"])
    return Scenario(name=name, path=path, data=resolved, robot=robot, model=robot, kind="drawing")


def scenario_from_dict(
    raw: dict[str, Any],
    name: str = "scenario",
    path: Path | None = None,
    text: str = "",
    overrides: Iterable[str] = (),
    *,
    allow_outside: bool = False,
    allow_code: bool | None = None,
    limits: Mapping[str, float] | None = None,
) -> Scenario:
    """Validate a scenario given as a dict (as parsed from TOML).

    A ``[sweep]`` table makes it a family of runs: each value of ``values`` is set at
    ``set`` (``"section.key"``) and validated as its own scenario (``members``); a sweep of
    more values than the ``members`` limit (:data:`~armctl.scenario.LIMITS`, or ``limits``)
    is refused before any member is made, and each distinct robot is built once.
    ``allow_outside``: ``[robot] file`` and a ``type``'s ``.py`` file may lie outside the
    scenario's folder.  ``allow_code``: False refuses a ``type`` that imports code (None:
    refused where ``ARMCTL_NO_CODE=1``).
    """
    where = str(path) if path else name
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: expected a table of sections, got {type(raw).__name__}")
    check_nesting(raw, where)
    data, paths = apply_overrides(raw, overrides)
    check_nesting(data, where)
    src = Source(file=str(path) if path else name, text=text, overrides=paths)
    kind = decide_kind(data, src)
    if kind == "drawing":
        return _drawing_scenario(data, name, path, src)
    base = path.parent if path else None
    types = TypeLookup(
        CodePolicy(base=base, allow_code=code_allowed(allow_code), allow_outside=allow_outside)
    )
    cache: RobotCache = {}

    def one(table: dict[str, Any]) -> tuple[dict[str, Any], Any, Any, dict[str, TypeEntry]]:
        """One scenario's (or sweep member's) sections, checks and robots."""
        out, entries = check_sections(table, kind, src, types)
        check_closed_loop(table, out, src)
        robot, model = check_robot(
            out, base, src, allow_outside, kind=kind, types=entries, lookup=types, cache=cache
        )
        return out, robot, model, entries

    sweep = data.pop("sweep", None)
    resolved, robot, model, _ = one(data)
    if sweep is None:
        return Scenario(
            name=name,
            path=path,
            data=resolved,
            robot=robot,
            model=model,
            kind=kind,
            types=dict(types.found),
            code=types.code,
        )
    keys, values, labels, panels = sweep_spec(sweep, src)
    check_members(len(values), src.where(("sweep",), table=True), limits)
    members = []
    for value, label in zip(values, labels):
        member = copy.deepcopy(data)
        for (section, key), v in zip(keys, value):
            member.setdefault(section, {})[key] = v
        try:
            r, rb, md, _ = one(member)
        except ScenarioError as err:
            raise ScenarioError(f"[sweep] member '{label}': {err}") from None
        members.append(
            Scenario(
                name=f"{name}[{label}]",
                path=path,
                data=r,
                robot=rb,
                model=md,
                kind=kind,
                types=dict(types.found),
                code=types.code,
            )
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
        types=dict(types.found),
        code=types.code,
    )


def load_scenario(
    name_or_path: str | Path,
    overrides: Iterable[str] = (),
    *,
    allow_outside: bool = False,
    allow_code: bool | None = None,
    limits: Mapping[str, float] | None = None,
) -> Scenario:
    """A shipped scenario by name, or a scenario file, validated (with ``--set`` overrides).

    Every kind loads here (:data:`~._scenario.KINDS`): a file with a ``[shape]`` table is a
    drawing.  The files a scenario names (``[robot] file``, a ``type``'s ``.py``) must lie
    under its own folder unless ``allow_outside``; the refusal says nothing about the other
    path.  A ``type`` that names code imports it unless ``allow_code`` is False (or, with
    None, ``ARMCTL_NO_CODE=1``).
    """
    path = scenario_path(name_or_path)
    raw, text = read_toml(path)
    return scenario_from_dict(
        raw,
        name=path.stem,
        path=path,
        text=text,
        overrides=overrides,
        allow_outside=allow_outside,
        allow_code=allow_code,
        limits=limits,
    )
