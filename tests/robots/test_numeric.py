"""The NumPy kernels of ``armctl.robots.numeric`` against the JAX ones, on random robots.

Random DH robots in both conventions and both inertia models (with armatures), random chains
of revolute and prismatic joints on random bases, the built-in DH robots and the corpus
Panda: every kernel (M, V, N, C qd, the inverse dynamics, M qdd + C qd, dT/dq, the tool frame
and Jacobian, dM/dq, Psi and the gyroscopic matrix J) at random states, as one batch, against
the JAX kernel vmapped over the same states.  And: ``armctl model`` imports no JAX.
"""

import json
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _corpus import package_root

from _dynamics_helpers import fast_jit
from armctl import hamiltonian as ph
from armctl.robots import (
    ChainRobot,
    DHRobot,
    get_robot,
    load_arrays,
    load_urdf,
    robot_arrays,
    robot_names,
)
from armctl.robots import _dynamics as D
from armctl.robots import numeric as N
from armctl.robots._kinematics import dh_transform
from armctl.robots._urdf_dh import rpy_matrix
from helpers import ALGEBRAIC

#: relative agreement (to the largest entry) of the two implementations in float64
RTOL = 1e-10
STATES = 5


def _random_dh(convention: str, n: int, seed: int, model: str = "rigid-body") -> DHRobot:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, 3, 3))
    return DHRobot(
        name=f"random-{convention}-{model}",
        convention=convention,  # type: ignore[arg-type]
        dh=jnp.asarray(rng.uniform(-1.5, 1.5, size=(n, 4))),
        tool=jnp.asarray(dh_transform(0.3, 0.1, 0.2, 0.4, "modified")),
        base=jnp.asarray(dh_transform(-0.2, 0.05, 0.1, 0.7, "standard")),
        mass=jnp.asarray(rng.uniform(0.5, 3.0, size=n)),
        com=jnp.asarray(rng.normal(size=(n, 3)) * 0.1),
        inertia=jnp.asarray(np.einsum("nij,nkj->nik", A, A) * 0.01 + 0.01 * np.eye(3)),
        cuboid=jnp.asarray(rng.uniform(0.05, 0.3, size=(n, 3))),
        joint_limits=jnp.asarray(np.tile([-3.0, 3.0], (n, 1))),
        torque_limits=jnp.ones(n) * 10.0,
        gravity=jnp.asarray(rng.normal(size=3) * 9.81),
        inertia_model=model,  # type: ignore[arg-type]
        armature=jnp.asarray(rng.uniform(0.0, 0.1, size=n)),
    )


def _pose(rng) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rpy_matrix(*rng.uniform(-np.pi, np.pi, 3)), rng.uniform(-0.4, 0.4, 3)
    return T


def _random_chain(n: int, seed: int) -> ChainRobot:
    rng = np.random.default_rng(seed)
    axes = rng.standard_normal((n, 3))
    types = tuple(str(t) for t in rng.choice(["revolute", "prismatic"], n))
    A = rng.normal(size=(n, 3, 3))
    return ChainRobot(
        name=f"random-chain-{seed}",
        joint_types=types,
        origin=jnp.asarray(np.array([_pose(rng) for _ in range(n)])),
        axis=jnp.asarray(axes / np.linalg.norm(axes, axis=1, keepdims=True)),
        tool=jnp.asarray(_pose(rng)),
        base=jnp.asarray(_pose(rng)),
        mass=jnp.asarray(rng.uniform(0.5, 3.0, size=n)),
        com=jnp.asarray(rng.normal(size=(n, 3)) * 0.1),
        inertia=jnp.asarray(np.einsum("nij,nkj->nik", A, A) * 0.01 + 0.01 * np.eye(3)),
        joint_limits=jnp.tile(jnp.array([-3.0, 3.0]), (n, 1)),
        torque_limits=jnp.full(n, 10.0),
        velocity_limits=jnp.full(n, jnp.inf),
        armature=jnp.asarray(rng.uniform(0.0, 0.1, size=n)),
        viscous=jnp.zeros(n),
        coulomb=jnp.zeros(n),
        gravity=jnp.asarray(rng.normal(size=3) * 9.81),
    )


