"""One browser tab of the studio: its scenario, its controls, its runs and its panels.

Every tab has its own :class:`Session` (viser gives each client its own GUI and scene), so
two tabs edit two scenarios at once; their jobs share the worker, each tab's newer request
superseding only its own older one.  An edit changes the session's scenario table and
asks the worker for a run; the answer updates the 3-D view, every chart, the metrics and
the claims together.
"""

import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from . import _panels
from ._controls import bound_warning, gain_controls, setting_controls
from ._document import Document, default_save_path, open_document, save, scenario_of, with_value
from ._form import Entry
from ._scene import ArmScene
from ._worker import Job

SPEEDS = ("0.25x", "0.5x", "1x", "2x", "4x")
FPS = 30.0
#: a run pending this long shows its progress (bar, phase and time), s; a quicker one
#: changes nothing on the page until its answer, which leaves the browser's time to draw it
SLOW_RUN = 0.5


class Session:
    """The studio in one tab (``client``: a viser ``ClientHandle``; ``app``: the
    :class:`~armctl.studio._app.Studio` holding the worker and the scenario list)."""

    def __init__(self, app, client, scenario: str) -> None:
        self.app, self.client, self.gui = app, client, client.gui
        self.lock = threading.RLock()
        self.runs = 0
        self.answer: dict | None = None
        self.pinned: dict | None = None
        self.batch: dict | None = None
        self.scene: ArmScene | None = None
        self.plots: dict[str, Any] = {}
        self.playing = False
        self.frame = 0
        self.closed = False
        self.pending_since: float | None = None
        self.phase = ""
        self.open(scenario)
        self._player = threading.Thread(target=self._play_loop, daemon=True)
        self._player.start()

    # -- opening a scenario ------------------------------------------------------------

    def open(self, scenario: str) -> None:
        with self.lock:
            self.doc: Document = open_document(scenario)
            self.raw = self.doc.raw
            self.scn = scenario_of(self.doc, self.raw)
            for origin in self.scn.code:  # code from a scenario is said, as armctl run says it
                print(f"armctl studio: {self.doc.name} imports code from {origin}", file=sys.stderr)
            self.bound: list[float] | None = None
            self.answer = self.pinned = self.batch = None
            #: the preview's state: "ask" (drawn for each run), "prepare" (its structure to be
            #: compiled after the next exact run) or "none" (this scenario has none)
            self.preview, self.no_preview = "prepare", ""
            self.shown = 0  # the number of the last run whose exact answer is drawn
            self.previews = 0  # how many previews were drawn (for tests)
            self._build_gui()
            self._ask_bound()
            self.request("opened")

    def _build_gui(self) -> None:
        gui = self.gui
        gui.reset()
        self.plots = {}
        self.entries: dict[str, Entry] = {}
        scn = self.scn
        entry = scn.controller_type
        law = entry.cls.law or entry.doc
        self.title = gui.add_markdown(f"**{self.doc.name}**: {scn.description}  \n*{law}*")
        self.status = gui.add_markdown("starting ...")
        self.progress = gui.add_progress_bar(0.0, animated=True, visible=False)
        with gui.add_folder("Scenario"):
            self.picker = gui.add_dropdown("scenario", self.app.scenario_choices(),
                                           initial_value=self.app.choice_of(self.doc))  # fmt: skip
            self.picker.on_update(self._pick)
            gui.add_button("Reset to the scenario's values").on_click(lambda _: self._reset())
            self.save_path = gui.add_text("save as", str(self._default_save()))
            gui.add_button("Save as scenario").on_click(lambda _: self._save())
            self.c_dir = gui.add_text("C into", str(self.app.folder / f"{self.doc.name}-c"))
            gui.add_button("Export C").on_click(lambda _: self._export_c())
        self.gains_folder = gui.add_folder("Gains")
        with self.gains_folder:
            self.gains_note = gui.add_markdown("reading the law's declaration ...")
            self.bound_note = gui.add_markdown("", visible=False)
        with gui.add_folder("Reference, initial state, duration (slow)", expand_by_default=False):
            gui.add_markdown("*Slow controls: a new duration or reference may compile a new "
                             "program or a new saturation bound; each applies when changed.*")  # fmt: skip
            for c in setting_controls(scn, self.raw):
                self._entry(c)
        with gui.add_folder("Compare"):
            gui.add_button("Pin this run as A").on_click(lambda _: self._pin(True))
            gui.add_button("Clear the pin").on_click(lambda _: self._pin(False))
            gui.add_markdown("*Batch: a gain's range as one vmapped sweep, overlaid.*")
            self.batch_gain = gui.add_dropdown("gain", ("-",), initial_value="-")
            self.batch_lo = gui.add_number("from", 1.0)
            self.batch_hi = gui.add_number("to", 2.0)
            self.batch_n = gui.add_number("runs", 5, min=2, max=32, step=1)
            gui.add_button("Run the batch").on_click(lambda _: self._run_batch())
        with gui.add_folder("Playback"):
            self.play = gui.add_button("Play / pause")
            self.play.on_click(lambda _: self._toggle_play())
            self.time = gui.add_slider("t [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0)
            self.time.on_update(self._scrub)
            self.speed = gui.add_dropdown("speed", SPEEDS, initial_value="1x")
        panel = gui.add_panel()
        with panel.add_tab("Signals"):
            self.signals_box = gui.add_folder("Charts", expand_by_default=True)
        with panel.add_tab("Metrics"):
            self.metrics_md = gui.add_markdown("no run yet")
            gui.add_markdown("**Exact record** (what `armctl run` writes to metrics.json):")
            self.record_md = gui.add_markdown("")
        with panel.add_tab("Thesis"):
            self.claims_md = gui.add_markdown("")
        with panel.add_tab("Batch"):
            self.batch_box = gui.add_folder("Batch overlay", expand_by_default=True)
            with self.batch_box:
                gui.add_markdown("*No batch yet (Compare, Run the batch).*")
        panel.dock_left()
        panel.set_width(560)

    def _default_save(self) -> Path:
        # a scenario of the current folder is saved beside it (its files stay in its tree)
        folder = self.doc.folder if self.app.is_local(self.doc.path) else self.app.folder
        return default_save_path(self.doc, folder)

    def _entry(self, c) -> Entry:
        from ._document import value_at

        value = value_at(self.raw, self.scn.data, c.section, c.key)
        if c.index is not None:
            value = self.scn.data[c.section][c.key][c.index]
        e = Entry(self.gui, c, value, self._changed, self._refused)
        self.entries[c.name] = e
        return e

    def _ask_bound(self) -> None:
        self._submit("bound", {}, self._on_bound)

    def _on_bound(self, ans: dict) -> None:
        if ans.get("superseded"):
            return
        with self.lock:
            self.bound = ans.get("bound")
            self._build_gains()

    def _build_gains(self) -> None:
        for name in [k for k in self.entries if k.startswith("controller.")]:
            self.entries.pop(name).remove()
        controls = gain_controls(self.scn, self.raw, self.bound)
        self.gains_note.content = (
            f"*{len(controls)} parameters of `{self.scn.data['controller']['type']}`, ranges "
            "and units from the law's declaration.*"
        )
        with self.gains_folder:
            for c in controls:
                self._entry(c)
        numeric = [c.name for c in controls if c.kind == "number"]
        if numeric:
            self.batch_gain.options = tuple(numeric)
            self.batch_gain.value = numeric[0]
            self._batch_defaults(numeric[0])
            self.batch_gain.on_update(lambda e: self._batch_defaults(self.batch_gain.value))
        self._bound_check()

    # -- edits -------------------------------------------------------------------------

    def _changed(self, c, value) -> None:
        with self.lock:
            self.raw = with_value(self.raw, self.scn.data, c.section, c.key, c.index, value)
            try:
                self.scn = scenario_of(self.doc, self.raw)
            except Exception as err:  # an ArmctlError: the value stays, the run is refused
                self._notify("refused", str(err), "red")
                return
            self._bound_check()
            if c.section == "reference" or (c.section == "initial" and self.bound is not None):
                self._ask_bound()
            why = " (slow: a new program)" if c.static else ""
            self.request(f"{c.label} = {value}{why}")

    def _refused(self, c, message: str) -> None:
        self._notify("refused", message, "red")

    def _bound_check(self) -> None:
        warns = [
            bound_warning(e.c, float(e.value))
            for e in self.entries.values()
            if e.c.bound is not None
        ]
        warns = [w for w in warns if w]
        self.bound_note.content = "\n\n".join(f"**⚠ {w}**" for w in warns)
        self.bound_note.visible = bool(warns)

    def _reset(self) -> None:
        with self.lock:
            self.raw = self.doc.raw
            self.scn = scenario_of(self.doc, self.raw)
            for e in self.entries.values():
                c = e.c
                from ._document import value_at

                v = value_at(self.raw, self.scn.data, c.section, c.key)
                e.set(self.scn.data[c.section][c.key][c.index] if c.index is not None else v)
            self._bound_check()
            self._ask_bound()
            self.request("reset")

    def _pick(self, event) -> None:
        if event.client is None:
            return
        try:
            self.open(self.app.scenario_of_choice(self.picker.value))
        except Exception as err:  # noqa: BLE001  (an ArmctlError: say it, keep the page)
            self._notify("cannot open", str(err), "red")

    # -- runs --------------------------------------------------------------------------

    def _submit(self, name: str, extra: dict, done, progress=None, lane: str = "") -> None:
        kwargs = {"doc_name": self.doc.name, "doc_path": str(self.doc.path), "raw": self.raw}
        kwargs.update(extra)
        self.app.runner.submit(Job((self.client.client_id, lane or name), name, kwargs, done,
                                   progress))  # fmt: skip

    def request(self, why: str) -> None:
        """Ask for a run of the current table (``why``: what changed), and for its preview
        first (:mod:`armctl.studio._preview`) where the scenario's loop is compiled.  The
        progress shows once the run has taken :data:`SLOW_RUN` s."""
        self.runs += 1
        n, t0 = self.runs, time.monotonic()
        self.pending_since, self.phase = t0, why
        self.pending_text = f"run {n}: {why} ..."
        if self.preview == "ask":
            self._submit("preview", {"compile": False}, lambda ans: self._on_preview(n, t0, ans))
        self._submit("run", {}, lambda ans: self._on_run(n, t0, ans), self._on_progress)

    def _on_preview(self, n: int, t0: float, ans: dict) -> None:
        if ans.get("superseded") or self.closed:
            return
        with self.lock:
            if "unavailable" in ans:
                if ans.get("later"):
                    self.preview = "prepare"
                elif ans.get("never"):
                    self.preview, self.no_preview = "none", ans["unavailable"]
                return
            if n != self.runs or self.shown >= n or "signals" not in ans:
                return  # a newer request, or the exact run is drawn already
            # the label stays while the exact run is pending (the progress adds to it)
            self.pending_text = (f"run {n}: {ans['label']} ({time.monotonic() - t0:.2f} s); "
                                 "the exact run follows")  # fmt: skip
            with self.client.atomic():
                self._status(self.pending_text)
                self._show(ans)
            self.previews += 1

    def _on_progress(self, text: str) -> None:
        self.phase = text

    def _on_run(self, n: int, t0: float, ans: dict) -> None:
        if ans.get("superseded") or self.closed:
            return
        with self.lock:
            self.pending_since = None
            self.shown = n
            if self.progress.visible:
                self.progress.visible = False
            wall = time.monotonic() - t0
            if "refused" in ans:
                self._status(f"run {n}: refused: {ans['refused']}")
                return
            if "failed" in ans:
                last = ans["failed"].strip().splitlines()[-1]
                self._status(f"run {n}: failed (a defect of armctl, please report it): {last}")
                return
            self.answer = ans
            m = ans["metrics"]
            if ans["ok"]:
                text = f"completed in {wall:.2f} s"
            else:
                what, _, why = _panels.outcome(ans["status"], m, ans["error"]).partition(": ")
                text = f"**⚠ {what}**" + (f": {why}" if why else "")
            claims = _panels.claims_table(self.doc.name, m)
            # one message group: the page applies the run's updates in one render
            with self.client.atomic():
                self._status(f"run {n}: {text}")
                if ans.get("frames") is not None:
                    self._show(ans)
                self.metrics_md.content = _panels.metrics_table(m)
                self.record_md.content = _panels.metrics_json(m)
                self.claims_md.content = (
                    claims or "*No claims of the reproduction registry read this scenario.*"
                )
            if self.preview == "prepare" and ans["ok"]:
                # compiled once the page has its run, so that it delays no first answer; in
                # a lane of its own, so that a move's preview does not supersede it (a
                # superseded job running past KILL_AFTER would stop the worker)
                self.preview = "ask"
                self._submit("preview", {}, lambda a: self._on_preview(n, t0, a), lane="compile")

    def _show(self, ans: dict) -> None:
        frames = ans["frames"]
        if self.scene is None or self.scene.frames["chain"].shape[1:] != frames["chain"].shape[1:]:
            self.scene = ArmScene(self.client.scene, frames)
            self._aim(frames)
        else:
            self.scene.frames = frames
            self.scene.trail.points = np.stack([frames["tool"][:-1], frames["tool"][1:]], 1).astype(
                np.float32
            )
        target = self.scn.data["controller"].get("target")
        if ans["frames"]["reference_path"] is None and target is not None:
            self.scene.set_target(list(target)[:3] + [0.0] * (3 - len(list(target)[:3])))
        self.scene.set_pinned(self.pinned["frames"] if self.pinned else None)
        t = frames["t"]
        self.time.max = float(t[-1]) if len(t) > 1 else 1.0
        self.time.step = max(float(t[-1] - t[0]) / max(len(t) - 1, 1), 1e-3)
        self.frame = min(self.frame, len(t) - 1)
        self.scene.show(self.frame)
        if ans.get("signals") is not None:
            self._draw_plots(ans)

    def _aim(self, frames: dict) -> None:
        """Look at the arm from the front right, far enough to see its whole run."""
        pts = frames["chain"].reshape(-1, 3)
        centre = 0.5 * (pts.max(axis=0) + pts.min(axis=0))
        size = self.scene.size if self.scene is not None else 1.0
        cam = self.client.camera
        cam.up_direction = (0.0, 0.0, 1.0)
        cam.position = tuple(map(float, centre + size * np.array([1.1, -1.5, 0.8])))
        cam.look_at = tuple(map(float, centre))

    def _draw_plots(self, ans: dict) -> None:
        for p in _panels.plots(
            ans, self.pinned if self.pinned and self.pinned.get("signals") is not None else None
        ):
            opts = p.options()
            h = self.plots.get(p.key)
            if h is not None and len(h.series) == len(opts["series"]):
                # only the data where the rest holds: a new series or scale rebuilds the chart
                h.data = opts["data"]
                if tuple(h.series) != tuple(opts["series"]):
                    h.series = opts["series"]
                shown = tuple(h.scales["y"]["range"])
                yrange = _panels.next_range(shown, p.yrange)
                if yrange != shown:
                    h.scales = {**opts["scales"], "y": {"auto": False, "range": list(yrange)}}
                continue
            if h is not None:
                h.remove()
            with self.signals_box:
                self.plots[p.key] = self.gui.add_uplot(**opts, order=list(_ORDER).index(p.key))

    def _pin(self, on: bool) -> None:
        with self.lock:
            self.pinned = self.answer if on else None
            if self.answer is not None and self.answer.get("frames") is not None:
                self._show(self.answer)

    def _batch_defaults(self, name: str) -> None:
        e = self.entries.get(name)
        if e is not None:
            self.batch_lo.value = float(f"{float(e.value) * 0.5:.4g}")
            self.batch_hi.value = float(f"{float(e.value) * 1.5:.4g}")

    def _run_batch(self) -> None:
        e = self.entries.get(self.batch_gain.value)
        if e is None:
            return
        lo, hi, n = float(self.batch_lo.value), float(self.batch_hi.value), int(self.batch_n.value)
        for x in (lo, hi):
            why = _check(e, x)
            if why:
                self._notify("refused", why, "red")
                return
        c = e.c
        full = list(self.scn.data["controller"][c.key]) if c.index is not None else None
        values, labels = [], []
        for x in np.linspace(lo, hi, max(2, n)):
            x = float(f"{x:.6g}")
            if full is not None:
                v = list(full)
                v[int(c.index)] = x  # type: ignore[arg-type]
                if v and isinstance(v[0], list):  # a full matrix: not swept entry-wise
                    return
                values.append(v)
            else:
                values.append(x)
            labels.append(f"{c.label}={x:.4g}")
        self._status(f"batch of {len(values)} runs over {c.label} ...")
        self._submit("batch", {"key": c.key, "values": values, "labels": labels}, self._on_batch)

    def _on_batch(self, ans: dict) -> None:
        if ans.get("superseded") or self.closed:
            return
        if "refused" in ans or "failed" in ans:
            self._notify("batch refused", str(ans.get("refused") or ans.get("failed")), "red")
            return
        p = _panels.batch_plot(ans["members"], self.answer)
        h = self.plots.pop("batch", None)
        if h is not None:
            h.remove()
        with self.batch_box:
            self.plots["batch"] = self.gui.add_uplot(**p.options())
        self._notify("batch", f"{len(ans['members'])} runs overlaid (tab Batch)", "blue")

    # -- save and export ---------------------------------------------------------------

    def _save(self) -> None:
        try:
            path, warns = save(self.doc, self.raw, self.save_path.value)
        except Exception as err:  # noqa: BLE001  (an ArmctlError: say it)
            self._notify("not saved", str(err), "red")
            return
        body = f"wrote {path}; `armctl run {path}` reproduces this run"
        if warns:
            body += "\n\n" + "\n\n".join(f"⚠ {w}" for w in warns)
        self.saved = path
        self._notify("saved", body, "yellow" if warns else "green")
        self.save_path.value = str(self._default_save())

    def _export_c(self) -> None:
        out = Path(self.c_dir.value).expanduser()
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            self._notify("Export C", f"cannot make {out}: {err}", "red")
            return
        self._notify("Export C", f"generating C for the current gains into {out} ...", "blue")

        def done(ans):
            if ans.get("superseded"):
                return
            if "files" in ans:
                self._notify("Export C", "wrote " + ", ".join(ans["files"]), "green")
            else:
                self._notify("Export C failed", str(ans.get("refused") or ans.get("failed")), "red")

        self._submit("codegen", {"out_dir": str(out)}, done)

    # -- playback and status -----------------------------------------------------------

    def _toggle_play(self) -> None:
        self.playing = not self.playing

    def _scrub(self, event) -> None:
        if event.client is None or self.scene is None:
            return
        t = self.scene.frames["t"]
        self.frame = int(np.searchsorted(t, float(self.time.value)).clip(0, len(t) - 1))
        self.scene.show(self.frame)

    def _play_loop(self) -> None:
        said = ""
        while not self.closed:
            time.sleep(1.0 / FPS)
            since = self.pending_since
            if since is not None and time.monotonic() - since > SLOW_RUN:
                if not self.progress.visible:
                    self.progress.visible = True
                    self._status(self.pending_text)
                text = f"{self.phase} ({time.monotonic() - since:.1f} s)"
                if text != said:  # a change of the page is a repaint: only when it reads new
                    self._status(text, keep=True)
                    said = text
            if not self.playing or self.scene is None:
                continue
            with self.lock:
                t = self.scene.frames["t"]
                speed = float(self.speed.value.rstrip("x"))
                now = float(t[self.frame]) + speed / FPS
                if now > t[-1]:
                    now, self.playing = float(t[-1]), False
                self.frame = int(np.searchsorted(t, now).clip(0, len(t) - 1))
                self.scene.show(self.frame)
                self.time.value = float(t[self.frame])

    def _status(self, text: str, keep: bool = False) -> None:
        if not keep:
            self.last_status = text
            self.status.content = text
        else:
            self.status.content = f"{self.last_status}  \n*{text}*"

    def _notify(self, title: str, body: str, color: str) -> None:
        self.client.add_notification(title, body, color=color, auto_close_seconds=12.0)

    def close(self) -> None:
        self.closed = True


_ORDER = ("errors", "torques", "storage", "balance", "task")


def _check(entry: Entry, x: float) -> str:
    from ._controls import check_number

    return check_number(entry.c, x)
