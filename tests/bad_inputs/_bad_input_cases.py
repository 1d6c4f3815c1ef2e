"""The bad-input catalogue: one row per mistake a user can make.

Each :class:`Case` says what was tried, how the input is made (``argv(tmp)`` gives the
``armctl`` command line, writing any files it needs under the folder ``tmp``), the
substring the one-line ``armctl: error: ...`` must hold, and, where a library call
reaches the same mistake, the exception class it raises (``library(tmp)``).
``make_reliability_doc.py`` turns this table into ``docs/reliability.md``.
"""

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from armctl.errors import (
    ArmctlError,
    DescriptionError,
    GainError,
    InputError,
    ScenarioError,
)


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
