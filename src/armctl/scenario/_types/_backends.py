"""Other implementations of a run's parts, by name: the real-time loop's period.

A package above the scenario layer (``armctl.codegen``: the generated C) registers what it
provides here when it is imported, so the scenario layer can offer it by name
(``[hardware] period = "c"``) without importing it: :func:`period_backend` imports the
provider on first use.
"""

import importlib
from collections.abc import Callable

from ...errors import InputError

#: name -> ``make(scenario) -> period``, the ``period`` argument of ``run_loop``
PERIOD_BACKENDS: dict[str, Callable] = {}
#: the module that registers each name when imported
PROVIDERS = {"c": "armctl.codegen"}


def register_period_backend(name: str, make: Callable) -> None:
    """Offer ``[hardware] period = name``: ``make(scenario)`` gives the loop's period."""
    PERIOD_BACKENDS[name] = make


def period_backend(name: str) -> Callable:
    """The ``make(scenario)`` registered as ``name`` (importing its provider if needed)."""
    if name not in PERIOD_BACKENDS and name in PROVIDERS:
        importlib.import_module(PROVIDERS[name])
    if name not in PERIOD_BACKENDS:
        raise InputError(f"[hardware] period: no period '{name}' (choose from jax, c)")
    return PERIOD_BACKENDS[name]
