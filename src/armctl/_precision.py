"""Float64 policy: armctl never computes silently in float32.

``import armctl`` imports no JAX.  It calls :func:`prepare_jax`, which makes JAX start in
float64 (``jax_enable_x64``) whenever JAX is imported later (through ``JAX_ENABLE_X64``,
which JAX reads when it is first imported), or switches it on at once if JAX is imported
already.  Every armctl package that computes with JAX calls :func:`configure_jax` before it
creates an array: float64 again if something switched it off, and armctl's persistent
compilation cache.  :func:`check_float64` refuses to run if something switched float64 off
after that.
"""

import os
import sys

#: armctl's persistent XLA compilation cache: a second ``armctl run`` of the same scenario
#: skips compilation.  ``ARMCTL_CACHE_DIR=""`` turns it off.
DEFAULT_CACHE_DIR = os.path.join(os.path.expanduser("~"), ".cache", "armctl", "xla")

_configured = False


def cache_dir() -> str:
    """The compilation cache folder (``$ARMCTL_CACHE_DIR/xla``, default ~/.cache/armctl/xla,
    beside armctl's other caches); "" when the cache is off."""
    root = os.environ.get("ARMCTL_CACHE_DIR")
    if root is None:
        return DEFAULT_CACHE_DIR
    return os.path.join(root, "xla") if root else ""


def _settings() -> dict[str, object]:
    """The JAX configuration armctl computes with: option name -> value."""
    out: dict[str, object] = {"jax_enable_x64": True}
    cache = cache_dir()
    if cache:
        out["jax_compilation_cache_dir"] = cache
        out["jax_persistent_cache_min_compile_time_secs"] = 0.0
        out["jax_persistent_cache_min_entry_size_bytes"] = 0
    return out


def configure_jax() -> None:
    """Switch JAX to float64 and to armctl's compilation cache (once per process; imports JAX).

    Called at the top of every armctl package that creates JAX arrays."""
    global _configured
    if _configured:
        return
    import jax

    for name, value in _settings().items():
        jax.config.update(name, value)
    _configured = True


def prepare_jax() -> None:
    """What ``import armctl`` does: make JAX start in float64, without importing JAX.

    JAX not imported yet: ``JAX_ENABLE_X64=1`` in the environment, which JAX reads when it
    is imported (subprocesses inherit it and start in float64 too); the compilation cache is
    set by :func:`configure_jax` when an armctl package that computes is imported.  JAX
    imported already: :func:`configure_jax` now."""
    if "jax" in sys.modules:
        configure_jax()
    else:
        os.environ["JAX_ENABLE_X64"] = "1"


def check_float64() -> None:
    """Raise :class:`~armctl.errors.PrecisionError` unless JAX computes in float64."""
    import jax
    import jax.numpy as jnp

    from .errors import PrecisionError

    if not jax.config.read("jax_enable_x64") or jnp.zeros(()).dtype != jnp.float64:
        raise PrecisionError(
            "JAX is in 32-bit mode; armctl needs float64 "
            "(do not set jax.config.update('jax_enable_x64', False))"
        )
