"""Float64 policy: armctl never computes silently in float32; and JAX's compilation cache.

``import armctl`` imports no JAX and sets nothing but float64: if JAX is imported already it
switches ``jax_enable_x64`` on at once (:func:`prepare_jax`); otherwise every armctl module
that computes with JAX calls :func:`configure_jax` when it is imported, before it creates an
array.  :func:`check_float64` refuses to run if something switched float64 off after that.
Nothing is written to the environment.

JAX's persistent compilation cache is a process-wide setting, so armctl leaves it alone
unless asked: :func:`configure` (``armctl.configure()``) points it at armctl's cache folder;
the ``armctl`` command calls it.
"""

import os
import sys

#: armctl's persistent XLA compilation cache: a second ``armctl run`` of the same scenario
#: skips compilation.  ``ARMCTL_CACHE_DIR=""`` turns it off.
DEFAULT_CACHE_DIR = os.path.join(os.path.expanduser("~"), ".cache", "armctl", "xla")

_configured = False
#: the cache folder :func:`configure` asked for (None: not asked; "": no cache)
_cache: str | None = None


def cache_dir() -> str:
    """The compilation cache folder (``$ARMCTL_CACHE_DIR/xla``, default ~/.cache/armctl/xla,
    beside armctl's other caches); "" when the cache is off."""
    root = os.environ.get("ARMCTL_CACHE_DIR")
    if root is None:
        return DEFAULT_CACHE_DIR
    return os.path.join(root, "xla") if root else ""


def _cache_settings(folder: str) -> dict[str, object]:
    if not folder:
        return {}
    return {
        "jax_compilation_cache_dir": folder,
        "jax_persistent_cache_min_compile_time_secs": 0.0,
        "jax_persistent_cache_min_entry_size_bytes": 0,
    }


def configure_jax() -> None:
    """Switch JAX to float64 (once per process; imports JAX), and to the compilation cache
    where :func:`configure` asked for one.  Called by every armctl module that creates JAX
    arrays, before it does."""
    global _configured
    if _configured:
        return
    import jax

    jax.config.update("jax_enable_x64", True)
    for name, value in _cache_settings(_cache or "").items():
        jax.config.update(name, value)
    _configured = True


def configure(*, cache_dir: str | None = None) -> None:
    """Keep the programs XLA compiles in a folder, so that a later process skips compiling
    them: ``cache_dir``, or (None) ``$ARMCTL_CACHE_DIR/xla`` (default ``~/.cache/armctl/xla``,
    beside armctl's other caches); ``""`` keeps none.

    JAX's compilation cache is one setting for the whole process, so armctl sets it only when
    asked: the ``armctl`` command does; a program or notebook that wants it calls this once,
    before its first run.  JAX is not imported here."""
    global _cache
    folder = globals()["cache_dir"]() if cache_dir is None else str(cache_dir)
    _cache = folder
    if "jax" in sys.modules:
        import jax

        for name, value in _cache_settings(folder).items():
            jax.config.update(name, value)


def prepare_jax() -> None:
    """What ``import armctl`` does: if JAX is imported already, float64 now; otherwise
    nothing (armctl's computing modules switch it on when they are imported)."""
    if "jax" in sys.modules:
        configure_jax()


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
