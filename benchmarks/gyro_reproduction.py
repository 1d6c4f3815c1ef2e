"""Thesis 001 numbers from armctl: Figures 3.2/3.8, 3.7(a)/(b), 3.9, 4.2 and Table A.1.

    .venv/bin/python benchmarks/gyro_reproduction.py [--out out/gyro] [--only fig39,fig42]

Writes ``numbers.json`` and one PNG per figure (paths over the velocity field) into the
output folder and prints a table; ``docs/reproduction.md`` quotes the result.
Every run is one batched, compiled ``simulate_batch`` call.
"""

import argparse
import json
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np

from armctl.analysis import (
    Circle,
    Segment,
    direction_error_deg,
    final_distance,
    max_abs_torque,
    max_orientation_error_deg,
    max_path_deviation,
    oscillation_band_deg,
    reach_time,
)
from armctl.control import (
    JointGyroscopicControl,
    LogCoshPotential,
    PlanarPose,
    PlanarPosition,
    QuadraticPotential,
    TaskGyroscopic,
    TransposeJacobian,
)
from armctl.plotting import save_paths_over_field
from armctl.references import circle_field, rectilinear_field
from armctl.robots import get_robot
from armctl.sim import Plant, simulate_batch, stack

SIM = dict(dt=0.005, solver="dopri8")
REACH_TOL = 0.015  # m: the 2-DoF experiment's "within 1.5 cm" (001 L602)


def _f(x) -> list[float]:
    return [float(v) for v in np.atleast_1d(np.asarray(x))]


def fig37(out: Path) -> dict:
    """Figure 3.7: planar2, tanh APE Kp = 3I, Cd = 0.5I, lambda = 5; (a) k sweep, (b) rho sweep."""
    r = get_robot("planar2")
    q0 = jnp.array([-np.pi / 2, np.pi / 2])
    x0 = PlanarPosition()(r, q0)
    xbar = jnp.array([0.39, 0.204])
    pot = LogCoshPotential(xbar, 3.0, 5.0)
    seg = Segment(x0, xbar)
    res = {}
    for name, values, make in (
        ("a", (0.0, 20.0, 60.0, 100.0), lambda k: (k, 100.0)),
        ("b", (3.0, 10.0, 30.0, 60.0, 100.0), lambda rho: (100.0, rho)),
    ):
        ctrls = []
        for v in values:
            k, rho = make(v)
            field = rectilinear_field(x0, xbar, rho)
            ctrls.append(TransposeJacobian(r, pot, 0.5, gyroscopic=TaskGyroscopic(r, field, k)))
        run = simulate_batch(Plant(r), stack(ctrls), None, q0, t1=10.0, **SIM)
        t = np.asarray(run.t[0])
        d = np.linalg.norm(np.asarray(run.ee)[..., :2] - np.asarray(xbar), axis=-1)
        arrive = [t[np.argmax(di < 0.05)] for di in d]
        res[name] = dict(
            values=list(values),
            max_path_deviation_m=_f(max_path_deviation(run.ee, seg)),
            approach_deviation_m=_f(
                [max_path_deviation(e, seg, t, a) for e, a in zip(run.ee, arrive)]
            ),
            final_distance_m=_f(final_distance(run.ee, xbar)),
            reach_time_s=_f(reach_time(run.t, run.ee, xbar, REACH_TOL)),
            max_abs_torque=_f(max_abs_torque(run.u)),
            max_work_check=float(np.max(np.abs(np.asarray(run.work_checks)))),
        )
        label = "k" if name == "a" else "rho"
        save_paths_over_field(
            out / f"fig3_7{name}.png",
            rectilinear_field(x0, xbar, 100.0),
            list(run.ee),
            labels=[f"{label} = {v:g}" for v in values],
            target=xbar,
            title=f"Figure 3.7({name})",
        )
    return res


#: Figures 3.2/3.8: the thesis gives one start, x = (-0.52, 0.35) m, and no target.
#: Target and the other three starts chosen here (documented in docs/reproduction.md).
XBAR_FIG32 = (0.30, 0.30)
Q0_FIG32 = (
    (2.2406, 1.2442, -1.2847),  # x = (-0.52, 0.35) m, the start named in the thesis
    (-0.6655, 1.2515, -1.1861),  # x = (0.60, -0.20) m
    (-2.2030, 1.6227, -0.4197),  # x = (0.10, -0.55) m
    (1.1506, 1.4766, -0.8272),  # x = (-0.10, 0.60) m
)


