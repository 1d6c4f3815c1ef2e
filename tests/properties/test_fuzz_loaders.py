"""Fuzzing the loaders of data files with hypothesis: the only failure is one ArmctlError line.

Targets: the scenario loader on mutated dicts (:func:`armctl.scenario.scenario_from_dict`),
on mutated TOML text and ``--set`` overrides (:func:`armctl.scenario.load_scenario`), the
robot TOML loader on mutated files (:func:`armctl.robots.load_robot_file`) and the safe
expression evaluator on random text and random grammar trees.  Contract: each example
returns or raises an :class:`~armctl.errors.ArmctlError` whose message is one line; no other
exception (0 tracebacks) and no example longer than ``HANG_S`` (0 hangs: a timer interrupts
it).  The seeds are the shipped scenarios and robots.

The budget is fixed and derandomized (the same examples every run): ``budget(n)`` examples
per target, about 10 s in all on one core.  ``ARMCTL_FUZZ_SCALE=N`` multiplies every budget
(a longer run: ``ARMCTL_FUZZ_SCALE=100 .venv/bin/python -m pytest -p no:xdist
tests/properties/test_fuzz_loaders.py``); ``ARMCTL_FUZZ_RANDOM=1`` draws fresh examples.
"""

import contextlib
import copy
import math
import os
import signal
import tomllib
import warnings
from datetime import timedelta

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import armctl  # noqa: F401
from armctl._safe_eval import FUNCTIONS, compile_expression, number
from armctl.errors import ArmctlError, InputError
from armctl.robots import load_robot_file
from armctl.scenario import CONTROLLERS, REFERENCES, SECTIONS, load_scenario, scenario_from_dict
from armctl.scenario.parts import scenario_path as _scenario_path

SCALE = int(os.environ.get("ARMCTL_FUZZ_SCALE", "1"))
RANDOM = os.environ.get("ARMCTL_FUZZ_RANDOM") == "1"
#: the longest one example may take before it counts as a hang, s
HANG_S = 20.0
#: hypothesis's per-example deadline (a slow example fails the test), ms
DEADLINE_MS = 5000


def budget(n: int) -> int:
    """``n`` examples times ``ARMCTL_FUZZ_SCALE``."""
    return n * SCALE


def fuzz_settings(n: int):
    return settings(
        max_examples=budget(n),
        deadline=timedelta(milliseconds=DEADLINE_MS),
        derandomize=not RANDOM,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
        phases=[Phase.explicit, Phase.generate],  # no shrinking: a failure prints at once
    )


class Hang(Exception):
    """An example ran longer than HANG_S."""


