"""armctl: model, simulate, tune and run energy-based controllers on robot manipulators.

armctl computes in float64.  Importing armctl enables JAX's 64-bit mode
(``jax_enable_x64``) before any array is created; :func:`armctl.check_float64`
refuses to run if something switched it off again.  See ``docs/design.md``.
"""

import jax as _jax

_jax.config.update("jax_enable_x64", True)

from ._precision import check_float64 as check_float64  # noqa: E402
from .errors import ArmctlError as ArmctlError  # noqa: E402

__version__ = "0.1.0"
