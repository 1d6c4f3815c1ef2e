"""Named tolerances and the error measure of the generated-C tests."""

import numpy as np

#: generated C against the JAX function at one state: max |c - j| <= EQUAL_RTOL max |j|
EQUAL_RTOL = 1e-12
#: a whole fixed-step run in C against the JAX run (same norm-wise relative measure)
RUN_RTOL = 1e-10
#: random states per comparison
STATES = 1000


def rel_err(c, j) -> float:
    """Norm-wise relative difference max |c - j| / max |j| (the difference when j = 0)."""
    c, j = np.asarray(c, dtype=float), np.asarray(j, dtype=float)
    if not j.size:
        return 0.0
    scale = float(np.max(np.abs(j)))
    diff = float(np.max(np.abs(c - j)))
    return diff / scale if scale > 0 else diff