@contextlib.contextmanager
def time_limit(seconds: float = HANG_S):
    def alarm(signum, frame):
        raise Hang(f"example ran longer than {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def only_armctl_errors(fn, *args, **kw):
    """Call ``fn``; an ArmctlError must be one line; anything else fails the test."""
    with time_limit(), warnings.catch_warnings():
        warnings.simplefilter("error", SyntaxWarning)  # printed, it would be a second line
        try:
            return fn(*args, **kw)
        except ArmctlError as err:
            msg = str(err)
            assert "\n" not in msg and "\r" not in msg, msg
            return err


SEED_SCENARIOS = (
    "pera3-circle-sim",
    "pera3-circle-exp",
    "pera3-spr",
    "planar2-gyro-kg-sweep",
    "planar2-joint-gyro",
    "planar3-gyro-circle",
    "planar3-se2-line",
    "pera3-circle-variable-gains",
)
SEED_ROBOTS = ("planar2", "pera3", "planar3")
ROBOT_DIR = _scenario_path("planar2-joint-gyro").parents[1] / "robots" / "data"

#: key names a mutation may insert: every section, key and type the schema knows
KEY_NAMES = sorted(
    {*SECTIONS["experiment"], "description", "sweep", "set", "values", "labels", "type"}
    | {"phases", "start"}
    | {k for sec in SECTIONS["experiment"].values() for k in (sec.keys or {})}
    | {k for entry in [*CONTROLLERS.values(), *REFERENCES.values()] for k in entry.keys}
)
TYPE_NAMES = sorted({*CONTROLLERS, *REFERENCES})
STRINGS = [
    "",
    " ",
    "pi/2",
    "-90*deg",
    "1/0",
    "atan2(1)",
    "sqrt(1, 2)",
    "sin()",
    "nan",
    "inf",
    "1e308*10",
    "10**400",
    "(-8)**(1/3)",
    "__import__('os')",
    "\x1b[31m",
    "a\rb",
    "a\nb",
    "\x00",
    "../x.toml",
    "/etc/passwd",
    "robots/planar2-free.toml",
    "controller.Kp",
    "simulation.duration",
    "reference.phases",
    "-" * 2000 + "1",
    "1" + "+1" * 600,
    "9" * 400,
    *TYPE_NAMES,
    "experiment",
    "sampled",
    "continuous",
    "rk4",
    "dopri8",
    "pera3",
    "planar2",
    "wam7",
]


def leaves():
    return st.one_of(
        st.booleans(),
        st.integers(),
        st.integers(-3, 3),
        st.floats(),
        st.floats(-10, 10),
        st.sampled_from(STRINGS),
        st.text(max_size=12),
        st.none(),
        st.dates(),
        st.times(),
        st.integers(0, 2).map(
            lambda k: (2**63, 10**400, -(10**5000))[k]
        ),  # no repr past 4300 digits
    )


def values():
    keys = st.one_of(st.sampled_from(KEY_NAMES), st.text(max_size=6), st.integers(-2, 2))
    return st.recursive(
        leaves(),
        lambda inner: st.one_of(
            st.lists(inner, max_size=4), st.dictionaries(keys, inner, max_size=4)
        ),
        max_leaves=8,
    )


def _paths(node, prefix=()):
    """Every (path, value) below ``node`` (dicts and lists)."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _set(root, path, value):
    node = root
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _delete(root, path):
    node = root
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


@st.composite
def mutated_dicts(draw):
    """A shipped scenario with 1-4 random edits: replace, delete, insert a key, retype."""
    name = draw(st.sampled_from(SEED_SCENARIOS))
    raw = copy.deepcopy(_SEEDS[name])
    for _ in range(draw(st.integers(1, 4))):
        paths = [p for p, _ in _paths(raw) if p]
        op = draw(st.sampled_from(["replace", "delete", "insert", "type"]))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        if op == "replace":
            _set(raw, path, draw(values()))
        elif op == "delete":
            _delete(raw, path)
        elif op == "type":
            _set(raw, path, draw(st.sampled_from(TYPE_NAMES)))
        else:
            tables = [p for p, v in _paths(raw) if isinstance(v, dict)]
            where = draw(st.sampled_from(tables))
            node = raw
            for p in where:
                node = node[p]
            node[draw(st.sampled_from(KEY_NAMES))] = draw(values())
    return raw


LINES = [
    "[sweep]",
    'set = "controller.Kp"',
    "values = [1, [2, 2], {a = 1}]",
    "[[reference.phases]]",
    "[[controller.phases]]",
    "start = 1e308",
    "start = -1",
    'type = "phased"',
    "q = [nan, inf]",
    "q = " + "[" * 40 + "]" * 40,
    "x = " + "[" * 3000 + "]" * 3000,
    'file = "/etc/passwd"',
    'file = "../../x.toml"',
    'description = "\\u001b[2J"',
    'mode = "experiment"',
    "[hardware]",
    "elbow_yaw = 1e308",
    "duration = 1e-300",
    "rate = 1e-300",
    "seed = -1",
    'alpha = ["atan2(1)", 1, 1]',
    "[robot]",
    'model = "wam7"',
    "mass_scale = 1e308",
    "base_offset = [1, 2]",
    "[initial]",
    "[plant]",
    "viscous = -1",
    "dt = 1e308",
    "substeps = 0",
    "'\\u0000' = 1",
    "duration = " + "9" * 5000,
    "duration = " + "9" * 400,
]


@st.composite
def mutated_texts(draw):
    """A shipped scenario's TOML text with 1-4 edits of lines, characters or bytes."""
    name = draw(st.sampled_from(SEED_SCENARIOS))
    lines = _SEED_TEXT[name].splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, max(len(lines) - 1, 0)))
        op = draw(st.sampled_from(["insert", "delete", "duplicate", "swap", "chars", "number"]))
        if op == "insert":
            lines.insert(i, draw(st.one_of(st.sampled_from(LINES), st.text(max_size=30))))
        elif op == "delete" and lines:
            del lines[i]
        elif op == "duplicate" and lines:
            lines.insert(i, lines[i])
        elif op == "swap" and lines:
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "chars" and lines:
            line = lines[i]
            k = draw(st.integers(0, len(line)))
            lines[i] = line[:k] + draw(st.text(max_size=4)) + line[k + draw(st.integers(0, 3)) :]
        elif op == "number" and lines and "=" in lines[i]:
            key = lines[i].split("=", 1)[0]
            num = draw(st.sampled_from(["0", "-1", "1e308", "-1e308", "nan", "inf", "1e-320"]))
            lines[i] = f"{key}= {num}"
    text = "\n".join(lines) + "\n"
    data = text.encode("utf-8", "surrogatepass")
    if draw(st.integers(0, 9)) == 0:  # now and then, bytes that are not UTF-8
        k = draw(st.integers(0, len(data)))
        data = data[:k] + draw(st.binary(min_size=1, max_size=3)) + data[k:]
    return data


