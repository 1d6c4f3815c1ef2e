"""Outputs of ``armctl tune``: the report (JSON), all samples (NPZ), the cost history and
trade-off plots, and the winning gains as a ready scenario file."""

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ._search import Evaluation
from ._space import Gains


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError("TOML has no NaN/Inf here")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, np.ndarray):
        return _toml_value(v.tolist())
    if isinstance(v, np.generic):
        return _toml_value(v.item())
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def to_toml(data: dict[str, Any], prefix: str = "") -> str:
    """A small TOML writer for scenario tables: scalars, arrays, nested tables and
    arrays of tables."""
    lines: list[str] = []
    tables = []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables.append((k, v))
        else:
            lines.append(f"{k} = {_toml_value(v)}")
    out = "\n".join(lines)
    for k, v in tables:
        name = f"{prefix}{k}"
        if isinstance(v, list):
            for item in v:
                out = out.rstrip("\n") + f"\n\n[[{name}]]\n" + to_toml(item, prefix=f"{name}.")
        else:
            out = out.rstrip("\n") + f"\n\n[{name}]\n" + to_toml(v, prefix=f"{name}.")
    return out.strip("\n") + "\n"


def _written(v: np.ndarray) -> float | list[float]:
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        return float(f"{float(a):.6g}")
    return [float(f"{x:.6g}") for x in a]


def tuned_scenario(raw: dict[str, Any], gains: Mapping[str, np.ndarray], note: str,
                   base: Path | None) -> dict[str, Any]:  # fmt: skip
    """The scenario ``raw`` (as read, overrides applied) with the tuned gains in
    [controller] (a matrix gain as its diagonal, the files' convention); the files it names
    (a robot file, a law's ``.py``) by absolute paths, so the file runs from anywhere."""
    import copy

    from ..scenario.parts import relocate_files

    d = copy.deepcopy(raw) if base is None else relocate_files(raw, base)
    d.pop("sweep", None)
    d["description"] = f"{d.get('description', '')} [tuned: {note}]".strip()
    ctrl = d.setdefault("controller", {})
    for name, v in gains.items():
        ctrl[name] = _written(v)
    return d


def _floor_significant(x: float, digits: int = 6) -> float:
    """x rounded down to ``digits`` significant digits (so a bound met stays met)."""
    if x <= 0 or not math.isfinite(x):
        return x
    v = float(f"{x:.{digits}g}")
    if v <= x:
        return v
    e = math.floor(math.log10(v)) - digits + 1
    return float(f"{v - 10.0**e:.{digits}g}")


def rounded_gains(
    gains: Mapping[str, np.ndarray], caps: Mapping[str, np.ndarray] | None = None
) -> Gains:
    """The gains as written to the scenario file: 6 significant digits; a gain with a cap
    (the saturated gain and its bound) is capped and rounded down, so a candidate at the
    bound stays within it."""
    caps = caps or {}
    out = {k: np.asarray(_written(v), dtype=float) for k, v in gains.items()}
    for k, cap in caps.items():
        v = np.minimum(np.asarray(gains[k], dtype=float), np.asarray(cap, dtype=float))
        out[k] = np.array([_floor_significant(float(x)) for x in v.reshape(-1)]).reshape(v.shape)
    return out


def samples_arrays(ev: Evaluation) -> dict[str, np.ndarray]:
    """Every candidate of ``ev`` as arrays (one row each) for ``samples.npz``."""
    names = list(ev.gains[0]) if ev.gains else []
    out = {name: np.array([g[name] for g in ev.gains]) for name in names}
    out.update(
        cost=np.asarray(ev.cost),
        tracking=np.asarray(ev.tracking),
        energy=np.asarray(ev.energy),
        overshoot=np.asarray(ev.overshoot),
        max_u=np.asarray(ev.max_u),
        feasible=np.asarray(ev.feasible),
        phase=np.asarray(ev.phase),
        best_so_far=ev.history(),
    )
    return out


#: The candidates' dots (matplotlib's first colour at 40 % opacity) and the grid lines'
#: colour (its default grey at 30 % on white).
FADED = (0.122, 0.467, 0.706, 0.4)
GRID = "0.9"


def _figure(width: float, height: float):
    """A figure on the Agg canvas (no pyplot: no global state) and its axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _done(fig, path: Path | None):
    fig.tight_layout()
    if path is None:
        return fig
    fig.savefig(path, dpi=120)
    return path


def plot_history(ev: Evaluation, path: Path | None, objective: str, baseline: float | None):
    """The cost of every candidate and the best so far, the scenario's gains dashed."""
    fig, ax = _figure(6.4, 4.0)
    c = np.asarray(ev.cost, dtype=float)
    k = np.arange(1, c.size + 1)
    fin = np.isfinite(c)
    ax.semilogy(k[fin], c[fin], ".", ms=3, color=FADED, label="candidate")
    h = ev.history()
    ax.semilogy(k[np.isfinite(h)], h[np.isfinite(h)], "-", lw=1.5, label="best so far")
    if baseline is not None and math.isfinite(baseline):
        ax.axhline(baseline, color="k", ls="--", lw=1, label="scenario's gains")
    ax.set_xlabel("evaluation")
    ax.set_ylabel(objective)
    ax.legend()
    ax.grid(True, which="both", color=GRID)
    return _done(fig, path)


def plot_tradeoff(
    ev: Evaluation, path: Path | None, best: int | None, baseline: Mapping[str, Any] | None
):
    """Tracking error against control effort for every candidate (the Pareto picture)."""
    tr, en = np.asarray(ev.tracking), np.asarray(ev.energy)
    ok = np.asarray(ev.feasible)
    fin = np.isfinite(tr) & np.isfinite(en)
    fig, ax = _figure(6.4, 4.6)
    ax.loglog(en[fin & ~ok], tr[fin & ~ok], "x", ms=3, color="0.6", label="infeasible")
    ax.loglog(en[fin & ok], tr[fin & ok], ".", ms=4, label="feasible")
    # Pareto front of the feasible ones
    idx = np.flatnonzero(fin & ok)
    if idx.size:
        order = idx[np.argsort(en[idx])]
        front, low = [], np.inf
        for i in order:
            if tr[i] < low:
                front.append(i)
                low = tr[i]
        ax.loglog(en[front], tr[front], "-", lw=1, color="C1", label="Pareto front")
    if best is not None:
        ax.loglog(en[best], tr[best], "*", ms=14, color="C3", label="winner")
    if baseline is not None and np.isfinite(baseline["tracking"]):
        ax.loglog(
            baseline["energy"],
            baseline["tracking"],
            "s",
            ms=8,
            mfc="none",
            color="k",
            label="scenario's gains",
        )
    ax.set_xlabel(r"$\int \sum u_i^2\, dt$  [N$^2$m$^2$s]")
    ax.set_ylabel("max |q - q_d| over the window [rad]")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", color=GRID)
    return _done(fig, path)
