"""The fixed sections of a scenario file and their keys, per kind of scenario.

:data:`SECTIONS` maps each kind (:data:`~._scenario.KINDS`) to its sections: whether each
is required, and its keys, or (``typed``) the registry whose entry named by the section's
``type`` gives its keys (``[controller]`` and ``[reference]`` of a closed-loop scenario,
``[shape]`` of a drawing).  Every kind is validated by the same loop over its sections
(:func:`armctl.scenario._spec._load.check_sections`).
"""

from dataclasses import dataclass
from types import MappingProxyType

from ...sim import SOLVERS
from .._schema import Key
from ._drawing import DRAWING_TABLES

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
#: ``[hardware]``: the simulated arm and the safety layer of an experiment scenario.
HARDWARE_KEYS: dict[str, Key] = {
    "offset": Key(
        "str",
        default="random",
        choices=("random", "none"),
        doc="encoder start-up offset (000 section 3.7.2): drawn from 'seed', or none",
    ),
    "seed": Key("int", default=0, doc="random seed of the offset and the noise"),
    "noise": Key("number", default=0.0, doc="encoder noise, counts (standard deviation)"),
    "elbow_yaw": Key(
        "number", default=0.0, doc="the simulated arm's rigid elbow-yaw angle Y_E, rad"
    ),
    "watchdog_misses": Key(
        "int", default=5, positive=True, doc="misses in 20 periods that hold the arm"
    ),
    "realtime": Key("bool", default=False, doc="run in wall-clock time, as on the arm"),
    "period": Key(
        "str",
        default="jax",
        choices=("jax", "c"),
        doc="the running period: the JAX function, or the generated C (armctl.cgen)",
    ),
}


@dataclass(frozen=True)
class Section:
    """A section of a scenario file: ``required``; its fixed ``keys``, or ``typed`` (the
    section whose ``type`` names the entry that gives its keys)."""

    required: bool
    keys: dict[str, Key] | None = None
    typed: str | None = None


#: The sections of a closed-loop scenario (simulation, sampled, experiment).
_CLOSED_LOOP: dict[str, Section] = {
    "robot": Section(True, ROBOT_KEYS),
    "plant": Section(False, PLANT_KEYS),
    "controller": Section(True, typed="controller"),
    "reference": Section(True, typed="reference"),
    "initial": Section(False, INITIAL_KEYS),
    "simulation": Section(True, SIMULATION_KEYS),
    # the experiment's only, but every closed-loop record echoes its defaults
    "hardware": Section(False, HARDWARE_KEYS),
}

#: kind -> its sections (besides the top-level ``description`` and, for closed-loop kinds,
#: ``[sweep]``).
SECTIONS = MappingProxyType(
    {
        "simulation": MappingProxyType(_CLOSED_LOOP),
        "sampled": MappingProxyType(_CLOSED_LOOP),
        "experiment": MappingProxyType({**_CLOSED_LOOP, "hardware": Section(False, HARDWARE_KEYS)}),
        "drawing": MappingProxyType(
            {
                "shape": Section(True, typed="shape"),
                "robot": Section(True, DRAWING_TABLES["robot"]),
                **{k: Section(False, v) for k, v in DRAWING_TABLES.items() if k != "robot"},
            }
        ),
    }
)
