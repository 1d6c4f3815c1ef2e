"""Gain tuning: the Appendix D grid, batched searches, gradient refinement, reports.

:func:`tune` is the entry point (``armctl tune``): it returns a :class:`TuneResult` that
saves itself.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from . import _appendix_d as appendix_d  # noqa: F401  (the thesis script, as a namespace)
from . import _report as report  # noqa: F401
from ._tune import TUNE_FILES as TUNE_FILES
from ._tune import TuneResult as TuneResult
from ._tune import tune as tune
