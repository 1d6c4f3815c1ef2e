"""Gain tuning: the Appendix D grid, batched searches, reports."""

from .._precision import configure_jax

configure_jax()  # float64 before any array of this package