def fig32_38(out: Path) -> dict:
    r = get_robot("planar3")
    xbar = jnp.asarray(XBAR_FIG32)
    pot = QuadraticPotential(xbar, 5.0)
    res = {}
    runs = {}
    for k in (0.0, 100.0):
        ctrls, q0s = [], []
        for q0 in Q0_FIG32:
            x0 = PlanarPosition()(r, jnp.asarray(q0))
            field = rectilinear_field(x0, xbar, 100.0)
            ctrls.append(TransposeJacobian(r, pot, 0.7, gyroscopic=TaskGyroscopic(r, field, k)))
            q0s.append(q0)
        run = simulate_batch(Plant(r), stack(ctrls), None, jnp.asarray(q0s), t1=15.0, **SIM)
        runs[k] = run
        starts = np.asarray(run.ee)[:, 0, :2]
        dev = [max_path_deviation(run.ee[i], Segment(starts[i], xbar)) for i in range(len(q0s))]
        res["fig3_2" if k == 0 else "fig3_8"] = dict(
            starts_m=[_f(s) for s in starts],
            max_path_deviation_m=_f(dev),
            final_distance_m=_f(final_distance(run.ee, xbar)),
            reach_time_s=_f(reach_time(run.t, run.ee, xbar, REACH_TOL)),
            max_abs_torque=_f(max_abs_torque(run.u)),
        )
    field = rectilinear_field(np.asarray(runs[0.0].ee)[0, 0, :2], xbar, 100.0)
    for k, name in ((0.0, "fig3_2"), (100.0, "fig3_8")):
        save_paths_over_field(
            out / f"{name}.png",
            field,
            list(runs[k].ee),
            labels=[f"start {i + 1}" for i in range(len(Q0_FIG32))],
            target=xbar,
            title=f"{name}: k = {k:g}",
        )
    return res


#: Figure 3.9 circle centre (not in the thesis): of the two circles of radius 0.18 m through
#: x0 and xbar, the one whose counter-clockwise (beta > 0) arc from x0 to xbar is the shorter.
def circle_centre(x0, xbar, r):
    x0, xbar = np.asarray(x0), np.asarray(xbar)
    mid, d = (x0 + xbar) / 2, xbar - x0
    h = np.sqrt(r**2 - (d @ d) / 4)
    n = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    cands = [mid + h * n, mid - h * n]

    def ccw_sweep(c):
        a0 = np.arctan2(*(x0 - c)[::-1])
        a1 = np.arctan2(*(xbar - c)[::-1])
        return (a1 - a0) % (2 * np.pi)

    return min(cands, key=ccw_sweep), [float(ccw_sweep(c)) for c in cands]


def fig39(out: Path) -> dict:
    r = get_robot("planar3")
    q0 = jnp.array([-np.pi / 2, np.pi / 4, np.pi / 4])
    x0 = np.asarray(PlanarPosition()(r, q0))
    xbar = np.array([0.38, -0.14])
    centre, sweeps = circle_centre(x0, xbar, 0.18)
    field = circle_field(centre, 0.18, 100.0, 5.0)
    pot = QuadraticPotential(xbar, 5.0)
    ks = (0.0, 100.0)
    ctrls = [TransposeJacobian(r, pot, 0.7, gyroscopic=TaskGyroscopic(r, field, k)) for k in ks]
    run = simulate_batch(Plant(r), stack(ctrls), None, q0, t1=10.0, **SIM)
    circ = Circle(centre, 0.18)
    ce = np.asarray(max_path_deviation(run.ee, circ))
    save_paths_over_field(
        out / "fig3_9.png",
        field,
        list(run.ee),
        labels=["transpose Jacobian", "gyroscopic k = 100"],
        target=xbar,
        title="Figure 3.9",
    )
    return dict(
        x0_m=_f(x0),
        centre_m=_f(centre),
        ccw_sweeps_deg=[float(np.degrees(s)) for s in sweeps],
        k=list(ks),
        max_contour_error_m=_f(ce),
        max_contour_error_pct_radius=_f(100 * ce / 0.18),
        final_distance_m=_f(final_distance(run.ee, xbar)),
        reach_time_s=_f(reach_time(run.t, run.ee, xbar, REACH_TOL)),
        max_abs_torque=_f(max_abs_torque(run.u)),
        max_work_check=float(np.max(np.abs(np.asarray(run.work_checks)))),
    )


