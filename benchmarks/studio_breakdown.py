"""Where the studio's slider-to-chart latency (W8) goes: timestamps in the studio's process
and in the page, and the worker's run split into its phases.

    .venv/bin/python benchmarks/studio_breakdown.py

Opens the studio on pera3-circle-sim in headless Chromium as W8 does
(:mod:`armctl.bench.workloads.studio_latency`), moves the alpha_1 slider 12 times and prints,
as medians from the pointer's release (ms): when the studio received the new value, when the
worker's answer came back, when the page's updates were sent, when the joint-error chart
drew the new run (uPlot's draw hook) and how long one read of the freshly drawn canvas
(``toDataURL``) takes.  Then, in this process, one warm run of the worker's job
(``studio._runs.single_run``) 10 times, with its phases (``armctl.run``'s last line), and
the preview's job (``studio._runs.preview_run``): its first call, which generates and
compiles the C, and 10 warm calls.  ``--worker`` times the worker's jobs only (no browser).
"""

import statistics
import time

_WATCH = """
window.__b = {};
document.addEventListener('pointerup', () => {
  window.__b = {up: performance.timeOrigin + performance.now()}; }, true);
for (const tp of Object.values(window.__viserTestpoints.uplots)) {
  const c = tp.chart, t = c.root.querySelector('.u-title');
  if (!t || t.textContent !== arguments[0]) continue;
  c.hooks.draw = c.hooks.draw || [];
  c.hooks.draw.push(() => {
    if (window.__b.draw) return;
    window.__b.draw = performance.timeOrigin + performance.now();
    const t0 = performance.now();
    c.root.querySelector('canvas').toDataURL();
    window.__b.read_ms = performance.now() - t0;
  });
}
"""


def page_timestamps(moves: int = 12) -> dict[str, float]:
    from armctl.bench.workloads import studio_latency as S
    from armctl.studio import _session, _worker

    seen: dict[str, float] = {}

    def stamp(cls, name, key):
        f = getattr(cls, name)

        def g(self, *a, **k):
            seen.setdefault(key + " (start)", time.time())
            out = f(self, *a, **k)
            seen.setdefault(key + " (end)", time.time())
            return out

        setattr(cls, name, g)

    stamp(_session.Session, "_changed", "the studio has the new value")
    stamp(_worker.Runner, "_serve", "the worker's run")
    stamp(_session.Session, "_on_run", "the page's updates made")
    # the range held: the chart's uPlot instance is updated, not made anew (its hook stays)
    _session._panels.next_range = lambda shown, wanted: shown if shown is not None else wanted
    driver, _ = S._page()
    driver.execute_script(_WATCH, S.CHART)
    rows: list[dict[str, float]] = []
    try:
        for _ in range(moves):
            seen.clear()
            S._move("status")
            time.sleep(0.8)
            b = driver.execute_script("return window.__b")
            up = b["up"]
            row = {k: 1000 * v - up for k, v in seen.items()}
            if b.get("draw"):
                row["the chart drawn"] = b["draw"] - up
                row["one read of the new canvas (toDataURL), ms"] = b["read_ms"]
            rows.append(row)
    finally:
        S._PAGE["close"]()
    keys = [k for k in rows[0]] + [k for r in rows for k in r if k not in rows[0]]
    return {k: statistics.median(r[k] for r in rows if k in r) for k in dict.fromkeys(keys)}


def worker_run(runs: int = 10) -> dict[str, float]:
    from armctl.progress import SilentProgress
    from armctl.scenario import run
    from armctl.studio import _runs
    from armctl.studio._document import open_document, scenario_of, with_value

    doc = open_document("pera3-circle-sim")
    scn = scenario_of(doc, doc.raw)
    alpha = list(scn.data["controller"]["alpha"])
    times: dict[str, list[float]] = {}
    for i in range(runs + 2):  # two first runs compile
        a = [alpha[0] * (1 + 0.01 * (i % 5)), *alpha[1:]]
        raw = with_value(doc.raw, scn.data, "controller", "alpha", None, a)
        t0 = time.perf_counter()
        _runs.single_run(doc.name, str(doc.path), raw)
        wall = time.perf_counter() - t0
        prog = SilentProgress()
        run(scenario_of(doc, raw), progress=prog)
        if i >= 2:
            times.setdefault("single_run", []).append(wall)
            for name, secs in prog.phases:
                times.setdefault(f"armctl.run: {name}", []).append(secs)
    return {k: 1000 * statistics.median(v) for k, v in times.items()}


def preview_job(runs: int = 10) -> dict[str, float]:
    from armctl.studio import _runs
    from armctl.studio._document import open_document, scenario_of, with_value

    doc = open_document("pera3-circle-sim")
    alpha = list(scenario_of(doc, doc.raw).data["controller"]["alpha"])
    out, warm = {}, []
    for i in range(runs + 1):
        raw = with_value(doc.raw, scenario_of(doc, doc.raw).data, "controller", "alpha", None,
                         [alpha[0] * (1 + 0.01 * (i % 5)), *alpha[1:]])  # fmt: skip
        t0 = time.perf_counter()
        ans = _runs.preview_run(doc.name, str(doc.path), raw)
        wall = time.perf_counter() - t0
        assert "signals" in ans, ans
        if i == 0:
            out["preview_run, first (generate and compile the C)"] = 1000 * wall
        else:
            warm.append(wall)
    out["preview_run, warm"] = 1000 * statistics.median(warm)
    return out


if __name__ == "__main__":
    import os
    import sys

    print(f"load average at the start: {os.getloadavg()}")
    if "--worker" not in sys.argv:
        print("from the pointer's release, ms (medians of 12 moves):")
        for k, v in page_timestamps().items():
            print(f"  {k:55s} {v:7.0f}")
    print("the worker's job in one warm process, ms (medians of 10):")
    for k, v in worker_run().items():
        print(f"  {k:55s} {v:7.1f}")
    print("the preview's job in the same process, ms (the warm one a median of 10):")
    for k, v in preview_job().items():
        print(f"  {k:55s} {v:7.1f}")
