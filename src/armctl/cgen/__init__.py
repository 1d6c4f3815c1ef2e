"""The generated-C core: a closed loop's period, law, reference and plant as C99.

``generate(loop, out_dir)`` writes one dependency-free C99 ``.c`` and one ``.h`` for a
:class:`ClosedLoop` (its plant, controller and reference, built from the same JAX definitions
that simulate): the real-time period (measurement, reference sample and controller state in;
torque -- or board counts through the PERA's actuation chain -- and the new state out;
finiteness checks and saturation as the safety layer does), the reference, the control law,
the plant's right-hand side, a fixed-step RK4 integrator and the two fixed-step run modes of
``simulate``.  ``load(loop)`` compiles it into the cache and returns the functions callable
from Python.  The emitter (a jaxpr -> C99 translation) and these functions sit below the
scenario layer, which uses them for ``[hardware] period = "c"``; :mod:`armctl.codegen` writes
a scenario's files (``armctl codegen``).  See ``docs/design.md`` ("Generated C").
"""

from ._backend import C_BACKEND as C_BACKEND
from ._backend import CBackend as CBackend
from ._compile import CFLAGS as CFLAGS
from ._compile import STATUS as STATUS
from ._compile import Compiled as Compiled
from ._compile import CompileError as CompileError
from ._compile import StatusError as StatusError
from ._compile import build_shared as build_shared
from ._compile import cache_dir as cache_dir
from ._compile import compiler as compiler
from ._compile import load as load
from ._emit import CodegenError as CodegenError
from ._function import Arg as Arg
from ._function import c_function as c_function
from ._generate import ClosedLoop as ClosedLoop
from ._generate import Generated as Generated
from ._generate import generate as generate
from ._generate import prefix_of as prefix_of
from ._model import Gain as Gain
from ._running_period import CompiledPeriod as CompiledPeriod
from ._running_period import compiled_running as compiled_running
from ._runs import compile_run as compile_run
from ._runs import fixed_step_batch as fixed_step_batch
from ._runs import fixed_step_states as fixed_step_states
from ._runs import gains_of as gains_of
from ._runs import refuse_diverging as refuse_diverging
