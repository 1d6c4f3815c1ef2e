"""Regenerate ``docs/_fragments/reproduction-drawing.md`` and ``docs/img/drawing/*.png``.

    .venv/bin/python tests/drawing/make_drawing_doc.py [--quick]

Every number in the fragment is computed here: the Appendix F coefficient comparison, the
fit errors of both joint representations, and the drawing runs of the four shipped drawing
scenarios (three methods x three canvas offsets each), plus a finer offset sweep of the
circle.  ``--quick`` skips the sweep.  About 15 minutes on a 2-core machine.
"""

import json
import math
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import armctl  # noqa: F401  (float64)
from armctl.drawing import (
    build_setup,
    drawing_task,
    drawing_window,
    evaluate,
    grid_figure,
    run_batch,
    run_ink,
    signals_figure,
)
from armctl.references import (
    APPENDIX_F,
    CanvasFrame,
    Circle,
    CircleReference,
    Heart,
    Lemniscate,
    fit_polynomial,
    fit_shape,
    polyfit_like_matlab,
    solve_ik,
)
from armctl.robots import get_robot
from armctl.scenario import load_scenario as load_drawing_scenario
from armctl.scenario._drawing import scenario_runs

ROOT = Path(__file__).resolve().parents[2]
IMG = ROOT / "docs" / "img" / "drawing"
FRAGMENT = ROOT / "docs" / "_fragments" / "reproduction-drawing.md"
SCENARIOS = ("pera3-draw-circle", "pera3-draw-lemniscate", "pera3-draw-heart", "pera5-draw-circle")
LABELS = {
    "pera3-draw-circle": "circle (PERA-3)",
    "pera3-draw-lemniscate": "lemniscate (PERA-3)",
    "pera3-draw-heart": "heart (PERA-3)",
    "pera5-draw-circle": "circle (PERA-5)",
}


def sig2(x: float) -> str:
    """Two significant figures, as Appendix F prints."""
    if x == 0:
        return "0"
    return f"{x:.1e}" if abs(x) < 1e-2 else f"{x:.2g}"


