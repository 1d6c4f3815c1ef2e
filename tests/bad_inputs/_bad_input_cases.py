"""The bad-input catalogue: one row per mistake a user can make.

Each :class:`Case` says what was tried, how the input is made (``argv(tmp)`` gives the
``armctl`` command line, writing any files it needs under the folder ``tmp``), the
substring the one-line ``armctl: error: ...`` must hold, and, where a library call
reaches the same mistake, the exception class it raises (``library(tmp)``).
``make_reliability_doc.py`` turns this table into ``docs/reliability.md``.
"""

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from armctl.errors import (
    ArmctlError,
    ClaimsError,
    DescriptionError,
    GainError,
    InputError,
    ScenarioError,
    SweepIncomplete,
    UnknownNameError,
)
from armctl.resident import WorkerError
from armctl.scenario import ResourceLimit


@dataclass(frozen=True)
class Case:
    id: str
    area: str  # cli, scenario, robot, gains, reference, initial, files, plant
    tried: str
    message: str
    argv: Callable[[Path], list[str]] | None = None
    library: Callable[[Path], object] | None = None
    exc: type[ArmctlError] | None = None


#: A cheap, valid scenario: 2-link arm, joint PD to a set point (nothing here simulates).
TINY = """\
description = "tiny: planar2 joint PD to a set point"
[robot]
name = "planar2"
[controller]
type = "joint_pd"
Kp = [10, 10]
Kd = [1, 1]
[reference]
type = "setpoint"
q = [0.5, 0.5]
[initial]
q = [0, 0]
[simulation]
duration = 0.2
dt = 0.01
solver = "rk4"
"""

#: The same arm under the position-only PBC (gains checked against Theorem 4.2).
PBC = """\
description = "tiny: planar2 PBC"
[robot]
name = "planar2"
[controller]
type = "pbc"
KI = [1, 1]
Kc = [1, 1]
Rc = [1, 1]
[reference]
type = "setpoint"
q = [0.5, 0.5]
[simulation]
duration = 0.2
"""

PDPBC = PBC.replace('type = "pbc"\nKI = [1, 1]\nKc = [1, 1]\nRc = [1, 1]',
                    'type = "pd_pbc"\nKp = [1, 1]\nKd = [1, 1]')  # fmt: skip

SAT = PBC.replace('type = "pbc"\nKI = [1, 1]',
                  'type = "saturated_pbc"\nalpha = [1, 1]\nbeta = [1, 1]')  # fmt: skip

CIRCLE = """\
description = "tiny: pera3 circle"
[robot]
name = "pera3-thesis"
[controller]
type = "joint_pd"
Kp = [10, 10, 10]
Kd = [1, 1, 1]
[reference]
type = "circle"
radius = 0.2
period = 15
[simulation]
duration = 0.2
"""

ROBOT = """\
name = "tiny"
convention = "modified"
[[joint]]
dh = [0, 0, 0, 0]
mass = 1.0
com = [0.1, 0, 0]
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
[[joint]]
dh = [0, 0.3, 0, 0]
mass = 0.5
com = [0.1, 0, 0]
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
"""


def _write(tmp: Path, text: str | bytes, name: str = "s.toml") -> Path:
    p = tmp / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


def run_file(text: str | bytes, *extra: str) -> Callable[[Path], list[str]]:
    """``armctl run <text written to s.toml> --out <tmp>/o`` plus ``extra``."""
    return lambda tmp: ["run", str(_write(tmp, text)), "--out", str(tmp / "o"), "-q", *extra]


def load_file(text: str | bytes) -> Callable[[Path], object]:
    """``build(load_scenario(<text written to s.toml>))``."""

    def call(tmp: Path) -> object:
        from armctl.scenario import build, load_scenario

        return build(load_scenario(str(_write(tmp, text))))

    return call


def scenario(id, area, tried, text, message, exc=ScenarioError) -> Case:
    return Case(id, area, tried, message, argv=run_file(text), library=load_file(text), exc=exc)


def edit(base: str, old: str, new: str) -> str:
    assert old in base, old
    return base.replace(old, new, 1)


def robot_case(id, tried, robot_text, message, exc=DescriptionError) -> Case:
    def argv(tmp: Path) -> list[str]:
        _write(tmp, robot_text, "r.toml")
        return ["model", str(tmp / "r.toml"), "--q", "0,0"]

    def library(tmp: Path) -> object:
        from armctl.robots._loader import load_robot_file as load_robot

        return load_robot(_write(tmp, robot_text, "r.toml"))

    return Case(id, "robot", tried, message, argv=argv, library=library, exc=exc)


def _out_under_file(tmp: Path) -> list[str]:
    (tmp / "afile").write_text("not a folder\n")
    return ["run", str(_write(tmp, TINY)), "--out", str(tmp / "afile" / "sub"), "-q"]


def _out_is_file(tmp: Path) -> list[str]:
    (tmp / "afile").write_text("not a folder\n")
    return ["run", str(_write(tmp, TINY)), "--out", str(tmp / "afile"), "-q"]


def _out_holds(name: str) -> Callable[[Path], list[str]]:
    def argv(tmp: Path) -> list[str]:
        (tmp / "o").mkdir()
        (tmp / "o" / name).write_text("{}\n")
        return ["run", str(_write(tmp, TINY)), "--out", str(tmp / "o"), "-q"]

    return argv


def _scenario_is_folder(tmp: Path) -> list[str]:
    (tmp / "d.toml").mkdir()
    return ["run", str(tmp / "d.toml"), "--out", str(tmp / "o")]


def _pdpbc_position_only(tmp: Path) -> object:
    from armctl.control import PDPBC as PDPBCLaw
    from armctl.references import SetPoint
    from armctl.robots import get_robot
    from armctl.sim import Plant, simulate

    robot = get_robot("planar2")
    law = PDPBCLaw(robot, Kp=[1.0, 1.0], Kd=[1.0, 1.0])
    return simulate(Plant(robot, sensors="position"), law, SetPoint([0.5, 0.5]), [0.0, 0.0], t1=0.1)


def _plant_bad_sensors(tmp: Path) -> object:
    from armctl.robots import get_robot
    from armctl.sim import Plant

    return Plant(get_robot("planar2"), sensors="torque")


def _simulate_nan_q0(tmp: Path) -> object:
    from armctl.control import JointPD
    from armctl.references import SetPoint
    from armctl.robots import get_robot
    from armctl.sim import Plant, simulate

    robot = get_robot("planar2")
    law = JointPD(robot, Kp=[1.0, 1.0], Kd=[1.0, 1.0])
    return simulate(Plant(robot), law, SetPoint([0.5, 0.5]), [float("nan"), 0.0], t1=0.1)


def _argv(*args: str) -> Callable[[Path], list[str]]:
    return lambda tmp: list(args)


def _worker_start(idle: float) -> object:
    """``armctl.resident.start``, which refuses the idle time before it starts anything."""
    from armctl.resident import start

    return start([sys.executable, "-c", "pass"], idle)


def _studio(scenario: str, port: int | None = None) -> object:
    """``armctl.studio`` as a library call that would serve without blocking (each bad
    input here is refused before any server starts)."""
    from armctl.studio import studio

    return studio(scenario, port=port, open_browser=False, block=False, say=lambda s: None)


#: A valid claims file of the reproduction report (``armctl reproduce --claims DIR``).
CLAIMS = """\
title = "tiny"
thesis = "000"
scenarios = ["pera3-circle-sim"]

[[claim]]
id = "tiny-settle"
where = "§5.2"
statement = "Convergence is achieved well within one second"
thesis_value = "well within 1 s"
scenario = "pera3-circle-sim"
metric = "settle_time"
unit = "s"
check = { op = "<", value = 1.0 }
explanation = ""
"""


def _claims_folder(tmp: Path, text: str | bytes) -> Path:
    (tmp / "claims").mkdir(exist_ok=True)
    _write(tmp / "claims", text, "t.toml")
    return tmp / "claims"


def claims_case(id: str, tried: str, text: str | bytes, message: str) -> Case:
    """``armctl reproduce --claims DIR`` with ``text`` as DIR's one topic file: refused as
    the files are read, before anything runs."""

    def argv(tmp: Path) -> list[str]:
        folder = _claims_folder(tmp, text)
        return ["reproduce", "--claims", str(folder), "--out", str(tmp / "o"), "-q"]

    def library(tmp: Path) -> object:
        from armctl.report import load_claims

        return load_claims(_claims_folder(tmp, text))

    return Case(id, "report", tried, message, argv=argv, library=library, exc=ClaimsError)


def _reproduce_out_is_file(tmp: Path) -> list[str]:
    (tmp / "afile").write_text("not a folder\n")
    return ["reproduce", "--only", "pera3-circle-sim", "--out", str(tmp / "afile"), "-q"]


def _reproduce_only(name: str) -> Callable[[Path], list[str]]:
    return lambda tmp: ["reproduce", "--only", name, "--out", str(tmp / "o"), "-q"]


def _reproduce_only_library(name: str) -> Callable[[Path], object]:
    def call(tmp: Path) -> object:
        from armctl.report import reproduce

        return reproduce(tmp / "o", only=[name])

    return call


def _animate(source, out, **kw) -> object:
    from armctl.scenario import animate

    return animate(source, out, **kw)


def _sweep_folder(tmp: Path) -> list[str]:
    """``armctl animate`` of a sweep's results folder (metrics.json and members/)."""
    (tmp / "o" / "members" / "000").mkdir(parents=True)
    (tmp / "o" / "metrics.json").write_text('{"runs": []}\n')
    return ["animate", str(tmp / "o"), "--out", str(tmp / "x.gif")]


#: An experiment through the hardware loop on the PERA: joint PD to a set point.
EXP = """\
description = "tiny: pera3 experiment"
[robot]
name = "pera3"
[controller]
type = "joint_pd"
Kp = [10, 10, 10]
Kd = [1, 1, 1]
[reference]
type = "setpoint"
q = [0.1, 0.1, 0.5]
[initial]
q = [0, 0, 0.5]
[simulation]
duration = 0.05
mode = "experiment"
solver = "rk4"
[hardware]
offset = "none"
"""

#: A phased reference: a set point, then another from t = 0.1 s.
PHASED = edit(
    TINY,
    'type = "setpoint"\nq = [0.5, 0.5]',
    'type = "phased"\n[[reference.phases]]\nstart = 0\ntype = "setpoint"\nq = [0, 0]\n'
    '[[reference.phases]]\nstart = 0.1\ntype = "setpoint"\nq = [0.5, 0.5]',
)


def scn(id: str, area: str, tried: str, base: str, old: str, new: str, message: str,
        exc=ScenarioError) -> Case:  # fmt: skip
    """A scenario case: ``base`` with ``old`` replaced by ``new``."""
    return scenario(id, area, tried, edit(base, old, new), message, exc)


def add(id: str, area: str, tried: str, base: str, extra: str, message: str,
        exc=ScenarioError) -> Case:  # fmt: skip
    """A scenario case: ``base`` with ``extra`` appended."""
    return scenario(id, area, tried, base + extra, message, exc)


def sets(id: str, area: str, tried: str, base: str, message: str, *overrides: str) -> Case:
    """``armctl run`` of ``base`` with ``--set`` overrides (the command line only)."""
    extra = [a for o in overrides for a in ("--set", o)]
    return Case(id, area, tried, message, argv=run_file(base, *extra))


def runs(id: str, area: str, tried: str, text: str, message: str) -> Case:
    """``armctl run`` of ``text`` only: the mistake is found when the run is set up."""
    return Case(id, area, tried, message, argv=run_file(text))


def cli(id: str, area: str, tried: str, message: str, *argv: str) -> Case:
    return Case(id, area, tried, message, argv=_argv(*argv))


def _scenario_robot_file(name: str) -> Callable[[Path], list[str]]:
    """A scenario in ``tmp/a`` whose ``[robot] file`` is ``name`` (``tmp/r.toml`` exists)."""

    def argv(tmp: Path) -> list[str]:
        (tmp / "a").mkdir(exist_ok=True)
        (tmp / "r.toml").write_text(ROBOT)
        p = _write(tmp / "a", edit(TINY, 'name = "planar2"', f'file = "{name}"'))
        return ["run", str(p), "--out", str(tmp / "o"), "-q"]

    return argv


def _scenario_robot_library(name: str) -> Callable[[Path], object]:
    def call(tmp: Path) -> object:
        from armctl.scenario import load_scenario

        _scenario_robot_file(name)(tmp)
        return load_scenario(str(tmp / "a" / "s.toml"))

    return call


