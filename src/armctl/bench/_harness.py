"""The benchmark harness: timing, peer agreement, peak memory and the JSON record.

A :class:`Workload` is one fixed task (``key`` "W1" ... "W10", optionally a ``size`` label for
the growth curves of W7) run by several :class:`Entry` objects: armctl first, then every
peer.  For each entry the harness

1. calls ``prepare()`` (imports, model building, compilation: not timed).  A peer that cannot
   run here raises :class:`Skip` (or ``ImportError``) and is reported as skipped, with why;
2. calls the returned function once (warm-up) and, for a peer, runs ``check(output, outputs)``
   against the outputs of the entries before it (armctl's): the largest deviation of the
   peer's closed-loop trajectory or kernel values.  Above ``tolerance`` the peer is reported
   as ``"disagrees"`` and **not timed**: a faster wrong answer does not count;
3. times ``repeats`` further calls (wall clock, ``time.perf_counter``), or for a latency entry
   (``calls > 0``) times each of ``calls`` single calls, and records the peak resident memory
   of the process during them (Linux ``VmHWM``, reset through ``/proc/self/clear_refs``).

An entry's function may return :class:`Measured` to report a time it measured itself (a
subprocess's wall time, say, excluding its set-up) and a peak memory of its own.
"""

import math
import os
import statistics
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

#: status of an entry in the record
OK, SKIPPED, DISAGREES, FAILED = "ok", "skipped", "disagrees", "failed"


class Skip(Exception):
    """Raised by ``prepare`` (or the first call) when a peer cannot run here; the text says why."""


@dataclass
class Measured:
    """A result that carries its own timing (seconds) and optionally its own peak memory and
    ``extra`` fields for the record (those of the last timed call are kept)."""

    value: Any = None
    seconds: float | None = None
    peak_rss_mb: float | None = None
    extra: dict[str, Any] | None = None


@dataclass
class Prepared:
    """What ``prepare`` may return instead of a bare function: the timed ``fn`` and an
    untimed ``output()`` giving the value the agreement check compares (default: the value
    of the warm-up call)."""

    fn: Callable[[], Any]
    output: Callable[[], Any] | None = None


@dataclass
class Entry:
    """One tool's implementation of a workload.

    ``prepare() -> fn``; ``fn()`` is what is timed.  ``check(output, outputs) -> deviation``
    compares this entry's output with those of the entries before it (``outputs[name]``).
    ``per``: how many runs or evaluations one call does (``per_run_s`` = median / per).
    ``calls``: a latency entry, timed call by call ``calls`` times (median, p99).
    ``repeats``: fixed number of timed calls (default: from the time budget).
    ``first_call_counts``: the entry compiles nothing (or next to nothing beside its run), so
    its warm-up call is a fair sample; with ``repeats=1``, or when that call alone exceeds the
    budget and the budget asks for one slow repeat, it is the one timed sample (saves a slow
    run's second call).
    """

    name: str
    prepare: Callable[[], "Callable[[], Any] | Prepared"]
    check: Callable[[Any, Mapping[str, Any]], float] | None = None
    tolerance: float = 0.0
    per: int = 1
    calls: int = 0
    repeats: int | None = None
    kind: str = "peer"  # "armctl", "armctl-variant" or "peer"
    note: str = ""
    first_call_counts: bool = False


@dataclass
class Workload:
    key: str
    title: str
    entries: list[Entry]
    size: str | None = None  # W7: one workload per size, nested under the key
    note: str = ""
    #: what the entries share is released after the last of them (W8's browser and studio)
    close: Callable[[], None] | None = None


@dataclass
class Budget:
    """How many timed repeats: enough to fill ``seconds``, within [min_repeats, max_repeats]."""

    seconds: float = 3.0
    min_repeats: int = 3
    max_repeats: int = 20
    min_repeats_slow: int = 1  # when one call alone exceeds ``seconds``
    deadline: float | None = None  # time.monotonic() after which no workload is started

    def repeats(self, first_call_s: float) -> int:
        if first_call_s >= self.seconds:
            return self.min_repeats_slow
        n = int(self.seconds / max(first_call_s, 1e-9))
        return max(self.min_repeats, min(self.max_repeats, n))


