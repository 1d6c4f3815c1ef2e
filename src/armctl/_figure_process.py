"""A helper process that saves matplotlib figures while this process saves others.

Saving a figure as a PNG (its layout, rasterising, compressing) is most of what a run's
figures cost, and it runs on one core.  :func:`save_figures` hands part of the figures,
pickled, to a second Python process that has only matplotlib imported and saves the rest
in this one, so two cores draw at once.  The helper is started early (:func:`start`: it
imports matplotlib while this process imports JAX and runs), kept for the life of this
process (a resident worker's later runs reuse it), runs in its own session (a Ctrl-C at the
terminal is this process's to handle) and ends when this process closes its pipe.  A helper
that fails, or is not wanted (``ARMCTL_FIGURE_PROCESS=0``), leaves its share to this
process: every figure is saved either way, and the files are the same bytes.

Messages: this process sends a pickle (its own figures) prefixed by its length; the helper
answers JSON, so this process never unpickles what another process wrote.

This module imports neither JAX nor matplotlib: the helper starts before either is needed.
"""

import atexit
import json
import os
import pickle
import struct
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any, BinaryIO

#: ``ARMCTL_FIGURE_PROCESS=0`` saves every figure in this process.
ENV = "ARMCTL_FIGURE_PROCESS"
_LENGTH = struct.Struct("<Q")

_helper: "subprocess.Popen[bytes] | None" = None
_lock = threading.Lock()


def wanted() -> bool:
    """Whether figures may be saved in a helper process (not ``ARMCTL_FIGURE_PROCESS=0``)."""
    return os.environ.get(ENV, "1").strip() not in ("0", "false", "no", "off")


def start() -> None:
    """Start this process's helper if it is wanted and not running (returns at once)."""
    global _helper
    if not wanted():
        return
    with _lock:
        if _helper is not None and _helper.poll() is None:
            return
        try:
            _helper = subprocess.Popen(
                [sys.executable, "-m", "armctl._figure_process"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
        except OSError:
            _helper = None
        else:
            atexit.register(_close, _helper)


def _close(helper: "subprocess.Popen[bytes]") -> None:
    """End the helper: its pipe closed, it returns from :func:`serve`."""
    for stream in (helper.stdin, helper.stdout):
        if stream is not None:
            try:
                stream.close()
            except OSError:
                pass
    try:
        helper.wait(timeout=2.0)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()


def save_figure(fig: Any, path: Path) -> None:
    """``fig`` saved to ``path`` atomically (a partial file never has the name)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.partial")
    try:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _cost(fig: Any) -> float:
    """A figure's relative cost to save: its panels (each one's ticks and labels)."""
    return 1.0 + len(fig.axes)


def _split(figures: dict[str, Any]) -> tuple[list[str], list[str]]:
    """The names this process saves and those the helper saves: the costliest first, each
    to the side with less so far (this side starts with the pickling and the hand-over)."""
    mine: list[str] = []
    theirs: list[str] = []
    load = [1.0, 0.0]
    for name in sorted(figures, key=lambda n: -_cost(figures[n])):
        side = 0 if load[0] <= load[1] else 1
        (mine if side == 0 else theirs).append(name)
        load[side] += _cost(figures[name])
    return mine, theirs


def _write(stream: BinaryIO, blob: bytes) -> None:
    stream.write(_LENGTH.pack(len(blob)) + blob)
    stream.flush()


def _read(stream: BinaryIO) -> bytes | None:
    head = stream.read(_LENGTH.size)
    if len(head) < _LENGTH.size:
        return None
    (size,) = _LENGTH.unpack(head)
    blob = stream.read(size)
    return blob if len(blob) == size else None


def _hand_over(jobs: list[tuple[str, Any]]) -> "subprocess.Popen[bytes] | None":
    """Send ``jobs`` to the running helper; the helper, or None if it could not take them."""
    helper = _helper
    if helper is None or helper.poll() is not None or helper.stdin is None:
        return None
    try:
        _write(helper.stdin, pickle.dumps(jobs, protocol=pickle.HIGHEST_PROTOCOL))
    except (OSError, pickle.PicklingError, TypeError, AttributeError):
        return None
    return helper


def _answer(helper: "subprocess.Popen[bytes]") -> set[str]:
    """The paths the helper says it saved (none if it failed or went away)."""
    assert helper.stdout is not None
    try:
        blob = _read(helper.stdout)
        reply = json.loads(blob) if blob is not None else {}
    except (OSError, ValueError):
        reply = {}
    return set(reply.get("saved", []))


def save_figures(figures: dict[str, Any], folder: Path, *, parallel: bool = True) -> list[str]:
    """Save each figure into ``folder`` under its name; the names, in ``figures``' order.

    With ``parallel`` and a helper running (:func:`start`), part of them is saved there at
    the same time; what the helper does not confirm is saved here."""
    folder = Path(folder)
    mine, theirs = list(figures), list[str]()
    if parallel and len(figures) > 1 and wanted():
        start()
        with _lock:
            mine, theirs = _split(figures)
            helper = _hand_over([(str(folder / n), figures[n]) for n in theirs])
            if helper is None:
                mine, theirs = list(figures), []
            for name in mine:
                save_figure(figures[name], folder / name)
            if theirs:
                assert helper is not None
                saved = _answer(helper)
                for name in theirs:
                    if str(folder / name) not in saved:
                        save_figure(figures[name], folder / name)
    else:
        for name in mine:
            save_figure(figures[name], folder / name)
    return list(figures)


def serve(inp: BinaryIO, out: BinaryIO) -> None:
    """The helper's loop: save each batch of pickled figures, answer which were saved."""
    import matplotlib

    matplotlib.use("agg")
    import matplotlib.figure  # noqa: F401  (imported before the first batch arrives)
    import mpl_toolkits.mplot3d  # noqa: F401

    while (blob := _read(inp)) is not None:
        saved: list[str] = []
        try:
            for path, fig in pickle.loads(blob):
                save_figure(fig, Path(path))
                saved.append(path)
            reply: dict[str, Any] = {"saved": saved}
        except Exception as err:  # the parent saves what is not confirmed
            reply = {"saved": saved, "error": f"{type(err).__name__}: {err}"}
        _write(out, json.dumps(reply).encode())


if __name__ == "__main__":
    # the answers go to the pipe the parent reads; anything printed, to stderr
    answers = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    serve(sys.stdin.buffer, answers)