def outside(id: str, tried: str, name: str) -> Case:
    """A scenario naming a file outside its folder: refused, the same line if it exists."""
    return Case(
        id,
        "files",
        tried,
        "is not under the scenario's folder",
        argv=_scenario_robot_file(name),
        library=_scenario_robot_library(name),
        exc=ScenarioError,
    )


def expression(id: str, text: str, message: str) -> Case:
    """``[simulation] duration = "<text>"``."""
    quoted = text.replace("\\", "\\\\").replace('"', '\\"')
    shown = f"{text[:40]!r}" + ("..." if len(text) > 40 else "")
    return scenario(id, "expressions", f"duration = {shown}",
                    edit(TINY, "duration = 0.2", f'duration = "{quoted}"'), message)  # fmt: skip


def long_sum(n: int) -> str:
    """``1+1+...+1`` with ``n`` additions."""
    return "1" + "+1" * n


R = ROBOT
J2 = "dh = [0, 0.3, 0, 0]\nmass = 0.5"

CASES: tuple[Case, ...] = (
    # -- the command line -------------------------------------------------------------
    Case(
        "cli-no-command",
        "cli",
        "armctl with no command",
        "the following arguments are required: COMMAND",
        argv=_argv(),
    ),
    Case("cli-unknown-command", "cli", "armctl rnu", "invalid choice: 'rnu'", argv=_argv("rnu")),
    Case(
        "worker-unknown-action",
        "cli",
        "armctl worker strat",
        "invalid choice: 'strat'",
        argv=_argv("worker", "strat"),
    ),  # fmt: skip
    Case(
        "worker-idle-not-positive",
        "cli",
        "armctl worker start --idle -5",
        "--idle must be a positive number of seconds, got -5.0",
        argv=_argv("worker", "start", "--idle", "-5"),
        library=lambda tmp: _worker_start(-5.0),
        exc=WorkerError,
    ),
    Case(
        "studio-drawing",
        "cli",
        "armctl studio pera3-draw-heart (a drawing, not one run)",
        "pera3-draw-heart is a drawing scenario",
        argv=_argv("studio", "pera3-draw-heart", "--no-browser"),
        library=lambda tmp: _studio("pera3-draw-heart"),
        exc=InputError,
    ),
    Case(
        "studio-unknown-scenario",
        "cli",
        "armctl studio pera3-circel-sim",
        "unknown scenario 'pera3-circel-sim'",
        argv=_argv("studio", "pera3-circel-sim", "--no-browser"),
        library=lambda tmp: _studio("pera3-circel-sim"),
        exc=UnknownNameError,
    ),
    Case(
        "studio-port",
        "cli",
        "armctl studio --port 70000",
        "--port 70000 is not a port number",
        argv=_argv("studio", "--port", "70000", "--no-browser"),
        library=lambda tmp: _studio("pera3-circle-sim", port=70000),
        exc=InputError,
    ),
    Case(
        "cli-run-no-scenario",
        "cli",
        "armctl run",
        "the following arguments are required: NAME_OR_PATH",
        argv=_argv("run"),
    ),
    Case(
        "cli-unknown-option",
        "cli",
        "armctl run TINY --frobnicate",
        "unrecognized arguments: --frobnicate",
        argv=run_file(TINY, "--frobnicate"),
    ),
    Case(
        "cli-set-no-equals",
        "cli",
        "--set simulation.duration",
        "expected section.key=value",
        argv=run_file(TINY, "--set", "simulation.duration"),
    ),
    Case(
        "cli-set-no-section",
        "cli",
        "--set duration=1",
        "--set duration: unknown key 'duration'",
        argv=run_file(TINY, "--set", "duration=1"),
    ),
    Case(
        "cli-set-unknown-key",
        "cli",
        "--set simulation.durations=1",
        "did you mean 'duration'?",
        argv=run_file(TINY, "--set", "simulation.durations=1"),
    ),
    Case(
        "cli-set-bad-value",
        "cli",
        "--set simulation.duration=-1",
        "--set simulation.duration: must be positive",
        argv=run_file(TINY, "--set", "simulation.duration=-1"),
    ),
    Case(
        "cli-model-qdot-length",
        "cli",
        "armctl model pera3 --q 0,0,0 --qdot 0,0",
        "expected 3 values",
        argv=_argv("model", "pera3", "--q", "0,0,0", "--qdot", "0,0"),
    ),
    Case(
        "cli-model-q-nan",
        "cli",
        "armctl model pera3 --q nan,0,0",
        "unknown name 'nan'",
        argv=_argv("model", "pera3", "--q", "nan,0,0"),
    ),
    Case(
        "cli-model-unsafe-expr",
        "cli",
        "armctl model planar2 --q __import__('os'),0",
        "only the functions",
        argv=_argv("model", "planar2", "--q", "__import__('os'),0"),
    ),
    # -- scenario files ---------------------------------------------------------------
    scenario(
        "scn-empty-file", "scenario", "an empty file", "", "missing required key 'description'"
    ),
    scenario(
        "scn-description-two-lines",
        "scenario",
        "a two-line description",
        edit(TINY, '"tiny: planar2 joint PD to a set point"', '"""a\nb"""'),
        "description",
    ),
    scenario(
        "scn-duration-zero",
        "scenario",
        "duration = 0",
        edit(TINY, "duration = 0.2", "duration = 0"),
        "[simulation] duration",
    ),
    scenario(
        "scn-dt-negative",
        "scenario",
        "dt = -0.01",
        edit(TINY, "dt = 0.01", "dt = -0.01"),
        "[simulation] dt",
    ),
    scenario(
        "scn-substeps-fraction",
        "scenario",
        "substeps = 2.5",
        edit(TINY, 'solver = "rk4"', 'solver = "rk4"\nsubsteps = 2.5'),
        "[simulation] substeps",
    ),
    scenario(
        "scn-save-every-zero",
        "scenario",
        "save_every = 0",
        edit(TINY, 'solver = "rk4"', 'solver = "rk4"\nsave_every = 0'),
        "[simulation] save_every",
    ),
    scenario(
        "scn-mode-typo",
        "scenario",
        'mode = "sampeld"',
        edit(TINY, 'solver = "rk4"', 'solver = "rk4"\nmode = "sampeld"'),
        "did you mean 'sampled'?",
    ),
    scenario(
        "scn-saturate-string",
        "scenario",
        'saturate = "yes"',
        TINY + '[plant]\nsaturate = "yes"\n',
        "[plant] saturate",
    ),
    scenario(
        "scn-viscous-length",
        "scenario",
        "viscous = [1, 2, 3] on a 2-joint arm",
        TINY + "[plant]\nviscous = [1, 2, 3]\n",
        "[plant] viscous",
    ),
    scenario(
        "scn-mass-scale-zero",
        "scenario",
        "mass_scale = 0",
        edit(TINY, 'name = "planar2"', 'name = "planar2"\nmass_scale = 0'),
        "[robot] mass_scale",
    ),
    scenario(
        "scn-model-joint-count",
        "scenario",
        "model = planar3 for the planar2 plant",
        edit(TINY, 'name = "planar2"', 'name = "planar2"\nmodel = "planar3"'),
        "has 3 joints",
    ),
    scenario(
        "scn-robot-none",
        "scenario",
        "[robot] with neither name nor file",
        edit(TINY, 'name = "planar2"', ""),
        "give exactly one of 'name'",
    ),
    scenario(
        "scn-robot-file-missing",
        "scenario",
        "[robot] file that does not exist",
        edit(TINY, 'name = "planar2"', 'file = "nope.toml"'),
        "nope.toml",
    ),
    scenario(
        "scn-section-is-value",
        "scenario",
        "controller = 3 instead of a table",
        "controller = 3\n" + TINY.replace("[controller]", "[controller_]"),
        "unknown section 'controller_'",
    ),
    scenario(
        "scn-key-of-other-type",
        "scenario",
        "Kp in a pbc controller",
        edit(PBC, "KI = [1, 1]", "KI = [1, 1]\nKp = [1, 1]"),
        "unknown key 'Kp'",
    ),
    scenario(
        "scn-expr-unsafe",
        "scenario",
        "Kp = [\"__import__('os').system('true')\", 1]",
        edit(TINY, "Kp = [10, 10]", "Kp = [\"__import__('os').system('true')\", 1]"),
        "[controller] Kp[0]: expected a number",
    ),
    scenario(
        "scn-expr-unknown-function",
        "scenario",
        'duration = "foo(1)"',
        edit(TINY, "duration = 0.2", 'duration = "foo(1)"'),
        "only the functions",
    ),
    scenario(
        "scn-expr-division-by-zero",
        "scenario",
        'duration = "1/0"',
        edit(TINY, "duration = 0.2", 'duration = "1/0"'),
        "division by zero",
    ),
    scenario(
        "scn-not-utf8",
        "files",
        "a scenario file that is not UTF-8",
        b'description = "\xff\xfe"\n',
        "cannot read scenario file",
    ),
    scenario(
        "scn-sweep-unknown-key",
        "scenario",
        'sweep over "controller.Kq"',
        TINY + '[sweep]\nset = "controller.Kq"\nvalues = [[1, 1], [2, 2]]\n',
        "unknown key 'Kq'",
    ),
    scenario(
        "scn-sweep-no-values",
        "scenario",
        "sweep with values = []",
        TINY + '[sweep]\nset = "controller.Kd"\nvalues = []\n',
        "'values' must be a non-empty list",
    ),
    scenario(
        "scn-sweep-labels-length",
        "scenario",
        "sweep with 2 values and 1 label",
        TINY + '[sweep]\nset = "controller.Kd"\nvalues = [[1, 1], [2, 2]]\nlabels = ["a"]\n',
        "'labels' must have one string per value",
    ),
    scenario(
        "scn-sweep-bad-member",
        "scenario",
        "sweep whose second member has a bad Kd",
        TINY + '[sweep]\nset = "controller.Kd"\nvalues = [[1, 1], [1]]\n',
        "[controller] Kd: expected 2 numbers",
    ),
    # -- initial state ----------------------------------------------------------------
    scenario(
        "init-q-nan",
        "initial",
        "[initial] q = [nan, 0]",
        edit(TINY, "q = [0, 0]", "q = [nan, 0]"),
        "[initial] q[0]: nan is not finite",
    ),
    scenario(
        "init-qd-inf",
        "initial",
        "[initial] qd = [inf, 0]",
        edit(TINY, "q = [0, 0]", "q = [0, 0]\nqd = [inf, 0]"),
        "[initial] qd[0]: inf is not finite",
    ),
    scenario(
        "init-q-length",
        "initial",
        "[initial] q = [0, 0, 0] on a 2-joint arm",
        edit(TINY, "q = [0, 0]", "q = [0, 0, 0]"),
        "[initial] q: expected 2 numbers",
    ),
    # -- gains ------------------------------------------------------------------------
    scenario(
        "gain-pdpbc-kd-negative",
        "gains",
        "pd_pbc Kd = [1, -1]",
        edit(PDPBC, "Kd = [1, 1]", "Kd = [1, -1]"),
        "Kd must be positive definite",
        GainError,
    ),
    scenario(
        "gain-pdpbc-kp-nonsymmetric",
        "gains",
        "pd_pbc Kp = [[1, 0.5], [0, 1]]",
        edit(PDPBC, "Kp = [1, 1]", "Kp = [[1, 0.5], [0, 1]]"),
        "Kp must be symmetric",
        GainError,
    ),
    scenario(
        "gain-pbc-ki-indefinite",
        "gains",
        "pbc KI = [[1, 2], [2, 1]] (eigenvalue -1)",
        edit(PBC, "KI = [1, 1]", "KI = [[1, 2], [2, 1]]"),
        "KI must be positive definite",
        GainError,
    ),
    scenario(
        "gain-matrix-shape",
        "gains",
        "pbc Kc = [[1, 0, 0], [0, 1, 0]] (2x3)",
        edit(PBC, "Kc = [1, 1]", "Kc = [[1, 0, 0], [0, 1, 0]]"),
        "expected a 2x2 matrix",
    ),
    scenario(
        "gain-sat-alpha-zero",
        "gains",
        "saturated_pbc alpha = [0, 1]",
        edit(SAT, "alpha = [1, 1]", "alpha = [0, 1]"),
        "alpha[0]: must be positive",
    ),
    scenario(
        "gain-sat-beta-negative",
        "gains",
        "saturated_pbc beta = [1, -1]",
        edit(SAT, "beta = [1, 1]", "beta = [1, -1]"),
        "beta[1]: must be positive",
    ),
    scenario(
        "gain-jointpd-kd-nan",
        "gains",
        "joint_pd Kd = [nan, 1]",
        edit(TINY, "Kd = [1, 1]", "Kd = [nan, 1]"),
        "Kd[0]: nan is not finite",
    ),
    # -- references -------------------------------------------------------------------
    scenario(
        "ref-type-typo",
        "reference",
        'type = "setpiont"',
        edit(TINY, 'type = "setpoint"', 'type = "setpiont"'),
        "did you mean 'setpoint'?",
    ),
    scenario(
        "ref-setpoint-missing-q",
        "reference",
        "setpoint without q",
        edit(TINY, "q = [0.5, 0.5]\n", ""),
        "missing required key 'q'",
    ),
    scenario(
        "ref-setpoint-beyond-limits",
        "reference",
        "setpoint q = [10, 0] rad",
        edit(TINY, "q = [0.5, 0.5]", "q = [10, 0]"),
        "outside its limits",
    ),
    scenario(
        "ref-circle-radius-negative",
        "reference",
        "circle radius = -0.2",
        edit(CIRCLE, "radius = 0.2", "radius = -0.2"),
        "radius: must be positive",
    ),
    scenario(
        "ref-circle-period-zero",
        "reference",
        "circle period = 0",
        edit(CIRCLE, "period = 15", "period = 0"),
        "period: must be positive",
    ),
    scenario(
        "ref-circle-out-of-reach",
        "reference",
        "circle radius = 5 m on the PERA",
        edit(CIRCLE, "radius = 0.2", "radius = 5"),
        "is not reachable",
    ),
    scenario(
        "ref-phased-no-phases",
        "reference",
        "phased reference with phases = []",
        edit(TINY, 'type = "setpoint"\nq = [0.5, 0.5]', 'type = "phased"\nphases = []'),
        "needs at least one phase",
    ),
    # -- robot descriptions -----------------------------------------------------------
    robot_case(
        "robot-convention-typo",
        'convention = "modifed"',
        edit(R, '"modified"', '"modifed"'),
        "did you mean 'modified'?",
    ),
    robot_case(
        "robot-no-joints",
        "a robot file without [[joint]]",
        R.split("[[joint]]")[0],
        "needs at least one [[joint]]",
    ),
    robot_case(
        "robot-com-length",
        "com = [0.1, 0]",
        edit(R, "com = [0.1, 0, 0]", "com = [0.1, 0]"),
        "com: expected 3 numbers",
    ),
    robot_case(
        "robot-inertia-length",
        "inertia with 5 numbers",
        edit(R, "inertia = [0.01, 0.01, 0.01, 0, 0, 0]", "inertia = [0.01, 0.01, 0.01, 0, 0]"),
        "inertia: expected 6 numbers",
    ),
    robot_case(
        "robot-mass-nan",
        "mass = nan",
        edit(R, "mass = 1.0", "mass = nan"),
        "mass: nan is not finite",
    ),
    robot_case(
        "robot-mass-missing",
        "a joint without mass",
        edit(R, "mass = 0.5\n", ""),
        "missing required key 'mass'",
    ),
    robot_case(
        "robot-torque-limit-negative",
        "torque_limit = -1",
        edit(R, "mass = 1.0", "mass = 1.0\ntorque_limit = -1"),
        "torque_limit must be positive",
    ),
    robot_case(
        "robot-limits-reversed",
        "limits = [1, -1]",
        edit(R, "mass = 1.0", "mass = 1.0\nlimits = [1, -1]"),
        "lower < upper",
    ),
    # -- files ------------------------------------------------------------------------
    Case(
        "file-scenario-missing",
        "files",
        "armctl run missing.toml",
        "no scenario file",
        argv=lambda tmp: ["run", str(tmp / "missing.toml"), "--out", str(tmp / "o")],
    ),
    Case(
        "file-scenario-is-folder",
        "files",
        "armctl run d.toml where d.toml is a folder",
        "is a folder, not a file",
        argv=_scenario_is_folder,
    ),
    Case(
        "file-robot-missing",
        "files",
        "armctl model nope.toml --q 0,0",
        "no robot file",
        argv=lambda tmp: ["model", str(tmp / "nope.toml"), "--q", "0,0"],
    ),
    Case(
        "file-out-under-file",
        "files",
        "--out afile/sub where afile is a regular file",
        "cannot create the folder",
        argv=_out_under_file,
    ),
    Case(
        "file-out-is-file",
        "files",
        "--out afile, a regular file",
        "exists and is not a folder",
        argv=_out_is_file,
    ),
    Case(
        "file-out-holds-metrics",
        "files",
        "--out holding metrics.json, no --force",
        "already holds results (metrics.json); use --force",
        argv=_out_holds("metrics.json"),
    ),
    Case(
        "file-out-holds-figure",
        "files",
        "--out holding positions.png, no --force",
        "already holds results (positions.png); use --force",
        argv=_out_holds("positions.png"),
    ),
    # -- plant and simulate (library) -------------------------------------------------
    Case(
        "plant-pdpbc-position-only",
        "plant",
        'PD-PBC (needs velocities) on Plant(..., sensors="position") via armctl.sim.simulate',
        "needs joint velocities",
        library=_pdpbc_position_only,
        exc=InputError,
    ),
    Case(
        "plant-bad-sensors",
        "plant",
        'Plant(..., sensors="torque")',
        "sensors must be 'state' or 'position'",
        library=_plant_bad_sensors,
        exc=InputError,
    ),
    Case(
        "sim-q0-nan",
        "initial",
        "armctl.sim.simulate with q0 = [nan, 0]",
        "q0 contains NaN",
        library=_simulate_nan_q0,
        exc=InputError,
    ),
)

