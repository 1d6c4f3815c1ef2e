"""Every shipped scenario's metrics against the baselines written before a change.

``baselines/NAME.json`` holds, per scenario, the record of its shortened run (``short``: the
run of the every-scenario test, checked in the default suite) and of the scenario as shipped
(``full``: checked under ``--long``), written by ``make_metrics_baselines.py`` from the
numerics they guard.  One rule decides a match:

* an unchanged program gives the same doubles: every number matches exactly;
* XLA compiles for the host's instruction set, and a machine with other vector or FMA
  instructions rounds differently, so on a host whose instruction set differs from the one
  recorded the numbers are compared to :data:`OTHER_HOST_RTOL` instead (the run's own
  integration error is many orders larger); a metric that is itself a sum of round-off
  (:data:`RESIDUALS`) has no digits that another host reproduces, so there it matches when
  both values are round-off, within :data:`RESIDUAL_ATOL`;
* where a change of algorithm is recorded in :data:`CHANGED` (an entry per scenario, with its
  reason), that tolerance applies; :data:`CHANGED_FULL` records one that only the run as
  shipped shows;
* a metric added since the baselines were written is named in :data:`ADDED`; every key the
  baseline holds must still be there and match.

Volatile keys (wall-clock times) and the scenario file's absolute path are left out.
"""

import json
import math
import platform
from pathlib import Path

from armctl.scenario import load_scenario
from armctl.scenario.parts import VOLATILE_KEYS

#: A shortened run of each kind (as the every-scenario test runs them).
SHORT = {
    "simulation": [
        "simulation.duration=0.2",
        'simulation.solver="rk4"',
        "simulation.peak_refine=1",
    ],
    "sampled": ["simulation.duration=0.2"],
    "experiment": ["simulation.duration=0.2"],
    "drawing": [
        "shape.period=2",
        'fit.method="fourier"',
        'drawing.methods=["force"]',
        "drawing.offsets=[0.0]",
        "fit.samples=401",
    ],
}
#: Scenarios whose 5 ms steps are beyond rk4's stability: their shortened run keeps 1 ms.
STIFF = ("planar3-se2-line", "planar3-se2-tj-vs-gyro", "planar3-se2-tj-vs-gyro-x475")


def short_overrides(name: str) -> list[str]:
    """The shortened run of ``name``: past the last phase start of a phased experiment."""
    scn = load_scenario(name)
    sets = SHORT[scn.kind] + (["simulation.dt=0.001"] if name in STIFF else [])
    starts = [
        p["start"]
        for section in ("controller", "reference")
        if scn.kind != "drawing" and scn.data[section].get("type") == "phased"
        for p in scn.data[section]["phases"]
    ]
    if starts:
        sets = [s for s in sets if not s.startswith("simulation.duration=")]
        sets.append(f"simulation.duration={max(starts) + 0.2:g}")
    return sets


#: Keys of a record that name the machine's paths, not the run.
PATH_KEYS = ("scenario_file",)

BASELINES = Path(__file__).resolve().parent / "baselines"

#: Relative tolerance on a host whose instruction set differs from the baselines' host.
OTHER_HOST_RTOL = 1e-12
#: Metrics that are round-off residuals, not results: ``key: what it is``.  On another host
#: (AVX-512 against the baselines' AVX2) the WAM's work check moved from 1.3e-14 to 2.1e-14 J
#: and a planar arm's from 2.9e-17 to 5.2e-17 J, while every other metric held 1e-12.
RESIDUALS = {
    "max_abs_work_check": "the power balance's residual (supplied - stored - dissipated), J",
}
#: The bound below which a residual is round-off, J: a defect of the energy record or the
#: integration shows at 1e-8 J or more (the runs' own integration error)
RESIDUAL_ATOL = 1e-12

#: A batched continuous run steps with diffrax's stage loop instead of stages written out
#: in the trace: the same method, its sums in another order.
ROLLED = "a batched continuous run's RK4 stages in diffrax's loop, not written out"
ROUNDOFF_RTOL = 1e-12
#: the absolute part, J or rad: the work check and the Lyapunov function's largest increase
#: are differences of O(0.1) quantities, so their round-off (1e-17 to 2e-16) is absolute
ROUNDOFF_ATOL = 1e-15
#: Scenarios whose program changed on purpose: ``name: (rtol, atol, reason)``.
CHANGED: dict[str, tuple[float, float, str]] = {
    name: (ROUNDOFF_RTOL, ROUNDOFF_ATOL, ROLLED)
    for name in (
        "planar2-joint-gyro",
        "planar2-gyro-rho-sweep",
        "planar3-gyro-initials",
        "planar3-tj-initials",
    )
}

