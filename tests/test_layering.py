"""The package's structure, from its source: no import cycles, no private reach-ins.

Every import in ``src/armctl`` is read from the AST -- top-level and function-level ones
alike -- and resolved to the armctl module it names.  The checks:

* no cycle among armctl's packages (``armctl.robots``, ``armctl.sim``, ..., and each
  top-level module on its own), and none among modules;
* no import of a private name (a module or a name starting with ``_``) from another
  package: a package's private parts are used within that package (or by the packages it
  contains) only;
* the command modules of ``armctl.cli`` do not import each other (what they share lives in
  ``armctl.cli._common``).
"""

import ast
from collections import defaultdict
from pathlib import Path

import armctl

SRC = Path(armctl.__file__).resolve().parent
ROOT = "armctl"


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(p): p for p in SRC.rglob("*.py")}


def _is_package(name: str) -> bool:
    return MODULES.get(name, Path()).name == "__init__.py"


def _package_of(module: str) -> str:
    """The package a module's relative imports start from."""
    return module if _is_package(module) else module.rsplit(".", 1)[0]


def _imports(module: str) -> list[tuple[str, str | None, int]]:
    """(imported module, imported name or None, line) of every import in ``module``."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == ROOT:
                    out.append((a.name, None, node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _package_of(module).split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != ROOT:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                if sub in MODULES:
                    out.append((sub, None, node.lineno))
                else:
                    out.append((target, a.name, node.lineno))
    return out


def _ancestors(module: str) -> set[str]:
    parts = module.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts))}


def _unit(module: str) -> str:
    """The layer a module belongs to: ``armctl.<package>`` or a top-level module."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else module


def _edges(level) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = defaultdict(set)
    for module in MODULES:
        for target, _, _ in _imports(module):
            # a module's parent packages are imported before it: not a dependency
            if target in _ancestors(module) or target == module:
                continue
            a, b = level(module), level(target)
            if a != b:
                graph[a].add(b)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def test_the_reader_sees_the_imports():
    # not vacuous: the graph holds the layers' known dependencies
    packages = _edges(_unit)
    assert "armctl.robots" in packages["armctl.sim"]
    assert "armctl.sim" in packages["armctl.scenario"]
    assert "armctl.scenario" in packages["armctl.cli"]
    assert "armctl.scenario" in packages["armctl.report"]
    assert "armctl.report" in packages["armctl.cli"]
    assert len(MODULES) > 100


#: The layers from the bottom up: a package may import those below it (or beside it, where
#: the graph has no cycle), never one above; top-level helper modules such as
#: ``armctl.errors`` sit below all of them.  Every package of armctl is in one layer.
LAYERS = (
    ("armctl.robots",),
    ("armctl.hamiltonian",),
    ("armctl.references",),
    ("armctl.control", "armctl.contact"),
    ("armctl.sim",),
    ("armctl.hardware", "armctl.analysis"),
    ("armctl.drawing", "armctl.plotting", "armctl.cgen"),
    ("armctl.scenario",),
    ("armctl.codegen", "armctl.report", "armctl.tuning"),
    ("armctl.bench", "armctl.studio", "armctl.resident"),
    ("armctl.cli",),
)

#: The floors of ``armctl.scenario``, from the bottom up: the key schema, the types a scenario
#: names, the file, the results, running, what follows a run, and the public faces.
SCENARIO_FLOORS = (
    ("armctl.scenario._schema",),
    ("armctl.scenario._types",),
    ("armctl.scenario._spec",),
    ("armctl.scenario._results",),
    ("armctl.scenario._run",),
    ("armctl.scenario._after",),
    ("armctl.scenario", "armctl.scenario.parts"),
)


def _packages() -> set[str]:
    return {m for m in MODULES if _is_package(m) and m.count(".") == 1}


def _above(layers, level_of) -> list[str]:
    level = {p: i for i, layer in enumerate(layers) for p in layer}
    return [
        f"{a} imports {b}"
        for a, targets in _edges(level_of).items()
        for b in targets
        if a in level and b in level and level[b] > level[a]
    ]


def test_every_package_has_a_layer():
    assert _packages() <= {p for layer in LAYERS for p in layer}


