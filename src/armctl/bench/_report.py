"""Loading the suite, the machine record, the run as a whole and its text table."""

import os
import platform
import time
from collections.abc import Callable
from datetime import UTC, datetime
from types import ModuleType
from typing import Any

from ..errors import InputError
from ._harness import Budget, Workload, run_suite

WORKLOAD_KEYS = ("W1", "W2", "W3", "W4", "W5", "W6", "W7", "W8", "W9", "W10")
#: the versions recorded (distribution name, label); missing ones are recorded as None
PACKAGES = (
    ("jax", "jax"),
    ("jaxlib", "jaxlib"),
    ("equinox", "equinox"),
    ("diffrax", "diffrax"),
    ("numpy", "numpy"),
    ("scipy", "scipy"),
    ("pin", "pinocchio"),
    ("mujoco", "mujoco"),
    ("roboticstoolbox-python", "roboticstoolbox-python"),
)


def find_suite() -> ModuleType:
    """The module of workloads W1-W7 shipped with armctl (:mod:`armctl.bench.workloads.suite`).

    Imported on first use: it imports no peer (SciPy, MuJoCo, roboticstoolbox-python,
    Pinocchio) until a workload prepares it."""
    from .workloads import suite

    return suite


def _version(dist: str) -> str | None:
    """An installed distribution's version, without importing it."""
    from importlib import metadata

    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _memory_gib() -> float | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return round(float(line.split()[1]) / 2**20, 1)
    except OSError:
        pass
    return None


def machine_info() -> dict[str, Any]:
    """Machine, Python and package versions (for docs/performance.md and the JSON)."""
    from .. import __version__

    return {
        "armctl": __version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "memory_gib": _memory_gib(),
        "versions": {label: _version(dist) for dist, label in PACKAGES},
        "env": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "XLA_FLAGS")},
    }


def parse_only(text: str | None) -> list[str]:
    """``--only W1,W3`` -> ["W1", "W3"]; an unknown key is a one-line error."""
    if text is None:
        return list(WORKLOAD_KEYS)
    keys = [k.strip().upper() for k in text.split(",") if k.strip()]
    bad = [k for k in keys if k not in WORKLOAD_KEYS]
    if bad or not keys:
        raise InputError(
            f"--only: unknown workload {', '.join(bad) or repr(text)} "
            f"(choose from {', '.join(WORKLOAD_KEYS)})"
        )
    return keys


def run_bench(
    quick: bool,
    only: list[str] | None = None,
    progress: Callable[[str], None] | None = None,
    suite: ModuleType | None = None,
) -> dict[str, Any]:
    """Run the suite; one dict keyed "W1" ... "W10" plus "meta"."""
    keys = list(only or WORKLOAD_KEYS)
    suite = suite or find_suite()
    started = time.monotonic()
    load_start = os.getloadavg()
    budget: Budget = suite.budget(quick)
    workloads: list[Workload] = [w for w in suite.workloads(quick, keys) if w.key in keys]
    results, load = run_suite(workloads, budget, progress)
    out: dict[str, Any] = {k: results.get(k, {}) for k in keys}
    meta = {
        "command": "armctl bench" + (" --quick" if quick else "") + " --json",
        "quick": quick,
        "started_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "wall_s": None,
        "load_avg_start": list(load_start),
        "load_avg_end": list(os.getloadavg()),
        "load_avg_per_workload": load,
        "machine": machine_info(),
        "workloads": {w.key + (f"[{w.size}]" if w.size else ""): w.title for w in workloads},
        "notes": {w.key: w.note for w in workloads if w.note},
    }
    targets = getattr(suite, "targets", None)
    meta["targets"] = [t for t in targets(out) if t["workload"] in keys] if targets else []
    meta["wall_s"] = time.monotonic() - started
    out["meta"] = meta
    return out


def _fmt_s(x: float | None) -> str:
    if x is None:
        return "-"
    if x < 1e-3:
        return f"{x * 1e6:.1f} us"
    if x < 1.0:
        return f"{x * 1e3:.2f} ms"
    return f"{x:.2f} s"


def _rows(name: str, rec: dict[str, Any], label: str) -> str:
    if rec.get("status") != "ok":
        return f"  {label:34s} {rec.get('status', '?')}: {rec.get('reason', '')}"
    ratio = rec.get("ratio_to_armctl")
    r = f"{ratio:8.2f}x" if ratio is not None else ""
    extra = ""
    if "per_run_s" in rec:
        extra += f"  per run {_fmt_s(rec['per_run_s'])}"
    if "p99_s" in rec:
        extra += f"  p99 {_fmt_s(rec['p99_s'])}"
    if rec.get("max_deviation") is not None:
        extra += f"  dev {rec['max_deviation']:.2g}"
    return (
        f"  {label:34s} {_fmt_s(rec['median_s']):>10s} "
        f"[{_fmt_s(rec['min_s'])} .. {_fmt_s(rec['max_s'])}] {r}{extra}"
    )


def render_table(result: dict[str, Any]) -> str:
    """The record as text: one block per workload, one line per tool (and size)."""
    lines = []
    meta = result.get("meta", {})
    titles = meta.get("workloads", {})
    for key in WORKLOAD_KEYS:
        if key not in result:
            continue
        title = titles.get(key) or "one record per size (titles in meta.workloads)"
        lines.append(f"{key}  {title}")
        for name, rec in result[key].items():
            if "status" in rec or "median_s" in rec:
                lines.append(_rows(name, rec, name))
            else:  # nested by size
                for size, r in rec.items():
                    lines.append(_rows(name, r, f"{name} [{size}]"))
    targets = meta.get("targets", [])
    if targets:
        lines.append("targets")
        for t in targets:
            mark = {True: "met", False: "MISSED", None: "n/a"}[t.get("met")]
            value = t.get("value")
            shown = "-" if value is None else f"{value:.4g}"
            lines.append(f"  {t['workload']}: {t['target']}: {shown} ({mark})")
    if meta:
        la = meta.get("load_avg_start", [])
        lines.append(
            f"machine: {meta['machine']['cpu']}, {meta['machine']['cores']} cores; "
            f"load average at start {', '.join(f'{x:.2f}' for x in la)}; "
            f"{meta.get('wall_s', 0):.0f} s in all"
        )
    return "\n".join(lines)
