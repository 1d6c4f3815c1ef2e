"""The figures of the task-space laws of thesis 001: the end-effector paths over the field
their law uses (001 Figures 3.2, 3.7-3.9, 4.2), the side-by-side comparison of two laws
(Figures 3.2 and 3.8, 4.2 (a) and (b)) and the direction error of the joint-space law
(Figure A.2).  Agg canvas, no pyplot.
"""

from typing import Any

import numpy as np

from ...control import task_field, task_orientation

Table = dict[str, Any]

#: Appendix A: the direction-error band is read after this time (001 Table A.1), s.
BAND_AFTER = 20.0


def uses_field(table: Table) -> bool:
    """Whether the law of a ``transpose_jacobian`` table uses its velocity field (a
    gyroscopic term with a non-zero gain)."""
    return table["field"] != "none" and table["gyro_gain"] != 0.0


def law_label(table: Table) -> str:
    """What a ``transpose_jacobian`` table's law is, for a legend: "k_p^g = 0 (no
    gyroscopic force)", "k_p^g = 100, rho = 100"."""
    if not uses_field(table):
        return "$k_p^g$ = 0 (no gyroscopic force)"
    text = f"$k_p^g$ = {table['gyro_gain']:g}"
    return text + (f", $\\rho$ = {table['rho']:g}" if table["field"] == "line" else "")


def _legend(tables, labels) -> list[str]:
    """Per run: its label where every run has the same law (a sweep of starts), else its
    law (a sweep of gains), with the label added where the laws alone do not tell the runs
    apart."""
    laws = [law_label(t) for t in tables]
    labels = list(labels) or [f"run {i + 1}" for i in range(len(tables))]
    if len(set(laws)) == 1:
        return labels
    if len(set(laws)) == len(laws):
        return laws
    return [f"{lab}: {law}" for lab, law in zip(labels, laws)]


def _same_field(a: Table, b: Table) -> bool:
    """Whether two tables declare the same velocity field (the keys it is built from)."""
    keys = ("field", "start", "start_q", "rho", "centre", "radius", "semi_axes", "angle",
            "alpha", "beta", "target")  # fmt: skip
    return all(np.array_equal(np.asarray(a.get(k)), np.asarray(b.get(k))) for k in keys)


def path_figure(model, tables, trajectories, labels=(), title: str = "", path=None, ax=None):
    """The end-effector path(s) over the field their law uses (none for a law without a
    gyroscopic term: then only the paths, the starts and the target).

    ``tables``: one ``[controller]`` table per trajectory (or one for all).  A pose task
    (SE(2), 001 Figure 4.2) draws the tool's frame along each path.
    """
    from ...plotting import plot_paths_over_field

    tables = [tables] * len(trajectories) if isinstance(tables, dict) else list(tables)
    table = tables[0]
    if table["task"] == "position3d":
        from ...plotting import pose_figure

        orient = task_orientation(table)
        return pose_figure(
            model,
            trajectories,
            np.asarray(table["target"], dtype=float),
            labels=labels,
            target_rotation=orient.get("target_rotation"),
            target_axis=orient.get("target_axis"),
            axis=orient.get("axis", 2),
            path=path,
            title=title,
        )
    fields = [task_field(model, t) if uses_field(t) else None for t in tables]
    used = [t for t, f in zip(tables, fields) if f is not None]
    shared = all(_same_field(t, used[0]) for t in used[1:]) if used else True
    field = fields[[f is not None for f in fields].index(True)] if used and shared else None
    curves = None if shared else [None if f is None else np.asarray(f.curve(300)) for f in fields]
    paths = [np.asarray(tr.ee) for tr in trajectories]
    rotations = (
        [np.asarray(tr.ee_rotation) for tr in trajectories] if table["task"] == "pose" else None
    )
    fig = plot_paths_over_field(
        field,
        paths,
        labels=_legend(tables, labels),
        target=np.asarray(table["target"])[:2],
        title=title,
        ax=ax,
        rotations=rotations,
        curves=curves,
    )
    if path is not None:
        fig.savefig(path)
        return path
    return fig


