"""Gain tuning (issue 10): the Appendix D grid, batched searches, reports."""
