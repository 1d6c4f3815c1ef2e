"""A suite module like ``armctl.bench.workloads.suite``, with trivial workloads, for the tests
of the harness and of ``armctl bench``."""

import types

import numpy as np

from armctl.bench import Budget, Entry, Workload

FAST = Budget(seconds=0.01, min_repeats=2, max_repeats=3)


def max_dev(out, outs):
    return float(np.max(np.abs(np.asarray(out) - np.asarray(outs["armctl"]))))


def counting(value, calls):
    def prepare():
        def fn():
            calls.append(1)
            return value

        return fn

    return prepare


def fake_suite(peer_offset: float = 0.0) -> types.ModuleType:
    """A suite module like armctl.bench.workloads.suite, with trivial workloads."""
    mod = types.ModuleType("fake_suite")
    ref = np.linspace(0.0, 1.0, 5)

    def workloads(quick, keys):
        out = []
        for k in keys:
            entries = [
                Entry("armctl", lambda: lambda: ref, kind="armctl"),
                Entry("peer", lambda: lambda: ref + peer_offset, check=max_dev, tolerance=1e-9),
            ]
            if k == "W7":
                out += [Workload(k, f"size {s}", entries, size=f"n{s}") for s in (1, 10)]
            else:
                out.append(Workload(k, f"fake {k}", entries))
        return out

    mod.budget = lambda quick: FAST
    mod.workloads = workloads
    mod.targets = lambda results: [
        {"workload": "W1", "target": "peer / armctl >= 1", "value": 1.0, "met": True}
    ]
    return mod


def is_stats(rec):
    return {"median_s", "min_s", "max_s"} <= set(rec)