def _panel_title(table: Table) -> str:
    if not uses_field(table):
        return "transpose-Jacobian control (3.1) alone"
    eq = "(4.5)" if table["task"] == "pose" else "(3.13)"
    return f"with the gyroscopic force {eq}: {law_label(table)}"


def comparison_figure(model, groups, title: str = ""):
    """Side by side, one panel per law: ``groups`` is a list of ``(panel title, tables,
    trajectories, labels)`` (001 Figure 3.2 against Figure 3.8: the same starts without and
    with the gyroscopic force).  The panels share their axes' limits."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ...plotting import fit_limits

    fig = Figure(figsize=(5.2 * len(groups), 5.6), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    pts = [np.asarray(tr.ee)[:, :2] for _, _, trs, _ in groups for tr in trs]
    pts += [np.asarray(g[1][0]["target"], dtype=float)[None, :2] for g in groups]
    xlim, ylim = fit_limits(np.concatenate(pts), 0.05)
    heads = [_panel_title(g[1][0]) for g in groups]
    if len(set(heads)) < len(heads):  # the laws do not tell the panels apart
        heads = [g[0] for g in groups]
    for ax, head, (_, tables, trajs, labels) in zip(axes, heads, groups):
        path_figure(model, tables, trajs, labels, title=head, ax=ax)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
    if title:
        import textwrap

        fig.suptitle(textwrap.fill(title, 110), fontsize=10)
    return fig


def direction_figure(table: Table, trajectories, labels=(), title: str = ""):
    """001 Figure A.2: the direction error theta = angle(qdot, qbar_dot) against time, one
    panel per run (each on its own scale: the band shrinks as 1/k_g, Table A.1), the band
    after :data:`BAND_AFTER` s shaded with its bounds written (theta_osc,min/max)."""
    import textwrap

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ...analysis import direction_error_deg, oscillation_band_deg

    n = len(trajectories)
    fig = Figure(figsize=(8.0, 1.2 + 1.5 * n), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    labels = list(labels) or [f"run {i + 1}" for i in range(n)]
    qbar = np.asarray(table["qbar_dot"], dtype=float)
    for i, (ax, tr, lab) in enumerate(zip(axes, trajectories, labels)):
        t = np.asarray(tr.t)
        T = float(t[-1])
        after = BAND_AFTER if T > BAND_AFTER else T / 2
        theta = np.asarray(direction_error_deg(tr.qd, qbar))
        lo, hi = (float(v) for v in oscillation_band_deg(tr.t, theta, after))
        ax.plot(t, theta, lw=1.0, color=f"C{i}")
        ax.axvspan(after, T, color="0.92", zorder=0)
        for v in (lo, hi):
            ax.axhline(v, color="0.3", ls=":", lw=0.9)
        ax.text(
            0.99, 0.95, f"{lab}: band after {after:g} s {lo:.2f} .. {hi:.2f} deg",
            transform=ax.transAxes, ha="right", va="top", fontsize=7,
            bbox=dict(fc="white", ec="none", alpha=0.8),
        )  # fmt: skip
        # the scale of the band, not of the initial transient (theta(0) is 45 deg and more)
        late = theta[t >= min(1.0, after)]
        span = max(float(np.max(np.abs(late))) if late.size else 1.0, 1e-3)
        ax.set_ylim(-1.25 * span, 1.25 * span)
        ax.set_ylabel(r"$\theta$ [deg]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0.0, float(np.asarray(trajectories[0].t)[-1]))
    head = r"angle $\theta$ between $\dot q$ and $\bar{\dot q}$ (001 Figure A.2)"
    fig.suptitle(textwrap.fill(f"{title}: {head}" if title else head, 100), fontsize=9)
    return fig
