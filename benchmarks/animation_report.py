"""The animation sizes and times of docs/animations.md, measured on shipped scenarios.

    .venv/bin/python benchmarks/animation_report.py            # measure, record, rewrite
    .venv/bin/python benchmarks/animation_report.py --no-run   # rewrite from the record

Runs one scenario of each view (a 3-D PERA, a planar arm of thesis 001 over its field, a
WAM, a drawing), animates each as a GIF and an MP4 at the defaults (real time, 15 fps,
480 px) from the result in memory, and times ``armctl animate pera3-circle-sim`` end to
end (the run included).  Writes ``benchmarks/records/animations.json`` and the table
between the ``<!-- animations:begin -->`` and ``<!-- animations:end -->`` markers of
docs/animations.md (tests/plotting/test_animation_doc.py checks that the page shows the
record).  About 10 minutes on a loaded 2-core machine.
"""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "animations.md"
RECORD = REPO / "benchmarks" / "records" / "animations.json"
BEGIN, END = "<!-- animations:begin -->", "<!-- animations:end -->"
#: (what, scenario, overrides, member of a sweep)
CASES = (
    ("3-D PERA, joint reference", "pera3-circle-sim", (), None),
    ("planar arm over its field (001 Fig 3.9)", "planar3-gyro-circle", (), None),
    ("WAM-4, 3-D line (001 Fig 3.11, the member k = 10)", "wam4-gyro-line", (), 1),
    ("drawing, force control, nominal canvas", "pera3-draw-heart",
     ('drawing.methods=["force"]', "drawing.offsets=[0.0]"), None),
)  # fmt: skip


def measure() -> dict:
    from PIL import Image

    import armctl
    from armctl.scenario import load_scenario

    rows = []
    with tempfile.TemporaryDirectory() as d:
        for what, name, sets, member in CASES:
            scn = load_scenario(name, list(sets))
            t0 = time.perf_counter()
            result = armctl.run(scn if member is None else scn.members[member])
            run_s = time.perf_counter() - t0
            row = {"what": what, "scenario": name, "run_s": run_s}
            for fmt in ("gif", "mp4"):
                out = Path(d) / f"{name}.{fmt}"
                t0 = time.perf_counter()
                result.animate(out)
                row[f"{fmt}_s"] = time.perf_counter() - t0
                row[f"{fmt}_mb"] = out.stat().st_size / 1e6
            with Image.open(Path(d) / f"{name}.gif") as im:
                row["frames"] = im.n_frames
            rows.append(row)
            print(row, flush=True)
        armctl_bin = Path(sys.executable).parent / "armctl"
        out = Path(d) / "x.gif"
        t0 = time.perf_counter()
        subprocess.run([str(armctl_bin), "animate", "pera3-circle-sim", "--out", str(out), "-q"],
                       check=True, stdout=subprocess.DEVNULL)  # fmt: skip
        cli = {"command": "armctl animate pera3-circle-sim --out x.gif",
               "wall_s": time.perf_counter() - t0, "gif_mb": out.stat().st_size / 1e6}  # fmt: skip
    return {
        "date": time.strftime("%Y-%m-%d"),
        "cores": len(os.sched_getaffinity(0)),
        "load_average": os.getloadavg()[0],
        "rows": rows,
        "cli": cli,
    }


def render(record: dict) -> str:
    """The Markdown table of ``record`` (what the page shows between its markers)."""
    lines = [
        BEGIN,
        f"Measured on {record['date']}, {record['cores']} cores (load average "
        f"{record['load_average']:.1f}), defaults (real time, 15 fps, 480 px):",
        "",
        "| run | scenario | frames | GIF | GIF render | MP4 | MP4 render | the run |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in record["rows"]:
        lines.append(
            f"| {r['what']} | `{r['scenario']}` | {r['frames']} | {r['gif_mb']:.2f} MB | "
            f"{r['gif_s']:.1f} s | {r['mp4_mb']:.2f} MB | {r['mp4_s']:.1f} s | {r['run_s']:.0f} s |"
        )
    c = record["cli"]
    lines += [
        "",
        "Each GIF is its robot's first animation in the process, so its time includes compiling "
        "the arm's kinematics (one `jit` of the joint axes, link frames and tool pose); the MP4 "
        "made after it does not.  A drawing needs no kinematics.",
        "",
        f"`{c['command']}` end to end (start-up, the run, the animation; the XLA "
        f"compilation cache holding the run's programs from the first row): {c['wall_s']:.0f} s, "
        f"{c['gif_mb']:.2f} MB.",
        END,
    ]
    return "\n".join(lines)


def rewrite(record: dict) -> None:
    text = DOC.read_text(encoding="utf-8")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(head + render(record) + tail, encoding="utf-8")


if __name__ == "__main__":
    if "--no-run" in sys.argv:
        rec = json.loads(RECORD.read_text(encoding="utf-8"))
    else:
        rec = measure()
        RECORD.write_text(json.dumps(rec, indent=2) + "\n", encoding="utf-8")
    rewrite(rec)
    print(render(rec))
