"""Where a command's seconds go: imports, tracing, lowering, XLA compilation per program.

Run as a process, ``python -m armctl.bench._profile OUT.json ARMCTL-ARGUMENTS...``: it runs
``armctl ARMCTL-ARGUMENTS...`` in this process (its stdout discarded) and writes one JSON
object to ``OUT.json``:

* ``wall_s``: from this module's start to the command's end; ``import_s``: ``import jax``;
* ``phases``: the command's own phases (:meth:`armctl.progress.Progress.timed`, e.g.
  "checking alpha against the saturation bound", "compiling and running", "figures"), each
  ``{"name", "start_s", "seconds", "trace_s", "lower_s", "compile_s", "cache_read_s"}`` (the
  JAX work that started inside it), and ``"outside"``, the same sums for the JAX work outside
  every phase;
* ``programs``: one entry per XLA computation compiled or read from the persistent cache,
  in order, ``{"name", "phase", "ops", "trace_s", "lower_s", "compile_s", "cached"}``:
  ``ops`` is the number of StableHLO operations of the module handed to XLA (its size),
  ``trace_s`` the tracing of the function of that name just before it;
* ``totals``: trace, lower, compile and cache-read seconds over the whole run, the number of
  programs and of operations.

The durations come from JAX's own monitoring events (``jax.monitoring``: the jaxpr trace,
the jaxpr-to-MLIR lowering and the backend compilation of every jitted call); the sizes from
a wrapper around JAX's compile-or-read-the-cache step (``jax._src.compiler``, a private
function: where a JAX version lacks it, ``ops`` is null).  Counting the operations walks
each module once, a few milliseconds per thousand operations.
"""

import json
import sys
import time
from collections.abc import Callable
from typing import Any

T0 = time.time()

#: jax.monitoring's events -> the field they add to
EVENTS = {
    "/jax/core/compile/jaxpr_trace_duration": "trace_s",
    "/jax/core/compile/jaxpr_to_mlir_module_duration": "lower_s",
    "/jax/core/compile/backend_compile_duration": "compile_s",
    "/jax/compilation_cache/cache_retrieval_time_sec": "cache_read_s",
}


def _bare(name: str) -> str:
    """``jit(_dense)``, ``jit__dense`` -> ``_dense``: the function a module was made from."""
    while name.startswith(("jit(", "pjit(")) and name.endswith(")"):
        name = name[name.index("(") + 1 : -1]
    return name[4:] if name.startswith("jit_") else name