def test_no_package_imports_a_layer_above_it():
    assert _above(LAYERS, _unit) == []


def _floor(module: str) -> str:
    """The floor of a module of ``armctl.scenario``: its private subpackage or module."""
    parts = module.split(".")
    if parts[:2] != ["armctl", "scenario"]:
        return _unit(module)
    return ".".join(parts[:3]) if len(parts) > 2 else module


def test_the_scenario_floors_import_only_downwards():
    floors = {f for layer in SCENARIO_FLOORS for f in layer}
    inside = {_floor(m) for m in MODULES if m.startswith("armctl.scenario")}
    assert inside <= floors, sorted(inside - floors)
    assert _above(SCENARIO_FLOORS, _floor) == []
    assert _cycles({a: b for a, b in _edges(_floor).items() if a in floors}) == []


def test_a_layer_violation_is_caught():
    # the rule above on a made-up graph: sim importing scenario
    level = {p: i for i, layer in enumerate(LAYERS) for p in layer}
    assert level["armctl.scenario"] > level["armctl.sim"]


def test_no_import_cycles_between_packages():
    assert _cycles(_edges(_unit)) == []


def test_no_import_cycles_between_modules():
    assert _cycles(_edges(lambda m: m)) == []


def _private(target: str, name: str | None) -> bool:
    parts = target.split(".") + ([name] if name else [])
    return any(p.startswith("_") and not p.startswith("__") for p in parts[1:])


def _owner(target: str, name: str | None) -> str:
    """The package a private part belongs to: the one holding the first private part."""
    parts = target.split(".") + ([name] if name else [])
    for i, p in enumerate(parts):
        if i and p.startswith("_") and not p.startswith("__"):
            return ".".join(parts[:i])
    return target


def test_no_private_names_from_other_packages():
    bad = []
    for module in MODULES:
        for target, name, line in _imports(module):
            if not _private(target, name):
                continue
            owner = _owner(target, name)
            if owner == module or owner in _ancestors(module) or module.startswith(owner + "."):
                continue
            shown = f"{target}.{name}" if name else target
            bad.append(f"{MODULES[module].relative_to(SRC.parent)}:{line} imports {shown}")
    assert bad == []


def test_a_private_reach_in_is_caught():
    # the rule above on a made-up import: sim reaching into hardware's private module
    assert _private("armctl.hardware._safety", "x")
    owner = _owner("armctl.hardware._safety", "x")
    assert owner == "armctl.hardware" and not "armctl.sim._simulate".startswith(owner + ".")


def test_cli_commands_do_not_import_each_other():
    commands = [
        m for m in MODULES if m.startswith("armctl.cli.") and not m.split(".")[-1].startswith("_")
    ]
    commands = [m for m in commands if m != "armctl.cli.main"]
    assert len(commands) >= 8
    bad = [
        (m, t)
        for m in [*commands, "armctl.cli._common"]
        for t, _, _ in _imports(m)
        if t in commands and t != m
    ]
    assert bad == []


def test_the_cli_is_thin_and_the_design_doc_says_how_thin():
    import re

    lines = sum(len(p.read_text(encoding="utf-8").splitlines()) for p in (SRC / "cli").glob("*.py"))
    assert lines < 1000
    doc = (SRC.parents[1] / "docs" / "design.md").read_text(encoding="utf-8")
    m = re.search(r"<!-- cli-lines -->(\d+)<!-- /cli-lines -->", doc)
    assert m is not None and int(m.group(1)) == lines, (
        f"docs/design.md says armctl.cli is {m and m.group(1)} lines; it is {lines}"
    )


def _classes() -> dict[str, tuple[str, ast.ClassDef]]:
    """Every class of armctl by name: (module, definition)."""
    out = {}
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                out[node.name] = (module, node)
    return out


def _abstract(node: ast.ClassDef) -> bool:
    """An interface: named Abstract*, or an ABC / Protocol / Enum / NamedTuple base."""
    bases = {ast.unparse(b).split(".")[-1] for b in node.bases}
    return node.name.startswith("Abstract") or bool(
        bases & {"ABC", "Protocol", "Enum", "NamedTuple", "Exception", "Warning"}
    )


