"""The text a run's result prints: what matters for its kind, never a table of NaN.

Joint-space tasks get the joint-tracking table; task-space laws their path, distance,
reach, orientation and work figures; the joint-space gyroscopic law its direction-error
band; experiments their Table 5.1 row (and, for a set point, the settling); drawings one
line per run.  A value that does not exist for a run (no storage function, never settled)
is said in words.
"""

import math
from pathlib import Path
from typing import Any

import numpy as np


def fmt(x: Any, missing: str = "n/a") -> str:
    """A number in 4 significant digits, or ``missing`` for None/NaN."""
    if x is None:
        return missing
    x = float(x)
    return missing if not math.isfinite(x) else f"{x:.4g}"


def joint_table(m: dict, n: int, label: str = "", prismatic: tuple[bool, ...] = ()) -> str:
    """The joint-tracking metrics of :func:`armctl.analysis.summary` as a text table
    (``prismatic``: per joint, whether it slides: its rows are in m and N, not rad, N m)."""
    slides = [i for i, p in enumerate(prismatic) if p]
    if slides:  # units per column, said once below the table
        names = [f"q{i + 1} [{'m' if i in slides else 'rad'}]" for i in range(n)]
        pos, force, impulse = "[*]", "[*]", "[*] s"
    else:
        names, pos, force, impulse = [f"q{i + 1}" for i in range(n)], "[rad]", "[N m]", "[N m s]"
    head = f"{'':24s}" + "".join(f"{name:>11s}" for name in names)
    rows = [label, head] if label else [head]

    def row(name: str, values, missing: str = "-") -> None:
        vals = list(values)
        if all(v is None or not math.isfinite(float(v)) for v in vals):
            return  # a row with no number at all says nothing
        rows.append(f"{name:24s}" + "".join(f"{fmt(v, missing):>11s}" for v in vals))

    for w, v in m["max_abs_error"].items():
        row(f"max |e| {w} {pos}", v)
    for w, v in m["mean_abs_error"].items():
        row(f"mean |e| {w} {pos}", v)
    row(f"overshoot {pos}", m["overshoot"])
    row("overshoot at [s]", m.get("overshoot_time", ()))
    row(f"excursion {pos}", m.get("excursion", ()))
    row("excursion at [s]", m.get("excursion_time", ()))
    row(f"max |u| {force}", m["max_abs_u"])
    row(f"int |u| dt {impulse}", m["integral_abs_u"])
    if slides:
        joints = ", ".join(f"q{i + 1}" for i in slides)
        rows.append(f"[*] m and N for the prismatic {joints}; rad and N m for the others")
    st = m["settle_time"]
    settle = (
        "not settled by the end of the run"
        if st is None or not math.isfinite(st)
        else f"{st:.4g} s"
    )
    unit = "rad, m for the prismatic" if slides else "rad"
    band = f"{m['settle_band']:g} {unit}"
    rows.append(f"settle time (|e| <= {band}): {settle}")
    v0, vT = m["lyapunov_initial"], m["lyapunov_final"]
    if v0 is None or not math.isfinite(float(v0)):
        rows.append("Lyapunov function: none (the law has no storage function)")
        flows = m.get("energy")
        if flows:
            rows.append(
                "energy flows (no passivity verdict without a storage function): "
                f"work of the law {fmt(sum(flows['work_j'].values()))} J, "
                f"arm's energy change {fmt(flows['arm_energy_change_j'])} J, "
                f"friction {fmt(flows['dissipation_j'])} J, "
                f"residual {fmt(flows['residual_j'])} J"
            )
    else:
        verdict = "yes" if m["lyapunov_nonincreasing"] else "no"
        rows.append(
            f"Lyapunov function non-increasing: {verdict} "
            f"(largest step increase {fmt(m['lyapunov_max_increase'])}, "
            f"V(0) = {fmt(v0)}, V(T) = {fmt(vT)})"
        )
    return "\n".join(rows)


#: The task-space figures a record may hold: key, label, unit.
TASK_ROWS = (
    ("max_path_deviation_m", "max path deviation", "m"),
    ("max_line_deviation_m", "max deviation from the straight line", "m"),
    ("path_length_m", "path length", "m"),
    ("final_distance_m", "final distance to the target", "m"),
    ("reach_time_s", "reach time", "s"),
    ("max_orientation_error_deg", "max orientation error", "deg"),
    ("final_orientation_error_deg", "final orientation error", "deg"),
    ("max_orientation_potential", "max orientation potential U_o", ""),
    ("max_tilt_deg", "max tilt of the tool axis", "deg"),
    ("final_tilt_deg", "final tilt of the tool axis", "deg"),
    ("max_abs_torque", "max |tau|", "N m"),
    ("max_abs_work_check", "max |qdot^T tau_g| (workless: 0)", "W"),
)


