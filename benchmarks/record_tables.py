"""Tables of docs/performance.md from saved ``armctl bench --json`` records.

    .venv/bin/armctl bench --only W8 --json > benchmarks/records/w8-DATE-preview-a.json
    .venv/bin/armctl bench --quick --only W4 --json > benchmarks/records/quick-w4-DATE-worker.json
    .venv/bin/armctl bench --quick --only W10 --json > benchmarks/records/w10-DATE.json
    .venv/bin/python benchmarks/record_tables.py

Rewrites the parts of docs/performance.md between each block's markers (:data:`BLOCKS`):

* W8 (``<!-- w8:begin -->``): one table per set of records (:data:`SETS`), a row per
  record, a column per entry (median [min .. max] of its moves) and the load at the
  record's start;
* W4's resident worker (``<!-- w4-worker:begin -->``): per ``armctl run`` command of
  :data:`W4_RECORD`, its own process cold and warm, a second run in one process and a
  client of a resident worker, beside the warm target;
* W4's figures (``<!-- w4-figures:begin -->``): :data:`W4_FIGURES_RECORD`'s warm commands
  with every figure saved in the command's process and with the helper process, own
  process and worker, their ratios within the record;
* W10 (``<!-- w10:begin -->``): per chain, the cold and warm first runs and the two steps,
  and the plot :data:`W10_PLOT` (rewritten with the page).

``--no-write`` prints the tables instead.
"""

import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "performance.md"
RECORDS = REPO / "benchmarks" / "records"
BEGIN, END = "<!-- w8:begin -->", "<!-- w8:end -->"
#: (the set's title, its records' file names without the ``.json``)
SETS = (
    (
        "Without the preview (every chart is the exact run)",
        [f"w8-2026-12-25-{x}" for x in "abcd"],
    ),
    (
        "With the preview (the first chart drawn is the preview)",
        [f"w8-2026-12-25-preview-{x}" for x in "abc"],
    ),
)
#: the column of each entry
COLUMNS = {
    "armctl": "`armctl`",
    "armctl: exact run drawn": "exact run drawn",
    "armctl: pixels": "`armctl: pixels`",
    "armctl: run shown, charts not yet drawn": "status line",
    "armctl: charts built anew": "charts built anew",
}


def _cell(rec: dict | None) -> str:
    if rec is None:
        return "–"
    if rec.get("status") != "ok":
        return f"*{rec.get('status')}*"
    return f"{rec['median_s']:.2f} s [{rec['min_s']:.2f} .. {rec['max_s']:.2f}]"


def render(sets=SETS) -> str:
    out = [BEGIN]
    for title, names in sets:
        records = {n: json.loads((RECORDS / f"{n}.json").read_text()) for n in names}
        entries = [e for e in COLUMNS if any(e in r["W8"] for r in records.values())]
        out += ["", f"*{title}*, medians [min .. max] (n per entry in the records):", ""]
        out.append("| record | load | " + " | ".join(COLUMNS[e] for e in entries) + " |")
        out.append("|---|---|" + "---|" * len(entries))
        for name, r in records.items():
            load = r["meta"]["load_avg_start"][0]
            cells = " | ".join(_cell(r["W8"].get(e)) for e in entries)
            out.append(f"| `{name}` | {load:.1f} | {cells} |")
    out += ["", END]
    return "\n".join(out)


#: W4's record of the resident worker, and its commands: (entry prefix, what, warm target)
W4_RECORD = "quick-w4-2026-12-25-worker"
W4_COMMANDS = (
    ("pera3", "armctl", "`run pera3-circle-sim`, figures", "pera3-circle-sim warm, figures"),
    ("pera3_no_plots", "pera3_no_plots_warm", "the same, `--no-plots`",
     "pera3-circle-sim warm, --no-plots"),
    ("pera5", "pera5_warm", "`run pera5-circle-sim`, figures", "pera5-circle-sim warm"),
    ("urdf7", "urdf7_warm", "7-DoF URDF (Panda), saturated PBC, figures",
     "7-DoF URDF saturated PBC warm"),
)  # fmt: skip
W4_BEGIN, W4_END = "<!-- w4-worker:begin -->", "<!-- w4-worker:end -->"


def _s(rec: dict | None) -> str:
    if rec is None:
        return "–"
    return f"{rec['median_s']:.2f} s" if rec.get("status") == "ok" else f"*{rec.get('status')}*"