def fig42(out: Path) -> dict:
    r = get_robot("planar3")
    q0 = jnp.array([-np.pi / 3, 2 * np.pi / 3, -np.pi / 3])
    task = PlanarPose()
    h0 = np.asarray(task(r, q0))
    res = {"h0": _f(h0)}
    for label, target in (("printed", (0.0475, 0.3, 0.0)), ("x1=0.475", (0.475, 0.3, 0.0))):
        hbar = np.asarray(target)
        field = rectilinear_field(h0, hbar, 100.0)
        pot = QuadraticPotential(hbar, 8.0)
        ks = (0.0, 200.0)
        ctrls = [
            TransposeJacobian(
                r,
                pot,
                [1.0, 0.6, 0.6],
                task=task,
                gyroscopic=TaskGyroscopic(r, field, k, task=task),
            )
            for k in ks
        ]
        run = simulate_batch(Plant(r), stack(ctrls), None, q0, t1=30.0, **SIM)
        seg = Segment(h0[:2], hbar[:2])
        res[label] = dict(
            target=_f(hbar),
            k=list(ks),
            max_path_deviation_m=_f(max_path_deviation(run.ee, seg)),
            max_orientation_error_deg=_f(max_orientation_error_deg(run.ee_rotation, hbar[2])),
            final_distance_m=_f(final_distance(run.ee, hbar[:2])),
            reach_time_s=_f(reach_time(run.t, run.ee, hbar[:2], REACH_TOL)),
            max_abs_torque=_f(max_abs_torque(run.u)),
            max_work_check=float(np.max(np.abs(np.asarray(run.work_checks)))),
        )
        save_paths_over_field(
            out / f"fig4_2_{label.replace('=', '')}.png",
            field,
            list(run.ee),
            labels=["transpose Jacobian", "gyroscopic k = 200"],
            target=hbar,
            title=f"Figure 4.2 (target {label})",
        )
    return res


#: Appendix A set-up (not in the thesis): qbar_dot = (0.2, 0.2) rad/s, initial velocity
#: 1 rad/s on joint 1, arm stretched out.  ``QBAR_UNIT`` shows the 1/|qbar_dot| scaling.
QBAR_A = (0.2, 0.2)
QBAR_UNIT = (1 / np.sqrt(2), 1 / np.sqrt(2))
QD0_A = (1.0, 0.0)
TABLE_A1 = ((-20.02, 13.65), (-9.14, 7.66), (-4.38, 4.02), (-2.14, 2.05), (-0.42, 0.42))


def table_a1(out: Path) -> dict:
    r = get_robot("planar2")
    arm = r.replace(joint_limits=jnp.array([[-1e3, 1e3]] * 2))  # free rotation, 30 s
    kgs = (0.5, 1.0, 2.0, 4.0, 20.0)
    res: dict = {"kg": list(kgs), "thesis": [list(b) for b in TABLE_A1]}
    for label, qbar in (("qbar=(0.2,0.2)", QBAR_A), ("qbar=unit", QBAR_UNIT)):
        ctrls = stack([JointGyroscopicControl(arm, qbar, kg) for kg in kgs])
        run = simulate_batch(
            Plant(arm), ctrls, None, jnp.zeros(2), jnp.asarray(QD0_A), t1=30.0, **SIM
        )
        theta = direction_error_deg(run.qd, np.asarray(qbar))
        lo, hi = oscillation_band_deg(run.t, theta, after=20.0)
        E = np.asarray(run.energy)
        half = (np.asarray(hi) - np.asarray(lo)) / 2
        res[label] = dict(
            qbar_dot=list(qbar),
            theta_min_deg=_f(lo),
            theta_max_deg=_f(hi),
            kg_qbar_half_width_deg=_f(np.asarray(kgs) * np.linalg.norm(qbar) * half),
            energy_rel_drift=_f(np.ptp(E, axis=1) / E[:, 0]),
            max_work_check=float(np.max(np.abs(np.asarray(run.work_checks)))),
        )
    return res


def fig39_gain(out: Path) -> dict:
    """How Figure 3.9's contour error depends on the (unstated) gyroscopic gain."""
    r = get_robot("planar3")
    q0 = jnp.array([-np.pi / 2, np.pi / 4, np.pi / 4])
    x0 = np.asarray(PlanarPosition()(r, q0))
    xbar = np.array([0.38, -0.14])
    centre, _ = circle_centre(x0, xbar, 0.18)
    field = circle_field(centre, 0.18, 100.0, 5.0)
    pot = QuadraticPotential(xbar, 5.0)
    ks = (50.0, 100.0, 200.0, 300.0, 400.0, 1000.0)
    ctrls = [TransposeJacobian(r, pot, 0.7, gyroscopic=TaskGyroscopic(r, field, k)) for k in ks]
    run = simulate_batch(Plant(r), stack(ctrls), None, q0, t1=10.0, **SIM)
    ce = np.asarray(max_path_deviation(run.ee, Circle(centre, 0.18)))
    return dict(k=list(ks), max_contour_error_m=_f(ce), max_abs_torque=_f(max_abs_torque(run.u)))


PARTS = {
    "fig37": fig37,
    "fig32": fig32_38,
    "fig39": fig39,
    "fig39k": fig39_gain,
    "fig42": fig42,
    "tableA1": table_a1,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/gyro")
    ap.add_argument("--only", default=",".join(PARTS))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "numbers.json"
    numbers = json.loads(path.read_text()) if path.exists() else {}
    for name in args.only.split(","):
        t0 = time.perf_counter()
        numbers[name] = PARTS[name](out)
        print(f"{name} ({time.perf_counter() - t0:.0f} s):")
        print(json.dumps(numbers[name], indent=1))
        path.write_text(json.dumps(numbers, indent=2) + "\n")


if __name__ == "__main__":
    main()
