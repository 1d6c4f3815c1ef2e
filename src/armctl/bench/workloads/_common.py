"""What the workloads share: the seed, the agreement check, the scenarios' set-ups."""

import math
from pathlib import Path

import numpy as np

from armctl.bench import Skip

SEED = 8
#: the WAM URDF of the shared folder beside a source checkout (``src/armctl/bench/workloads``
#: -> ``../shared``); an installed armctl has none, and W5 gives MuJoCo armctl's own export
SHARED_WAM_URDF = (
    Path(__file__).resolve().parents[5] / "shared" / "robots" / "wam" / "wam7dof_dh.urdf"
)


def max_dev(ref_name: str, relative: bool = False):
    """check(output, outputs): max |output - outputs[ref_name]| over common samples."""

    def check(out, outs):
        if ref_name not in outs:
            raise Skip(f"no {ref_name} run to compare with")
        a, b = np.asarray(out, dtype=float), np.asarray(outs[ref_name], dtype=float)
        if a.shape != b.shape and a.ndim == b.ndim and a.shape[1:] == b.shape[1:]:
            k = min(len(a), len(b))  # a trajectory one sample shorter or longer
            a, b = a[:k], b[:k]
        if a.shape != b.shape:
            raise ValueError(f"shapes differ: {a.shape} against {b.shape}")
        dev = float(np.max(np.abs(a - b))) if a.size else 0.0
        if relative:
            scale = float(np.max(np.abs(b))) if b.size else 0.0
            dev = dev / scale if scale > 1e-12 else dev
        return dev if np.isfinite(dev) else float("nan")

    return check


def pera3_setup(solver: str = "rk4"):
    from armctl.scenario import build, load_scenario

    return build(load_scenario("pera3-circle-sim", [f"simulation.solver='{solver}'"]))


def pera3_params(setup, alpha=None, beta=None, Kc=None, Rc=None):
    """The peers' numbers: the printed model's coefficients and the law's gains."""
    from .pera3_numpy import Pera3Params

    c, r, ref = setup.controller, setup.controller.robot, setup.reference
    names = ("m11", "m11s", "m13", "m22", "m33", "v1", "v2")
    return Pera3Params(
        *(float(getattr(r, k)) for k in names),
        alpha=np.asarray(c.alpha) if alpha is None else alpha,
        beta=np.asarray(c.beta) if beta is None else beta,
        Kc=np.diag(np.asarray(c.Kc)) if Kc is None else Kc,
        Rc=np.diag(np.asarray(c.Rc)) if Rc is None else Rc,
        radius=float(ref.radius),
        period=float(ref.period),
        length=float(ref.length),
    )


# -- W1 and the horizon curve of W7 ----------------------------------------------------------


def pera5_setup():
    from armctl.scenario import build, load_scenario

    return build(load_scenario("pera5-circle-sim"))


def pera5_states(setup, k: int = 64):
    """k seeded states near the reference: (t, q, x_c)."""
    import jax

    rng = np.random.default_rng(SEED)
    ts = rng.uniform(0.0, 15.0, k)
    qd = np.asarray(jax.vmap(setup.reference.position)(ts))
    return [
        (float(t), q + 0.05 * rng.normal(size=5), 0.01 * rng.normal(size=5)) for t, q in zip(ts, qd)
    ]


def synthetic_chain(n: int = 12):
    """A seeded-free, fixed n-joint spatial chain (standard DH, rigid-body inertia)."""
    from armctl.robots import robot_from_dict

    joints = []
    for i in range(n):
        m = 3.0 * 0.85**i
        d = 0.12 - 0.005 * i
        joints.append(
            {
                "dh": [(-math.pi / 2, math.pi / 2)[i % 2], 0.04 if i % 3 == 0 else 0.0, d, 0.0],
                "limits": [-math.pi, math.pi],
                "torque_limit": 100.0,
                "mass": m,
                "com": [0.01, -0.02, 0.5 * d],
                "inertia": [m * v for v in (0.004, 0.0045, 0.003, 0.0002, -0.0001, 0.00015)],
            }
        )
    return robot_from_dict(
        {"name": f"synth{n}", "convention": "standard", "gravity": [0, 0, -9.81], "joint": joints}
    )


def kernel_robot(name: str):
    if name == "synth12":
        return synthetic_chain(12)
    from armctl.robots import get_robot

    return get_robot(name)


def random_states(robot, B: int):
    rng = np.random.default_rng(SEED)
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    return rng.uniform(lo, hi, (B, robot.n)), rng.normal(size=(B, robot.n))