class Recorder:
    """Collects the monitoring events, the compiled modules and the command's phases."""

    def __init__(self) -> None:
        self.spans: list[tuple[str, float, float, str]] = []  # (field, start, end, name)
        self.modules: list[dict[str, Any]] = []
        self.phases: list[dict[str, Any]] = []

    def span(self, event: str, start: float, end: float, **kw: Any) -> None:
        field = EVENTS.get(event)
        if field is not None:
            self.spans.append((field, start, end, _bare(str(kw.get("fun_name", "?")))))

    def duration(self, event: str, seconds: float, **kw: Any) -> None:
        # the persistent cache reports its read as a duration only
        if EVENTS.get(event) == "cache_read_s":
            now = time.time()
            self.spans.append(("cache_read_s", now - seconds, now, "?"))

    def install(self) -> None:
        import jax.monitoring as monitoring

        monitoring.register_event_time_span_listener(self.span)
        monitoring.register_event_duration_secs_listener(self.duration)
        self._wrap_compile()
        self._wrap_stages()

    def _wrap_compile(self) -> None:
        try:
            from jax._src import compiler
        except ImportError:  # pragma: no cover - another JAX layout: no sizes
            return
        inner = getattr(compiler, "compile_or_get_cached", None)
        if inner is None:  # pragma: no cover
            return
        modules = self.modules

        def wrapped(backend, computation, *args, **kwargs):
            start = time.time()
            try:
                out = inner(backend, computation, *args, **kwargs)
            finally:
                modules.append(
                    {"name": _module_name(computation), "ops": _count_ops(computation),
                     "start": start, "end": time.time()}
                )  # fmt: skip
            return out

        compiler.compile_or_get_cached = wrapped  # type: ignore[assignment]

    def _wrap_stages(self) -> None:
        from armctl.progress import Progress

        # every phase, announced (stage) or not, is timed by Progress.timed
        inner = Progress.timed
        phases = self.phases

        def timed(progress, text: str, work: Callable[[], Any]) -> Any:
            start = time.time()
            try:
                return inner(progress, text, work)
            finally:
                phases.append({"name": text, "start": start, "end": time.time()})

        Progress.timed = timed  # type: ignore[method-assign]

    def report(self, wall: float, import_s: float) -> dict[str, Any]:
        # the outermost phases only (a phase may run inside another)
        phases: list[dict[str, Any]] = []
        for p in sorted(self.phases, key=lambda p: p["start"]):
            if not any(q["start"] <= p["start"] and p["end"] <= q["end"] for q in phases):
                phases.append(p)

        def phase_of(t: float) -> str | None:
            for p in phases:
                if p["start"] <= t <= p["end"]:
                    return p["name"]
            return None

        fields = ("trace_s", "lower_s", "compile_s", "cache_read_s")
        rows: list[dict[str, Any]] = [
            {"name": p["name"], "start_s": p["start"] - T0, "seconds": p["end"] - p["start"],
             **dict.fromkeys(fields, 0.0)}
            for p in phases
        ]  # fmt: skip
        outside: dict[str, Any] = {"name": "outside the phases", **dict.fromkeys(fields, 0.0)}
        by_name = {r["name"]: r for r in rows}
        for field, start, end, _ in self.spans:
            name = phase_of(start)
            target = by_name.get(name) if name is not None else outside
            (target or outside)[field] += end - start
        programs = []
        for m in self.modules:
            # the wrapped call is XLA's compilation, or the read of its persistent cache
            inside = [s for s in self.spans if m["start"] <= s[1] and s[2] <= m["end"]]
            cached = any(f == "cache_read_s" for f, *_ in inside)
            name = _bare(m["name"])
            before = [s for s in self.spans if s[2] <= m["start"] + 1e-3 and s[3] == name]
            trace = [s for s in before if s[0] == "trace_s"]
            lower = [s for s in before if s[0] == "lower_s"]
            programs.append(
                {"name": name, "phase": phase_of(m["start"]), "ops": m["ops"],
                 "trace_s": trace[-1][2] - trace[-1][1] if trace else 0.0,
                 "lower_s": lower[-1][2] - lower[-1][1] if lower else 0.0,
                 "compile_s": 0.0 if cached else m["end"] - m["start"],
                 "cache_read_s": m["end"] - m["start"] if cached else 0.0, "cached": cached}
            )  # fmt: skip
        totals = {f: sum(e - s for g, s, e, _ in self.spans if g == f) for f in fields}
        totals["programs"] = len(programs)
        totals["ops"] = sum(p["ops"] or 0 for p in programs)
        return {"wall_s": wall, "import_s": import_s, "phases": rows, "outside": outside,
                "programs": programs, "totals": totals}  # fmt: skip


def _module_name(computation: Any) -> str:
    try:
        from jax._src.lib.mlir import ir

        return ir.StringAttr(computation.operation.attributes["sym_name"]).value
    except Exception:  # noqa: BLE001 -- a name is a nicety
        return "?"


def _count_ops(computation: Any) -> int | None:
    """The number of operations in an MLIR module (every nesting level)."""
    try:
        from jax._src.lib.mlir import ir

        count = [0]

        def visit(op: Any) -> Any:
            count[0] += 1
            return ir.WalkResult.ADVANCE

        computation.operation.walk(visit)
        return count[0] - 1  # the module itself
    except Exception:  # noqa: BLE001 -- no walk in this MLIR binding: no size
        return None


def _cpu_devices() -> None:
    """One XLA CPU device per core (at most 8, or ``ARMCTL_CPU_DEVICES``), as the ``armctl``
    console script sets before JAX starts (``armctl.cli.main``), so that the profiled run
    compiles what the command compiles."""
    import os

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    try:
        n = int(os.environ.get("ARMCTL_CPU_DEVICES", min(cores or 1, 8)))
    except ValueError:
        n = 1
    flags = os.environ.get("XLA_FLAGS", "")
    if n >= 2 and "xla_force_host_platform_device_count" not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} --xla_force_host_platform_device_count={n}".strip()


def main(argv: list[str]) -> int:
    """Profile ``armctl ARGS`` (``argv`` = [OUT.json, *ARGS]); the command's exit status."""
    import os
    import runpy

    out, args = argv[0], argv[1:]
    _cpu_devices()
    t = time.time()
    import jax  # noqa: F401

    import_s = time.time() - t
    recorder = Recorder()
    recorder.install()
    devnull = open(os.devnull, "w")  # noqa: SIM115
    stdout, sys.stdout = sys.stdout, devnull
    sys.argv = ["armctl", *args]
    code = 0
    try:  # the command as its console script runs it
        runpy.run_module("armctl.cli.main", run_name="__main__")
    except SystemExit as exit_:
        code = int(exit_.code or 0)
    finally:
        sys.stdout = stdout
        devnull.close()
    wall = time.time() - T0
    record = {"exit": code, "args": args, **recorder.report(wall, import_s)}
    with open(out, "w", encoding="utf-8") as f:
        json.dump(record, f, indent=1)
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
