"""The robot-file formats as data: every key of a robot TOML file and every URDF element read.

The loaders take their key lists from here, and ``docs/robots.md`` is generated from it
(``tests/robots/make_robots_doc.py``; a test keeps the two in sync), so a key cannot be added
to one without the other.
"""

from typing import NamedTuple

#: the inertia models of a DH robot file (``inertia_model``)
INERTIA_MODELS: tuple[str, ...] = ("rigid-body", "thesis")


class FileKey(NamedTuple):
    """One key: its name, unit (or kind), default (``""``: required) and meaning."""

    name: str
    unit: str
    default: str
    meaning: str


TOP = (
    FileKey("name", "text", "the file's stem", "the robot's name"),
    FileKey("summary", "text", '""', "one line shown by `armctl robots`"),
    FileKey(
        "convention",
        "text",
        '"modified"',
        'DH convention of the rows: "modified" (Craig) or "standard"',
    ),
    FileKey(
        "inertia_model",
        "text",
        '"rigid-body"',
        '"rigid-body" (the inertia tensors) or "thesis" (only the cuboid moment about z)',
    ),
    FileKey("gravity", "m/s^2", "[0, 0, -9.81]", "gravitational acceleration in the world frame"),
    FileKey("tool", "[rad, m, m, rad]", "none", "a fixed DH row from the last frame to the tool"),
    FileKey(
        "tool_matrix", "4x4, m", "identity", "the tool as a rigid transform (instead of `tool`)"
    ),
    FileKey("base_matrix", "4x4, m", "identity", "world to frame 0, a rigid transform"),
    FileKey(
        "inertia_check",
        "text",
        '"warn"',
        'principal moments breaking the triangle inequality: "warn" (with the numbers), '
        '"accept" (published data as it is) or "strict" (refuse)',
    ),
    FileKey("joint", "table array", "", "one `[[joint]]` table per joint, base to tip"),
)

JOINT = (
    FileKey("name", "text", '"q<i>"', "the joint's name"),
    FileKey(
        "type",
        "text",
        '"revolute"',
        '"revolute" (q turns about the row\'s z: theta = q + theta_offset) or "prismatic" (q '
        "slides along it: d + q, m; its limits in m, velocity_limit in m/s, torque_limit in N)",
    ),
    FileKey("dh", "[rad, m, m, rad]", "", "(alpha, a, d, theta_offset) in the file's convention"),
    FileKey(
        "limits",
        "[rad, rad]",
        "[-pi, pi]",
        "lower and upper joint position (m, prismatic: required)",
    ),
    FileKey("limits_deg", "[deg, deg]", "none", "the same in degrees (instead of `limits`)"),
    FileKey("torque_limit", "N m", "inf", "symmetric actuator torque limit at the joint"),
    FileKey("velocity_limit", "rad/s", "inf", "joint speed limit"),
    FileKey("mass", "kg", "", "mass of the body the joint moves"),
    FileKey("com", "m", "[0, 0, 0]", "centre of mass in the joint's frame"),
    FileKey(
        "inertia",
        "kg m^2",
        "from `cuboid`",
        "about the CoM, frame axes: [ixx, iyy, izz, ixy, ixz, iyz] or a 3x3 list",
    ),
    FileKey(
        "cuboid",
        "m",
        "[0, 0, 0]",
        "box sizes (x, y, z); the inertia of a uniform box if no `inertia`",
    ),
    FileKey("gear_ratio", "1", "1", "motor turns per joint turn, G (its sign is ignored)"),
    FileKey(
        "rotor_inertia", "kg m^2", "0", "motor rotor inertia J_m; adds J_m G^2 to M's diagonal"
    ),
    FileKey(
        "armature", "kg m^2", "0", "reflected inertia J_m G^2 directly (instead of the two above)"
    ),
    FileKey("viscous", "N m s/rad", "0", "viscous friction at the joint (the plant's damping)"),
    FileKey("coulomb", "N m", "0", "Coulomb friction at the joint"),
)

URDF = (
    FileKey("<joint type>", "text", "", "revolute, continuous (unbounded), prismatic or fixed"),
    FileKey(
        "<origin xyz rpy>", "m, rad", "0 0 0", "the joint frame in the parent link, kept as written"
    ),
    FileKey(
        "<axis xyz>",
        "1",
        "1 0 0",
        "unit axis in the joint frame; normalised if within 1e-3 of unit length, else refused",
    ),
    FileKey(
        "<limit lower upper>",
        "rad or m",
        "unbounded",
        "joint range; lower = upper = 0 (what exporters write for none) means unbounded; a "
        "revolute or prismatic joint without <limit> is unbounded, with a warning",
    ),
    FileKey("<limit effort>", "N m or N", "inf", "torque (force) limit; 0 means none"),
    FileKey("<limit velocity>", "rad/s or m/s", "inf", "speed limit; 0 means none"),
    FileKey("<dynamics damping>", "N m s/rad", "0", "viscous friction"),
    FileKey("<dynamics friction>", "N m", "0", "Coulomb friction"),
    FileKey(
        "<actuator gear_ratio rotor_inertia>",
        "1, kg m^2",
        "1, 0",
        "armctl's extension (a child of <joint>, ignored by other readers): armature J_m G^2 "
        "(the sign of G is ignored, as in a robot TOML file)",
    ),
    FileKey(
        "<mimic joint>", "", "none", "refused on the chain (no joint constraints); off it, locked"
    ),
    FileKey(
        "<inertial> origin, mass, inertia",
        "m, kg, kg m^2",
        "0",
        "per link; fused links sum (a zero-mass link keeps its tensor)",
    ),
    FileKey(
        "<collision> box, cylinder, sphere",
        "m, rad",
        "none",
        "per link, for figures (robot.collision, on the body the link is fused into); meshes "
        "are skipped",
    ),
)

IMPORT_OPTIONS = (
    FileKey(
        "tip",
        "link name",
        "the one end",
        "the end effector; the chain is root to tip (without it: the end every moving joint "
        "reaches, said in a warning where the tree has others)",
    ),
    FileKey(
        "locked", "{joint: rad or m}", "{} (0)", "joints held fixed; every joint off the chain is"
    ),
    FileKey("gravity", "m/s^2", "[0, 0, -9.81]", "not part of URDF"),
    FileKey(
        "representation", "text", '"chain"', '"chain" (as written) or "dh" (rebuilt as standard DH)'
    ),
    FileKey(
        "check",
        "true/false",
        "true",
        "false: no dynamics checks (a file with kinematics only; armctl model --kinematics)",
    ),
)


def names(keys: tuple[FileKey, ...]) -> tuple[str, ...]:
    """The key names of a schema table."""
    return tuple(k.name for k in keys)


def markdown_table(keys: tuple[FileKey, ...]) -> str:
    """A Markdown table of a schema table (the generated reference of ``docs/robots.md``)."""
    rows = ["| key | unit | default | meaning |", "|---|---|---|---|"]
    for k in keys:
        default = k.default if k.default else "required"
        name = k.name.replace("|", "\\|")
        rows.append(f"| `{name}` | {k.unit} | {default} | {k.meaning} |")
    return "\n".join(rows)