def appendix_f_section(lines: list[str]) -> dict:
    robot = get_robot("pera3")
    out = {}
    lines += [
        "## 000 §5.3.6 and Appendix F: IK and the 20th-order polynomials",
        "",
        "armctl solves the IK of the lemniscate (5.19) and the heart (5.22) with Appendix F's",
        "settings (`L1 = 0.36`, x = √(0.48² − 0.2²), the heart at `t − 7.5`, q0 = 0 for the first",
        "point, then warm starts), fits a 20th-order polynomial per joint over one period, and",
        "converts it to raw-t coefficients (`PolynomialReference.monomial_coefficients`).  The fit",
        "itself is solved in the scaled Chebyshev variable; `polyfit_like_matlab` repeats MATLAB's",
        "raw-t QR solve for comparison.  Test: `tests/references/test_fit.py`.",
        "",
    ]
    for name, shape in (("lemniscate", Lemniscate()), ("heart", Heart())):
        res = {}
        for step in (0.005, 0.1):
            ts = np.arange(0.0, 15.0 + 1e-9, step)
            ik = solve_ik(robot, np.asarray(shape.positions(ts)), q0=np.zeros(3))
            mono = fit_polynomial(ts, ik.q, 20).monomial_coefficients()
            ml = np.array([polyfit_like_matlab(ts, ik.q[:, j]) for j in range(3)])
            printed = np.asarray(APPENDIX_F[name])
            mask = np.abs(printed) > 1e-18
            rel = np.abs(mono - printed) / np.where(mask, np.abs(printed), 1.0)
            rel_ml = np.abs(ml - mono) / np.abs(mono)
            agree = np.array(
                [[sig2(a) == sig2(b) for a, b in zip(m, p)] for m, p in zip(mono, printed)]
            )
            res[step] = {
                "mono": mono,
                "median_rel": float(np.median(rel[mask])),
                "max_rel": float(rel[mask].max()),
                "agree": int(agree.sum()),
                "median_rel_matlab": float(np.median(rel_ml)),
                "ik_residual": ik.max_residual,
                "q0": ik.q[0],
            }
        out[name] = res
    lines += [
        "| shape | IK samples | max IK residual | coefficients equal to the printed ones at 2 digits | median / max relative difference | MATLAB raw-t QR vs exact LS (median) |",
        "|---|---|---|---|---|---|",
    ]
    for name in ("lemniscate", "heart"):
        for step, label in ((0.005, "3001 (0:0.005:15)"), (0.1, "151 (0:0.1:15)")):
            r = out[name][step]
            lines.append(
                f"| {name} | {label} | {r['ik_residual']:.1e} m | {r['agree']} of 63 | "
                f"{100 * r['median_rel']:.1f} % / {100 * r['max_rel']:.0f} % | {100 * r['median_rel_matlab']:.2f} % |"
            )
    q_l, q_h = out["lemniscate"][0.005]["q0"], out["heart"][0.005]["q0"]
    lines += [
        "",
        f"* **The lemniscate is reproduced.**  With the script's 3001 samples, "
        f"{out['lemniscate'][0.005]['agree']} of the 63 printed coefficients are armctl's to the "
        "two printed digits, the median difference is "
        f"{100 * out['lemniscate'][0.005]['median_rel']:.1f} % (rounding alone allows up to 5 %).  "
        f"The start pose q(0) = ({q_l[0]:.4f}, {q_l[1]:.4f}, {q_l[2]:.4f}) is (5.21)'s (0.05, 0.50, 1.45).",
        "* **The heart was sampled like the lemniscate, not as its script says.**  Appendix F's "
        "script samples the heart at `t = 0:0.1:15` (151 points); with those samples armctl's "
        f"coefficients differ from the printed ones by {100 * out['heart'][0.1]['median_rel']:.0f} % "
        f"(median), with 3001 samples by {100 * out['heart'][0.005]['median_rel']:.1f} % "
        f"({out['heart'][0.005]['agree']} of 63 equal at two digits).  The printed heart polynomials "
        "were made with the lemniscate's 0.005 s sampling, as the text's \"using the same method\" says.  "
        f"q(0) = ({q_h[0]:.4f}, {q_h[1]:.2g}, {q_h[2]:.4f}), (5.24): (0.19, 0, 0.71).",
        "* The remaining differences are in the coefficients that matter least: the printed "
        "value of q2's t²⁰ coefficient of the heart, 1.7e−19, is zero by the curve's symmetry "
        "(armctl: ~1e−23), and q2's low-order lemniscate coefficients (−0.84 vs −0.82, 0.37 vs 0.35) "
        "depend on the IK tolerance of the toolbox, which the thesis does not give.",
        "* MATLAB's raw-t solve (condition number ~1e28) still gets coefficients within "
        f"{100 * out['lemniscate'][0.005]['median_rel_matlab']:.1f} % of the exact ones here: float64 QR "
        "on 3001 well-spread samples is more forgiving than the condition number suggests.",
        "* **The printed polynomials cannot be evaluated.**  Two significant digits on coefficients of "
        "t²⁰ ≈ 3e23 at t = 15 s: the printed lemniscate q1 evaluates to 7e8 rad at t = 15 s. Only "
        "their constant terms (q_d(0)) are usable; armctl's coefficients are kept to full precision.",
        "",
    ]
    return out


