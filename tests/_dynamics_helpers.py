"""Helpers shared by the model tests: random states and a quickly compiled ``jit``.

The model tests evaluate large unrolled graphs (M, its Jacobian, Psi, C) once each, so XLA's
compile time, not run time, dominates them.  :func:`fast_jit` compiles with LLVM
optimisation off and without the CPU fusion emitters, which cuts compile time two- to
three-fold; the results agree with the default compilation to a few ulp (checked on pera5:
M, Psi, C, C qd, N and Mdot differ by at most 1e-15 relative).
"""

import jax
import jax.numpy as jnp
import numpy as np

#: Number of random configurations for the per-configuration identities.
N_CONFIGURATIONS = 1000

FAST_COMPILE = {"xla_backend_optimization_level": 0, "xla_cpu_use_fusion_emitters": False}
#: for long-running code (an ODE solve): keep LLVM's optimisation, which halves run time
FAST_COMPILE_OPTIMISED = {"xla_cpu_use_fusion_emitters": False}


def fast_jit(f, run_time_matters: bool = False):
    """``jax.jit(f)`` compiled with :data:`FAST_COMPILE`, or plain if XLA refuses the options."""
    options = FAST_COMPILE_OPTIMISED if run_time_matters else FAST_COMPILE
    fast, plain = jax.jit(f, compiler_options=options), jax.jit(f)

    def call(*args):
        try:
            return fast(*args)
        except Exception as err:  # an XLA without these options: compile normally
            if "compile option" not in str(err):
                raise
            return plain(*args)

    return call


def configurations(robot, n: int = N_CONFIGURATIONS, seed: int = 0) -> jnp.ndarray:
    """``n`` configurations drawn uniformly within the robot's joint limits."""
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    rng = np.random.default_rng(seed)
    return jnp.asarray(rng.uniform(lo, hi, size=(n, robot.n)))


def velocities(robot, n: int = N_CONFIGURATIONS, seed: int = 1, scale: float = 1.0) -> jnp.ndarray:
    """``n`` joint velocities, normal with standard deviation ``scale`` rad/s."""
    rng = np.random.default_rng(seed)
    return jnp.asarray(scale * rng.normal(size=(n, robot.n)))


def max_abs(x, axis=None):
    """max |x| (over ``axis``) as NumPy."""
    return np.max(np.abs(np.asarray(x)), axis=axis)
