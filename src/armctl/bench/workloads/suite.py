"""The suite of ``armctl bench``: its workloads in running order, budgets and speed targets.

armctl runs each workload through its public API (``armctl.scenario``, ``armctl.sim``,
``armctl.control``, ``armctl.robots``); the peers are the code of the other modules of
:mod:`armctl.bench.workloads`, each given the same model and gains as numbers.  One module
per workload (``w1_pera3`` ... ), the shared set-ups in ``_common``, the targets, tolerances
and budgets in ``targets``.  Every random draw is seeded (``_common.SEED``).
docs/performance.md describes every workload and the choices made here.
"""

from armctl.bench import Workload

from . import (
    studio_latency,
    w1_pera3,
    w2_batch,
    w3_step,
    w4_first_run,
    w5_wam,
    w6_kernels,
    w9_profile,
    w10_scaling,
)
from .targets import budget as budget
from .targets import targets as targets

#: the costliest (W4's processes, W5's compilation of the 7-DoF law) last, so that a --quick
#: run past its time budget still has the others
RUN_ORDER = ("W1", "W2", "W3", "W6", "W7", "W8", "W4", "W5", "W9", "W10")


def workloads(quick: bool, keys) -> list[Workload]:
    """The workloads of ``keys`` in running order (W7's sizes after the others)."""
    make = {
        "W1": lambda: [w1_pera3.w1()],
        "W2": lambda: [w2_batch.w2(quick)],
        "W3": lambda: [w3_step.w3(quick)],
        "W4": lambda: [w4_first_run.w4()],
        "W5": lambda: [w5_wam.w5(quick)],
        "W6": lambda: w6_kernels.w6(quick),
        "W7": lambda: w1_pera3.w7_horizons(quick) + w2_batch.w7_batches(quick),
        "W8": lambda: [studio_latency.w8()],
        "W9": lambda: [w9_profile.w9()],
        "W10": lambda: w10_scaling.w10(quick),
    }
    out: list[Workload] = []
    for k in (k for k in RUN_ORDER if k in keys):
        out += make[k]()
    return out
