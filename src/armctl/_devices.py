"""The XLA CPU devices of the ``armctl`` process (set in the environment before JAX starts)."""

import os
import sys


def cpu_devices() -> None:
    """One XLA CPU device per core (at most 8; ``ARMCTL_CPU_DEVICES=N`` sets N), so that
    ``simulate_batch`` can split a batch between the cores (XLA:CPU runs one computation
    on one core).  Only for the ``armctl`` process itself, set in the environment before
    JAX starts (nothing is imported here); single runs are unaffected."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    try:
        n = int(os.environ.get("ARMCTL_CPU_DEVICES", min(cores, 8)))
    except ValueError:
        n = 1
    flags = os.environ.get("XLA_FLAGS", "")
    if n < 2 or "xla_force_host_platform_device_count" in flags or "jax" in sys.modules:
        return
    os.environ["XLA_FLAGS"] = f"{flags} --xla_force_host_platform_device_count={n}".strip()
