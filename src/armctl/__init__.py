"""armctl: model, simulate, tune and run energy-based controllers on robot manipulators.

armctl computes in float64.  Importing armctl enables JAX's 64-bit mode
(``jax_enable_x64``) before any array is created; :func:`armctl.check_float64`
refuses to run if something switched it off again.  See ``docs/design.md``.
"""

import os as _os

import jax as _jax

_jax.config.update("jax_enable_x64", True)

# Persistent XLA compilation cache: a second ``armctl run`` of the same scenario skips
# compilation.  ARMCTL_CACHE_DIR="" turns it off; the default is ~/.cache/armctl/xla.
_cache = _os.environ.get(
    "ARMCTL_CACHE_DIR", _os.path.join(_os.path.expanduser("~"), ".cache", "armctl", "xla")
)
if _cache:
    _jax.config.update("jax_compilation_cache_dir", _cache)
    _jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    _jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)

from ._precision import check_float64 as check_float64  # noqa: E402
from .errors import ArmctlError as ArmctlError  # noqa: E402

__version__ = "0.1.0"


def __getattr__(name: str):
    # ``armctl.run`` is the scenario layer's entry point, imported on first use
    if name in ("run", "load"):
        from . import scenario

        return getattr(scenario, name)
    raise AttributeError(f"module 'armctl' has no attribute {name!r}")
