"""The studio's panels as data: each plot's arrays, series and axes (uPlot's options), the
metrics table and the claims table, from a run's answer (:mod:`armctl.studio._runs`).

Nothing here touches the browser; :mod:`armctl.studio._session` sends what these build.
Every plot gets an explicit y range from its finite values, so that a diverged run's
huge last samples, or the gaps (NaN) of the saturation markers, cannot spoil the scale.
"""

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: joint colours (matplotlib's tab10), and the pinned run's grey
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip
PINNED = "#9a9a9a"


@dataclass(frozen=True)
class Plot:
    """One uPlot chart: ``data`` (x first), ``series`` (one per array), y ``range``."""

    key: str
    title: str
    ylabel: str
    data: tuple[np.ndarray, ...]
    series: tuple[dict[str, Any], ...]
    yrange: tuple[float, float]

    def options(self) -> dict[str, Any]:
        """The keyword arguments of ``gui.add_uplot`` for this chart."""
        return {
            "data": self.data,
            "series": self.series,
            "title": self.title,
            "scales": {"x": {"time": False}, "y": {"auto": False, "range": list(self.yrange)}},
            "axes": ({"label": "t [s]"}, {"label": self.ylabel}),
            "legend": {"show": True},
            "aspect": 1.7,
        }


def _color(i: int) -> str:
    return COLORS[i % len(COLORS)]


def _yrange(arrays, pad: float = 0.06) -> tuple[float, float]:
    vals = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays] or [np.zeros(1)])
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        return (-1.0, 1.0)
    # a diverging run's last samples: the scale follows the bulk (99.5 % of the samples)
    lo, hi = np.quantile(vals, [0.0025, 0.9975]) if vals.size > 400 else (vals.min(), vals.max())
    lo, hi = float(lo), float(hi)
    if hi - lo < 1e-12:
        lo, hi = lo - 0.5 * (abs(lo) or 1.0), hi + 0.5 * (abs(hi) or 1.0)
    span = hi - lo
    return (lo - pad * span, hi + pad * span)


#: a chart keeps its y range while a new run's range lies inside it and spans at least
#: this share of it.  A new range rebuilds the chart in the browser (viser's uPlot
#: component makes a new chart for new scales; the data alone is drawn into the old one),
#: and an axis that jumps at each step of a drag makes the runs hard to compare; curves
#: that fill a third of the chart's height are still read to about a percent of the range.
KEEP_RANGE_SHARE = 1.0 / 3.0


def range_holds(shown: tuple[float, float], wanted: tuple[float, float]) -> bool:
    """Whether a chart showing the y range ``shown`` keeps it for data whose own range is
    ``wanted`` (:data:`KEEP_RANGE_SHARE`)."""
    (a, b), (lo, hi) = shown, wanted
    return a <= lo and hi <= b and (hi - lo) >= KEEP_RANGE_SHARE * (b - a)


def next_range(shown: tuple[float, float] | None, wanted: tuple[float, float]):
    """The y range a chart showing ``shown`` takes for data whose own range is ``wanted``:
    ``shown`` while it holds (:func:`range_holds`); else the hull of both while ``wanted``
    fills :data:`KEEP_RANGE_SHARE` of it, so that going back and forth between two
    settings draws both on one scale; else ``wanted``."""
    if shown is None:
        return wanted
    if range_holds(shown, wanted):
        return shown
    hull = (min(shown[0], wanted[0]), max(shown[1], wanted[1]))
    return hull if range_holds(hull, wanted) else wanted


def _series(label: str, color: str, dash: bool = False, width: float = 1.5, points=False):
    s: dict[str, Any] = {"label": label, "stroke": color, "width": width}
    if dash:
        s["dash"] = [6, 4]
    if points:
        s.update(width=0, points={"show": True, "size": 5, "stroke": color, "fill": color})
    return s