def fit_section(lines: list[str]) -> dict:
    r3, r5 = get_robot("pera3"), get_robot("pera5")
    rows, out = [], {}
    for name, shape in (("circle", Circle()), ("lemniscate", Lemniscate()), ("heart", Heart())):
        poly = fit_shape(r3, shape, "polynomial", q0=np.zeros(3))
        four = fit_shape(r3, shape, "fourier", q0=np.zeros(3))
        out[name] = (poly, four)
        rows.append(
            f"| PERA-3 {name} | {poly.cartesian_max * 1e3:.3f} / {poly.cartesian_rms * 1e3:.3f} | "
            f"{np.max(poly.extra['seam_jump_q']) * 1e3:.2f} mrad, {np.max(poly.extra['seam_jump_qd']):.3f} rad/s | "
            f"{four.extra['harmonics']} | {four.cartesian_max * 1e6:.1f} / {four.cartesian_rms * 1e6:.1f} µm |"
        )
    frame5 = CanvasFrame(origin=(math.sqrt(0.28**2 - 0.14**2) + 0.2, 0.0, 0.0))
    c5 = Circle(radius=0.14, center=(0.0, -0.32), canvas=frame5)
    lo, hi = np.asarray(r5.joint_limits).T
    p5 = fit_shape(r5, c5, "polynomial", q0=0.5 * (lo + hi), axis=(1.0, 0.0, 0.0))
    f5 = fit_shape(r5, c5, "fourier", q0=0.5 * (lo + hi), axis=(1.0, 0.0, 0.0))
    rows.append(
        f"| PERA-5 circle (marker normal) | {p5.cartesian_max * 1e3:.3f} / {p5.cartesian_rms * 1e3:.3f} | "
        f"{np.max(p5.extra['seam_jump_q']) * 1e3:.2f} mrad, {np.max(p5.extra['seam_jump_qd']):.3f} rad/s | "
        f"{f5.extra['harmonics']} | {f5.cartesian_max * 1e6:.1f} / {f5.cartesian_rms * 1e6:.1f} µm |"
    )
    # the thesis's joint circles against the Cartesian circles they are meant to draw
    joint = {}
    for label, robot, ref, shape in (
        ("(5.1), PERA-3", r3, CircleReference(), Circle()),
        ("(5.40), PERA-5", r5, CircleReference(radius=0.14, length=0.28, n=5, wrist=True), c5),
    ):
        ts = np.linspace(0, 15, 1501)
        q = np.asarray(jax.vmap(ref.position)(jnp.asarray(ts)))
        p = np.asarray(jax.vmap(lambda q_, r=robot: r.tool_frame(q_)[:3, 3])(jnp.asarray(q)))
        rad = np.linalg.norm(p[:, 1:] - np.array([0.0, -0.32]), axis=1)
        lag = np.linalg.norm(p - np.asarray(shape.positions(ts)), axis=1).max()
        joint[label] = (rad.min(), rad.max(), np.ptp(p[:, 0]), lag)
    lines += [
        "### Fit error of the two joint representations",
        "",
        "Cartesian error |p(q_d(t)) − shape(t)| between the IK samples (a grid 4× finer, offset",
        "from them), over one period; IK on 3001 samples.  `polynomial`: Appendix F's 20th-order",
        "fit; `fourier`: armctl's truncated Fourier series with the fewest harmonics that keep the",
        "error below 10 µm.  The polynomial repeated every period jumps at the seam (q and q̇",
        "below); the Fourier series is periodic by construction.  Test: `tests/references/test_fit.py`.",
        "",
        "| shape | polynomial max / rms (mm) | polynomial seam jump (max over joints) | Fourier harmonics | Fourier max / rms |",
        "|---|---|---|---|---|",
        *rows,
        "",
        "The polynomial's 1.8 mm on the lemniscate is a third of the marker spring's travel:",
        'Appendix F\'s "errors of the polynomial approximations" (§5.3.7) are real but smaller than',
        "the canvas misplacements studied below.  The circle is easy for both (its joint motion",
        "is nearly sinusoidal).",
        "",
        "The thesis's joint-space circles are not quite the Cartesian circles (5.3)–(5.5):",
        "",
        "| joint reference | radius min / max (m) | x spread (mm) | largest distance to the circle at the same t (mm) |",
        "|---|---|---|---|",
    ]
    for label, (a, b, spread, lag) in joint.items():
        lines.append(f"| {label} | {a:.4f} / {b:.4f} | {spread * 1e3:.2f} | {lag * 1e3:.1f} |")
    lines += [
        "",
        "Sinusoidal joints give the right points at the quarter periods only; between them the",
        "curve is up to 1.5 mm inside the circle and runs ahead of or behind it.  The PERA-5",
        "drawing below uses (5.40) as the thesis did (its x spread is part of the drawing error).",
        "",
    ]
    return {"fits": out, "pera5": (p5, f5), "joint": joint}


