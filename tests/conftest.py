"""Shared test set-up: armctl enables float64 on import; keep XLA to one thread per worker."""

import os

os.environ.setdefault(
    "XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
)
os.environ.setdefault("MPLBACKEND", "Agg")

import armctl  # noqa: E402,F401  (enables jax_enable_x64)
