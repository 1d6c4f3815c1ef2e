"""docs/performance.md from a saved ``armctl bench --json`` record: tables and W7 plots.

    .venv/bin/armctl bench --json > out/bench.json
    .venv/bin/python benchmarks/perf_report.py out/bench.json

Rewrites the part of docs/performance.md between the ``<!-- bench:begin -->`` and
``<!-- bench:end -->`` markers (the tables) and writes docs/img/perf/w7_horizon.png and
docs/img/perf/w7_batch.png.  ``--no-write`` prints the tables instead.
"""

import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "performance.md"
IMG = REPO / "docs" / "img" / "perf"
BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"
KEYS = ("W1", "W2", "W3", "W4", "W5", "W6", "W7")
SIZED = {
    "W6": "dynamics kernels; size = robot:kernel:mode (one state, or batched per evaluation)",
    "W7": "growth: W1's horizon x1, x10, x100 and W2's batch size (states every 400 steps)",
}


def fmt_s(x):
    if x is None:
        return "–"
    if x < 1e-3:
        return f"{x * 1e6:.1f} µs"
    if x < 1.0:
        return f"{x * 1e3:.2f} ms"
    return f"{x:.2f} s"


def _cell(rec, field="median_s"):
    return fmt_s(rec.get(field)) if rec.get("status") == "ok" else f"*{rec.get('status')}*"


def _ratio(rec):
    r = rec.get("ratio_to_armctl")
    return "–" if r is None else f"{r:.3g}×"


def _dev(rec):
    d = rec.get("max_deviation")
    return "–" if d is None else f"{d:.2g} (tol {rec.get('tolerance', 0):.0e})"


def _flat(result, key):
    """[(tool, size or None, record)] of one workload."""
    rows = []
    for name, rec in result.get(key, {}).items():
        if "status" in rec or "median_s" in rec:
            rows.append((name, None, rec))
        else:
            rows += [(name, size, r) for size, r in rec.items()]
    return rows


def tables(result) -> str:
    meta = result.get("meta", {})
    titles = meta.get("workloads", {})
    out = []
    m = meta.get("machine", {})
    la = meta.get("load_avg_start", [])
    out.append(
        f"Recorded {meta.get('started_utc', '?')} with `{meta.get('command', '')}` on "
        f"{m.get('cpu', '?')}, {m.get('cores', '?')} cores, {m.get('memory_gib', '?')} GiB; "
        f"Python {m.get('python', '?')}; load average at start "
        f"{', '.join(f'{x:.2f}' for x in la)} (1, 5, 15 min); {meta.get('wall_s', 0):.0f} s in all.\n"
    )
    vers = m.get("versions", {})
    out.append(
        "Versions: " + ", ".join(f"{k} {v or 'not installed'}" for k, v in vers.items()) + ".\n"
    )
    for key in KEYS:
        if key not in result:
            continue
        rows = _flat(result, key)
        title = titles.get(key, SIZED.get(key, ""))
        out.append(f"**{key}** {title}\n" if title else f"**{key}**\n")
        sized = any(size for _, size, _ in rows)
        head = (
            "| tool | "
            + ("size | " if sized else "")
            + "median | min | max | per run | p99 | × armctl | max deviation | peak RSS |"
        )
        out.append(head)
        out.append("|" + "---|" * (head.count("|") - 1))
        for name, size, rec in (
            sorted(rows, key=lambda r: (r[1] or "", r[0] != "armctl")) if sized else rows
        ):
            if rec.get("status") != "ok":
                cells = (
                    [name]
                    + ([size] if sized else [])
                    + [f"*{rec.get('status')}*: {rec.get('reason', '')}"]
                )
                out.append(
                    "| " + " | ".join(cells) + " |" + " |" * (head.count("|") - len(cells) - 1)
                )
                continue
            peak = rec.get("peak_rss_mb")
            cells = (
                [name]
                + ([size] if sized else [])
                + [
                    _cell(rec),
                    _cell(rec, "min_s"),
                    _cell(rec, "max_s"),
                    fmt_s(rec.get("per_run_s")) if "per_run_s" in rec else "–",
                    fmt_s(rec.get("p99_s")) if "p99_s" in rec else "–",
                    _ratio(rec),
                    _dev(rec),
                    "–" if peak is None else f"{peak:.0f} MiB",
                ]
            )
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    targets = meta.get("targets", [])
    if targets:
        out.append("**Targets**, from the medians above:\n")
        out.append("| workload | target | value | met |")
        out.append("|---|---|---|---|")
        for t in targets:
            v = t.get("value")
            met = {True: "yes", False: "**no**", None: "not measured"}[t.get("met")]
            shown = "–" if v is None else (fmt_s(v) if t.get("unit") == "s" else f"{v:.3g}×")
            out.append(f"| {t['workload']} | {t['target']} | {shown} | {met} |")
        out.append("")
    return "\n".join(out)


def plots(result) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    IMG.mkdir(parents=True, exist_ok=True)
    written = []
    w7 = result.get("W7", {})
    for prefix, xlabel, fname, xval in (
        ("horizon_x", "simulated time (s)", "w7_horizon.png", lambda s: 20.0 * float(s)),
        ("batch_", "batch size (gain sets)", "w7_batch.png", float),
    ):
        fig, ax = plt.subplots(figsize=(5, 3.4), dpi=80)
        drew = False
        for name, by_size in w7.items():
            pts = sorted(
                (xval(size[len(prefix) :]), rec["median_s"])
                for size, rec in by_size.items()
                if size.startswith(prefix) and rec.get("status") == "ok"
            )
            if pts:
                xs, ys = zip(*pts)
                ax.loglog(xs, ys, "o-", label=name)
                drew = True
        if not drew:
            plt.close(fig)
            continue
        ax.set_xlabel(xlabel)
        ax.set_ylabel("wall time, median (s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("W7: " + ("horizon" if prefix.startswith("h") else "batch"), fontsize=10)
        fig.tight_layout()
        path = IMG / fname
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written


def main(argv) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    result = json.loads(Path(argv[0]).read_text())
    text = tables(result)
    if "--no-write" in argv:
        print(text)
        return 0
    doc = DOC.read_text()
    if BEGIN not in doc or END not in doc:
        print(f"{DOC}: no {BEGIN} ... {END} markers", file=sys.stderr)
        return 1
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(f"{head}{BEGIN}\n{text}\n{END}{tail}")
    for p in plots(result):
        print(f"wrote {p.relative_to(REPO)}")
    print(f"wrote {DOC.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
