"""The speed targets of docs/performance.md, the agreement tolerances and the time budgets."""

import time

from armctl.bench import Budget

#: agreement tolerances (rad unless noted); docs/performance.md says where they come from
TOL_SAME_METHOD = 1e-4  # the same fixed-step method in (q, qd) instead of armctl's (q, p)
TOL_SAME_METHOD_BATCH = 1e-3  # the same, over gain sets whose RK4 error is larger than W1's
TOL_ACCURATE = 5e-4  # solve_ivp (tight tolerances) against armctl's dopri8 5 ms run
TOL_WAM = 1e-3  # W5: 10 s of the 7-DoF closed loop, different integrators
TOL_KERNEL = 1e-8  # W6/W3: relative to the largest entry
TOL_GENERATED = 1e-9  # armctl's generated C against its JAX run (the same arithmetic)

# -- budgets ----------------------------------------------------------------------------------

#: W4's targets: (entry, what, seconds at most)
W4_TARGETS = (
    ("help", "armctl --help", 0.5),
    ("version", "armctl --version", 0.5),
    ("list", "armctl list", 0.5),
    ("armctl", "pera3-circle-sim warm, figures", 3.0),
    ("pera3_no_plots_warm", "pera3-circle-sim warm, --no-plots", 1.5),
    ("armctl_cold", "pera3-circle-sim cold, figures", 6.0),
    ("pera5_warm", "pera5-circle-sim warm", 3.0),
    ("pera5_cold", "pera5-circle-sim cold", 10.0),
    ("urdf7_warm", "7-DoF URDF saturated PBC warm", 3.0),
    ("urdf7_cold", "7-DoF URDF saturated PBC cold", 15.0),
    ("model_urdf7", "armctl model on a 7-DoF URDF, cold", 2.0),
    ("model_chain64", "armctl model on a 64-link chain, cold", 10.0),
    ("second_run", "a second armctl.run in one process", 0.3),
)
QUICK_LIMIT_S = 200.0  # no workload starts later (from the start of the suite)


def budget(quick: bool) -> Budget:
    if quick:
        return Budget(
            seconds=2.0,
            min_repeats=3,
            max_repeats=15,
            min_repeats_slow=1,
            deadline=time.monotonic() + QUICK_LIMIT_S,
        )
    return Budget(seconds=15.0, min_repeats=5, max_repeats=50, min_repeats_slow=3)


# -- helpers ----------------------------------------------------------------------------------


def _get(results, key, name, field="median_s", size=None):
    rec = results.get(key, {}).get(name)
    if rec is None:
        return None
    if size is not None:
        rec = rec.get(size)
        if rec is None:
            return None
    return rec.get(field)


def _target(workload, text, value, ok):
    unit = "s" if text.endswith((" s", " us")) else "ratio"
    met = None if value is None else bool(ok(value))
    return {"workload": workload, "target": text, "value": value, "unit": unit, "met": met}


def targets(results) -> list[dict]:
    """The speed targets of docs/performance.md, evaluated on this run's numbers (ratios of medians)."""
    out = []
    out.append(
        _target(
            "W8",
            "studio slider to chart <= 0.5 s",
            _get(results, "W8", "armctl"),
            lambda v: v <= 0.5,
        )  # fmt: skip
    )
    for peer in ("numpy_rk4", "scipy_solve_ivp"):
        r = _get(results, "W1", peer, "ratio_to_armctl")
        out.append(_target("W1", f"{peer} / armctl >= 50", r, lambda v: v >= 50))
    w1a, per = _get(results, "W1", "armctl"), _get(results, "W2", "armctl", "per_run_s")
    out.append(
        _target(
            "W2",
            "W1 armctl / W2 armctl per run >= 20",
            None if not (w1a and per) else w1a / per,
            lambda v: v >= 20,
        )
    )
    out.append(
        _target("W3", "armctl median < 50 us", _get(results, "W3", "armctl"), lambda v: v < 50e-6)
    )
    out.append(
        _target(
            "W3",
            "armctl p99 < 200 us",
            _get(results, "W3", "armctl", "p99_s"),
            lambda v: v < 200e-6,
        )
    )
    out.append(
        _target(
            "W3",
            "armctl_c median <= 10 us",
            _get(results, "W3", "armctl_c"),
            lambda v: v <= 10e-6,
        )
    )
    out.append(
        _target(
            "W3",
            "armctl_c p99 <= 30 us",
            _get(results, "W3", "armctl_c", "p99_s"),
            lambda v: v <= 30e-6,
        )
    )
    c1, cref = _get(results, "W1", "armctl_c"), _get(results, "W1", "c_reference")
    out.append(
        _target(
            "W1",
            "armctl_c / c_reference <= 2",
            None if not (c1 and cref) else c1 / cref,
            lambda v: v <= 2.0,
        )
    )
    for entry, what, limit in W4_TARGETS:
        out.append(_target("W4", f"{what} <= {limit:g} s", _get(results, "W4", entry),
                           lambda v, limit=limit: v <= limit))  # fmt: skip
    out.append(
        _target(
            "W5",
            "roboticstoolbox / armctl >= 10",
            _get(results, "W5", "roboticstoolbox", "ratio_to_armctl"),
            lambda v: v >= 10,
        )
    )
    out.append(
        _target(
            "W5",
            "mujoco / armctl > 1",
            _get(results, "W5", "mujoco", "ratio_to_armctl"),
            lambda v: v > 1,
        )
    )
    sizes = [s for s in results.get("W6", {}).get("armctl", {}) if s.endswith(":batched")]
    for s in sizes:
        a = _get(results, "W6", "armctl", "per_run_s", s)
        p = _get(results, "W6", "pinocchio", "per_run_s", s)
        out.append(
            _target(
                "W6",
                f"{s}: armctl / pinocchio per evaluation <= 3",
                None if not (a and p) else a / p,
                lambda v: v <= 3,
            )
        )
    return out