def task_lines(m: dict) -> list[str]:
    """The task-space (or direction-band) metrics of a record, one per line."""
    out = []
    for key, label, unit in TASK_ROWS:
        if key not in m:
            continue
        v = m[key]
        if key == "reach_time_s" and (v is None or not math.isfinite(float(v))):
            text = f"not within {m.get('reach_tolerance_m', 0.015) * 100:g} cm of the target"
        elif key == "reach_time_s":
            text = f"{fmt(v)} s (within {m.get('reach_tolerance_m', 0.015) * 100:g} cm)"
        else:
            text = f"{fmt(v)}{' ' + unit if unit else ''}"
        if key == "max_path_deviation_m" and m.get("path"):
            text += f" (from the {m['path']})"
        out.append(f"{label + ':':42s}{text}")
    if "theta_min_deg" in m:
        out.append(
            f"{'direction error band after ' + fmt(m['theta_band_after_s']) + ' s:':42s}"
            f"{fmt(m['theta_min_deg'])} .. {fmt(m['theta_max_deg'])} deg"
        )
    return out


def is_task_record(m: dict) -> bool:
    return (
        any(k in m for k, _, _ in TASK_ROWS[:1])
        or "theta_min_deg" in m
        or ("final_distance_m" in m)
    )


def simulation_summary(name: str, description: str, m: dict, n: int,
                       prismatic: tuple[bool, ...] = ()) -> str:  # fmt: skip
    """The summary of one simulated run (``prismatic``: as for :func:`joint_table`)."""
    head = f"{name}: {description}"
    if is_task_record(m):
        lines = [head, *task_lines(m)]
    else:
        lines = [joint_table(m, n, head, prismatic)]
    if m.get("status") not in (None, "completed"):
        lines.append(f"status: {m['status']}")
    return "\n".join(lines)


def member_line(name: str, r: dict) -> str:
    """One sweep member in one line: its key metrics."""
    lab = r.get("label", "")
    head = f"{name} [{lab}]"
    if r.get("status", "completed") != "completed":
        return f"{head}: {r.get('status')}: {r.get('error', '')}".rstrip(": ")
    parts = []
    if "theta_min_deg" in r:
        parts.append(
            f"theta band after {fmt(r['theta_band_after_s'])} s "
            f"{fmt(r['theta_min_deg'])} .. {fmt(r['theta_max_deg'])} deg"
        )
    for key, label, unit in (
        ("max_path_deviation_m", "path deviation", "m"),
        ("final_distance_m", "final distance", "m"),
        ("reach_time_s", "reach time", "s"),
        ("max_orientation_error_deg", "max orientation error", "deg"),
        ("max_tilt_deg", "max tilt", "deg"),
    ):
        if key in r:
            v = r[key]
            missing = "not reached" if key == "reach_time_s" else "n/a"
            parts.append(f"{label} {fmt(v, missing)}{' ' + unit if fmt(v) != 'n/a' else ''}")
    if "drift_rad" in r:
        parts.append(f"max drift from the start {fmt(np.max(r['drift_rad']))} rad")
    if "table_5_1" in r:
        parts.append(experiment_row(r))
    if not parts:  # a joint-space task: the tracking that matters
        mx = r["max_abs_error"].get("[1, T]") or next(iter(r["max_abs_error"].values()))
        parts.append(f"max |e| on [1, T] {fmt(max(mx, key=lambda v: -1 if v is None else v))} rad")
        st = r.get("settle_time")
        parts.append(
            "not settled" if st is None or not math.isfinite(st) else f"settles at {fmt(st)} s"
        )
    return f"{head}: " + "; ".join(parts)


def experiment_row(r: dict) -> str:
    """Table 5.1's figures of one experiment run, in one line (or why it has none)."""
    tb = r.get("table_5_1")
    if tb is None:
        return r.get("table_5_1_missing", "no Table 5.1 row")
    w = tb["window"]
    return (
        f"over ({w[0]:g}, {w[1]:g}] s max |e| "
        + ", ".join(f"{x:.3g}" for x in tb["max_error"])
        + " rad, max counts "
        + ", ".join(f"{x:.0f}" for x in tb["max_counts"])
    )


