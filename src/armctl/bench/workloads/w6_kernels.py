"""W6: the dynamics kernels M, gravity, C qd and J against Pinocchio."""

import numpy as np

from armctl.bench import Entry, Prepared, Workload

from ._common import kernel_robot, max_dev, random_states
from .targets import TOL_KERNEL


def _armctl_kernel(name: str, kernel: str, batched: bool, B: int):
    def prepare():
        import jax
        import jax.numpy as jnp

        from armctl.robots import coriolis_vector, gravity_torque, jacobian

        robot = kernel_robot(name)
        f = {
            "M": lambda q, qd: robot.mass_matrix(q),
            "gravity": lambda q, qd: gravity_torque(robot, q),
            "Cqd": lambda q, qd: coriolis_vector(robot, q, qd),
            "J": lambda q, qd: jacobian(robot, q),
        }[kernel]
        Q, QD = random_states(robot, B)
        if batched:
            g = jax.jit(jax.vmap(f))
            Qj, QDj = jnp.asarray(Q), jnp.asarray(QD)
            return lambda: np.asarray(g(Qj, QDj))
        g1 = jax.jit(f)
        q, qd = Q[0], QD[0]
        return Prepared(
            lambda: np.asarray(g1(q, qd)),
            lambda: np.array([np.asarray(g1(a, b)) for a, b in zip(Q, QD)]),
        )

    return prepare


def _pinocchio_kernel(name: str, kernel: str, batched: bool, B: int):
    def prepare():
        from armctl.robots import robot_to_urdf

        from .pinocchio_peers import PinocchioArm

        robot = kernel_robot(name)
        arm = PinocchioArm(robot_to_urdf(robot), np.asarray(robot.gravity))
        Q, QD = random_states(robot, B)
        many = arm.batched(kernel)
        if batched:
            return lambda: many(Q, QD)
        one = arm.kernel(kernel)
        q, qd = Q[0], QD[0]
        return Prepared(lambda: one(q, qd), lambda: many(Q, QD))

    return prepare


def w6(quick: bool) -> list[Workload]:
    robots = ("wam7", "synth12") if quick else ("planar2", "pera3", "pera5", "wam7", "synth12")
    B = 256 if quick else 1000
    calls = 200 if quick else 3000
    out = []
    for name in robots:
        for kernel in ("M", "gravity", "Cqd", "J"):
            for batched in (False, True):
                mode = "batched" if batched else "single"
                per = B if batched else 1
                kw = dict(
                    calls=0 if batched else calls,
                    per=per,
                    repeats=(10 if quick else 30) if batched else None,
                )
                out.append(
                    Workload(
                        "W6",
                        f"{kernel} of {name}, {'vmapped over ' + str(B) + ' states' if batched else 'one state'}",
                        [
                            Entry(
                                "armctl",
                                _armctl_kernel(name, kernel, batched, B),
                                kind="armctl",
                                **kw,
                            ),
                            Entry(
                                "pinocchio",
                                _pinocchio_kernel(name, kernel, batched, B),
                                check=max_dev("armctl", relative=True),
                                tolerance=TOL_KERNEL,
                                **kw,
                            ),
                        ],
                        size=f"{name}:{kernel}:{mode}",
                    )
                )
    return out


# -- the suite and its targets ----------------------------------------------------------------
