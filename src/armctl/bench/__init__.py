"""``armctl bench``: armctl against the tools users would otherwise use.

The harness (:mod:`armctl.bench._harness`) is generic: workloads of entries, timing after
warm-up, the peer-agreement check, peak memory, one JSON record.  The workloads W1-W7 and
the peers (NumPy/SciPy, roboticstoolbox-python, MuJoCo, Pinocchio) ship with armctl in
:mod:`armctl.bench.workloads`; the peers' tools are optional (``pip install 'armctl[bench]'``)
and a missing one is a skipped entry.  See ``docs/performance.md``.
"""

from ._harness import DISAGREES as DISAGREES
from ._harness import FAILED as FAILED
from ._harness import OK as OK
from ._harness import SKIPPED as SKIPPED
from ._harness import Budget as Budget
from ._harness import Entry as Entry
from ._harness import Measured as Measured
from ._harness import Prepared as Prepared
from ._harness import Skip as Skip
from ._harness import Workload as Workload
from ._harness import run_entry as run_entry
from ._harness import run_suite as run_suite
from ._harness import run_workload as run_workload
from ._harness import stats as stats
from ._report import WORKLOAD_KEYS as WORKLOAD_KEYS
from ._report import find_suite as find_suite
from ._report import machine_info as machine_info
from ._report import parse_only as parse_only
from ._report import render_table as render_table
from ._report import run_bench as run_bench
