"""Float64 policy: armctl never computes silently in float32."""

import jax
import jax.numpy as jnp

from .errors import PrecisionError


def check_float64() -> None:
    """Raise :class:`PrecisionError` unless JAX computes in float64."""
    if not jax.config.read("jax_enable_x64") or jnp.zeros(()).dtype != jnp.float64:
        raise PrecisionError(
            "JAX is in 32-bit mode; armctl needs float64 "
            "(do not set JAX_ENABLE_X64=0 or jax.config.update('jax_enable_x64', False))"
        )
