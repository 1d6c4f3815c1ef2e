"""armctl: model, simulate, tune and run energy-based controllers on robot manipulators.

armctl computes in float64.  ``import armctl`` imports neither JAX nor matplotlib; it makes
JAX start in 64-bit mode (``jax_enable_x64``) before any array is created, and every
package that computes with JAX switches it on again if it was switched off
(:mod:`armctl._precision`).  :func:`armctl.check_float64` refuses to run if something
switched it off after that.  See ``docs/design.md``.
"""

import typing as _typing

from ._precision import check_float64 as check_float64
from ._precision import prepare_jax as _prepare_jax
from .errors import ArmctlError as ArmctlError

__version__ = "0.1.0"

_prepare_jax()

#: names of ``armctl`` that live in a subpackage, imported on first use: name -> module
_LAZY = {"run": "armctl.scenario", "load": "armctl.scenario", "studio": "armctl.studio"}


def __getattr__(name: str) -> _typing.Any:
    """``armctl.run``, ``armctl.load``, ``armctl.studio``: import their subpackage on first use."""
    module = _LAZY.get(name)
    if module is not None:
        import importlib

        try:
            return getattr(importlib.import_module(module), name)
        except AttributeError:
            pass
    raise AttributeError(f"module 'armctl' has no attribute {name!r}")