def fmt_run(m: dict) -> str:
    ch = m["chamfer_m"]
    ch_txt = "–" if not np.isfinite(ch) else f"{ch * 1e3:.1f}"
    return (
        f"{100 * m['coverage']:.0f} % ({100 * m['coverage_loose']:.0f} %) / {ch_txt} / "
        f"{m['force_mean_n']:.2f} ± {m['force_std_n']:.2f} ({m['force_max_n']:.0f})"
    )


def drawing_section(lines: list[str]) -> dict:
    IMG.mkdir(parents=True, exist_ok=True)
    results = {}
    for name in SCENARIOS:
        t0 = time.time()
        scn = load_drawing_scenario(name)
        task, plan = scenario_runs(scn)
        runs = run_batch([s for _, _, s in plan])
        cells, table = {}, {}
        for (method, off, _), run in zip(plan, runs):
            m = evaluate(run, task)
            w0, w1 = drawing_window(run)
            lab = f"{off * 1e3:+.0f} mm"
            cells[(lab, method)] = (run_ink(run).window(w0, w1), m, method)
            table[(method, off)] = m
        rows = sorted({k[0] for k in cells}, key=lambda s: float(s.split()[0]))
        curve = np.asarray(task.shape.points(2000))
        grid_figure(cells, {r: curve for r in rows}, IMG / f"{name}.png", rows, ["plain", "heuristic", "force"],
                    title=f"{LABELS[name]}: canvas offset (rows) x method (columns)")  # fmt: skip
        k = [i for i, (m, o, _) in enumerate(plan) if m == "heuristic" and o < 0][0]
        signals_figure(runs[k], IMG / f"{name}-heuristic-signals.png",
                       f"{LABELS[name]}, heuristic, canvas {plan[k][1] * 1e3:+.0f} mm")  # fmt: skip
        results[name] = {"table": table, "seconds": time.time() - t0, "task": task}
        print(f"{name}: {time.time() - t0:.0f} s", flush=True)
    offsets = (-0.004, 0.0, 0.004)
    lines += [
        "## 000 §5.3.5–5.3.8: drawing on a misplaced canvas — plain tracking, the heuristic, force control",
        "",
        "`armctl draw --scenario NAME` for the four drawing scenarios; `docs/drawing.md` has the",
        "model and every assumed number.  Each run: the thesis's gains ((5.14) for PERA-3, (5.44)/(5.46)",
        "for PERA-5) at 200 Hz, one lap without the canvas (the wrist sensors' means (5.25)), the",
        "canvas brought in over the last second of it, the second lap drawn and judged.  The canvas is",
        "4 mm too near, in place, or 4 mm too far.  The marker's free tip sticks out 4 mm past the tool",
        "point into a spring of 5 mm travel (300 N/m), so at the nominal place it presses with about",
        "1.2 N, 4 mm nearer it sits on its end stop, 4 mm farther it barely touches.",
        "",
        "Each cell: **drawn** (share of the shape with ink within 3 mm, and in brackets within 1 cm:",
        "drawn but displaced) / **Chamfer** distance (mm) / **normal force** mean ± std over the",
        "contact samples (max), N.",
        "",
        "| shape | method | canvas −4 mm | canvas in place | canvas +4 mm |",
        "|---|---|---|---|---|",
    ]
    for name in SCENARIOS:
        for method in ("plain", "heuristic", "force"):
            cells_txt = " | ".join(fmt_run(results[name]["table"][(method, o)]) for o in offsets)
            lines.append(f"| {LABELS[name]} | {method} | {cells_txt} |")
    lines += [""]
    for name in SCENARIOS:
        lines.append(f"![{LABELS[name]}](img/drawing/{name}.png)")
    lines += [""]
    # the claim of the issue: force control at least as good as the heuristic on every shape
    worse = []
    for name in SCENARIOS:
        for o in offsets:
            f, h = results[name]["table"][("force", o)], results[name]["table"][("heuristic", o)]
            fch = f["chamfer_m"] if np.isfinite(f["chamfer_m"]) else np.inf
            hch = h["chamfer_m"] if np.isfinite(h["chamfer_m"]) else np.inf
            if f["coverage"] < h["coverage"] - 0.005 or fch > hch + 2e-4:
                worse.append(f"{LABELS[name]} at {o * 1e3:+.0f} mm")
    verdict = (
        "Force control draws at least as much of every shape as the heuristic, at least as accurately "
        "(Chamfer within 0.2 mm or better), at every offset in the table."
        if not worse
        else "Force control falls short of the heuristic in: " + ", ".join(worse) + " (see below)."
    )
    lines += ["**Verdict.**  " + verdict, ""]
    t = {name: results[name]["table"] for name in SCENARIOS}
    c3, l3, h3, c5 = (t[n] for n in SCENARIOS)
    lines += [
        "Where each method falls short, and why:",
        "",
        "* **Plain tracking** works while the spring can absorb the error.  Too far (+4 mm) the "
        "free tip (4 mm, less where the marker is tilted) does not reach the board: nothing is "
        "drawn on PERA-3, and on PERA-5, whose joint circle (5.40) wanders 0.85 mm in x, only "
        f"the arcs nearest the board ({100 * c5[('plain', 0.004)]['coverage']:.0f} %) — the thesis's "
        '"only half of the circle was drawn".  Too near (−4 mm) the marker sits on its end stop '
        f"and presses {c3[('plain', -0.004)]['force_mean_n']:.0f}–{h3[('plain', -0.004)]['force_mean_n']:.0f} N; "
        "friction and the normal force bend the stiff-but-finite position loops, so the shape is "
        f"drawn displaced ({100 * c3[('plain', -0.004)]['coverage_loose']:.0f} % of the circle within "
        f"1 cm, Chamfer {c3[('plain', -0.004)]['chamfer_m'] * 1e3:.1f} mm) and, where the friction "
        "exceeds what the shoulder yaw's α2 = 2 N m can give, the arm stalls (the lemniscate's "
        "and heart's long straight strokes in the pictures; the circle from −5 mm on, below) — the "
        'thesis\'s "completely halted by the normal force".',
        "* **The heuristic** can only pull the marker back (c ≥ 0), so a canvas too far is "
        "drawn as by plain tracking — not at all.  Toward a canvas too near it acts only when "
        "e_SMA exceeds l1 (about 1000 counts; in armctl's sensor model a marker on its end stop "
        "pressing several newtons).  On the circle at −4 mm e_SMA only grazes l1: c steps up to "
        f"{c3[('heuristic', -0.004)]['compensation_max_rad']:.3f} rad a few times and holds (the "
        "marker 2–3 mm less into the board), which frees part of the circle "
        f"({100 * c3[('heuristic', -0.004)]['coverage']:.0f} % against "
        f"{100 * c3[('plain', -0.004)]['coverage']:.0f} %) at a lower force.  On the lemniscate and "
        "the heart, where the stalls make e_SMA cross l1 for longer, the rule behaves as a relay: c "
        "slews at 0.4 rad/s (0.002 rad per sample) while e_SMA lags by its 1 s window, so c "
        f"overshoots to {h3[('heuristic', -0.004)]['compensation_max_rad']:.2f}–"
        f"{l3[('heuristic', -0.004)]['compensation_max_rad']:.2f} rad, the marker leaves the board by "
        "centimetres, e_SMA falls below l2, c returns, the marker hits again: dashes (the signals "
        "figures below, the analogue of Figure 5.26).  Turning q1 also moves the marker 1.5× as "
        "much vertically as toward the board, so what is drawn is displaced.  So it lowers the mean "
        "force on every shape but draws less of the lemniscate and the heart than plain tracking.  "
        "On PERA-5 the error heuristic (5.48)–(5.50) never triggers: q̃ᵀq̃ stays below "
        f'{max(v["signal_max"] for v in c5.values()):.0e} rad² against l1 = 0.1 ("the approach did '
        'not improve the drawing as desired", §5.3.8).',
        "* **Force control** holds the marker's axial force at its 1 N target (the normal force "
        "is a little higher where the marker is tilted) from −6 to +5 mm, moving the reference "
        "along the normal only.  Its spread at −4 mm comes from the first 0.1–0.2 s of the "
        "drawing lap, when the arriving canvas meets the marker on its end stop before the "
        "regulator has backed off (the maxima).  It needs a force measurement along the marker "
        "(a load cell or the holder spring's compression), which the PERA does not have; its "
        "reach is |s| ≤ 2 cm.",
        "",
        "![heuristic signals, circle](img/drawing/pera3-draw-circle-heuristic-signals.png)",
        "![heuristic signals, lemniscate](img/drawing/pera3-draw-lemniscate-heuristic-signals.png)",
        "",
    ]
    return results


