"""Start, stop and ask after the resident worker (``armctl worker start|stop|status``)."""

import subprocess
import time

from ..errors import ArmctlError
from ._client import ask
from ._place import IDLE, address, folder

#: how long ``start`` waits for a new worker to answer (its imports), s
START_TIMEOUT = 120.0


class WorkerError(ArmctlError):
    """The resident worker could not be started or stopped."""


def status() -> dict | None:
    """The worker serving this armctl and environment (``pid``, ``since``, ``served``,
    ``idle``, ``path``), or None if none listens."""
    return ask({"ping": True})


def start(launch: list[str], idle: float = IDLE) -> dict:
    """A worker for this armctl and environment, started unless one listens already: the
    process ``launch`` with ``--idle IDLE`` added (``armctl worker serve``, which calls
    :func:`serve`); its status, with ``started``: whether this call started it."""
    if not (idle > 0):
        raise WorkerError(f"worker start: --idle must be a positive number of seconds, got {idle}")
    try:
        path = address(create=True)
    except OSError as err:
        raise WorkerError(f"worker start: {err}") from None
    found = status()
    if found is not None:
        return dict(found, started=False)
    log = path.with_suffix(".log")
    with open(log, "w") as out:
        proc = subprocess.Popen([*launch, "--idle", repr(float(idle))], stdin=subprocess.DEVNULL,
                                stdout=out, stderr=out, start_new_session=True)  # fmt: skip
    end = time.monotonic() + START_TIMEOUT
    while time.monotonic() < end:
        found = status()
        if found is not None:
            return dict(found, started=True)
        if proc.poll() is not None:
            lines = log.read_text(errors="replace").strip().splitlines()
            why = lines[-1] if lines else f"exit status {proc.returncode}"
            raise WorkerError(f"worker start: the worker exited while starting: {why}")
        time.sleep(0.1)
    proc.terminate()
    raise WorkerError(f"worker start: no answer from the worker in {START_TIMEOUT:.0f} s")


def stop() -> int:
    """Stop this user's workers: the one serving this armctl and environment, and those
    left by an earlier install or environment (they would otherwise wait out their idle
    time); how many were running."""
    try:
        place = folder()
    except OSError:
        return 0
    stopped = 0
    for path in sorted(place.glob("worker-*.sock")):
        if ask({"stop": True}, path) is None:
            continue
        stopped += 1
        end = time.monotonic() + 10.0
        while path.exists() and time.monotonic() < end:
            time.sleep(0.05)
    return stopped


def describe(info: dict | None) -> str:
    """A worker's status in one line."""
    if info is None:
        return "none is running"
    age = time.time() - float(info["since"])
    return (f"pid {info['pid']}, up {age:.0f} s, {info['served']} command(s) served, "
            f"stops after {info['idle']:.0f} s idle; {info['path']}")  # fmt: skip


def command(action: str, launch: list[str], idle: float | None = None) -> tuple[str, int]:
    """``armctl worker ACTION`` (start, stop, status): what it prints and its exit status;
    ``launch``: the command that serves (see :func:`start`)."""
    if action == "start":
        info = start(launch, IDLE if idle is None else idle)
        return f"{'started' if info['started'] else 'already running'}: {describe(info)}", 0
    if action == "stop":
        n = stop()
        return (f"stopped {n}" if n else "none was running"), 0
    info = status()
    return (f"running: {describe(info)}" if info else describe(info)), 0 if info else 1
