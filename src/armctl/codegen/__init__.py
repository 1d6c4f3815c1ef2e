"""A scenario's generated C: deploy a law on a real-time computer (``armctl codegen``).

``generate(scenario, out_dir)`` writes one dependency-free C99 ``.c`` and one ``.h`` for a
scenario's closed loop (the real-time period, the law, the reference, the plant and its
fixed-step runs), and ``load(scenario)`` compiles it into the cache and returns the functions
callable from Python; both are the core's (:mod:`armctl.cgen`), which sits below the
scenario layer, applied to the loop a scenario describes.  The core's other names are
re-exported here.  See ``docs/design.md`` ("Generated C") and ``examples/realtime_c/``.
"""

from ..cgen import C_BACKEND as C_BACKEND
from ..cgen import CFLAGS as CFLAGS
from ..cgen import STATUS as STATUS
from ..cgen import Arg as Arg
from ..cgen import ClosedLoop as ClosedLoop
from ..cgen import CodegenError as CodegenError
from ..cgen import Compiled as Compiled
from ..cgen import CompiledPeriod as CompiledPeriod
from ..cgen import CompileError as CompileError
from ..cgen import Gain as Gain
from ..cgen import Generated as Generated
from ..cgen import StatusError as StatusError
from ..cgen import build_shared as build_shared
from ..cgen import c_function as c_function
from ..cgen import cache_dir as cache_dir
from ..cgen import compile_run as compile_run
from ..cgen import compiled_running as compiled_running
from ..cgen import compiler as compiler
from ..cgen import fixed_step_batch as fixed_step_batch
from ..cgen import fixed_step_states as fixed_step_states
from ..cgen import gains_of as gains_of
from ..cgen import prefix_of as prefix_of
from ._deploy import closed_loop as closed_loop
from ._deploy import generate as generate
from ._deploy import load as load
from ._deploy import refuse_diverging as refuse_diverging
from ._deploy import same_code as same_code