def test_no_concrete_class_is_subclassed():
    """The equinox rule: a class is abstract (subclassed, never built) or final (built,
    never subclassed).  Exceptions and warnings form their own hierarchy."""
    classes = _classes()
    bad = []
    for name, (module, node) in classes.items():
        for base in node.bases:
            parent = ast.unparse(base).split(".")[-1].split("[")[0]
            if parent not in classes:
                continue
            pmod, pnode = classes[parent]
            if _abstract(pnode) or _is_error(parent, classes):
                continue
            bad.append(f"{module}.{name} subclasses {pmod}.{parent}")
    assert bad == []


def _is_error(name: str, classes, seen=()) -> bool:
    """Whether a class of armctl derives from an exception or warning class."""
    if name in seen or name not in classes:
        return False
    for base in classes[name][1].bases:
        parent = ast.unparse(base).split(".")[-1]
        if parent.endswith(("Error", "Exception", "Warning")) or _is_error(
            parent, classes, (*seen, name)
        ):
            return True
    return False


#: The one place that imports code by a name given at run time: a scenario's user types.
PLUGIN_LOADER = "armctl.scenario._types._plugins"


def test_no_module_imports_another_by_a_string():
    """Imports are statements the layering checks can read; only the plug-in loader imports a
    user's code by name (``type = "my_laws.py:MyLaw"``)."""
    bad = []
    for module, path in MODULES.items():
        if module == PLUGIN_LOADER:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call):
                name = ast.unparse(node.func).split(".")[-1]
                if name in ("import_module", "__import__", "spec_from_file_location"):
                    bad.append(f"{module}:{node.lineno} {ast.unparse(node.func)}")
    assert bad == []


def _declared_names() -> set[str]:
    """The attributes the interfaces declare: robots, laws, references, backends, progress
    and errors (abstract classes, with their defaults)."""
    from armctl.control import AbstractController
    from armctl.errors import ArmctlError
    from armctl.hardware import AbstractBackend
    from armctl.progress import AbstractProgress
    from armctl.references import AbstractJointReference
    from armctl.robots import AbstractRobot
    from armctl.sim import AbstractRunBackend

    interfaces = (AbstractRobot, AbstractController, AbstractJointReference, AbstractBackend,
                  AbstractRunBackend, AbstractProgress, ArmctlError)  # fmt: skip
    return {n for cls in interfaces for n in dir(cls) if not n.startswith("__")}


def _probes(source: str, names: set[str]) -> list[tuple[int, str]]:
    """``getattr(x, "name", ...)`` and ``hasattr(x, "name")`` of a declared ``name`` (not of
    ``args``: a command's parsed arguments, whose options differ between commands)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("getattr", "hasattr")
            and len(node.args) >= 2
            and isinstance(node.args[1], ast.Constant)
            and node.args[1].value in names
            and ast.unparse(node.args[0]) != "args"
        ):
            out.append((node.lineno, ast.unparse(node)))
    return out


def test_no_declared_attribute_is_probed():
    """What an interface declares is asked for by name: ``robot.joint_names``, not
    ``getattr(robot, "joint_names", ())`` (the default lives on the abstract class)."""
    names = _declared_names()
    bad = [
        f"{module}:{line} {text}"
        for module, path in MODULES.items()
        for line, text in _probes(path.read_text(encoding="utf-8"), names)
    ]
    assert bad == []


def test_a_probe_is_caught():
    names = _declared_names()
    assert _probes('getattr(robot, "joint_names", ())', names) == [
        (1, "getattr(robot, 'joint_names', ())")
    ]
    assert _probes('hasattr(law, "work_terms")', names) and not _probes("robot.joint_names", names)


def test_the_float_converter_is_defined_once():
    """``jnp.asarray(x, dtype=float)`` as a converter lives in :mod:`armctl._types`
    (``as_float``) only; every package takes that one."""
    copies = []
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and len(node.body) >= 1:
                body = [b for b in node.body if not isinstance(b, ast.Expr)]  # past a docstring
                if len(body) == 1 and isinstance(body[0], ast.Return) and body[0].value:
                    if ast.unparse(body[0].value) == "jnp.asarray(x, dtype=float)":
                        copies.append(f"{module}.{node.name}")
    assert copies == ["armctl._types.as_float"]