def _on(t: np.ndarray, t_other: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``y`` sampled at ``t_other`` read at ``t`` (a pinned run on the current run's grid)."""
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        return np.interp(t, t_other, y, left=np.nan, right=np.nan)
    return np.stack([np.interp(t, t_other, c, left=np.nan, right=np.nan) for c in y.T], axis=1)


def _per_joint(key, title, ylabel, t, Y, names, pinned=None, pinned_t=None) -> Plot:
    data = [t]
    series: list[dict[str, Any]] = [{"label": "t"}]
    for j in range(Y.shape[1]):
        data.append(Y[:, j])
        series.append(_series(names[j], _color(j)))
    ranges = [Y]
    if pinned is not None and pinned_t is not None:
        P = _on(t, pinned_t, pinned)
        for j in range(P.shape[1]):
            data.append(P[:, j])
            series.append(_series(f"{names[j]} (A, pinned)", PINNED, dash=True, width=1.0))
        ranges.append(P)
    return Plot(key, title, ylabel, tuple(data), tuple(series), _yrange(ranges))


def plots(answer: dict, pinned: dict | None = None) -> list[Plot]:
    """The charts of a run (and of the pinned run ``pinned``, overlaid as A)."""
    sig = answer["signals"]
    t = sig["t"]
    n = sig["error"].shape[1]
    ps = pinned["signals"] if pinned else None
    pt = ps["t"] if ps else None
    out = [
        _per_joint(
            "errors",
            "Joint errors q - q_d",
            "rad",
            t,
            sig["error"],
            [f"e{j + 1}" for j in range(n)],
            ps and ps["error"],
            pt,
        ),  # fmt: skip
        torque_plot(answer, pinned),
    ]
    if "supplied" in sig:
        data = [t, sig["lyapunov"]]
        series = [{"label": "t"}, _series("V(t), the law's storage", "#000000", width=2.0)]
        if ps is not None:
            data.append(_on(t, pt, ps["lyapunov"]))
            series.append(_series("V(t) (A, pinned)", PINNED, dash=True))
        out.append(Plot("storage", "Storage function V(t)", "J", tuple(data), tuple(series),
                        _yrange(data[1:])))  # fmt: skip
        names_b = (("supplied", "supplied: ∫ q̇ᵀu dt"), ("stored", "stored: H(t) - H(0)"),
                   ("dissipated", "dissipated: ∫ q̇ᵀf dt"), ("residual", "residual"))  # fmt: skip
        data = [t] + [sig[k] for k, _ in names_b]
        series = [{"label": "t"}] + [
            _series(label, _color(i), dash=k == "residual") for i, (k, label) in enumerate(names_b)
        ]
        out.append(Plot("balance", "Power balance of the arm", "J", tuple(data), tuple(series),
                        _yrange(data[1:])))  # fmt: skip
    ee = sig["ee"]
    data = [t] + [ee[:, i] for i in range(3)]
    series = [{"label": "t"}] + [_series(f"tool {c}", _color(i)) for i, c in enumerate("xyz")]
    out.append(Plot("task", "Task space: the tool's position", "m", tuple(data), tuple(series),
                    _yrange(data[1:])))  # fmt: skip
    return out


def torque_plot(answer: dict, pinned: dict | None = None) -> Plot:
    """Commanded torques, each joint's limit (dashed) and the samples at or past it (dots)."""
    sig = answer["signals"]
    t, u = sig["t"], sig["u"]
    limits = np.asarray(answer["limits"], dtype=float)
    data = [t]
    series: list[dict[str, Any]] = [{"label": "t"}]
    for j in range(u.shape[1]):
        data.append(u[:, j])
        series.append(_series(f"u{j + 1}", _color(j)))
    for j in range(u.shape[1]):
        data.append(np.full_like(t, limits[j]))
        series.append(_series(f"±limit {j + 1}", _color(j), dash=True, width=1.0))
        data.append(np.full_like(t, -limits[j]))
        series.append(_series(f"-limit {j + 1}", _color(j), dash=True, width=1.0))
    for j in range(u.shape[1]):
        over = np.abs(u[:, j]) >= limits[j]
        data.append(np.where(over, u[:, j], np.nan))
        series.append(_series(f"u{j + 1} saturated", _color(j), points=True))
    if pinned is not None:
        P = _on(t, pinned["signals"]["t"], pinned["signals"]["u"])
        for j in range(P.shape[1]):
            data.append(P[:, j])
            series.append(_series(f"u{j + 1} (A, pinned)", PINNED, dash=True, width=1.0))
    lo, hi = _yrange([u])
    top = float(np.max(limits)) * 1.08
    yr = (min(lo, -top), max(hi, top))
    return Plot("torques", "Torques against their limits", "N m", tuple(data), tuple(series), yr)


def batch_plot(members: list[dict], current: dict | None) -> Plot:
    """The batch's runs overlaid: the norm of the joint error of each member."""
    base = next((m["signals"] for m in members if m["signals"] is not None), None)
    t = base["t"] if base is not None else np.zeros(2)
    data = [t]
    series: list[dict[str, Any]] = [{"label": "t"}]
    for i, m in enumerate(members):
        s = m["signals"]
        y = (
            np.full_like(t, np.nan)
            if s is None
            else _on(t, s["t"], np.linalg.norm(s["error"], axis=1))
        )
        data.append(y)
        series.append(_series(m["label"], _color(i), width=1.2))
    if current is not None and current.get("signals") is not None:
        s = current["signals"]
        data.append(_on(t, s["t"], np.linalg.norm(s["error"], axis=1)))
        series.append(_series("current run", "#000000", dash=True, width=2.0))
    return Plot("batch", f"Batch overlay of {len(members)} runs (vmap; not the single runs' "
                "bit-exact records): |q - q_d|", "rad", tuple(data), tuple(series),
                _yrange(data[1:]))  # fmt: skip


# ---------------------------------------------------------------------------
# tables
# ---------------------------------------------------------------------------

#: the metrics the table shows first, when the record has them
FIRST = ("status", "settle_time", "max_abs_error", "rms_error", "max_abs_u", "lyapunov_max_rise",
         "max_path_deviation_m", "final_distance_m", "diverged_at")  # fmt: skip
#: keys of the record that are not metrics of the run
NOT_METRICS = ("scenario", "warnings", "scenario_name", "scenario_file", "armctl_version",
               "kind", "robot", "law", "joints", "wall_time_s")  # fmt: skip


def _text(v: Any) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int | float):
        return "n/a" if not math.isfinite(v) else f"{v:.4g}"
    if isinstance(v, list) and len(v) <= 8 and all(isinstance(x, int | float | None) for x in v):
        return "[" + ", ".join(_text(x) for x in v) + "]"
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_text(x)}" for k, x in list(v.items())[:4])
    if isinstance(v, str):
        return v
    return "…"


