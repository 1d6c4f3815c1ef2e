"""Sweep members run one by one, each saved as it finishes: nothing finished is lost.

``OUT/members/NNN/metrics.json`` and ``trajectory.npz`` are written atomically when member
NNN finishes.  An interruption (Ctrl-C) or a failing member does not lose the others: the
runner records what finished, what failed and what was not run, and ``armctl run --resume``
reuses every finished member whose resolved scenario is unchanged.
"""

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..._io import json_roundtrip, write_json, write_npz
from ...errors import ArmctlError
from ...progress import Countdown, seconds_text
from ...sim import Trajectory


class MemberStore:
    """The members of one sweep and where they keep their results: each member's label, its
    scenario as it reads back from JSON (normalised once, here) and ``OUT/members/NNN``.

    A member's saved results are read at most once (:meth:`finished` remembers them)."""

    def __init__(
        self, out: Path | None, resume: bool, labels: Sequence[str], scenarios: Sequence[dict]
    ):
        assert len(labels) == len(scenarios), "one label per member scenario"
        self.root = None if out is None else Path(out) / "members"
        self.resume = resume and out is not None
        self.labels = tuple(labels)
        self.scenarios = tuple(json_roundtrip(s) for s in scenarios)
        self._found: dict[int, tuple[dict, dict] | None] = {}

    def __len__(self) -> int:
        return len(self.labels)

    def folder(self, i: int) -> Path:
        assert self.root is not None
        return self.root / f"{i:03d}"

    def finished(self, i: int) -> tuple[dict, dict] | None:
        """The saved (record, arrays) of member ``i`` if resuming and its scenario matches."""
        if not self.resume:
            return None
        if i not in self._found:
            self._found[i] = self._read(i)
        return self._found[i]

    def _read(self, i: int) -> tuple[dict, dict] | None:
        import json
        import zipfile

        f = self.folder(i)
        try:
            record = json.loads((f / "metrics.json").read_text(encoding="utf-8"))
            # opened here: NumPy leaves a file it cannot read open
            with open(f / "trajectory.npz", "rb") as fh, np.load(fh) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, UnicodeDecodeError):
            return None  # missing, truncated or corrupt: the member is simply run again
        if not isinstance(record, dict):
            return None
        same = record.get("member_scenario") == self.scenarios[i]
        # a diverged member is kept as it is: running it again diverges again
        kept = record.get("status") in ("completed", "diverged")
        return (record, arrays) if same and kept else None

    def save(self, i: int, record: dict, arrays: dict) -> None:
        """Member ``i``'s arrays and record (with its scenario), atomically."""
        if self.root is None:  # a run without a results folder keeps its members in memory
            return
        f = self.folder(i)
        f.mkdir(parents=True, exist_ok=True)
        write_npz(f / "trajectory.npz", arrays)
        write_json(f / "metrics.json", {**record, "member_scenario": self.scenarios[i]})


def run_members(
    store: MemberStore,
    run: Callable[[int], tuple[dict, dict]],
    say: Callable[[str], None],
    clock: Callable[[], float] = time.perf_counter,
) -> dict[str, Any]:
    """Run member ``i`` of ``store`` by ``run(i) -> (record, arrays)`` unless already finished.

    After each member, ``say`` gets one line: ``run 3 of 5 (kg=2) finished in 1.2 s; about
    2.4 s left`` (the mean wall time of the members run so far, by ``clock`` in seconds,
    times the members left; a reused member counts as done but not in the mean).

    Returns ``records`` (one per member that has one: finished, resumed or failed),
    ``arrays`` per finished member, ``failed`` (label -> message), ``stopped`` (label ->
    why: a member that ran but did not complete, diverged or stopped by the safety layer;
    its record says so), ``not_run`` (labels) and ``interrupted``.  A failing member (any
    other :class:`ArmctlError`) is recorded and the sweep goes on; Ctrl-C stops it after
    saving what finished.
    """
    records: list[dict] = []
    arrays: dict[int, dict] = {}
    failed: dict[str, str] = {}
    stopped: dict[str, str] = {}
    interrupted = False
    not_run: list[str] = []
    count = Countdown(len(store), clock)
    for i, label in enumerate(store.labels):
        if interrupted:
            not_run.append(label)
            continue
        which = f"run {i + 1} of {len(store)} ({label})"
        saved = store.finished(i)
        if saved is not None:
            count.add(timed=False)
            say(f"{which}: finished earlier, reused (--resume){count.left_text()}")
            rec, arr = saved
            rec = {k: v for k, v in rec.items() if k != "member_scenario"}
            if rec.get("status") != "completed":
                stopped[label] = str(rec.get("error") or rec.get("status"))
            records.append({**rec, "resumed": True})
            arrays[i] = arr
            continue
        count.start()  # the time of this member only, not of loading the reused ones
        try:
            rec, arr = run(i)
        except KeyboardInterrupt:
            interrupted = True
            not_run.append(label)
            continue
        except ArmctlError as err:
            secs = count.add()
            say(f"{which} failed after {seconds_text(secs)}: {err}{count.left_text()}")
            failed[label] = str(err)
            records.append({"label": label, "status": "failed", "error": str(err)})
            if isinstance(err.partial, Trajectory):  # the finite part of a diverged run
                arrays[i] = err.partial.arrays()
            continue
        rec = {"label": label, **rec}
        store.save(i, rec, arr)
        records.append(rec)
        arrays[i] = arr
        secs = count.add()
        status = str(rec.get("status", "completed"))
        if status != "completed":
            stopped[label] = str(rec.get("error") or status)
            status = status.split(" (")[0]  # "stopped by the safety layer (hold)"
        else:
            status = "finished"
        say(f"{which} {status} in {seconds_text(secs)}{count.left_text()}")
    return {
        "records": records,
        "arrays": arrays,
        "failed": failed,
        "stopped": stopped,
        "not_run": not_run,
        "interrupted": interrupted,
    }