#: The full drawings first differ where the energy record entered the drawing loop (each
#: term's held work, friction and canvas work): its program is another, its numbers differ
#: at round-off.  The shortened drawings still match exactly.
DRAWING_LOOP = "the drawing loop's program with the energy record: round-off"
#: The full lemniscate amplifies round-off (contact, quantised sensors, four methods over
#: two periods): one ulp of one joint's friction moves its metrics by up to 1e-6 relative
#: (``test_the_full_lemniscate_amplifies_one_ulp_by_less_than_its_tolerance``)
LEMNISCATE_RTOL = 1e-5
#: Scenarios whose run as shipped (``full``) changed on purpose, where the shortened run
#: did not: ``name: (rtol, atol, reason)``.
CHANGED_FULL: dict[str, tuple[float, float, str]] = {
    "pera3-draw-heart": (ROUNDOFF_RTOL, ROUNDOFF_ATOL, DRAWING_LOOP),
    "pera3-draw-circle": (ROUNDOFF_RTOL, ROUNDOFF_ATOL, DRAWING_LOOP),
    "pera5-draw-circle": (ROUNDOFF_RTOL, ROUNDOFF_ATOL, DRAWING_LOOP),
    "pera3-draw-lemniscate": (LEMNISCATE_RTOL, ROUNDOFF_ATOL, DRAWING_LOOP + ", amplified"),
}
#: Metrics added since the baselines were written: ``key: what it is``.  A record may hold
#: these beyond its baseline (every key the baseline holds must still match); any other
#: key the baseline lacks is a difference.
ADDED: dict[str, str] = {
    "energy": "the energy record: a drawing run's, and the flows of a law without storage",
    "start_torque_nm": "the potential's torque at t = 0 from the model (Figure 4.2's cause)",
    "start_torque_max_nm": "its largest magnitude",
    "torque_peak_time_s": "when |u| is largest (Figure 4.2's cause)",
    "max_path_deviation_of_radius": "a circle's deviation as a share of its radius (Fig 3.9)",
    "segment_length_m": "the start-target segment's length (the WAM's pose runs)",
    "after_transient": "Table 5.1's maxima after the x_c reset's transient",
    "gravity_hold_max_counts": "the gravity-hold level of Table 5.1's max{u}",
    "max_counts_time_s": "when Table 5.1's max{u} falls",
    "max_error_time_s": "when Table 5.1's max error falls",
}


def host() -> dict:
    """The machine and the instruction-set features XLA's CPU code depends on."""
    flags: list[str] = []
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                have = set(line.split(":", 1)[1].split())
                flags = sorted(f for f in have if f.startswith(("avx", "fma", "amx", "sse4")))
                break
    except OSError:
        pass
    return {"machine": platform.machine(), "isa": flags}


def _strip(x):
    if isinstance(x, dict):
        return {k: _strip(v) for k, v in x.items() if k not in VOLATILE_KEYS and k not in PATH_KEYS}
    if isinstance(x, list):
        return [_strip(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def record_of(result) -> dict:
    """The result's metrics without the volatile keys, as JSON types."""
    return _strip(json.loads(json.dumps(result.metrics)))


def baseline(name: str, which: str) -> dict:
    """The stored record of ``name``'s ``short`` or ``full`` run, and its host."""
    rec = json.loads((BASELINES / f"{name}.json").read_text())
    return {"host": rec["host"], **rec[which]}


def _differences(want, got, path, rtol, atol, out, residual=0.0):
    if isinstance(want, dict) and isinstance(got, dict):
        for k in sorted(set(want) | set(got)):
            if k not in want and k in ADDED:
                continue
            if k not in want or k not in got:
                out.append(f"{path}.{k}: {'missing' if k not in got else 'new'}")
            elif k in RESIDUALS and residual:
                _differences(want[k], got[k], f"{path}.{k}", rtol, max(atol, residual), out)
            else:
                _differences(want[k], got[k], f"{path}.{k}", rtol, atol, out, residual)
    elif isinstance(want, list) and isinstance(got, list) and len(want) == len(got):
        for i, (a, b) in enumerate(zip(want, got)):
            _differences(a, b, f"{path}[{i}]", rtol, atol, out, residual)
    elif (
        isinstance(want, float | int)
        and isinstance(got, float | int)
        and not isinstance(want, bool)
        and not isinstance(got, bool)
    ):
        if want != got and not abs(want - got) <= atol + rtol * abs(want):
            out.append(f"{path}: {want!r} -> {got!r}")
    elif want != got:
        out.append(f"{path}: {want!r} -> {got!r}")


def differences(name: str, which: str, result) -> list[str]:
    """Where ``result``'s record differs from the baseline, under the module's one rule."""
    base = baseline(name, which)
    rtol, atol = 0.0, 0.0
    other_host = base["host"] != host()
    if which == "full" and name in CHANGED_FULL:
        rtol, atol, _ = CHANGED_FULL[name]
    elif name in CHANGED:
        rtol, atol, _ = CHANGED[name]
    elif other_host:
        rtol = OTHER_HOST_RTOL
    out: list[str] = []
    _differences(base["metrics"], record_of(result), name, rtol, atol, out,
                 RESIDUAL_ATOL if other_host else 0.0)  # fmt: skip
    return out