def _robots():
    out = [
        _random_dh("modified", 4, 0),
        _random_dh("standard", 6, 1),
        _random_dh("modified", 5, 2, "thesis"),
        _random_dh("standard", 3, 3, "thesis"),
        _random_chain(5, 4),
        _random_chain(8, 5),
    ]
    out += [r for r in (get_robot(n) for n in robot_names()) if robot_arrays(r) is not None]
    root = package_root()
    if root is not None:
        path = root / "panda_description/urdf/panda.urdf"
        out.append(load_urdf(path, tip="panda_hand", locked={"panda_finger_joint1": 0.02}))
    return out


ROBOTS = _robots()
#: the default suite's share (the JAX side's compilation dominates): both conventions, both
#: inertia models, a chain with prismatic joints; the rest with --long
QUICK = {"random-modified-rigid-body", "random-standard-thesis", "random-chain-4"}


def _jax_values(robot, Q, Qd, Qdd):
    def f(q, qd, qdd):
        M = robot.mass_matrix(q)
        return {
            "M": M,
            "V": robot.potential_energy(q),
            "N": D.gravity_torque(robot, q),
            "Cqd": D.coriolis_vector(robot, q, qd),
            "ID": D.inverse_dynamics(robot, q, qd, qdd),
            "inertial": D.inertial_torque(robot, q, qd, qdd),
            "dTdq": D.kinetic_energy_gradient(robot, q, qd),
            "T": robot.tool_frame(q),
            "frames": robot.link_frames(q),
            "J": D.jacobian(robot, q),
            "dM": D.mass_matrix_derivative(robot, q),
            "Psi": ph.psi(robot, q),
            "gyro": ph.gyroscopic_matrix(robot, q, M @ qd),
        }

    out = fast_jit(jax.vmap(f))(jnp.asarray(Q), jnp.asarray(Qd), jnp.asarray(Qdd))
    return {k: np.asarray(v) for k, v in out.items()}


def _numpy_values(a, Q, Qd, Qdd):
    ch = N.Pass(a, Q)
    M = N.mass_matrix(a, Q, ch)
    return {
        "M": M,
        "V": N.potential_energy(a, Q, ch),
        "N": N.gravity_torque(a, Q, ch),
        "Cqd": N.coriolis_vector(a, Q, Qd, ch),
        "ID": N.inverse_dynamics(a, Q, Qd, Qdd, ch),
        "inertial": N.inertial_torque(a, Q, Qd, Qdd, ch),
        "dTdq": N.kinetic_energy_gradient(a, Q, Qd, ch),
        "T": N.tool_frame(a, Q, ch),
        "frames": ch.frames(),
        "J": N.jacobian(a, Q, ch),
        "dM": N.mass_matrix_derivative(a, Q),
        "Psi": N.psi_of_mass_matrix(M),
        "gyro": N.gyroscopic_matrix(a, Q, np.einsum("...ij,...j->...i", M, Qd)),
    }


@pytest.mark.parametrize(
    "robot",
    [pytest.param(r, marks=() if r.name in QUICK else pytest.mark.long) for r in ROBOTS],
    ids=lambda r: r.name,
)
def test_every_numpy_kernel_equals_the_jax_kernel(robot):
    rng = np.random.default_rng(7)
    lo, hi = np.asarray(robot.joint_limits).T
    Q = rng.uniform(np.maximum(lo, -3.0), np.minimum(hi, 3.0), (STATES, robot.n))
    Qd, Qdd = rng.normal(size=(2, STATES, robot.n))
    ours = _numpy_values(robot_arrays(robot), Q, Qd, Qdd)
    theirs = _jax_values(robot, Q, Qd, Qdd)
    for key, want in theirs.items():
        got = ours[key]
        assert got.shape == want.shape, (key, got.shape, want.shape)
        scale = max(float(np.max(np.abs(want))), 1e-12)
        assert float(np.max(np.abs(got - want))) <= RTOL * scale, key