OVERRIDE_KEYS = sorted(
    {f"{s}.{k}" for s, sec in SECTIONS["experiment"].items() for k in (sec.keys or {})}
    | {"controller.alpha", "controller.Kp", "reference.phases.2.start", "reference.radius"}
)
OVERRIDE_VALUES = [
    "1",
    "-1",
    "0",
    "1e308",
    "nan",
    "inf",
    "[1, 2]",
    "[[1]]",
    '"pi/2"',
    '"atan2(1)"',
    "true",
    "{a = 1}",
    "[" * 2000 + "]" * 2000,
    "9" * 5000,
    "sampled",
    "experiment",
    "'\\u001b'",
    "",
    "=",
]


@pytest.fixture(scope="module", autouse=True)
def _seeds():
    """The parsed seeds (and one load of each, so no example pays for a first import)."""
    for name in SEED_SCENARIOS:
        text = _scenario_path(name).read_text()
        _SEED_TEXT[name] = text
        _SEEDS[name] = tomllib.loads(text)
        load_scenario(name)
    for name in SEED_ROBOTS:
        _ROBOT_TEXT[name] = (ROBOT_DIR / f"{name}.toml").read_text()


_SEEDS: dict = {}
_SEED_TEXT: dict = {}
_ROBOT_TEXT: dict = {}


@given(raw=mutated_dicts())
@fuzz_settings(150)
def test_fuzz_scenario_dicts(raw):
    """A shipped scenario as a dict with 1-4 random edits: a scenario or one error line."""
    base = _scenario_path("planar2-joint-gyro")
    only_armctl_errors(scenario_from_dict, raw, path=base)  # files relative to the shipped folder


@given(data=mutated_texts())
@fuzz_settings(150)
def test_fuzz_scenario_files(data, tmp_path_factory):
    """A shipped scenario file with 1-4 edited lines, characters, numbers or bytes."""
    folder = tmp_path_factory.mktemp("fuzz", numbered=True)
    (folder / "robots").mkdir()
    (folder / "robots" / "planar2-free.toml").write_text(
        (_scenario_path("planar2-joint-gyro").parent / "robots" / "planar2-free.toml").read_text()
    )
    p = folder / "s.toml"
    p.write_bytes(data)
    only_armctl_errors(load_scenario, str(p))