def _peak_reset() -> None:
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


def _status_kb(field_name: str) -> float | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(field_name + ":"):
                    return float(line.split()[1])
    except OSError:
        return None
    return None


def peak_rss_mb() -> float | None:
    """Peak resident memory of this process since the last reset (``VmHWM``), MiB."""
    kb = _status_kb("VmHWM")
    return None if kb is None else kb / 1024.0


def one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    msg = text[0] if text else ""
    return f"{type(err).__name__}: {msg}" if not isinstance(err, Skip) else msg


def stats(samples: list[float], per: int = 1) -> dict[str, Any]:
    """median/min/max/mean (and p99 for many samples) of timed samples, seconds."""
    out: dict[str, Any] = {
        "median_s": statistics.median(samples),
        "min_s": min(samples),
        "max_s": max(samples),
        "mean_s": statistics.fmean(samples),
        "n": len(samples),
    }
    if len(samples) >= 20:
        ordered = sorted(samples)
        out["p99_s"] = ordered[min(len(ordered) - 1, math.ceil(0.99 * len(ordered)) - 1)]
    if per != 1:
        out["per"] = per
        out["per_run_s"] = out["median_s"] / per
    return out


def _empty(status: str, reason: str, **extra) -> dict[str, Any]:
    return {
        "median_s": None,
        "min_s": None,
        "max_s": None,
        "status": status,
        "reason": reason,
        **extra,
    }


def _seconds(result: Any, wall: float) -> float:
    if isinstance(result, Measured) and result.seconds is not None:
        return float(result.seconds)
    return wall


def _value(result: Any) -> Any:
    return result.value if isinstance(result, Measured) else result


def run_entry(entry: Entry, outputs: dict[str, Any], budget: Budget) -> dict[str, Any]:
    """Prepare, warm up, check and time one entry; its record (never raises for the entry's
    own errors: they become ``skipped`` or ``failed``)."""
    try:
        made = entry.prepare()
        prepared = made if isinstance(made, Prepared) else Prepared(made)
        fn = prepared.fn
        if entry.first_call_counts:
            _peak_reset()
        t0 = time.perf_counter()
        first = fn()
        first_s = _seconds(first, time.perf_counter() - t0)
        first_extra = first.extra if isinstance(first, Measured) else None
        if prepared.output is not None:
            first = prepared.output()
    except (Skip, ImportError) as err:
        return _empty(SKIPPED, one_line(err))
    except Exception as err:  # a peer's own failure is reported, the bench goes on
        return _empty(FAILED, one_line(err))
    record: dict[str, Any] = {}
    if entry.check is not None:
        try:
            dev = float(entry.check(_value(first), outputs))
        except Exception as err:
            return _empty(FAILED, f"agreement check: {one_line(err)}")
        record.update(max_deviation=dev, tolerance=entry.tolerance)
        if not (dev <= entry.tolerance):  # NaN disagrees too
            return _empty(
                DISAGREES,
                f"max deviation {dev:.3g} from armctl exceeds the tolerance {entry.tolerance:.3g}",
                max_deviation=dev,
                tolerance=entry.tolerance,
            )
    outputs[entry.name] = _value(first)
    samples: list[float] = []
    extra: dict[str, Any] = dict(first_extra or {})
    own_peak: list[float] = []
    slow = entry.repeats is None and first_s >= budget.seconds and budget.min_repeats_slow <= 1
    reuse = entry.first_call_counts and entry.calls == 0 and (slow or entry.repeats == 1)
    if not reuse:
        _peak_reset()
    try:
        if reuse:
            samples.append(first_s)
        elif entry.calls > 0:
            for _ in range(entry.calls):
                t0 = time.perf_counter()
                r = fn()
                samples.append(_seconds(r, time.perf_counter() - t0))
        else:
            n = entry.repeats
            while n is None or len(samples) < n:
                t0 = time.perf_counter()
                r = fn()
                samples.append(_seconds(r, time.perf_counter() - t0))
                if isinstance(r, Measured) and r.peak_rss_mb is not None:
                    own_peak.append(r.peak_rss_mb)
                if isinstance(r, Measured) and r.extra:
                    extra = dict(r.extra)
                if n is None:  # the warm-up may have compiled: size the run by a warm call
                    n = budget.repeats(samples[0] if not entry.first_call_counts else first_s)
    except Exception as err:
        return _empty(FAILED, one_line(err))
    peak = max(own_peak) if own_peak else peak_rss_mb()
    record = {**stats(samples, entry.per), **record, **extra, "peak_rss_mb": peak, "status": OK}
    if entry.note:
        record["note"] = entry.note
    return record