def test_a_batch_is_the_states_one_by_one():
    a = robot_arrays(get_robot("wam7"))
    Q = np.random.default_rng(0).uniform(-2, 2, (2, 3, 7))
    batch = N.mass_matrix(a, Q)
    assert batch.shape == (2, 3, 7, 7)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(batch[i, j], N.mass_matrix(a, Q[i, j]), rtol=0, atol=1e-15)


def test_loaded_arrays_are_the_robots_arrays():
    """A built-in robot and a URDF file read without JAX give the arrays of the JAX robot."""
    names = ["pera3", "wam7", "puma560"]
    root = package_root()
    if root is not None:
        names.append(str(root / "xarm_description/urdf/xarm7.urdf"))
    for name in names:
        ours, theirs = load_arrays(name), robot_arrays(get_robot(name))
        assert ours is not None and theirs is not None
        for key in ("base", "tool", "mass", "com", "inertia", "joint_limits", "armature"):
            np.testing.assert_array_equal(getattr(ours, key), getattr(theirs, key), err_msg=key)
        assert (ours.kind, ours.prismatic, ours.joint_names, ours.link_names) == (
            theirs.kind,
            theirs.prismatic,
            theirs.joint_names,
            theirs.link_names,
        )
    assert load_arrays("pera3-thesis") is None  # a printed model: no recursive form


