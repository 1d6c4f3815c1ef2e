"""The robot-file formats as data: every key of a robot TOML file and every URDF element read.

The loaders take their key lists from here, and ``docs/robots.md`` is generated from it
(``tests/robots/make_robots_doc.py``; a test keeps the two in sync), so a key cannot be added
to one without the other.
"""

from typing import NamedTuple


class Key(NamedTuple):
    """One key: its name, unit (or kind), default (``""``: required) and meaning."""

    name: str
    unit: str
    default: str
    meaning: str


TOP = (
    Key("name", "text", "the file's stem", "the robot's name"),
    Key("summary", "text", '""', "one line shown by `armctl robots`"),
    Key(
        "convention",
        "text",
        '"modified"',
        'DH convention of the rows: "modified" (Craig) or "standard"',
    ),
    Key(
        "inertia_model",
        "text",
        '"rigid-body"',
        '"rigid-body" (the inertia tensors) or "thesis" (only the cuboid moment about z)',
    ),
    Key("gravity", "m/s^2", "[0, 0, -9.81]", "gravitational acceleration in the world frame"),
    Key("tool", "[rad, m, m, rad]", "none", "a fixed DH row from the last frame to the tool"),
    Key("tool_matrix", "4x4, m", "identity", "the tool as a rigid transform (instead of `tool`)"),
    Key("base_matrix", "4x4, m", "identity", "world to frame 0, a rigid transform"),
    Key(
        "inertia_check",
        "text",
        '"warn"',
        'principal moments breaking the triangle inequality: "warn" (with the numbers), '
        '"accept" (published data as it is) or "strict" (refuse)',
    ),
    Key("joint", "table array", "", "one `[[joint]]` table per joint, base to tip"),
)

JOINT = (
    Key("name", "text", '"q<i>"', "the joint's name"),
    Key(
        "type",
        "text",
        '"revolute"',
        '"revolute" (q turns about the row\'s z: theta = q + theta_offset) or "prismatic" (q '
        "slides along it: d + q, m; its limits in m, velocity_limit in m/s, torque_limit in N)",
    ),
    Key("dh", "[rad, m, m, rad]", "", "(alpha, a, d, theta_offset) in the file's convention"),
    Key(
        "limits",
        "[rad, rad]",
        "[-pi, pi]",
        "lower and upper joint position (m, prismatic: required)",
    ),
    Key("limits_deg", "[deg, deg]", "none", "the same in degrees (instead of `limits`)"),
    Key("torque_limit", "N m", "inf", "symmetric actuator torque limit at the joint"),
    Key("velocity_limit", "rad/s", "inf", "joint speed limit"),
    Key("mass", "kg", "", "mass of the body the joint moves"),
    Key("com", "m", "[0, 0, 0]", "centre of mass in the joint's frame"),
    Key(
        "inertia",
        "kg m^2",
        "from `cuboid`",
        "about the CoM, frame axes: [ixx, iyy, izz, ixy, ixz, iyz] or a 3x3 list",
    ),
    Key(
        "cuboid",
        "m",
        "[0, 0, 0]",
        "box sizes (x, y, z); the inertia of a uniform box if no `inertia`",
    ),
    Key("gear_ratio", "1", "1", "motor turns per joint turn, G (its sign is ignored)"),
    Key("rotor_inertia", "kg m^2", "0", "motor rotor inertia J_m; adds J_m G^2 to M's diagonal"),
    Key("armature", "kg m^2", "0", "reflected inertia J_m G^2 directly (instead of the two above)"),
    Key("viscous", "N m s/rad", "0", "viscous friction at the joint (the plant's damping)"),
    Key("coulomb", "N m", "0", "Coulomb friction at the joint"),
)

URDF = (
    Key("<joint type>", "text", "", "revolute, continuous (unbounded), prismatic or fixed"),
    Key(
        "<origin xyz rpy>", "m, rad", "0 0 0", "the joint frame in the parent link, kept as written"
    ),
    Key(
        "<axis xyz>",
        "1",
        "1 0 0",
        "unit axis in the joint frame; normalised if within 1e-3 of unit length, else refused",
    ),
    Key(
        "<limit lower upper>",
        "rad or m",
        "unbounded",
        "joint range; lower = upper = 0 (what exporters write for none) means unbounded; a "
        "revolute or prismatic joint without <limit> is unbounded, with a warning",
    ),
    Key("<limit effort>", "N m or N", "inf", "torque (force) limit; 0 means none"),
    Key("<limit velocity>", "rad/s or m/s", "inf", "speed limit; 0 means none"),
    Key("<dynamics damping>", "N m s/rad", "0", "viscous friction"),
    Key("<dynamics friction>", "N m", "0", "Coulomb friction"),
    Key(
        "<actuator gear_ratio rotor_inertia>",
        "1, kg m^2",
        "1, 0",
        "armctl's extension (a child of <joint>, ignored by other readers): armature J_m G^2 "
        "(the sign of G is ignored, as in a robot TOML file)",
    ),
    Key("<mimic joint>", "", "none", "refused on the chain (no joint constraints); off it, locked"),
    Key(
        "<inertial> origin, mass, inertia",
        "m, kg, kg m^2",
        "0",
        "per link; fused links sum (a zero-mass link keeps its tensor)",
    ),
    Key(
        "<collision> box, cylinder, sphere",
        "m, rad",
        "none",
        "per link, for figures (robot.collision, on the body the link is fused into); meshes "
        "are skipped",
    ),
)

IMPORT_OPTIONS = (
    Key(
        "tip",
        "link name",
        "the one end",
        "the end effector; the chain is root to tip (without it: the end every moving joint "
        "reaches, said in a warning where the tree has others)",
    ),
    Key("locked", "{joint: rad or m}", "{} (0)", "joints held fixed; every joint off the chain is"),
    Key("gravity", "m/s^2", "[0, 0, -9.81]", "not part of URDF"),
    Key(
        "representation", "text", '"chain"', '"chain" (as written) or "dh" (rebuilt as standard DH)'
    ),
    Key(
        "check",
        "true/false",
        "true",
        "false: no dynamics checks (a file with kinematics only; armctl model --kinematics)",
    ),
)


def names(keys: tuple[Key, ...]) -> tuple[str, ...]:
    """The key names of a schema table."""
    return tuple(k.name for k in keys)


def markdown_table(keys: tuple[Key, ...]) -> str:
    """A Markdown table of a schema table (the generated reference of ``docs/robots.md``)."""
    rows = ["| key | unit | default | meaning |", "|---|---|---|---|"]
    for k in keys:
        default = k.default if k.default else "required"
        name = k.name.replace("|", "\\|")
        rows.append(f"| `{name}` | {k.unit} | {default} | {k.meaning} |")
    return "\n".join(rows)