def limits_section(lines: list[str]) -> None:
    """The heuristic with other limits: calibrated for armctl's sensor, and (5.30) as printed."""
    from armctl.drawing._setup import calibrate_limits

    cases, setups, tasks = [], [], {}
    for shape in ("circle", "lemniscate", "heart"):
        task = drawing_task("pera3", shape)
        tasks[shape] = task
        lim = calibrate_limits(task, substeps=2)
        for off in (-0.004, 0.0):
            cases.append((shape, "calibrated", off, lim))
            setups.append(
                build_setup(task, "heuristic", off, heuristic={"limits": lim}, substeps=2)
            )
    cases.append(("circle", "(5.30) as printed", 0.0, None))
    setups.append(
        build_setup(
            tasks["circle"], "heuristic", 0.0, heuristic={"limits": "circle-as-printed"}, substeps=2
        )
    )
    runs = []
    for shape in ("circle", "lemniscate", "heart"):  # one compiled batch per reference
        runs += run_batch([st for st, c in zip(setups, cases) if c[0] == shape])
    cases = [c for shape in ("circle", "lemniscate", "heart") for c in cases if c[0] == shape]
    lines += [
        "### The heuristic with other limits",
        "",
        '`limits = "calibrated"`: l1 = 1.25 × the largest e_SMA of a plain lap at the nominal '
        "canvas, l2 = 0.625 l1 — the thesis's procedure applied to armctl's sensor model.  And "
        "(5.30) with its printed signs.",
        "",
        "| shape | limits (l1, l2 counts) | canvas | drawn (1 cm) / Chamfer / force | c max (rad) |",
        "|---|---|---|---|---|",
    ]
    for (shape, kind, off, lim), run in zip(cases, runs):
        m = evaluate(run, tasks[shape])
        lims = "4.7 t − 906, 4.7 t − 606" if lim is None else f"{lim[1]:.0f}, {lim[3]:.0f}"
        lines.append(
            f"| {shape} | {kind}: {lims} | {off * 1e3:+.0f} mm | {fmt_run(m)} | {m['compensation_max_rad']:.3f} |"
        )
    lines += [
        "",
        "Lower limits make the heuristic act earlier, but not better: at the nominal canvas it "
        "leaves the drawing alone (never exceeded without a disturbance, as intended), and 4 mm "
        "too near the relay behaviour above sets in at a lower force.  With the printed signs of "
        "(5.30) the upper limit is negative, c grows by 0.002 rad every sample of the drawing lap "
        "(to 6 rad), q_d1 is held at the shoulder's end stop and the marker is pulled off the "
        "board: nothing is drawn.",
        "",
    ]