@given(
    name=st.sampled_from(SEED_SCENARIOS),
    sets=st.lists(
        st.tuples(
            st.one_of(st.sampled_from(OVERRIDE_KEYS), st.text(max_size=12)),
            st.one_of(st.sampled_from(OVERRIDE_VALUES), st.text(max_size=12)),
        ),
        min_size=1,
        max_size=3,
    ),
)
@fuzz_settings(100)
def test_fuzz_scenario_overrides(name, sets):
    """1-3 random ``--set`` overrides of a shipped scenario."""
    only_armctl_errors(load_scenario, name, [f"{k}={v}" for k, v in sets])


ROBOT_LINES = [
    "[[joint]]",
    "dh = [0, 0.3, 0, 0]",
    "mass = 1e308",
    "mass = nan",
    'mass = "atan2(1)"',
    "com = [1, 2]",
    "inertia = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]",
    "inertia = [1e308, 1e308, 1e308, 0, 0, 0]",
    "limits = [1, -1]",
    "limits_deg = [0, 1e308]",
    "torque_limit = 0",
    "tool_matrix = [[1, 0], [0, 1]]",
    "base_matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0]]",
    'convention = "modifed"',
    'inertia_model = "x"',
    "gravity = [0, 0]",
    "cuboid = [-1, 1, 1]",
    'name = "\\u001b[31m"',
]


@st.composite
def mutated_robots(draw):
    lines = _ROBOT_TEXT[draw(st.sampled_from(SEED_ROBOTS))].splitlines()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["insert", "delete", "replace", "number"]))
        if op == "insert":
            lines.insert(i, draw(st.sampled_from(ROBOT_LINES)))
        elif op == "delete":
            del lines[i]
        elif op == "replace":
            lines[i] = draw(st.sampled_from(ROBOT_LINES))
        elif "=" in lines[i]:
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {draw(st.sampled_from(['0', '-1', '1e308', 'nan', '[]', '{}']))}"
        if not lines:
            break
    return "\n".join(lines) + "\n"


@given(text=mutated_robots())
@fuzz_settings(40)
def test_fuzz_robot_files(text, tmp_path_factory):
    """A shipped robot file with 1-3 edited lines: a robot or one error line."""
    p = tmp_path_factory.mktemp("robot", numbered=True) / "r.toml"
    p.write_text(text)
    only_armctl_errors(load_robot_file, p)


ALPHABET = "0123456789.e+-*/() ,piatnsqrcolgbdxu_"


def grammar():
    names = st.sampled_from(["pi", "e", "tau", "deg", "t", "x"])
    nums = st.one_of(
        st.integers(0, 10**6).map(str),
        st.floats(0, 1e6, allow_nan=False).map(repr),
        st.sampled_from(["1e308", "1e-320", "0", "0.0", "9" * 300]),
    )

    def extend(inner):
        binop = st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "**"]), inner).map(
            lambda t: f"({t[0]}{t[1]}{t[2]})"
        )
        unary = st.tuples(st.sampled_from(["-", "+"]), inner).map("".join)
        call = st.tuples(st.sampled_from(FUNCTIONS), st.lists(inner, max_size=3)).map(
            lambda t: f"{t[0]}({', '.join(t[1])})"
        )
        return st.one_of(binop, unary, call)

    return st.recursive(st.one_of(nums, names), extend, max_leaves=12)


@given(text=st.one_of(st.text(alphabet=ALPHABET, max_size=40), st.text(max_size=20), grammar()))
@fuzz_settings(600)
def test_fuzz_expressions(text):
    """Random text and random grammar trees: a finite float or one InputError line."""
    out = only_armctl_errors(number, text, "x")
    assert isinstance(out, InputError) or (isinstance(out, float) and math.isfinite(out))
    f = only_armctl_errors(compile_expression, text, ("t",))
    if callable(f):
        only_armctl_errors(f, math, t=0.5)


def test_the_harness_catches_a_crash_and_a_hang():
    """A non-ArmctlError escapes; an endless example is interrupted."""
    with pytest.raises(ZeroDivisionError):
        only_armctl_errors(lambda: 1 / 0)
    with pytest.raises(Hang):
        with time_limit(0.2):
            while True:
                pass