#: robot file cases: a top-level key added after ``convention``
_TOP = 'convention = "modified"'


def _top(extra: str) -> str:
    return edit(R, _TOP, f"{_TOP}\n{extra}")


_INERTIA = "inertia = [0.01, 0.01, 0.01, 0, 0, 0]"

#: More cases: every command, the expression grammar, files a scenario names, nesting,
#: control characters, the hardware section, robot files.
MORE: tuple[Case, ...] = (
    # -- each command's own options ------------------------------------------------------
    cli("cli-robots-extra", "cli", "armctl robots pera3", "unrecognized arguments: pera3", "robots", "pera3"),
    cli("cli-list-extra", "cli", "armctl list extra", "unrecognized arguments: extra", "list", "extra"),
    cli("cli-list-option", "cli", "armctl list --keys", "unrecognized arguments: --keys", "list", "--keys"),
    cli("cli-model-no-q", "cli", "armctl model pera3", "the following arguments are required: --q", "model", "pera3"),
    cli("cli-model-unknown-robot", "cli", "armctl model pear3 --q 0", "unknown robot 'pear3' (did you mean 'pera3'?)", "model", "pear3", "--q", "0"),
    cli("cli-model-q-short", "cli", "armctl model pera3 --q 0,0", "--q: expected 3 values", "model", "pera3", "--q", "0,0"),
    cli("cli-model-q-empty", "cli", "armctl model pera3 --q ''", "--q: empty entry", "model", "pera3", "--q", ""),
    cli("cli-model-q-gap", "cli", "armctl model pera3 --q 0,,0", "--q: empty entry in '0,,0'", "model", "pera3", "--q", "0,,0"),
    cli("cli-model-q-word", "cli", "armctl model pera3 --q a,b,c", "unknown name 'a'", "model", "pera3", "--q", "a,b,c"),
    cli("cli-model-q-inf", "cli", "armctl model pera3 --q 1e999,0,0", "'1e999' is not finite", "model", "pera3", "--q", "1e999,0,0"),
    cli("cli-model-q-atan2", "cli", "armctl model pera3 --q atan2(1),0,0", "atan2 takes 2 arguments, got 1", "model", "pera3", "--q", "atan2(1),0,0"),
    cli("cli-model-q-sqrt2", "cli", "armctl model pera3 --q sqrt(1,2),0,0", "'(' was never closed", "model", "pera3", "--q", "sqrt(1,2),0,0"),
    cli("cli-model-q-decimal", "cli", "armctl model planar2 --q 1if,0 (Python warns on it)", "cannot read expression '1if'", "model", "planar2", "--q", "1if,0"),
    cli("cli-model-q-sin0", "cli", "armctl model pera3 --q sin(),0,0", "sin takes 1 argument, got 0", "model", "pera3", "--q", "sin(),0,0"),
    cli("cli-model-qdot-nan", "cli", "armctl model pera3 --q 0,0,0 --qdot nan,0,0", "--qdot entry 'nan'", "model", "pera3", "--q", "0,0,0", "--qdot", "nan,0,0"),
    cli("cli-model-qdot-long", "cli", "armctl model pera3 --q 0,0,0 --qdot 0,0,0,0", "--qdot: expected 3 values", "model", "pera3", "--q", "0,0,0", "--qdot", "0,0,0,0"),
    cli("cli-run-unknown-name", "cli", "armctl run pera3-circle-sm", "unknown scenario 'pera3-circle-sm' (did you mean 'pera3-circle-sim'?)", "run", "pera3-circle-sm"),
    cli("cli-sweep-no-scenario", "cli", "armctl sweep", "the following arguments are required: NAME_OR_PATH", "sweep"),
    cli("cli-sweep-unknown", "cli", "armctl sweep nope-sweep", "unknown scenario 'nope-sweep'", "sweep", "nope-sweep"),
    cli("cli-compare-unknown", "cli", "armctl compare nope1 nope2", "unknown scenario 'nope1'", "compare", "nope1", "nope2"),
    cli("cli-compare-not-experiments", "cli", "armctl compare pera3-circle-sim pera3-circle-exp", "is not an experiment scenario", "compare", "pera3-circle-sim", "pera3-circle-exp"),
    cli("cli-linearize-none", "cli", "armctl linearize", "the following arguments are required: NAME_OR_PATH", "linearize"),
    cli("cli-linearize-unknown", "cli", "armctl linearize nope", "unknown scenario 'nope'", "linearize", "nope"),
    cli("cli-linearize-at-word", "cli", "armctl linearize pera3-circle-sim --at soon", "argument --at: invalid float value: 'soon'", "linearize", "pera3-circle-sim", "--at", "soon"),
    cli("cli-linearize-q-short", "cli", "armctl linearize pera3-circle-sim --q 0", "--q: expected 3 values", "linearize", "pera3-circle-sim", "--q", "0"),
    cli("cli-linearize-q-nan", "cli", "armctl linearize pera3-circle-sim --q nan,0,0", "unknown name 'nan'", "linearize", "pera3-circle-sim", "--q", "nan,0,0"),
    cli("cli-linearize-bad-set", "cli", "armctl linearize pera3-circle-sim --set x.y=1", "unknown section 'x'", "linearize", "pera3-circle-sim", "--set", "x.y=1"),
    cli("cli-tune-no-budget", "cli", "armctl tune pera3-circle-sim", "the following arguments are required: --budget", "tune", "pera3-circle-sim"),
    cli("cli-tune-budget-zero", "cli", "armctl tune pera3-circle-sim --budget 0", "--budget must be at least 1", "tune", "pera3-circle-sim", "--budget", "0"),
    cli("cli-tune-budget-word", "cli", "armctl tune pera3-circle-sim --budget many", "argument --budget: invalid int value: 'many'", "tune", "pera3-circle-sim", "--budget", "many"),
    cli("cli-tune-objective", "cli", "armctl tune pera3-circle-sim --budget 4 --objective speed", "argument --objective: invalid choice: 'speed'", "tune", "pera3-circle-sim", "--budget", "4", "--objective", "speed"),
    cli("cli-tune-method", "cli", "armctl tune pera3-circle-sim --budget 4 --method grid", "argument --method: invalid choice: 'grid'", "tune", "pera3-circle-sim", "--budget", "4", "--method", "grid"),
    cli("cli-tune-range-unknown", "cli", "armctl tune pera3-circle-pdpbc-sim --budget 4 --range Kq=1:2", "tune: PDPBC has no tunable parameter 'Kq'; choose from Kp, Kd", "tune", "pera3-circle-pdpbc-sim", "--budget", "4", "--range", "Kq=1:2"),
    cli("cli-tune-range-form", "cli", "armctl tune pera3-circle-pdpbc-sim --budget 4 --range Kp=1", "--range 'Kp=1': expected NAME=LO:HI", "tune", "pera3-circle-pdpbc-sim", "--budget", "4", "--range", "Kp=1"),
    cli("cli-tune-range-order", "cli", "armctl tune pera3-circle-pdpbc-sim --budget 4 --range Kp=10:1", "tune: PDPBC.Kp: the range 10:1 must be finite with LO < HI", "tune", "pera3-circle-pdpbc-sim", "--budget", "4", "--range", "Kp=10:1"),
    cli("cli-tune-range-positive", "cli", "armctl tune pera3-circle-pdpbc-sim --budget 4 --range Kp=-1:10", "tune: PDPBC.Kp is declared positive: its range must start above 0", "tune", "pera3-circle-pdpbc-sim", "--budget", "4", "--range", "Kp=-1:10"),
    cli("cli-tune-range-saturated", "cli", "armctl tune pera3-circle-sim --budget 4 --range alpha=0.5:2", "the range of the saturated gain is a fraction of the saturation bound", "tune", "pera3-circle-sim", "--budget", "4", "--range", "alpha=0.5:2"),
    cli("cli-tune-hold-unknown", "cli", "armctl tune pera3-circle-sim --budget 4 --hold gamma", "tune: SaturatedPBC has no tunable parameter 'gamma'", "tune", "pera3-circle-sim", "--budget", "4", "--hold", "gamma"),
    cli("cli-tune-local", "cli", "armctl tune pera3-circle-sim --budget 4 --local 2", "--local must be in [0, 1], got 2.0", "tune", "pera3-circle-sim", "--budget", "4", "--local", "2"),
    cli("cli-tune-no-reference", "cli", "armctl tune planar3-gyro-circle --budget 4", "tune: the scenario has no joint reference", "tune", "planar3-gyro-circle", "--budget", "4"),
    cli("cli-tune-wrapped-law", "cli", "armctl tune pera5-circle-exp --budget 4", "wraps SaturatedPBC; tune a scenario whose [controller] is the law itself", "tune", "pera5-circle-exp", "--budget", "4"),
    cli("cli-tune-unknown", "cli", "armctl tune nope --budget 4", "unknown scenario 'nope'", "tune", "nope", "--budget", "4"),
    cli("cli-tune-batch-word", "cli", "armctl tune pera3-circle-sim --budget 4 --batch x", "argument --batch: invalid int value: 'x'", "tune", "pera3-circle-sim", "--budget", "4", "--batch", "x"),
    cli("cli-bench-only-unknown", "cli", "armctl bench --only W99", "--only: unknown workload W99", "bench", "--only", "W99"),
    cli("cli-bench-extra", "cli", "armctl bench now", "unrecognized arguments: now", "bench", "now"),
    cli("cli-draw-no-shape", "cli", "armctl draw", "give a SHAPE", "draw"),
    cli("cli-draw-unknown-shape", "cli", "armctl draw hart", "unknown shape 'hart' (did you mean 'heart'?)", "draw", "hart"),
    cli("cli-draw-robot", "cli", "armctl draw heart --robot wam7", "unknown robot 'wam7'", "draw", "heart", "--robot", "wam7"),
    cli("cli-draw-method", "cli", "armctl draw heart --method magic", "unknown drawing method 'magic'", "draw", "heart", "--method", "magic"),
    cli("cli-draw-offset-word", "cli", "armctl draw heart --canvas-offset near", "--canvas-offset: cannot read 'near' as a length", "draw", "heart", "--canvas-offset", "near"),
    cli("cli-draw-fit", "cli", "armctl draw heart --fit spline", "unknown fit 'spline'", "draw", "heart", "--fit", "spline"),
    cli("cli-draw-periods-zero", "cli", "armctl draw heart --periods 0", "--periods: at least 2", "draw", "heart", "--periods", "0"),
    cli("cli-draw-period-negative", "cli", "armctl draw heart --period -1", "--period: seconds per lap between 1 and 600", "draw", "heart", "--period", "-1"),
    cli("cli-draw-limits", "cli", "armctl draw heart --method heuristic --limits loose", "limits: 'loose' is not one of thesis, calibrated", "draw", "heart", "--method", "heuristic", "--limits", "loose", "-q"),
    cli("cli-draw-shape-and-scenario", "cli", "armctl draw heart --scenario nope.toml", "give a SHAPE or --scenario, not both", "draw", "heart", "--scenario", "nope.toml"),
    Case("cli-animate-format", "cli", "armctl animate pera3-circle-sim --out x.avi", "unknown animation format (.avi); use .gif or .mp4", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.avi")], library=lambda tmp: _animate("pera3-circle-sim", tmp / "x.avi"), exc=InputError),
    Case("cli-animate-out-folder", "cli", "armctl animate pera3-circle-sim --out DIR (a folder)", "is a folder; give a file name ending in .gif or .mp4", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp)], library=lambda tmp: _animate("pera3-circle-sim", tmp), exc=InputError),
    Case("cli-animate-missing-folder", "cli", "armctl animate out/nope --out x.gif (no such folder)", "no saved run folder or scenario file", argv=lambda tmp: ["animate", str(tmp / "nope"), "--out", str(tmp / "x.gif")], library=lambda tmp: _animate(tmp / "nope", tmp / "x.gif"), exc=InputError),
    Case("cli-animate-unknown-scenario", "cli", "armctl animate pera3-circel-sim --out x.gif", "unknown scenario 'pera3-circel-sim' (did you mean 'pera3-circle-sim'?)", argv=lambda tmp: ["animate", "pera3-circel-sim", "--out", str(tmp / "x.gif")]),
    Case("cli-animate-speed-negative", "cli", "armctl animate pera3-circle-sim --out x.gif --speed -2", "--speed must be a positive number of simulated s per s, got -2.0", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.gif"), "--speed", "-2"], library=lambda tmp: _animate("pera3-circle-sim", tmp / "x.gif", speed=-2.0), exc=InputError),
    Case("cli-animate-speed-word", "cli", "armctl animate pera3-circle-sim --out x.gif --speed fast", "argument --speed: invalid float value: 'fast'", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.gif"), "--speed", "fast"]),
    Case("cli-animate-fps-zero", "cli", "armctl animate pera3-circle-sim --out x.gif --fps 0", "--fps must be a whole number from 1 to 60", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.gif"), "--fps", "0"]),
    Case("cli-animate-size-tiny", "cli", "armctl animate pera3-circle-sim --out x.gif --size 8", "--size must be a whole number of pixels from 64 to 2048", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.gif"), "--size", "8"]),
    Case("cli-animate-no-out", "cli", "armctl animate pera3-circle-sim", "the following arguments are required: --out", argv=_argv("animate", "pera3-circle-sim")),
    Case("cli-animate-not-a-run", "cli", "armctl animate DIR --out x.gif (a folder without metrics.json)", "is a folder without metrics.json: not a saved run", argv=lambda tmp: ["animate", str(tmp), "--out", str(tmp / "x.gif")]),
    Case("cli-animate-sweep-folder", "cli", "armctl animate OUT --out x.gif (a sweep's results folder)", "holds a sweep: animate one member's folder", argv=_sweep_folder),
    Case("cli-animate-set-saved", "cli", "armctl animate OUT --out x.gif --set simulation.duration=1 (a saved run)", "--set changes a scenario before it runs; a saved run is as it ran", argv=lambda tmp: [*_sweep_folder(tmp)[:4], "--set", "simulation.duration=1"]),
    Case("cli-animate-method-not-drawing", "cli", "armctl animate pera3-circle-sim --out x.gif --method force", "method and offset choose a drawing's run; this run is not a drawing", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.gif"), "--method", "force"], library=lambda tmp: _animate("pera3-circle-sim", tmp / "x.gif", method="force"), exc=InputError),
    Case("cli-animate-sweep-no-member", "cli", "armctl animate planar2-gyro-kg-sweep --out x.gif (no --member)", "is a sweep of 4 runs: choose one with --member 0..3", argv=lambda tmp: ["animate", "planar2-gyro-kg-sweep", "--out", str(tmp / "x.gif")], library=lambda tmp: _animate("planar2-gyro-kg-sweep", tmp / "x.gif"), exc=InputError),
    Case("cli-animate-member-not-sweep", "cli", "armctl animate pera3-circle-sim --out x.gif --member 1", "member chooses a sweep's run; this run is not a sweep", argv=lambda tmp: ["animate", "pera3-circle-sim", "--out", str(tmp / "x.gif"), "--member", "1"]),
    Case("cli-draw-fit-none-plain", "cli", "armctl draw heart --fit none", "the plain method tracks a joint reference", argv=lambda tmp: ["draw", "heart", "--fit", "none", "--out", str(tmp / "d"), "-q"]),
    cli("cli-draw-inverse-free-gain", "cli", "armctl run pera3-draw-heart --set inverse_free.stifness=1", "unknown key 'stifness' (did you mean 'stiffness'?)", "run", "pera3-draw-heart", "--set", "inverse_free.stifness=1"),
    Case("cli-run-batch-plain", "cli", "armctl run TINY --batch 0 (not a sweep)", "--batch applies to [sweep] scenarios", argv=run_file(TINY, "--batch", "0")),
    # -- --set overrides ----------------------------------------------------------------
    sets("set-index-zero", "overrides", "--set reference.phases.0.start=0", PHASED, "array positions count from 1", "reference.phases.0.start=0"),
    sets("set-index-beyond", "overrides", "--set reference.phases.3.start=0", PHASED, "no entry 3 in reference.phases", "reference.phases.3.start=0"),
    sets("set-into-number", "overrides", "--set simulation.duration.x=1", TINY, "--set simulation.duration.x: expected section.key=value", "simulation.duration.x=1"),
    sets("set-empty-part", "overrides", "--set simulation..dt=1", TINY, "expected section.key=value", "simulation..dt=1"),
    sets("set-unreadable", "overrides", "--set controller.Kp=[1,", TINY, "cannot read '[1,' as a TOML value", "controller.Kp=[1,"),
    sets("set-deep", "overrides", "--set initial.q=[[[...]]] (5000 deep)", TINY, "--set initial.q: the value is nested too deeply", "initial.q=" + "[" * 5000 + "]" * 5000),
    sets("set-escape", "overrides", "--set '\\x1b[31m.x=1'", TINY, "unknown section '\\x1b[31m'", "\x1b[31m.x=1"),
    sets("set-cr-value", "overrides", "--set controller.type='a\\rb'", TINY, "unknown controller type 'a\\rb'", 'controller.type="a\\rb"'),
    sets("set-wrong-type", "overrides", "--set simulation.substeps=1.5", TINY, "--set simulation.substeps: expected an integer", "simulation.substeps=1.5"),
    sets("set-table-to-value", "overrides", "--set controller=3", TINY, "--set controller: expected a table", "controller=3"),
    sets("set-phase-after-end", "overrides", "--set simulation.duration=0.05 (phase 2 at 0.1 s)", PHASED, "not before the end of the run ([simulation] duration = 0.05 s)", "simulation.duration=0.05"),
    sets("set-elbow-yaw-huge", "hardware", "--set hardware.elbow_yaw=1e308", EXP, "the rigid joint Y_E at 1e+308 rad is outside its end stops", "hardware.elbow_yaw=1e308"),
    sets("set-elbow-yaw-end-stop", "hardware", "--set hardware.elbow_yaw=2 (beyond 105 deg)", EXP, "the rigid joint Y_E at 2 rad is outside its end stops", "hardware.elbow_yaw=2"),
    # -- the expression grammar ------------------------------------------------------------
    expression("expr-atan2-one", "atan2(1)", "atan2 takes 2 arguments, got 1"),
    expression("expr-sqrt-two", "sqrt(1, 2)", "sqrt takes 1 argument, got 2"),
    expression("expr-sin-none", "sin()", "sin takes 1 argument, got 0"),
    expression("expr-atan2-three", "atan2(1, 2, 3)", "atan2 takes 2 arguments, got 3"),
    expression("expr-starred", "atan2(*[1, 2])", "atan2 takes 2 arguments, got 1"),
    expression("expr-keyword", "sqrt(x=1)", "keyword arguments are not allowed"),
    expression("expr-100k-terms", long_sum(100_000), "longer than the limit 1000"),
    expression("expr-deep-unary", "-" * 900 + "1", "nested deeper than 100 levels"),
    expression("expr-deep-calls", "sin(" * 120 + "1" + ")" * 120, "nested deeper than 100 levels"),
    expression("expr-deep-parens", "(" * 300 + "1" + ")" * 300, "too many nested parentheses"),
    expression("expr-overflow", "10**400", "the result is too large"),
    expression("expr-exp-overflow", "exp(1000)", "the result is too large"),
    expression("expr-log-zero", "log(0)", "math domain error"),
    expression("expr-sqrt-negative", "sqrt(-1)", "math domain error"),
    expression("expr-complex", "(-8)**(1/3)", "not a real number"),
    expression("expr-inf", "1e308*10", "is not finite"),
    expression("expr-attribute", "pi.real", "'Attribute' is not allowed"),
    expression("expr-lambda", "(lambda: 1)()", "only the functions"),
    expression("expr-compare", "1 < 2", "'Compare' is not allowed"),
    expression("expr-string", "'a'", "only numbers are allowed"),
    expression("expr-unknown-name", "tau2", "unknown name 'tau2'"),
    expression("expr-syntax", "1 +", "cannot read expression"),
    expression("expr-empty", "", "cannot read expression ''"),
    expression("expr-huge-integer", "9" * 400, "the result is too large"),
    expression("expr-complex-literal", "1j", "only numbers are allowed"),
    expression("expr-modulo", "7 % 2", "'BinOp' is not allowed"),
    expression("expr-floor-division", "7 // 2", "'BinOp' is not allowed"),
    # -- files a scenario names ----------------------------------------------------------
    outside("file-robot-etc-passwd", '[robot] file = "/etc/passwd"', "/etc/passwd"),
    outside("file-robot-parent", '[robot] file = "../r.toml" (it exists)', "../r.toml"),
    outside("file-robot-parent-missing", '[robot] file = "../nope.toml" (it does not exist)', "../nope.toml"),
    outside("file-robot-climb", '[robot] file = "sub/../../r.toml"', "sub/../../r.toml"),
    outside("file-robot-absolute", '[robot] file = "/tmp" (a folder elsewhere)', "/tmp"),
    scn("file-robot-both", "scenario", "[robot] with name and file", TINY, 'name = "planar2"', 'name = "planar2"\nfile = "r.toml"', "give exactly one of 'name'"),
    scn("file-robot-not-toml", "files", "[robot] file naming the scenario itself", TINY, 'name = "planar2"', 'file = "s.toml"', "unknown key 'description'"),
    # -- nesting, encodings, control characters ------------------------------------------------
    add("scn-toml-deep-arrays", "scenario", "q = [[[...]]] 5000 deep", TINY, "[plant]\nviscous = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    add("scn-toml-deep-tables", "scenario", "x = {a = {a = ...}} 2000 deep", TINY, "x = " + "{a = " * 2000 + "1" + "}" * 2000 + "\n", "TOML nested too deeply to read"),
    add("scn-toml-nested-40", "scenario", "[plant] viscous nested 40 deep", TINY, "[plant]\nviscous = " + "[" * 40 + "]" * 40 + "\n", "nested deeper than 32"),
    scenario("scn-not-utf8-latin1", "files", "a Latin-1 description", 'description = "caf\xe9"\n'.encode("latin-1"), "cannot read scenario file"),
    scenario("scn-utf16", "files", "a UTF-16 file", TINY.encode("utf-16"), "cannot read scenario file"),
    scenario("scn-bom", "files", "a UTF-8 file with a byte-order mark", "\ufeff" + TINY, "TOML syntax error"),
    scn("scn-description-escape", "scenario", "description with terminal escape codes", TINY, '"tiny: planar2 joint PD to a set point"', '"\\u001b[2J\\u001b[31mred"', "control characters"),
    scn("scn-description-cr", "scenario", "description with a carriage return", TINY, '"tiny: planar2 joint PD to a set point"', '"ok\\rhidden"', "control characters"),
    scn("scn-description-bell", "scenario", "description with a bell", TINY, '"tiny: planar2 joint PD to a set point"', '"ding\\u0007"', "control characters"),
    scn("scn-description-number", "scenario", "description = 3", TINY, '"tiny: planar2 joint PD to a set point"', "3", "description: expected a string"),
    add("scn-key-escape", "scenario", "a key named with escape codes", TINY, '"\\u001b[31m" = 1\n', "\\x1b[31m"),
    add("scn-labels-escape", "scenario", "a sweep label with escape codes", TINY, '[sweep]\nset = "controller.Kd"\nvalues = [[1, 1]]\nlabels = ["\\u001b[31m"]\n', "control characters"),
    scn("scn-choice-escape", "scenario", 'solver = "\\x1b[31m"', TINY, 'solver = "rk4"', 'solver = "\\u001b[31m"', "is not one of"),
    # -- TOML itself ------------------------------------------------------------------------
    add("toml-syntax", "scenario", "a line 'x = '", TINY, "x = \n", "TOML syntax error"),
    add("toml-duplicate-key", "scenario", "duration given twice", TINY, "duration = 1\n", "TOML syntax error"),
    add("toml-duplicate-table", "scenario", "[simulation] twice", TINY, "[simulation]\n", "TOML syntax error"),
    scn("toml-unclosed-string", "scenario", "an unclosed string", TINY, '"tiny: planar2 joint PD to a set point"', '"tiny', "TOML syntax error"),
    add("toml-section-array", "scenario", "[[simulation]] as an array of tables", TINY.replace('[simulation]\nduration = 0.2\ndt = 0.01\nsolver = "rk4"\n', ""), "[[simulation]]\nduration = 0.2\n", "[simulation]: expected a table, got list"),
    scn("toml-huge-integer", "scenario", "duration = 999...9 (5000 digits)", TINY, "duration = 0.2", "duration = " + "9" * 5000, "a TOML value too large to read"),
    sets("set-huge-integer", "overrides", "--set simulation.duration=999...9 (5000 digits)", TINY, "the value is too large to read", "simulation.duration=" + "9" * 5000),
    add("toml-top-level-key", "scenario", "an unknown top-level key", "frobnicate = 1\n" + TINY, "", "unknown key 'frobnicate'"),
    add("toml-null-key", "scenario", "a key holding a NUL character", TINY, '"\\u0000" = 1\n', "unknown key '\\x00'"),
    add("toml-datetime", "scenario", "duration = 1979-05-27 (a date)", TINY.replace("duration = 0.2\n", ""), "duration = 1979-05-27\n", "[simulation] duration: expected a number, got date"),
    # -- [simulation] -----------------------------------------------------------------------
    scn("sim-duration-word", "scenario", 'duration = "long"', TINY, "duration = 0.2", 'duration = "long"', "unknown name 'long'"),
    scn("sim-duration-list", "scenario", "duration = [1]", TINY, "duration = 0.2", "duration = [1]", "expected a number"),
    scn("sim-duration-bool", "scenario", "duration = true", TINY, "duration = 0.2", "duration = true", "expected a number"),
    scn("sim-duration-inf", "scenario", "duration = inf", TINY, "duration = 0.2", "duration = inf", "is not finite"),
    scn("sim-duration-missing", "scenario", "no duration", TINY, "duration = 0.2\n", "", "missing required key 'duration'"),
    scn("sim-rate-zero", "scenario", "rate = 0", TINY, 'solver = "rk4"', 'solver = "rk4"\nrate = 0', "rate: must be positive"),
    scn("sim-rtol-negative", "scenario", "rtol = -1e-8", TINY, 'solver = "rk4"', 'solver = "rk4"\nrtol = -1e-8', "rtol: must be positive"),
    scn("sim-atol-string", "scenario", 'atol = "small"', TINY, 'solver = "rk4"', 'solver = "rk4"\natol = "small"', "unknown name 'small'"),
    scn("sim-solver-typo", "scenario", 'solver = "rk5"', TINY, 'solver = "rk4"', 'solver = "rk5"', "is not one of"),
    scn("sim-adaptive-string", "scenario", 'adaptive = "yes"', TINY, 'solver = "rk4"', 'solver = "rk4"\nadaptive = "yes"', "expected true or false"),
    scn("sim-adaptive-fixed-solver", "scenario", "adaptive = true with rk4", TINY, 'solver = "rk4"', 'solver = "rk4"\nadaptive = true', "has no error estimate"),
    scn("sim-adaptive-sampled", "scenario", "adaptive = true in mode sampled", TINY, 'solver = "rk4"', 'solver = "dopri5"\nadaptive = true\nmode = "sampled"', "adaptive steps apply to mode"),
    scn("sim-substeps-zero", "scenario", "substeps = 0", TINY, 'solver = "rk4"', 'solver = "rk4"\nsubsteps = 0', "substeps: must be at least 1"),
    scn("sim-save-every-string", "scenario", 'save_every = "2"', TINY, 'solver = "rk4"', 'solver = "rk4"\nsave_every = "2"', "expected an integer"),
    scn("sim-missing-section", "scenario", "no [simulation]", TINY, '[simulation]\nduration = 0.2\ndt = 0.01\nsolver = "rk4"\n', "", "missing required section [simulation]"),
    scn("sim-unknown-key", "scenario", "[simulation] steps = 10", TINY, 'solver = "rk4"', 'solver = "rk4"\nsteps = 10', "unknown key 'steps'"),
    # -- [robot] and [plant] -------------------------------------------------------------------
    scn("robot-name-unknown", "scenario", 'name = "pear3"', TINY, 'name = "planar2"', 'name = "pear3"', "unknown robot 'pear3'"),
    scn("robot-name-number", "scenario", "name = 3", TINY, 'name = "planar2"', "name = 3", "expected a string"),
    scn("robot-model-unknown", "scenario", 'model = "nope"', TINY, 'name = "planar2"', 'name = "planar2"\nmodel = "nope"', "unknown robot 'nope'"),
    scn("robot-mass-scale-negative", "scenario", "mass_scale = -1", TINY, 'name = "planar2"', 'name = "planar2"\nmass_scale = -1', "mass_scale: must be positive"),
    scn("robot-mass-scale-expr", "scenario", 'mass_scale = "1/0"', TINY, 'name = "planar2"', 'name = "planar2"\nmass_scale = "1/0"', "division by zero"),
    scn("robot-base-offset-length", "scenario", "base_offset = [1, 2]", TINY, 'name = "planar2"', 'name = "planar2"\nbase_offset = [1, 2]', "expected [x, y, z]"),
    scn("robot-tool-offset-nan", "scenario", "tool_offset = [nan, 0, 0]", TINY, 'name = "planar2"', 'name = "planar2"\ntool_offset = [nan, 0, 0]', "is not finite"),
    scn("robot-section-missing", "scenario", "no [robot]", TINY, '[robot]\nname = "planar2"\n', "", "missing required section [robot]"),
    add("plant-coulomb-velocity-zero", "plant", "coulomb_velocity = 0", TINY, "[plant]\ncoulomb_velocity = 0\n", "coulomb_velocity: must be positive"),
    add("plant-unknown-key", "plant", "[plant] damping = 1", TINY, "[plant]\ndamping = 1\n", "unknown key 'damping'"),
    add("plant-coulomb-string", "plant", 'coulomb = "lots"', TINY, '[plant]\ncoulomb = "lots"\n', "unknown name 'lots'"),
    add("plant-viscous-table", "plant", "viscous = {a = 1}", TINY, "[plant]\nviscous = {a = 1}\n", "[plant] viscous: expected a number, got table"),
    # -- [controller] ------------------------------------------------------------------------
    scn("ctrl-type-missing", "gains", "[controller] without type", TINY, 'type = "joint_pd"\n', "", "missing required key 'type'"),
    scn("ctrl-type-typo", "gains", 'type = "joint_dp"', TINY, 'type = "joint_pd"', 'type = "joint_dp"', "unknown controller type 'joint_dp' (did you mean 'joint_pd'?)"),
    scn("ctrl-type-number", "gains", "type = 1", TINY, 'type = "joint_pd"', "type = 1", "expected a string"),
    scn("ctrl-kp-missing", "gains", "joint_pd without Kp", TINY, "Kp = [10, 10]\n", "", "missing required key 'Kp'"),
    scn("ctrl-kp-string", "gains", 'Kp = "10"', TINY, "Kp = [10, 10]", 'Kp = "10"', "Kp: expected a list of numbers, got string"),
    scn("ctrl-ki-mixed", "gains", "pbc KI = [1, [1, 2]]", PBC, "KI = [1, 1]", "KI = [1, [1, 2]]", "mixes numbers and lists"),
    scn("ctrl-ki-ragged", "gains", "pbc KI = [[1, 0], [0]]", PBC, "KI = [1, 1]", "KI = [[1, 0], [0]]", "expected a 2x2 matrix"),
    scn("ctrl-kp-empty", "gains", "Kp = []", TINY, "Kp = [10, 10]", "Kp = []", "Kp: expected 2 numbers"),
    scn("ctrl-kd-inf", "gains", "Kd = [inf, 1]", TINY, "Kd = [1, 1]", "Kd = [inf, 1]", "is not finite"),
    scn("ctrl-sat-alpha-nan", "gains", "alpha = [nan, 1]", SAT, "alpha = [1, 1]", "alpha = [nan, 1]", "is not finite"),
    scn("ctrl-sat-alpha-expr", "gains", 'alpha = ["atan2(1)", 1]', SAT, "alpha = [1, 1]", 'alpha = ["atan2(1)", 1]', "atan2 takes 2 arguments"),
    scn("ctrl-pbc-rc-negative", "gains", "pbc Rc = [-1, 1]", PBC, "Rc = [1, 1]", "Rc = [-1, 1]", "Rc must be positive definite", GainError),
    scn("ctrl-pbc-kc-zero", "gains", "pbc Kc = [0, 1]", PBC, "Kc = [1, 1]", "Kc = [0, 1]", "Kc must be positive definite", GainError),
    scn("ctrl-phased-no-phases", "gains", "phased controller, phases = []", TINY, 'type = "joint_pd"\nKp = [10, 10]\nKd = [1, 1]', 'type = "phased"\nphases = []', "needs at least one phase"),
    scn("ctrl-phased-not-tables", "gains", "phased controller, phases = [1, 2]", TINY, 'type = "joint_pd"\nKp = [10, 10]\nKd = [1, 1]', 'type = "phased"\nphases = [1, 2]', "expected an array of tables"),
    # -- [reference] -------------------------------------------------------------------------
    scn("ref-type-missing", "reference", "[reference] without type", TINY, 'type = "setpoint"\n', "", "missing required key 'type'"),
    scn("ref-setpoint-q-string", "reference", 'q = "up"', TINY, "q = [0.5, 0.5]", 'q = "up"', "expected a list of numbers"),
    scn("ref-setpoint-q-length", "reference", "q = [0.5]", TINY, "q = [0.5, 0.5]", "q = [0.5]", "expected 2 numbers"),
    scn("ref-circle-radius-word", "reference", 'radius = "big"', CIRCLE, "radius = 0.2", 'radius = "big"', "unknown name 'big'"),
    scn("ref-circle-unknown-key", "reference", "circle centre = [0, 0]", CIRCLE, "radius = 0.2", "radius = 0.2\ncentre = [0, 0]", "unknown key 'centre'"),
    scn("ref-phase-after-end", "reference", "a phase that starts after the run ends", PHASED, "start = 0.1", "start = 5", "not before the end of the run"),
    scn("ref-phase-at-end", "reference", "a phase that starts when the run ends", PHASED, "start = 0.1", "start = 0.2", "not before the end of the run"),
    scn("ref-phase-first-not-zero", "reference", "the first phase starts at 0.05 s", PHASED, "start = 0\n", "start = 0.05\n", "must begin at 0"),
    scn("ref-phase-decreasing", "reference", "phase starts 0, 0", PHASED, "start = 0.1", "start = 0", "must begin at 0 and increase"),
    scn("ref-phase-no-type", "reference", "a phase without type", PHASED, 'start = 0.1\ntype = "setpoint"\n', "start = 0.1\n", "missing required key 'type'"),
    scn("ref-phase-phased", "reference", "a phase of type phased", PHASED, 'start = 0.1\ntype = "setpoint"', 'start = 0.1\ntype = "phased"', "a phase cannot be phased itself"),
    scn("ref-phase-start-nan", "reference", "start = nan", PHASED, "start = 0.1", "start = nan", "is not finite"),
    scn("ref-phase-q-length", "reference", "a phase with q of 3 numbers", PHASED, "q = [0, 0]", "q = [0, 0, 0]", "expected 2 numbers"),
    scn("ref-phase-local-time", "reference", 'local_time = "yes"', PHASED, 'type = "phased"', 'type = "phased"\nlocal_time = "yes"', "expected true or false"),
    # -- [initial] ---------------------------------------------------------------------------
    scn("init-q-string", "initial", 'q = "zero"', TINY, "q = [0, 0]", 'q = "zero"', "expected a list of numbers"),
    scn("init-q-expr", "initial", 'q = ["sqrt(1, 2)", 0]', TINY, "q = [0, 0]", 'q = ["sqrt(1, 2)", 0]', "sqrt takes 1 argument"),
    scn("init-unknown-key", "initial", "[initial] p = [0, 0]", TINY, "q = [0, 0]", "q = [0, 0]\np = [0, 0]", "unknown key 'p'"),
    scn("init-qd-length", "initial", "qd = [0]", TINY, "q = [0, 0]", "q = [0, 0]\nqd = [0]", "expected 2 numbers"),
    # -- [sweep] -----------------------------------------------------------------------------
    add("sweep-set-number", "scenario", "set = 3", TINY, "[sweep]\nset = 3\nvalues = [1]\n", "'set' must be a string"),
    add("sweep-set-no-dot", "scenario", 'set = "Kp"', TINY, '[sweep]\nset = "Kp"\nvalues = [1]\n', "'set' must be a string 'section.key'"),
    add("sweep-set-section", "scenario", 'set = "control.Kp"', TINY, '[sweep]\nset = "control.Kp"\nvalues = [1]\n', "names no section 'control'"),
    add("sweep-values-table", "scenario", "values = {a = 1}", TINY, '[sweep]\nset = "controller.Kd"\nvalues = {a = 1}\n', "'values' must be a non-empty list"),
    add("sweep-unknown-key", "scenario", "[sweep] over = 1", TINY, '[sweep]\nset = "controller.Kd"\nvalues = [[1, 1]]\nover = 1\n', "unknown key 'over'"),
    add("sweep-not-table", "scenario", "sweep = 1", "sweep = 1\n" + TINY, "", "[sweep] must be a table"),
    add("sweep-keys-short-value", "scenario", "two keys, a value of one entry", TINY, '[sweep]\nset = ["controller.Kd", "controller.Kp"]\nvalues = [[[1, 1]]]\n', "each value must be a list of 2 entries"),
    add("sweep-keys-empty", "scenario", "set = []", TINY, '[sweep]\nset = []\nvalues = [1]\n', "'set' must name at least one"),
    add("sweep-panels-foreign", "scenario", 'panels = "controller.Kp" (not swept)', TINY, '[sweep]\nset = "controller.Kd"\nvalues = [[1, 1]]\npanels = "controller.Kp"\n', "'panels' must be one of the keys"),
    scn("sim-peak-refine-zero", "scenario", "peak_refine = 0", TINY, 'solver = "rk4"', 'solver = "rk4"\npeak_refine = 0', "must be at least 1"),
    add("sweep-member-nan", "scenario", "a sweep member with Kd = [nan, 1]", TINY, '[sweep]\nset = "controller.Kd"\nvalues = [[1, 1], [nan, 1]]\n', "is not finite"),
    add("sweep-member-phase-after-end", "scenario", "a sweep of durations shorter than a phase start", PHASED, '[sweep]\nset = "simulation.duration"\nvalues = [0.2, 0.05]\n', "not before the end of the run"),
    # -- [hardware] --------------------------------------------------------------------------
    scn("hw-section-continuous", "hardware", "[hardware] in mode continuous", TINY, 'solver = "rk4"', 'solver = "rk4"\n[hardware]\nseed = 1', "applies to mode 'experiment' only"),
    scn("hw-elbow-yaw-nan", "hardware", "elbow_yaw = nan", EXP, 'offset = "none"', 'offset = "none"\nelbow_yaw = nan', "is not finite"),
    runs("hw-elbow-yaw-huge", "hardware", "elbow_yaw = 1e308 (every count was NaN)", edit(EXP, 'offset = "none"', 'offset = "none"\nelbow_yaw = 1e308'), "outside its end stops"),
    runs("hw-elbow-yaw-beyond", "hardware", "elbow_yaw = 2 rad (beyond Table 3.1)", edit(EXP, 'offset = "none"', 'offset = "none"\nelbow_yaw = 2'), "outside its end stops"),
    scn("hw-offset-typo", "hardware", 'offset = "randon"', EXP, 'offset = "none"', 'offset = "randon"', "did you mean 'random'?"),
    runs("hw-noise-negative", "hardware", "noise = -1", edit(EXP, 'offset = "none"', 'offset = "none"\nnoise = -1'), "noise must be non-negative"),
    scn("hw-seed-float", "hardware", "seed = 1.5", EXP, 'offset = "none"', 'offset = "none"\nseed = 1.5', "expected an integer"),
    scn("hw-watchdog-zero", "hardware", "watchdog_misses = 0", EXP, 'offset = "none"', 'offset = "none"\nwatchdog_misses = 0', "must be at least 1"),
    scn("hw-realtime-string", "hardware", 'realtime = "yes"', EXP, 'offset = "none"', 'offset = "none"\nrealtime = "yes"', "expected true or false"),
    scn("hw-unknown-key", "hardware", "[hardware] port = 1", EXP, 'offset = "none"', 'offset = "none"\nport = 1', "unknown key 'port'"),
    runs("hw-planar-arm", "hardware", "mode experiment on planar2", edit(TINY, 'solver = "rk4"', 'solver = "rk4"\nmode = "experiment"'), "unknown joint 'q1'"),
    # -- robot files -------------------------------------------------------------------------
    robot_case("robot-tool-matrix-shape", "tool_matrix = [[1, 0], [0, 1]]", _top("tool_matrix = [[1, 0], [0, 1]]"), "tool_matrix: expected a 4x4"),
    robot_case("robot-tool-both", "tool and tool_matrix", _top("tool = [0, 0, 0, 0]\ntool_matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"), "give 'tool' or 'tool_matrix', not both"),
    robot_case("robot-base-matrix-rows", "base_matrix with 3 rows", _top("base_matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]"), "base_matrix: expected a 4x4"),
    robot_case("robot-gravity-length", "gravity = [0, -9.81]", _top("gravity = [0, -9.81]"), "gravity: expected 3 numbers, got 2"),
    robot_case("robot-inertia-model-typo", 'inertia_model = "rigid"', _top('inertia_model = "rigid"'), "did you mean 'rigid-body'?"),
    robot_case("robot-unknown-top-key", "colour = 1", _top("colour = 1"), "unknown key 'colour'"),
    robot_case("robot-joint-key-typo", "masss = 1", edit(R, "mass = 1.0", "mass = 1.0\nmasss = 1"), "unknown key 'masss' (did you mean 'mass'?)"),
    robot_case("robot-dh-length", "dh = [0, 0, 0]", edit(R, "dh = [0, 0, 0, 0]", "dh = [0, 0, 0]"), "expected 4 numbers, got 3"),
    robot_case("robot-mass-negative", "mass = -1", edit(R, "mass = 1.0", "mass = -1"), "mass must be non-negative"),
    robot_case("robot-mass-word", 'mass = "heavy"', edit(R, "mass = 1.0", 'mass = "heavy"'), "unknown name 'heavy'"),
    robot_case("robot-mass-atan2", 'mass = "atan2(1)"', edit(R, "mass = 1.0", 'mass = "atan2(1)"'), "atan2 takes 2 arguments"),
    robot_case("robot-cuboid-negative", "cuboid = [-1, 1, 1]", edit(R, "mass = 1.0", "mass = 1.0\ncuboid = [-1, 1, 1]"), "cuboid sizes must be non-negative"),
    robot_case("robot-limits-both", "limits and limits_deg", edit(R, "mass = 1.0", "mass = 1.0\nlimits = [-1, 1]\nlimits_deg = [-9, 9]"), "give 'limits' or 'limits_deg', not both"),
    robot_case("robot-inertia-not-psd", "inertia = [0.01, 0.01, -0.01, 0, 0, 0]", edit(R, _INERTIA, "inertia = [0.01, 0.01, -0.01, 0, 0, 0]"), "not positive semi-definite"),
    robot_case("robot-inertia-triangle", 'inertia = [0.01, 0.01, 1, 0, 0, 0] with inertia_check = "strict"', 'inertia_check = "strict"\n' + edit(R, _INERTIA, "inertia = [0.01, 0.01, 1, 0, 0, 0]"), "break the triangle inequality"),
    robot_case("robot-inertia-asymmetric", "a 3x3 inertia that is not symmetric", edit(R, _INERTIA, "inertia = [[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.01]]"), "inertia tensor is not symmetric"),
    robot_case("robot-joint-not-table", "joint = [1, 2]", 'name = "tiny"\njoint = [1, 2]\n', "joint 1: must be a table"),
    robot_case("robot-torque-limit-zero", "torque_limit = 0", edit(R, "mass = 1.0", "mass = 1.0\ntorque_limit = 0"), "torque_limit must be positive"),
    robot_case("robot-com-inf", "com = [inf, 0, 0]", edit(R, "com = [0.1, 0, 0]", "com = [inf, 0, 0]"), "com[0]: inf is not finite"),
    robot_case("robot-toml-syntax", "a robot file with a syntax error", R + "mass = \n", "TOML syntax error"),
)  # fmt: skip

CASES = CASES + MORE

REPORT: tuple[Case, ...] = (
    Case("cli-reproduce-only-unknown", "report", "armctl reproduce --only pera3-circle-simm", "unknown scenario or topic for --only 'pera3-circle-simm' (did you mean 'pera3-circle-sim'?)", argv=_reproduce_only("pera3-circle-simm"), library=_reproduce_only_library("pera3-circle-simm"), exc=UnknownNameError),
    Case("cli-reproduce-out-file", "report", "armctl reproduce --out FILE (an existing file)", "exists and is not a folder", argv=_reproduce_out_is_file),
    cli("cli-reproduce-claims-missing", "report", "armctl reproduce --claims nowhere", "no claims folder there", "reproduce", "--claims", "/nonexistent/claims", "-q"),
    cli("cli-reproduce-jobs-zero", "report", "armctl reproduce --jobs 0", "--jobs: at least 1 process, got 0", "reproduce", "--jobs", "0", "-q"),
    claims_case("claims-toml-syntax", "a claims file with a TOML syntax error", CLAIMS + "title = \n", "t.toml: not valid TOML"),
    claims_case("claims-not-utf8", "a claims file that is not UTF-8", b"title = \"\xff\"\n", "t.toml: not valid TOML"),
    claims_case("claims-animation-method-alone", "animation_method without an animation", edit(CLAIMS, 'scenarios = ["pera3-circle-sim"]\n', 'scenarios = ["pera3-circle-sim"]\nanimation_method = "force"\n'), "t.toml: animation_method: a method name, beside an animation"),
    claims_case("claims-unknown-key", "metrc = ... in a [[claim]]", edit(CLAIMS, 'metric = "settle_time"', 'metrc = "settle_time"'), "t.toml: claim 'tiny-settle': unknown key 'metrc' (did you mean 'metric'?)"),
    claims_case("claims-missing-metric", "a [[claim]] without metric", edit(CLAIMS, 'metric = "settle_time"\n', ""), "t.toml: claim 'tiny-settle': missing key 'metric'"),
    claims_case("claims-unknown-op", "check = { op = \"about\" }", edit(CLAIMS, 'op = "<"', 'op = "about"'), "t.toml: claim 'tiny-settle'.check.op: unknown op 'about'"),
    claims_case("claims-approx-no-tolerance", "op = \"approx\" without rtol or atol", edit(CLAIMS, 'op = "<"', 'op = "approx"'), "op 'approx' needs a positive 'rtol' or 'atol'"),
    claims_case("claims-approx-no-source", "op = \"approx\" with a tolerance but no source for it", edit(CLAIMS, 'op = "<"', 'op = "approx", rtol = 0.1'), "op 'approx' needs where its band comes from"),
    claims_case("claims-cause-no-check", "a [claim.cause] without the computation that backs it", CLAIMS + '\n[claim.cause]\ntext = "a reason"\n', "a cause needs at least one [[...cause.check]]"),
    claims_case("claims-no-value", "op = \"<=\" without value", edit(CLAIMS, 'op = "<", value = 1.0', 'op = "<="'), "op '<=' needs a 'value' (the thesis's number)"),
    claims_case("claims-value-string", "value = \"1 s\"", edit(CLAIMS, "value = 1.0", 'value = "1 s"'), "check.value: expected a finite number, got '1 s'"),
    claims_case("claims-unknown-scenario", "scenarios = [\"pera3-circle-simm\"]", CLAIMS.replace("pera3-circle-sim", "pera3-circle-simm"), "t.toml: scenarios: unknown scenario 'pera3-circle-simm' (did you mean 'pera3-circle-sim'?)"),
    claims_case("claims-scenario-not-in-topic", "a claim's scenario that its topic does not list", edit(CLAIMS, 'scenario = "pera3-circle-sim"', 'scenario = "pera3-circle-exp"'), "'pera3-circle-exp' is not in the topic's scenarios"),
    claims_case("claims-thesis", "thesis = \"002\"", edit(CLAIMS, 'thesis = "000"', 'thesis = "002"'), "t.toml: thesis: expected \"000\" or \"001\""),
    claims_case("claims-no-claim", "a topic file without [[claim]]", CLAIMS.split("[[claim]]")[0], "expected at least one [[claim]] table"),
    claims_case("claims-figure-outside", "figures = [\"pera3-circle-sim/../x.png\"]", edit(CLAIMS, "[[claim]]", 'figures = ["pera3-circle-sim/../x.png"]\n\n[[claim]]'), "is not '<one of the topic's scenarios>/<file>'"),
)  # fmt: skip

CASES = CASES + REPORT

#: A law of one's own, in ``law.py`` beside the scenario (``USER``): joint PD on planar2.
LAW = """\
from typing import ClassVar

from jaxtyping import Array, Float

from armctl.control import AbstractController, StateMeasurement, param
from armctl.robots import AbstractRobot


class MyPD(AbstractController):
    robot: AbstractRobot
    Kp: Float[Array, " n"] = param(positive=True)
    Kd: Float[Array, " n"]
    measurement: ClassVar = StateMeasurement

    def __call__(self, t, measurement, reference, state):
        u = -self.Kp * (measurement.q - reference.q) - self.Kd * measurement.qd
        return u, state
"""

USER = edit(TINY, 'type = "joint_pd"', 'type = "law.py:MyPD"')


def user_case(id: str, tried: str, law: str, message: str, scenario: str = USER,
              *extra: str, law_name: str = "law.py") -> Case:  # fmt: skip
    """``armctl run`` of ``scenario`` with ``law`` written beside it as ``law_name``."""

    def argv(tmp: Path) -> list[str]:
        _write(tmp, law, law_name)
        return run_file(scenario, *extra)(tmp)

    def library(tmp: Path) -> object:
        _write(tmp, law, law_name)
        from armctl.scenario import build, load

        return build(load(str(_write(tmp, scenario)), allow_code=not extra))

    return Case(id, "your law", tried, message, argv=argv, library=library, exc=ScenarioError)


def _law_outside(tmp: Path) -> list[str]:
    (tmp / "elsewhere").mkdir(exist_ok=True)
    _write(tmp / "elsewhere", LAW, "law.py")
    (tmp / "here").mkdir(exist_ok=True)
    text = edit(TINY, 'type = "joint_pd"', 'type = "../elsewhere/law.py:MyPD"')
    return ["run", str(_write(tmp / "here", text)), "--out", str(tmp / "o"), "-q"]


YOURS: tuple[Case, ...] = (
    user_case("law-syntax-error", "a syntax error in the law's file", LAW + "def broken(:\n", "law.py:18: syntax error"),
    user_case("law-import-error", "the law's file imports a module that is not there", "import nowhere_such_module\n" + LAW, "law.py:1: importing it raised ModuleNotFoundError"),
    user_case("law-raises-at-import", "the law's file raises at import", LAW + "raise RuntimeError('no')\n", "law.py:18: importing it raised RuntimeError: no"),
    user_case("law-class-missing", "type = \"law.py:MyDP\"", LAW, "has no class 'MyDP' (did you mean 'MyPD'?)", edit(USER, "law.py:MyPD", "law.py:MyDP")),
    user_case("law-not-a-controller", "a class that is not a controller", LAW + "\nclass Other:\n    pass\n", "'Other' in", edit(USER, "law.py:MyPD", "law.py:Other")),
    user_case("law-abstract", "a controller without __call__", LAW.replace("    def __call__", "    def call"), "does not define __call__"),
    user_case("law-no-measurement", "a controller without its measurement", LAW.replace("    measurement: ClassVar = StateMeasurement\n", ""), "declares no 'measurement' class variable"),
    user_case("law-file-missing", "type = \"nothere.py:MyPD\"", LAW, "no Python file 'nothere.py'", edit(USER, "law.py:MyPD", "nothere.py:MyPD")),
    user_case("law-form", "type = \"law.py:\" (no class)", LAW, "must be 'file.py:Class' or 'package.module:Class'", edit(USER, "law.py:MyPD", "law.py:")),
    user_case("law-param-misspelt", "Kdd = [1, 1] for the law's Kd", LAW, "unknown key 'Kdd' (did you mean 'Kd'?); allowed: Kd, Kp, type", edit(USER, "Kd = [1, 1]", "Kdd = [1, 1]")),
    user_case("law-param-missing", "the law's Kd left out", LAW, "missing required key 'Kd'", edit(USER, "Kd = [1, 1]\n", "")),
    user_case("law-param-length", "Kp = [10, 10, 10] on a 2-joint arm", LAW, "expected 2 numbers (one per joint", edit(USER, "Kp = [10, 10]", "Kp = [10, 10, 10]")),
    user_case("law-param-nan", "Kp = [nan, 10]", LAW, "is not finite", edit(USER, "Kp = [10, 10]", "Kp = [nan, 10]")),
    user_case("law-param-negative", "Kp = [-1, 10] where the law declares it positive", LAW, "must be positive", edit(USER, "Kp = [10, 10]", "Kp = [-1, 10]")),
    user_case("law-output-shape", "a law that returns 3 torques on a 2-joint arm", LAW.replace("        return u, state", "        return jnp.append(u, 0.0), state").replace("from typing", "import jax.numpy as jnp\nfrom typing"), "returns a torque of shape (3,), not (2,)"),
    user_case("law-nan-at-start", "a law whose torque at t = 0 is NaN", LAW.replace("        return u, state", "        return u * jnp.nan, state").replace("from typing", "import jax.numpy as jnp\nfrom typing"), "its torque at t = 0 is not finite (joints [1, 2])"),
    user_case("law-raises-when-called", "a law that raises when called", LAW.replace("        return u, state", "        raise ValueError('bad law')"), "calling it at t = 0 raised ValueError: bad law"),
    user_case("law-no-code", "--no-code with a law of one's own", LAW, "imports code, which --no-code (ARMCTL_NO_CODE=1) refuses", USER, "--no-code"),
    Case("law-outside-folder", "your law", "a law's .py outside the scenario's folder", "is not under the scenario's folder", argv=_law_outside),
    user_case("ref-class-not-reference", "[reference] type naming a controller class", LAW, "'MyPD' in", edit(USER, 'type = "setpoint"', 'type = "law.py:MyPD"')),
)  # fmt: skip

CASES = CASES + YOURS

# -- sweeps, library arguments, generated C, arms from the wild ------------------------------

#: A two-member sweep whose second member's gains make the run NaN at t = 0.01 s (run member
#: by member: their start velocities differ, the cheapest compilation of the kinds of sweep;
#: tests/properties/test_sweep_divergence.py covers every kind).
DIVERGING_SWEEP = edit(TINY, 'solver = "rk4"', 'solver = "rk4"\npeak_refine = 1').replace(
    "duration = 0.2", "duration = 0.05"
) + (
    '[sweep]\nset = ["controller.Kp", "initial.qd"]\nvalues = [[[10, 10], [0, 0]], '
    '[[1e7, 1e7], [0, 0.001]]]\nlabels = ["Kp=10", "Kp=1e7"]\n'
)

#: A one-joint arm (a pendulum) and a scenario on it.
PENDULUM = """\
name = "pendulum"
[[joint]]
dh = [0, 0, 0, 0]
mass = 1.0
com = [0.3, 0, 0]
inertia = [0.001, 0.001, 0.001, 0, 0, 0]
"""
ONE_JOINT = """\
description = "a pendulum"
[robot]
file = "r.toml"
[controller]
type = "joint_pd"
Kp = [10, 10]
Kd = [1]
[reference]
type = "setpoint"
q = [0.5]
[simulation]
duration = 0.2
"""

#: A vertical slide, then a revolute joint, as DH rows (modified convention).
SLIDE = """\
name = "slide"
[[joint]]
type = "prismatic"
dh = [0, 0, 0, 0]
limits = [0, 1]
mass = 2.0
com = [0, 0, -0.1]
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
[[joint]]
dh = [0, 0.3, 0, 0]
mass = 0.5
com = [0.1, 0, 0]
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
"""


def _urdf(links: str, joints: str, name: str = "arm") -> str:
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n<link name="base"/>\n{links}\n{joints}\n</robot>\n'


def _inertial(link: str, xyz: str = "0.2 0 0", mass: str = "1", i: str = "0.01") -> str:
    return (f'<link name="{link}"><inertial><origin xyz="{xyz}"/><mass value="{mass}"/>'
            f'<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial></link>')  # fmt: skip


def _revolute(name: str, parent: str, child: str, extra: str = "") -> str:
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="-3" upper="3" effort="10" velocity="2"/>{extra}</joint>')  # fmt: skip


TWO_LINKS = _inertial("a") + _inertial("b")
TWO_JOINTS = _revolute("j1", "base", "a") + _revolute("j2", "a", "b")
#: the same arm with two gripper fingers on b, each mimicking the other (or itself)
MIMIC_LOOP = _urdf(TWO_LINKS + _inertial("f1", i="0.001") + _inertial("f2", i="0.001"),
                   TWO_JOINTS + _revolute("g1", "b", "f1", '<mimic joint="g2"/>')
                   + _revolute("g2", "b", "f2", '<mimic joint="g1"/>'))  # fmt: skip
MIMIC_SELF = _urdf(TWO_LINKS + _inertial("f1", i="0.001"),
                   TWO_JOINTS + _revolute("g1", "b", "f1", '<mimic joint="g1"/>'))  # fmt: skip
#: links without <inertial>: the file gives kinematics only
KINEMATICS_ONLY = _urdf('<link name="a"/><link name="b"/>', TWO_JOINTS)
#: a centre of mass 198 km from its joint (a published model's mm read as m, times 1000)
COM_FAR = _urdf(_inertial("a") + _inertial("b", xyz="198000 0 0"), TWO_JOINTS)
#: an inertia of 1e11 kg m^2 on one link: M(q) ill-conditioned
ILL = _urdf(_inertial("a") + _inertial("b", i="1e11"), TWO_JOINTS)


def _model_urdf(text: str, *extra: str) -> Callable[[Path], list[str]]:
    def argv(tmp: Path) -> list[str]:
        _write(tmp, text, "r.urdf")
        return ["model", str(tmp / "r.urdf"), "--q", "0,0", *extra]

    return argv


def _urdf_library(text: str, **options) -> Callable[[Path], object]:
    def call(tmp: Path) -> object:
        from armctl.robots import load_urdf

        return load_urdf(_write(tmp, text, "r.urdf"), **options)

    return call


def urdf_case(id: str, tried: str, text: str, message: str, *extra: str, **options) -> Case:
    return Case(id, "robot", tried, message, argv=_model_urdf(text, *extra),
                library=_urdf_library(text, **options), exc=DescriptionError)  # fmt: skip


def _one_joint(tmp: Path) -> list[str]:
    _write(tmp, PENDULUM, "r.toml")
    return ["run", str(_write(tmp, ONE_JOINT)), "--out", str(tmp / "o"), "-q"]


def _one_joint_library(tmp: Path) -> object:
    from armctl.scenario import load_scenario

    _one_joint(tmp)
    return load_scenario(str(tmp / "s.toml"))


def _diverging_sweep_library(tmp: Path) -> object:
    import armctl

    return armctl.run(str(_write(tmp, DIVERGING_SWEEP))).check()


def _run_with(**kw) -> Callable[[Path], object]:
    def call(tmp: Path) -> object:
        import armctl

        return armctl.run(str(_write(tmp, TINY)), **kw)

    return call


def _save_into_other(tmp: Path) -> object:
    import numpy as np

    from armctl.scenario import SimulationResult, load_scenario

    (tmp / "other").mkdir()
    (tmp / "other" / "metrics.json").write_text('{"status": "completed"}\n')
    r = SimulationResult(scenario=load_scenario(str(_write(tmp, TINY))),
                         metrics={"status": "completed"}, arrays={"t": np.zeros(2)})  # fmt: skip
    return r.save(tmp / "other")


def _tune_with(**kw) -> Callable[[Path], object]:
    def call(tmp: Path) -> object:
        from armctl.tuning import tune

        return tune("pera3-circle-sim", **kw)

    return call


def _codegen_library(name: str, **kw) -> Callable[[Path], object]:
    def call(tmp: Path) -> object:
        from armctl.codegen import generate

        return generate(name, tmp / "c", **kw)

    return call


def _many_members(n: int) -> str:
    return (
        TINY
        + '[sweep]\nset = "controller.Kd"\nvalues = ['
        + ", ".join(f"[{1 + i % 7}, 1]" for i in range(n))
        + "]\n"
    )


ROUND3: tuple[Case, ...] = (
    # a sweep never hides a member that diverged
    Case("sweep-member-diverges", "sweeps", "a sweep whose member Kp = [1e7, 1e7] is NaN at t = 0.01 s", "[Kp=1e7] the run diverged at t = 0.01 s", argv=run_file(DIVERGING_SWEEP, "--no-plots"), library=_diverging_sweep_library, exc=SweepIncomplete),
    # the sweep's size, before its members are built
    scenario("sweep-members-beyond-limit", "sweeps", "a [sweep] of 20,000 values (the limit is 10,000)", _many_members(20_000), "[sweep] of 20000 values gives 2e+04 members, beyond the limit of 1e+04", exc=ResourceLimit),
    Case("sweep-members-limit-lowered", "sweeps", "a [sweep] of 3 values with --limit members=2", "[sweep] of 3 values gives 3 members, beyond the limit of 2 (raise it with --limit members=...)", argv=run_file(_many_members(3), "--limit", "members=2")),
    # the public arguments of the library
    Case("lib-run-overrides-string", "library", 'armctl.run(..., overrides="simulation.duration=0.1")', "run: overrides must be a list of 'section.key=value' strings, got one string", library=_run_with(overrides="simulation.duration=0.1"), exc=InputError),
    Case("lib-run-out-number", "library", "armctl.run(..., out=5)", "run: out must be a folder path (a str or pathlib.Path), got int 5", library=_run_with(out=5), exc=InputError),
    Case("lib-run-batch-string", "library", 'armctl.run(..., batch="2")', "run: batch must be a whole number, got str '2'", library=_run_with(batch="2"), exc=InputError),
    Case("lib-run-limits-partial", "library", 'armctl.run(..., limits={"samples": 1}) (a partial dict)', "gives 20 samples, beyond the limit of 1", library=_run_with(limits={"samples": 1}), exc=ResourceLimit),
    Case("lib-run-limits-unknown", "library", 'armctl.run(..., limits={"step": 1e9})', "run: limits: unknown key 'step' (did you mean 'steps'?)", library=_run_with(limits={"step": 1e9}), exc=InputError),
    Case("lib-run-limits-nan", "library", 'armctl.run(..., limits={"steps": nan})', "run: limits['steps'] must be a positive finite number, got nan", library=_run_with(limits={"steps": float("nan")}), exc=InputError),
    Case("lib-save-other-run", "library", "Result.save(folder) into another run's results", "already holds another run's results (metrics.json); pass force=True to overwrite them", library=_save_into_other, exc=InputError),
    Case("lib-tune-budget-string", "library", 'armctl.tuning.tune(..., budget="4")', "tune: budget must be a whole number, got str '4'", library=_tune_with(budget="4"), exc=InputError),
    # generated C: no silent choice
    Case("codegen-sweep-no-member", "codegen", "armctl codegen planar2-joint-gyro (a sweep of gains)", "is a sweep of 5 runs, each with its own gains: choose one with --member 0..4", argv=lambda tmp: ["codegen", "planar2-joint-gyro", "--out", str(tmp / "c")], library=_codegen_library("planar2-joint-gyro"), exc=InputError),
    Case("codegen-member-out-of-range", "codegen", "armctl codegen planar2-joint-gyro --member 7", "codegen: member must be one of 0..4, got 7", argv=lambda tmp: ["codegen", "planar2-joint-gyro", "--out", str(tmp / "c"), "--member", "7"], library=_codegen_library("planar2-joint-gyro", member=7), exc=InputError),
    Case("codegen-member-not-sweep", "codegen", "armctl codegen pera3-circle-sim --member 0", "member chooses a sweep's run; this scenario is not a sweep", argv=lambda tmp: ["codegen", "pera3-circle-sim", "--out", str(tmp / "c"), "--member", "0"], library=_codegen_library("pera3-circle-sim", member=0), exc=InputError),
    Case("codegen-gain-1e308", "codegen", "armctl codegen with joint PD Kp = [1e308, 10] (the simulation diverges)", "the scenario's run diverges in its first step (dt = 0.01 s: ARMCTL_NONFINITE_OUTPUT), as the simulation refuses it", argv=lambda tmp: ["codegen", str(_write(tmp, edit(TINY, "Kp = [10, 10]", "Kp = [1e308, 10]"))), "--out", str(tmp / "c")]),
    # arms from the wild
    Case("scn-one-joint-grammar", "scenario", "Kp = [10, 10] on a 1-joint arm", "expected 1 number (one per joint of the 1-joint robot 'pendulum'), got 2", argv=_one_joint, library=_one_joint_library, exc=ScenarioError),
    urdf_case("urdf-mimic-cycle", "two off-chain joints that mimic each other (tip b)", MIMIC_LOOP, "mimics itself through a cycle of <mimic> (g1 -> g2 -> g1)", "--tip", "b", tip="b"),
    urdf_case("urdf-mimic-self", "an off-chain joint that mimics itself (tip b)", MIMIC_SELF, "joint 'g1' mimics itself through a cycle of <mimic> (g1 -> g1)", "--tip", "b", tip="b"),
    urdf_case("urdf-kinematics-only", "a URDF whose links have no <inertial>", KINEMATICS_ONLY, "joint 1 ('j1') moves no mass or inertia; the bodies it moves without mass or inertia: a, b (a file with kinematics only?); for its kinematics only, load it with check=False (armctl model ... --kinematics)"),
    urdf_case("urdf-com-far", "a centre of mass at x = 198 km", COM_FAR, "body 2 ('b'): its centre of mass is 1.98e+05 m from its frame"),
    urdf_case("urdf-ill-conditioned", "an inertia of 1e11 kg m^2 on one link", ILL, "is ill-conditioned: eigenvalues"),
    robot_case("robot-com-far", "com = [198000, 0, 0] (km given as m)", edit(R, "com = [0.1, 0, 0]", "com = [198000, 0, 0]"), "body 1 ('q1'): its centre of mass is 1.98e+05 m from its frame"),
    robot_case("robot-row-type", 'type = "helical"', edit(R, "mass = 1.0", 'mass = 1.0\ntype = "helical"'), "joint 1: type must be 'revolute' or 'prismatic', not 'helical'"),
    robot_case("robot-prismatic-no-limits", 'type = "prismatic" without limits', edit(R, "mass = 1.0", 'mass = 1.0\ntype = "prismatic"'), "joint 1: a prismatic joint needs limits = [lo, hi] in m"),
    Case("cli-model-prismatic-beyond", "cli", "armctl model slide.toml --q 5,0 (a slide of 0..1 m)", "--q: joint 1 at 5 m is outside its limits [0, 1] m", argv=lambda tmp: ["model", str(_write(tmp, SLIDE, "r.toml")), "--q", "5,0"]),
    cli("cli-model-tip-not-urdf", "cli", "armctl model planar2 --q 0,0 --tip b", "tip and locked choose a URDF file's chain; 'planar2' is no .urdf file", "model", "planar2", "--q", "0,0", "--tip", "b"),
    Case("cli-model-locked-syntax", "cli", "armctl model arm.urdf --locked g1", "--locked 'g1': expected JOINT=VALUE", argv=_model_urdf(_urdf(TWO_LINKS, TWO_JOINTS), "--locked", "g1")),
    Case("cli-model-tip-unknown", "cli", "armctl model arm.urdf --tip c", "tip link 'c' is not a link of the file", argv=_model_urdf(_urdf(TWO_LINKS, TWO_JOINTS), "--tip", "c")),
)  # fmt: skip

CASES = CASES + ROUND3
