"""armctl: model, simulate, tune and run energy-based controllers on robot manipulators.

armctl computes in float64.  ``import armctl`` imports neither JAX nor matplotlib and sets no
global state but that: every armctl module that computes with JAX switches JAX to 64-bit mode
(``jax_enable_x64``) before it creates an array (:mod:`armctl._precision`), and
:func:`armctl.check_float64` refuses to run if something switched it off after that.
:func:`armctl.configure` keeps XLA's compiled programs in armctl's cache folder (the command
line does this).  See ``docs/design.md``.
"""

import typing as _typing

from ._precision import check_float64 as check_float64
from ._precision import configure as configure
from ._precision import prepare_jax as _prepare_jax
from .errors import ArmctlError as ArmctlError

__version__ = "0.1.0"

_prepare_jax()

#: names of ``armctl`` that live in a subpackage, imported on first use (``import armctl``
#: stays cheap: the command line's ``--help`` imports no JAX)
_LAZY = ("run", "load", "studio")


def __getattr__(name: str) -> _typing.Any:
    """``armctl.run``, ``armctl.load`` and ``armctl.studio`` (the studio module, callable):
    import their subpackage on first use."""
    if name == "studio":
        # an import statement of the submodule, not ``from . import``: that asks this
        # function for the name first
        import armctl.studio as studio

        return studio
    if name in _LAZY:
        from . import scenario

        return getattr(scenario, name)
    raise AttributeError(f"module 'armctl' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])