def test_armctl_model_imports_no_jax():
    code = (
        "import sys; from armctl.cli.main import main; "
        "assert main(['model', 'wam7', '--q', '0.1,0.2,0.3,0.4,0.5,0.6,0.7', '--json']) == 0; "
        "assert 'jax' not in sys.modules, 'jax was imported'"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert '"robot": "wam7"' in proc.stdout


ARM_URDF = """<?xml version="1.0"?><robot name="arm"><link name="base"/>
<link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0"
 ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<link name="b"><inertial><origin xyz="0.1 0.05 0"/><mass value="0.7"/><inertia ixx="0.004"
 ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial></link>
<link name="finger"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0"
 iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.5 0 0"
 rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
<joint name="finger_joint" type="prismatic"><parent link="b"/><child link="finger"/>
<origin xyz="0.5 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1"
 velocity="1"/></joint></robot>"""

BARE_URDF = (
    ARM_URDF.split("<joint", 1)[0].replace("<inertial>", "<!--").replace("</inertial>", "-->")
    + "<joint"
    + ARM_URDF.split("<joint", 1)[1]
)


def _model_json(capsys, *argv) -> dict:
    from armctl.cli.main import main

    assert main(["model", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_loaded_arrays_take_get_robots_options(tmp_path):
    """A URDF file with a tip and a locked joint, and a kinematics-only file with
    check=False: the arrays of the robot get_robot reads with the same options."""
    from armctl.errors import DescriptionError

    path, bare = tmp_path / "arm.urdf", tmp_path / "bare.urdf"
    path.write_text(ARM_URDF)
    bare.write_text(BARE_URDF)
    for name, options in (
        (str(path), {}),
        (str(path), {"tip": "b", "locked": {"finger_joint": 0.02}}),
        (str(bare), {"check": False}),
    ):
        ours = load_arrays(name, **options)
        theirs = robot_arrays(get_robot(name, **options))
        assert ours is not None and theirs is not None
        for key in ("base", "tool", "mass", "com", "inertia", "origin", "axis", "joint_limits"):
            np.testing.assert_array_equal(getattr(ours, key), getattr(theirs, key), err_msg=key)
        assert (ours.prismatic, ours.joint_names, ours.link_names) == (
            theirs.prismatic,
            theirs.joint_names,
            theirs.link_names,
        )
    with pytest.raises(DescriptionError) as numpy_error:
        load_arrays(str(bare))
    with pytest.raises(DescriptionError) as jax_error:
        get_robot(str(bare))
    assert str(numpy_error.value) == str(jax_error.value)
    assert "not positive definite" in str(numpy_error.value)


def test_armctl_model_prints_what_the_jax_model_gives(tmp_path, capsys):
    """``armctl model`` in NumPy against the JAX quantities of the same robot: a DH robot, a
    URDF chain with a tip and a locked joint, and kinematics only."""
    path = tmp_path / "arm.urdf"
    path.write_text(ARM_URDF)
    cases = (
        (["wam7", "--q", "0.1,-0.2,0.3,0.4,-0.5,0.6,0.7", "--qdot", "1,2,3,-1,-2,-3,0.5"], {}),
        (
            [
                str(path),
                "--q",
                "0.3,-0.4",
                "--qdot",
                "0.5,1",
                "--tip",
                "b",
                "--locked",
                "finger_joint=0.02",
            ],
            {"tip": "b", "locked": {"finger_joint": 0.02}},
        ),  # fmt: skip
    )
    for argv, options in cases:
        out = _model_json(capsys, *argv)
        robot = get_robot(argv[0], **options)
        want = ph.model_quantities(robot, np.asarray(out["q"]), np.asarray(out["qdot"]))
        assert set(out) == {"robot", "q", "qdot", *want}
        for key, value in want.items():
            value = np.asarray(value)
            scale = max(float(np.max(np.abs(value))), 1e-12)
            assert float(np.max(np.abs(np.asarray(out[key]) - value))) <= RTOL * scale, key
        kin = _model_json(capsys, *argv, "--kinematics")
        assert set(kin) == {"robot", "q", "qdot", "ee_position", "ee_rotation", "jacobian"}
        for key in ("ee_position", "ee_rotation", "jacobian"):
            assert kin[key] == out[key], key


def test_a_printed_model_and_a_prismatic_dh_row_go_through_jax(tmp_path, capsys):
    """No recursive NumPy form: the printed models' M and V are expressions, and a TOML file
    with a prismatic row is read as the ChainRobot of its rows."""
    slider = tmp_path / "slider.toml"
    slider.write_text(
        'name = "slider"\n[[joint]]\ndh = [0, 0, 0, 0]\nmass = 1.0\ncom = [0.1, 0, 0]\n'
        '[[joint]]\ntype = "prismatic"\ndh = [-1.5707963267948966, 0, 0.2, 0]\nmass = 0.5\n'
        "com = [0, 0, 0.05]\nlimits = [0.0, 0.5]\n"
    )
    assert load_arrays("pera3-thesis") is None
    assert load_arrays(str(slider)) is None
    out = _model_json(capsys, str(slider), "--q", "0.2,0.3")
    want = ph.model_quantities(get_robot(str(slider)), np.array([0.2, 0.3]), np.zeros(2))
    np.testing.assert_allclose(out["M"], np.asarray(want["M"]), rtol=1e-12, atol=1e-15)


#: random robots of both DH conventions and chains with prismatic joints on random bases
DERIVATIVE_ROBOTS = [
    _random_dh("modified", 4, 0),
    _random_dh("standard", 6, 1),
    _random_chain(5, 4),
    _random_chain(8, 5),
]


@pytest.mark.parametrize("robot", DERIVATIVE_ROBOTS, ids=lambda r: r.name)
def test_gravity_derivatives_equal_autodiff_of_the_jax_kernel(robot):
    """N_i, dN_i/dq and d^2 N_i/dq^2 of every joint i (the second and third derivatives of V)
    against ``jax.jacfwd`` and ``jax.hessian`` of the JAX kernel N at random states."""
    rng = np.random.default_rng(3)
    n = robot.n
    Q = rng.uniform(-3.0, 3.0, (STATES, n))

    def derivatives(q):
        def grav(x):
            return D.gravity_torque(robot, x)

        return grav(q), jax.jacfwd(grav)(q), jax.hessian(grav)(q)

    want = [np.asarray(x) for x in fast_jit(jax.vmap(derivatives))(jnp.asarray(Q))]
    states = np.repeat(Q, n, axis=0)  # every state with every joint
    joints = np.tile(np.arange(n), STATES)
    got = N.gravity_derivatives(robot_arrays(robot), states, joints)
    for what, ours, theirs in zip(("N_i", "dN_i/dq", "d2N_i/dq2"), got, want):
        theirs = theirs.reshape(STATES * n, *theirs.shape[2:])  # row (state, joint i)
        assert ours.shape == theirs.shape, (what, ours.shape, theirs.shape)
        scale = float(np.max(np.abs(theirs)))
        assert float(np.max(np.abs(ours - theirs))) <= ALGEBRAIC * scale, what
