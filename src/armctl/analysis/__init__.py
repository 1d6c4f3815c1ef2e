"""Analysis of simulation results: metrics computed from a :class:`~armctl.sim.Trajectory`.

Analysis depends on the result object, never the reverse: every function here is
a pure function of a trajectory's arrays.
"""

from ._metrics import DEFAULT_WINDOWS as DEFAULT_WINDOWS
from ._metrics import LYAPUNOV_TOL as LYAPUNOV_TOL
from ._metrics import SETTLE_BAND as SETTLE_BAND
from ._metrics import integral_abs_input as integral_abs_input
from ._metrics import lyapunov_max_increase as lyapunov_max_increase
from ._metrics import lyapunov_nonincreasing as lyapunov_nonincreasing
from ._metrics import max_abs_error as max_abs_error
from ._metrics import max_abs_input as max_abs_input
from ._metrics import mean_abs_error as mean_abs_error
from ._metrics import overshoot as overshoot
from ._metrics import settle_time as settle_time
from ._metrics import summary as summary
from ._metrics import window_label as window_label