def outcome(status: str, metrics: dict[str, Any], error: str | None) -> str:
    """What the run came to, in words: ``"diverged at t = 0.02 s"``, another status that
    is not ``completed`` with its message, or ``"completed"``."""
    if status == "diverged":
        t = metrics.get("diverged_at")
        at = f" at t = {t:.4g} s" if isinstance(t, int | float) and math.isfinite(t) else ""
        return f"diverged{at}" + (f": {error}" if error else "")
    if status != "completed":
        return status + (f": {error}" if error else "")
    return "completed"


def metrics_table(metrics: dict[str, Any]) -> str:
    """The run's record as a markdown table (4 significant digits; the exact record is
    :func:`metrics_json`).  A run that did not complete shows its status, where it
    stopped and how many samples it kept, and no other number: the others would describe
    the samples up to the divergence, not the run."""
    status = metrics.get("status", "completed")
    if status != "completed":
        rows = [f"| status | **{outcome(status, metrics, None)}** |"]
        rows += [f"| {k} | {_text(metrics[k])} |" for k in ("samples",) if k in metrics]
        return (
            "| metric | value |\n|---|---|\n" + "\n".join(rows) + "\n\n*The run did not "
            "complete: no metric of it is shown (the exact record below holds what "
            "`metrics.json` holds).*"
        )
    keys = [k for k in FIRST if k in metrics]
    keys += [k for k in metrics if k not in keys and k not in NOT_METRICS]
    rows = [f"| {k} | {_text(metrics[k])} |" for k in keys]
    return "| metric | value |\n|---|---|\n" + "\n".join(rows)


def metrics_json(metrics: dict[str, Any]) -> str:
    """The exact record (what ``metrics.json`` holds) as a fenced JSON block."""
    return "```json\n" + json.dumps(metrics, indent=1, sort_keys=True, allow_nan=False) + "\n```"


def claims_table(scenario_name: str, metrics: dict[str, Any]) -> str:
    """The thesis's numbers beside armctl's, for the claims of the reproduction registry
    that read this scenario ('' when it has none)."""
    from ..report import judge, load_claims, value_text

    rows = []
    for topic in load_claims():
        for claim in topic.claims:
            if claim.scenario != scenario_name:
                continue
            outcome = judge(claim, metrics)
            armctl = value_text(outcome.value) if outcome.value is not None else "n/a"
            thesis = claim.thesis_value or claim.check.text()
            rows.append(
                f"| {claim.statement[:70]} | {thesis} | {armctl} {claim.unit} | {outcome.verdict} |"
            )
    if not rows:
        return ""
    return ("| claim | thesis | armctl (this run) | verdict |\n|---|---|---|---|\n"
            + "\n".join(rows))  # fmt: skip
