"""Gain tuning: the Appendix D grid, batched searches, gradient refinement, reports.

:func:`tune` is the entry point (``armctl tune``): it returns a :class:`TuneResult` that
saves itself.  The search itself lives in :mod:`armctl.tuning.search`, the report's
pieces in :mod:`armctl.tuning.report`, refinement in :mod:`armctl.tuning.refine`.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._tune import TUNE_FILES as TUNE_FILES
from ._tune import TuneResult as TuneResult
from ._tune import tune as tune