def render_w4(name: str = W4_RECORD) -> str:
    r = json.loads((RECORDS / f"{name}.json").read_text())
    w4, targets = r["W4"], {t["target"]: t for t in r["meta"].get("targets", [])}
    out = [W4_BEGIN, "", f"`benchmarks/records/{name}.json` (load {r['meta']['load_avg_start'][0]:.1f}"
           f" at its start, {r['meta']['load_avg_end'][0]:.1f} at its end; one process per cold"
           " or warm case, three per worker case):", "",
           "| command | own process, cold | own process, warm | again in one process | "
           "client of a worker | warm target | met by the worker |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    for key, warm, what, target in W4_COMMANDS:
        cold = "armctl_cold" if key == "pera3" else f"{key}_cold"
        t = next((v for k, v in targets.items() if k.startswith(target)), None)
        bound = float(t["target"].rsplit("<=", 1)[1].split()[0]) if t else None
        worker = w4.get(f"{key}_worker")
        met = "–"
        if bound is not None and worker and worker.get("status") == "ok":
            met = (
                "yes"
                if worker["median_s"] <= bound
                else f"**no** (+{worker['median_s'] - bound:.2f} s)"
            )
        cells = [_s(w4.get(cold)), _s(w4.get(warm)), _s(w4.get(f"{key}_resident")), _s(worker),
                 f"≤ {bound:g} s" if bound is not None else "–", met]  # fmt: skip
        out.append(f"| {what} | " + " | ".join(cells) + " |")
    out += ["", W4_END]
    return "\n".join(out)


#: W4's record with the figures saved on two cores, and the commands it times both ways
W4_FIGURES_RECORD = "quick-w4-2026-12-25-figures"
W4_FIGURES = (
    ("pera5", "pera5_warm", "`run pera5-circle-sim`, figures", "pera5-circle-sim warm"),
    ("urdf7", "urdf7_warm", "7-DoF URDF (Panda), saturated PBC, figures",
     "7-DoF URDF saturated PBC warm"),
)  # fmt: skip
W4F_BEGIN, W4F_END = "<!-- w4-figures:begin -->", "<!-- w4-figures:end -->"


def _ratio(a: dict | None, b: dict | None) -> str:
    ok = a and b and a.get("status") == "ok" and b.get("status") == "ok"
    return f"{a['median_s'] / b['median_s']:.2f}" if ok else "–"  # type: ignore[index]


def render_w4_figures(name: str = W4_FIGURES_RECORD) -> str:
    r = json.loads((RECORDS / f"{name}.json").read_text())
    w4, targets = r["W4"], {t["target"]: t for t in r["meta"].get("targets", [])}
    out = [W4F_BEGIN, "", f"`benchmarks/records/{name}.json` (load {r['meta']['load_avg_start'][0]:.1f}"
           f" at its start, {r['meta']['load_avg_end'][0]:.1f} at its end; one process per own"
           " case, three per worker case; serial: `ARMCTL_FIGURE_PROCESS=0`):", "",
           "| command | own process, serial | own process, two cores | ratio | worker, serial | "
           "worker, two cores | ratio | warm target | met by the worker |",
           "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for key, warm, what, target in W4_FIGURES:
        t = next((v for k, v in targets.items() if k.startswith(target)), None)
        bound = float(t["target"].rsplit("<=", 1)[1].split()[0]) if t else None
        own_s, own_p = w4.get(f"{key}_warm_serial_figures"), w4.get(warm)
        wk_s, wk_p = w4.get(f"{key}_worker_serial_figures"), w4.get(f"{key}_worker")
        met = "–"
        if bound is not None and wk_p and wk_p.get("status") == "ok":
            over = wk_p["median_s"] - bound
            met = "yes" if over <= 0 else f"**no** (+{over:.2f} s)"
        cells = [_s(own_s), _s(own_p), _ratio(own_p, own_s), _s(wk_s), _s(wk_p),
                 _ratio(wk_p, wk_s), f"≤ {bound:g} s" if bound is not None else "–", met]  # fmt: skip
        out.append(f"| {what} | " + " | ".join(cells) + " |")
    out += ["", W4F_END]
    return "\n".join(out)


#: W10's records (title, file name) and their plot (written by :func:`plot_w10`)
W10_RECORDS = (
    ("a: the quick run's time budget stopped it after 12 joints", "w10-2026-12-25-a"),
    ("b: every size", "w10-2026-12-25-b"),
)
W10_PLOT = REPO / "docs" / "img" / "w10-scaling.png"
W10_BEGIN, W10_END = "<!-- w10:begin -->", "<!-- w10:end -->"


def _w10_rows(w10: dict) -> list[tuple[int, dict]]:
    sizes = sorted({size for entry in w10.values() for size in entry}, key=lambda s: int(s[1:]))
    return [(int(size[1:]), {e: w10[e].get(size) for e in w10}) for size in sizes]


def _us(rec: dict | None) -> str:
    if rec is None:
        return "–"
    if rec.get("status") == "skipped":
        return "not run"
    if rec.get("status") != "ok":
        return f"*{rec.get('status')}*"
    return f"{rec['median_s'] * 1e6:.0f} µs"


def _s10(rec: dict | None) -> str:
    """A W10 time, or why there is none (stopped at the process limit, not started)."""
    if rec is not None and rec.get("status") == "skipped":
        reason = rec.get("reason", "")
        if " over " in reason:
            return "> " + reason.split(" over ", 1)[1].split(" (", 1)[0]
        return "not run" if "time budget" in reason else f"*{reason}*"
    return _s(rec)


def render_w10(records=W10_RECORDS) -> str:
    out = [W10_BEGIN]
    for title, name in records:
        r = json.loads((RECORDS / f"{name}.json").read_text())
        out += ["", f"*{title}*: `benchmarks/records/{name}.json` (load "
                f"{r['meta']['load_avg_start'][0]:.1f} at its start, "
                f"{r['meta']['load_avg_end'][0]:.1f} at its end; one process per cold or warm "
                "case; a step's median over its calls):", "",
                "| joints | cold first run | warm first run | cold / n | armctl step | "
                "Pinocchio step | armctl / Pinocchio |", "|---|---|---|---|---|---|---|"]  # fmt: skip
        for n, row in _w10_rows(r["W10"]):
            cold = row.get("armctl_cold")
            per = f"{cold['median_s'] / n:.2f} s" if cold and cold.get("status") == "ok" else "–"
            cells = [_s10(cold), _s10(row.get("armctl_warm")), per, _us(row.get("armctl")),
                     _us(row.get("pinocchio")), _ratio(row.get("armctl"), row.get("pinocchio"))]  # fmt: skip
            out.append(f"| {n} | " + " | ".join(cells) + " |")
    out += ["", f"![W10: first run and control step against the joints](img/{W10_PLOT.name})",
            "", W10_END]  # fmt: skip
    return "\n".join(out)


def plot_w10(records=W10_RECORDS, path: Path = W10_PLOT) -> Path:
    """The W10 records as two log-log panels: the first runs (s) and the steps (µs); the
    first record dashed."""
    import matplotlib

    matplotlib.use("agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.5, 3.6), dpi=110, layout="constrained")
    left, right = fig.subplots(1, 2)
    for k, (title, name) in enumerate(records):
        rows = _w10_rows(json.loads((RECORDS / f"{name}.json").read_text())["W10"])
        style = "o--" if k < len(records) - 1 else "o-"
        tag = title.split(":")[0]

        def series(entry: str, scale: float = 1.0, rows=rows):
            pts = [(n, row[entry]["median_s"] * scale) for n, row in rows
                   if row.get(entry) and row[entry].get("status") == "ok"]  # fmt: skip
            return [p[0] for p in pts], [p[1] for p in pts]

        for entry, label, colour in (("armctl_cold", "cold", "C0"), ("armctl_warm", "warm", "C1")):
            left.plot(*series(entry), style, color=colour, label=f"{label} ({tag})")
        for entry, label, colour in (("armctl", "armctl", "C2"), ("pinocchio", "Pinocchio", "C3")):
            right.plot(*series(entry, 1e6), style, color=colour, label=f"{label} ({tag})")
        if k == len(records) - 1:
            ns, cold = series("armctl_cold")
            if 7 in ns:
                i = ns.index(7)
                line = [n for n, _ in rows if n >= 7]
                left.plot(line, [cold[i] * n / 7 for n in line], "k:", lw=1,
                          label="linear in n from n = 7")  # fmt: skip
            for n, row in rows:  # a run stopped at the process limit: a mark at the limit
                rec = row.get("armctl_cold") or {}
                if rec.get("status") == "skipped" and " over " in rec.get("reason", ""):
                    limit = float(rec["reason"].split(" over ", 1)[1].split()[0])
                    left.plot([n], [limit], "^", color="C0", label=f"cold: over {limit:g} s")
    left.set(xscale="log", yscale="log", xlabel="joints n", ylabel="wall time [s]",
             title="armctl run --no-plots (a process)")  # fmt: skip
    right.set(xscale="log", yscale="log", xlabel="joints n", ylabel="median per call [µs]",
              title="one control period, saturated PBC")  # fmt: skip
    from matplotlib.ticker import NullFormatter

    sizes = sorted({n for _, name in records for n, _ in
                    _w10_rows(json.loads((RECORDS / f"{name}.json").read_text())["W10"])})  # fmt: skip
    for ax in (left, right):
        ax.set_xticks(sizes, [str(n) for n in sizes])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.savefig(path)
    return path


#: each generated block: (its markers, its renderer)
BLOCKS = (
    ((BEGIN, END), render),
    ((W4_BEGIN, W4_END), render_w4),
    ((W4F_BEGIN, W4F_END), render_w4_figures),
    ((W10_BEGIN, W10_END), render_w10),
)


def main(argv) -> int:
    doc = DOC.read_text(encoding="utf-8")
    for (begin, end), make in BLOCKS:
        text = make()
        if "--no-write" in argv:
            print(text)
            continue
        if doc.count(begin) != 1 or doc.count(end) != 1:
            print(f"{DOC}: no single {begin} ... {end} pair", file=sys.stderr)
            return 2
        head, rest = doc.split(begin, 1)
        doc = head + text + rest.split(end, 1)[1]
    if "--no-write" not in argv:
        DOC.write_text(doc, encoding="utf-8")
        print(f"wrote {DOC} and {plot_w10()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