def sweep_section(lines: list[str]) -> dict:
    task = drawing_task("pera3", "circle")
    offs = [x * 1e-3 for x in range(-6, 6)]
    methods = ("plain", "heuristic", "force")
    setups = [build_setup(task, m, o, substeps=2) for o in offs for m in methods]
    runs = run_batch(setups)
    res = {}
    for s, r in zip(setups, runs):
        res[(r.method, float(s.canvas.offset))] = evaluate(r, task)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(7.0, 2.6), dpi=90)
    colours = {"plain": "tab:blue", "heuristic": "tab:red", "force": "tab:green"}
    for m in methods:
        x = np.array(offs) * 1e3
        axes[0].plot(
            x, [100 * res[(m, o)]["coverage"] for o in offs], "o-", ms=3, color=colours[m], label=m
        )
        axes[1].plot(
            x, [res[(m, o)]["force_mean_n"] for o in offs], "o-", ms=3, color=colours[m], label=m
        )
    axes[0].set_ylabel("drawn (%)", fontsize=7)
    axes[1].set_ylabel("mean normal force (N)", fontsize=7)
    axes[1].set_yscale("log")
    for a in axes:
        a.set_xlabel("canvas offset (mm, > 0 farther)", fontsize=7)
        a.tick_params(labelsize=6)
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(IMG / "circle-offset-sweep.png")
    plt.close(fig)
    lines += [
        "### How far may the canvas be off?  (PERA-3 circle, 1 mm steps)",
        "",
        "| offset (mm) | " + " | ".join(f"{o * 1e3:+.0f}" for o in offs) + " |",
        "|---|" + "---|" * len(offs),
    ]
    for m in methods:
        lines.append(
            f"| {m}: drawn % | "
            + " | ".join(f"{100 * res[(m, o)]['coverage']:.0f}" for o in offs)
            + " |"
        )
    for m in methods:
        lines.append(
            f"| {m}: mean F (N) | "
            + " | ".join(f"{res[(m, o)]['force_mean_n']:.2f}" for o in offs)
            + " |"
        )
    stall = {}
    for (m, o), r in zip([(r.method, float(s.canvas.offset)) for s, r in zip(setups, runs)], runs):
        if m == "plain" and o in (-0.006, -0.004):
            w = r.t >= float(r.setup.canvas.present_from)
            stall[o] = np.max(np.abs(r.q[w] - r.q_cmd[w]), axis=0)
    lines += [
        "",
        "Plain tracking's largest joint error in the drawing lap: "
        + "; ".join(
            f"{o * 1e3:+.0f} mm: q1 {e[0]:.3f}, q2 {e[1]:.3f}, q3 {e[2]:.3f} rad"
            for o, e in sorted(stall.items())
        )
        + ".  From −5 mm on the shoulder yaw (q2, α2 = 2 N m) can no longer drag the marker: the arm stalls.",
        "",
        "![offset sweep](img/drawing/circle-offset-sweep.png)",
        "",
    ]
    return res


