"""The arms of the ``example-robot-data`` wheel, and their comparison with Pinocchio.

Each entry: a file of the package, the tip link (None: the file's one leaf), and what it is.
Joints off the path to the tip are locked at 0 by armctl and by Pinocchio's reduced model.
"""

from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from _dynamics_helpers import fast_jit
from armctl.robots import coriolis_vector, gravity_torque, jacobian, load_urdf

#: (file under robots/, tip link or None, description)
CORPUS = [
    ("panda_description/urdf/panda.urdf", "panda_hand", "Franka Panda, fingers locked"),
    ("ur_description/urdf/ur3_robot.urdf", "tool0", "UR3"),
    ("ur_description/urdf/ur5_robot.urdf", "tool0", "UR5"),
    ("ur_description/urdf/ur10_robot.urdf", "tool0", "UR10"),
    ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", "Kinova Jaco 2, 6 DoF"),
    ("xarm_description/urdf/xarm7.urdf", None, "UFactory xArm7"),
    ("z1_description/urdf/z1.urdf", "link06", "Unitree Z1 without its gripper joint"),
    ("so_arm_description/urdf/so100.urdf", None, "SO-100 low-cost arm (5 DoF + jaw)"),
    ("so_arm_description/urdf/so101.urdf", None, "SO-101 low-cost arm (5 DoF + jaw)"),
    ("talos_data/robots/talos_left_arm.urdf", None, "TALOS humanoid's left arm"),
    (
        "tiago_description/robots/tiago_no_hand.urdf",
        "arm_tool_link",
        "TIAGo: prismatic torso + arm",
    ),
    ("baxter_description/urdf/baxter.urdf", "left_gripper", "Baxter's left arm, the rest locked"),
    ("double_pendulum_description/urdf/double_pendulum.urdf", None, "double pendulum"),
    ("finger_edu_description/robots/finger_edu.urdf", None, "TriFinger's single finger"),
]

QUANTITIES = ("M", "g", "Cqd", "J", "FK")


def package_root() -> Path | None:
    """``share/example-robot-data/robots`` of the installed wheel, or None."""
    try:
        import cmeel  # noqa: F401  (the wheel's installer, a dependency of the package)
    except ImportError:
        return None
    import sysconfig

    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
    return root if root.is_dir() else None


def pinocchio_model(pin, path: Path, robot):
    """Pinocchio's model of the file with every joint not in ``robot`` locked at 0."""
    full = pin.buildModelFromUrdf(str(path))
    keep = set(robot.joint_names)
    lock = [i for i in range(1, full.njoints) if full.names[i] not in keep]
    model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
    names = [model.names[i] for i in range(1, model.njoints)]
    assert names == list(robot.joint_names), (names, robot.joint_names)
    return model


def pinocchio_q(model, q: np.ndarray) -> np.ndarray:
    """armctl's joint angles as Pinocchio's configuration ((cos, sin) for a continuous joint)."""
    out = []
    for i in range(1, model.njoints):
        qi = q[model.joints[i].idx_v]
        out += [np.cos(qi), np.sin(qi)] if model.joints[i].nq == 2 else [qi]
    return np.array(out)


def states(robot, n: int, seed: int = 0):
    """``n`` configurations within the limits (+-pi where unbounded) and velocities."""
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, size=(n, robot.n)), rng.normal(size=(n, robot.n))


def _values(robot, Q, Qd):
    def f(q, qd):
        return (
            robot.mass_matrix(q),
            gravity_torque(robot, q),
            coriolis_vector(robot, q, qd),
            jacobian(robot, q),
            robot.tool_frame(q),
        )

    return jax.vmap(f)(Q, Qd)


_compiled = fast_jit(_values)


def _armctl_values(robot, Q, Qd):
    """M, g, C qd, J, FK at each state; arms of one structure share one compilation."""
    anonymous = robot.replace(name="", joint_names=(), link_names=(), tip_link="", summary="")
    return [np.asarray(x) for x in _compiled(anonymous, jnp.asarray(Q), jnp.asarray(Qd))]


def compare(pin, path: Path, tip: str | None, n: int = 100, seed: int = 0):
    """The armctl robot and ``{quantity: max relative error}`` against Pinocchio over n states.

    Relative: ``max |armctl - pinocchio| / scale`` per state and quantity, then the largest
    over the states; the scale is ``max |pinocchio|``, and for C qd (a sum of terms
    ``M qd qd`` that cancel where the arm is folded) ``max |M| max |qd|^2``.
    """
    robot = load_urdf(path, tip=tip, check=False)
    model = pinocchio_model(pin, path, robot)
    data = model.createData()
    fid = model.getFrameId(robot.tip_link)
    Q, Qd = states(robot, n, seed)
    ours = _armctl_values(robot, Q, Qd)
    worst = dict.fromkeys(QUANTITIES, 0.0)
    for k in range(n):
        q = pinocchio_q(model, Q[k])
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        cqd = pin.rnea(model, data, q, Qd[k], np.zeros(robot.n)) - g
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        T = data.oMf[fid].homogeneous
        for key, a, b in zip(QUANTITIES, ours, (M, g, cqd, J, T)):
            scale = float(np.max(np.abs(b)))
            if key == "Cqd":
                scale = float(np.max(np.abs(M)) * np.max(np.abs(Qd[k])) ** 2)
            scale = max(scale, 1e-300)
            worst[key] = max(worst[key], float(np.max(np.abs(a[k] - b))) / scale)
    return robot, worst