def run_workload(
    workload: Workload,
    budget: Budget,
    progress: Callable[[str], None] | None = None,
    started: bool = False,
) -> dict[str, dict[str, Any]]:
    """Every entry of one workload; ``{name: record}`` with ``ratio_to_armctl`` filled in.
    ``started``: another size of this workload ran before (the time budget does not stop it)."""
    if not started and budget.deadline is not None and time.monotonic() > budget.deadline:
        reason = "not started: past the time budget of this run (--quick)"
        if progress:
            progress(f"{workload.key}{f' [{workload.size}]' if workload.size else ''}: {reason}")
        return {e.name: _empty(SKIPPED, reason) for e in workload.entries}
    try:
        records = _run_entries(workload, budget, progress)
    finally:
        if workload.close is not None:
            workload.close()
    base = next((r for e, r in zip(workload.entries, records.values()) if e.kind == "armctl"), None)
    if base is not None and base.get("median_s"):
        for rec in records.values():
            if rec.get("median_s") is not None:
                rec["ratio_to_armctl"] = rec["median_s"] / base["median_s"]
    return records


def _run_entries(
    workload: Workload, budget: Budget, progress: Callable[[str], None] | None
) -> dict[str, dict[str, Any]]:
    outputs: dict[str, Any] = {}
    records: dict[str, dict[str, Any]] = {}
    armctl_ok = True
    for entry in workload.entries:
        label = workload.key + (f" [{workload.size}]" if workload.size else "")
        if progress:
            progress(f"{label} {entry.name} ...")
        if entry.kind == "peer" and not armctl_ok:
            rec = _empty(SKIPPED, "armctl's own run did not complete: nothing to compare with")
        else:
            rec = run_entry(entry, outputs, budget)
        records[entry.name] = rec
        if entry.kind == "armctl" and rec["status"] != OK:
            armctl_ok = False
        if progress:
            if rec["status"] == OK:
                tail = f"median {rec['median_s']:.4g} s (n = {rec['n']})"
            else:
                tail = f"{rec['status']}: {rec.get('reason', '')}"
            progress(f"{label} {entry.name}: {tail}")
    return records


def run_suite(
    workloads: list[Workload],
    budget: Budget,
    progress: Callable[[str], None] | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """All workloads; returns (results keyed "W1"... with W7-style sizes nested, load log)."""
    results: dict[str, Any] = {}
    load: dict[str, Any] = {}
    begun: set[str] = set()  # a workload once started runs all its sizes
    for w in workloads:
        before = os.getloadavg()
        records = run_workload(w, budget, progress, started=w.key in begun)
        if any(r.get("status") != SKIPPED for r in records.values()):
            begun.add(w.key)
        after = os.getloadavg()
        slot = results.setdefault(w.key, {})
        tag = w.key if w.size is None else f"{w.key}[{w.size}]"
        load[tag] = {"before": list(before), "after": list(after)}
        if w.size is None:
            slot.update(records)
        else:
            for name, rec in records.items():
                slot.setdefault(name, {})[w.size] = rec
    return results, load