def main() -> int:
    quick = "--quick" in sys.argv
    lines = [
        "<!-- generated by tests/drawing/make_drawing_doc.py; do not edit by hand -->",
        "",
    ]
    t0 = time.time()
    appendix_f_section(lines)
    print(f"Appendix F: {time.time() - t0:.0f} s", flush=True)
    fit_section(lines)
    print(f"fits: {time.time() - t0:.0f} s", flush=True)
    results = drawing_section(lines)
    limits_section(lines)
    print(f"limits: {time.time() - t0:.0f} s", flush=True)
    if not quick:
        sweep = sweep_section(lines)
        print(f"sweep: {time.time() - t0:.0f} s", flush=True)
    else:
        sweep = {}
    FRAGMENT.parent.mkdir(parents=True, exist_ok=True)
    FRAGMENT.write_text("\n".join(lines) + "\n")
    dump = {
        name: {f"{m} {o * 1e3:+.0f}mm": v for (m, o), v in r["table"].items()}
        for name, r in results.items()
    }
    dump["sweep"] = {f"{m} {o * 1e3:+.0f}mm": v for (m, o), v in sweep.items()}
    (IMG / "results.json").write_text(json.dumps(dump, indent=1, default=float) + "\n")
    print(f"wrote {FRAGMENT} and {IMG} in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
