"""W9: the cold path of a first run, profiled: where its seconds go, program by program.

Each entry runs one ``armctl run`` as a process with an empty ``ARMCTL_CACHE_DIR`` under
:mod:`armctl.bench._profile` and records, beside its wall time: the time to import JAX, the
command's phases with the tracing, lowering and XLA compilation that started in each, and
every program XLA compiled (its size in StableHLO operations and its compile time).  The
same three first runs as W4: pera3-circle-sim, pera5-circle-sim and the 7-DoF URDF arm.
"""

import json
import os
import sys
import tempfile
from pathlib import Path

from armctl.bench import Entry, Measured, Workload

from .w4_first_run import W4_COMMANDS, StartCaches, run_process

#: the W4 commands profiled: its three first runs
CASES = ("pera3", "pera5", "urdf7")
#: programs smaller than this (operations) are summed, not listed one by one
LIST_FROM_OPS = 50


def summarise(profile: dict) -> dict:
    """The record's ``profile``: the totals, the phases, the programs of LIST_FROM_OPS
    operations and more, and the smaller ones summed (most are single operations JAX runs
    eagerly)."""
    programs = profile["programs"]
    big = [p for p in programs if (p["ops"] or 0) >= LIST_FROM_OPS]
    small = [p for p in programs if (p["ops"] or 0) < LIST_FROM_OPS]
    keep = ("name", "phase", "ops", "trace_s", "lower_s", "compile_s", "cached")
    return {
        "wall_s": profile["wall_s"],
        "import_s": profile["import_s"],
        "totals": profile["totals"],
        "phases": profile["phases"] + [profile["outside"]],
        "programs": [{k: p[k] for k in keep} for p in big],
        "small_programs": {
            "count": len(small),
            "ops": sum(p["ops"] or 0 for p in small),
            "compile_s": sum(p["compile_s"] for p in small),
        },
    }


def _profiled(name: str):
    def prepare():
        caches = StartCaches([])
        caches.args = W4_COMMANDS[name][0](caches.work)

        def run():
            cache = Path(tempfile.mkdtemp(prefix="cache-", dir=caches.work))
            out = caches.work / "profile.json"
            cmd = [sys.executable, "-m", "armctl.bench._profile", str(out), *caches.args]
            measured = run_process(cmd, dict(os.environ, ARMCTL_CACHE_DIR=str(cache)))
            profile = json.loads(out.read_text())
            return Measured(
                seconds=measured.seconds,
                peak_rss_mb=measured.peak_rss_mb,
                extra={"profile": summarise(profile)},
            )

        return run

    return prepare


def w9() -> Workload:
    entries = [
        Entry(
            "armctl" if name == "pera3" else name,
            _profiled(name),
            kind="armctl" if name == "pera3" else "armctl-variant",
            first_call_counts=True,
            repeats=1,
            note=f"{W4_COMMANDS[name][1]}, cold, profiled",
        )
        for name in CASES
    ]
    return Workload(
        "W9",
        "the cold path of a first run, profiled: the time to import JAX, each phase's "
        "tracing, lowering and XLA compilation, and every program compiled with its size "
        "(StableHLO operations); pera3-circle-sim, pera5-circle-sim, the 7-DoF URDF arm",
        entries,
    )