def experiment_summary(name: str, description: str, r: dict, setpoint: bool) -> str:
    """The summary of one experiment run: status, Table 5.1's row (a set point: its
    settling and final error), the loop's compute time."""
    lines = [f"{name}: {description}", f"status: {r['status']}"]
    if "drift_rad" in r:
        lines.append(f"max drift from the start: {fmt(np.max(r['drift_rad']))} rad")
    elif setpoint:
        st = r.get("settle_time")
        lines.append(
            f"settle time (|e| <= {r['settle_band']:g} rad): "
            + ("not settled" if st is None or not math.isfinite(st) else f"{fmt(st)} s")
        )
        final = r.get("true_final_error_rad")
        if final is not None:
            lines.append("final error (true angles) [rad]: " + ", ".join(fmt(x) for x in final))
    else:
        lines.append("Table 5.1 " + experiment_row(r))
    osc = r.get("input_oscillation")
    if osc is not None:
        lo, hi = osc["band_hz"]
        w = osc["window"]
        parts = [
            f"u{i + 1} {fmt(p)} N m" + (f" at {fmt(f)} Hz" if fmt(f) != "n/a" else "")
            for i, (p, f) in enumerate(zip(osc["peak_to_peak"], osc["frequency_hz"]))
        ]
        lines.append(
            f"input oscillation {lo:g}-{hi:g} Hz on [{w[0]:g}, {w[1]:g}] s (peak to peak): "
            + ", ".join(parts)
        )
    tm = r.get("timing", {})
    if tm.get("compute_mean") is not None:
        lines.append(f"mean compute per period: {tm['compute_mean'] * 1e3:.2f} ms")
    return "\n".join(lines)


def drawing_summary(record: dict) -> str:
    """One line per drawing run, with unambiguous headers."""
    ref = (
        "no joint reference: no inverse kinematics"
        if record["fit"] == "none"
        else f"{record['fit']} reference"
    )
    head = f"{record['name']}: {record['robot']} draws the {record['shape']} ({ref})"
    cols = (
        f"{'run':22s}{'drawn':>8s}{'in 1 cm':>9s}{'Chamfer':>10s}{'F mean':>9s}{'F std':>8s}"
        f"{'F max':>8s}{'c max':>9s}{'s min..max':>16s}{'draw':>8s}"
    )
    units = (
        f"{'':22s}{'[%]':>8s}{'[%]':>9s}{'[mm]':>10s}{'[N]':>9s}{'[N]':>8s}"
        f"{'[N]':>8s}{'[rad]':>9s}{'[mm]':>16s}{'[s]':>8s}"
    )
    lines = [head, cols, units]
    for r in record["runs"]:
        ch = r["chamfer_m"]
        ch_txt = "-" if ch is None or not math.isfinite(ch) else f"{ch * 1e3:.2f}"
        lo, hi = r["offset_range_m"]
        td = r.get("time_to_draw_s")
        td_txt = "-" if td is None or not math.isfinite(td) else f"{td:.1f}"
        lines.append(
            f"{r['label']:22s}{100 * r['coverage']:8.1f}{100 * r['coverage_loose']:9.1f}"
            f"{ch_txt:>10s}{r['force_mean_n']:9.2f}{r['force_std_n']:8.2f}"
            f"{r['force_max_n']:8.1f}{r['compensation_max_rad']:9.3f}"
            f"{f'{lo * 1e3:.2f}..{hi * 1e3:.2f}':>16s}{td_txt:>8s}"
        )
    return "\n".join(lines)


def outcome_line(name: str, n: int, outcome: dict, out: Path | None) -> str:
    """One line: what finished, what diverged or failed, what was lost, how to resume."""
    done = sum(1 for r in outcome["records"] if r.get("status") == "completed")
    parts = [f"{name}: {done} of {n} runs finished"]
    for label, why in outcome.get("stopped", {}).items():
        parts.append(f"[{label}] {why}")
    if outcome["failed"]:
        parts.append("failed: " + ", ".join(outcome["failed"]))
    if outcome["not_run"]:
        parts.append("not run: " + ", ".join(outcome["not_run"]))
    if out is None:
        parts.append("nothing saved (no results folder)")
    else:
        parts.append(f"results kept in {out}" + ("" if outcome.get("batched") else "/members"))
    if outcome["not_run"] or outcome["failed"]:
        parts.append("rerun with --resume to finish")
    return "; ".join(parts)
