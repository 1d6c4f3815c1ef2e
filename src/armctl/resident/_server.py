"""The resident worker: one process that keeps JAX imported and the programs it ran loaded,
and runs the ``armctl`` commands that clients hand it, one at a time.

A request is a command line with the client's folder, its ``ARMCTL_*`` environment and
whether its stdout and stderr are terminals.  The worker runs it as the console script
would (its ``main``), in the client's folder, and sends back what the
command writes to stdout and stderr as it writes it, then its exit status.  A client that
is interrupted (Ctrl-C) or goes away interrupts the command, as Ctrl-C would in its own
process: what was computed is kept.  The worker stops after :data:`IDLE` s without a
request, on ``armctl worker stop``, or on SIGTERM, and removes its socket.
"""

import io
import os
import select
import signal
import socket
import struct
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

from . import _wire
from ._place import IDLE


class _Stream(io.TextIOBase):
    """A command's stdout or stderr: every write is a message to the client."""

    def __init__(self, conn: socket.socket, kind: str, tty: bool, lock: threading.Lock):
        self._conn, self._kind, self._tty, self._lock = conn, kind, bool(tty), lock

    def write(self, text: str) -> int:
        with self._lock:
            try:
                _wire.send(self._conn, {self._kind: text})
            except OSError:
                pass  # the client went away: the reader interrupts the command
        return len(text)

    def isatty(self) -> bool:
        return self._tty

    def writable(self) -> bool:
        return True

    @property
    def encoding(self) -> str:  # type: ignore[override]
        return "utf-8"


def _same_user(conn: socket.socket) -> bool:
    """Whether the peer runs as this user (Linux's SO_PEERCRED; elsewhere the folder's mode
    0700 is the only gate)."""
    if not hasattr(socket, "SO_PEERCRED"):
        return True
    creds = conn.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("3i"))
    _, uid, _ = struct.unpack("3i", creds)
    return uid == os.getuid()


def _run_one(conn: socket.socket, request: dict, entry) -> int:
    """Run the request's command with its output sent to ``conn``; its exit status."""
    import _thread

    lock, state = threading.Lock(), {"done": False}

    def listen() -> None:  # Ctrl-C at the client, or the client gone: interrupt the command
        try:
            while not _wire.receive(conn).get("interrupt"):
                pass
        except (OSError, ValueError):
            pass
        with lock:
            if not state["done"]:
                _thread.interrupt_main()

    tty = request.get("tty") or [False, False]
    saved = (os.getcwd(), dict(os.environ), sys.stdout, sys.stderr)
    sys.stdout, sys.stderr = _Stream(conn, "o", tty[0], lock), _Stream(conn, "e", tty[1], lock)
    threading.Thread(target=listen, daemon=True).start()
    try:
        os.chdir(request["cwd"])
        for name in [n for n in os.environ if n.startswith("ARMCTL_")]:
            os.environ.pop(name)
        os.environ.update({str(k): str(v) for k, v in dict(request.get("env") or {}).items()})
        # the user's wait started in the client: the command's last line reports it
        started = time.perf_counter() - max(0.0, time.time() - float(request["t0"]))
        try:
            rc = entry([str(a) for a in request["argv"]], started=started)
        finally:
            with lock:  # no interrupt from the listener after this
                state["done"] = True
    except KeyboardInterrupt:  # delivered after the command had caught its own
        rc = 130
    finally:
        sys.stdout, sys.stderr = saved[2], saved[3]
        os.environ.clear()
        os.environ.update(saved[1])
        os.chdir(saved[0])
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close("all")
    return rc


def _warm() -> None:
    """What every run needs, imported before the first request."""
    from .. import plotting, scenario  # noqa: F401  (JAX, equinox, diffrax, matplotlib)


def _listening(path: Path) -> bool:
    probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    probe.settimeout(1.0)
    try:
        probe.connect(str(path))
        return True
    except OSError:
        return False
    finally:
        probe.close()


def serve(entry: Callable[..., int], path: str | Path | None = None, idle: float = IDLE,
          warm: bool = True) -> int:  # fmt: skip
    """Listen at ``path`` (default :func:`address`) and run the command lines handed to it
    with ``entry(argv, started=...)`` (the command line's ``main``) until ``idle`` s pass
    without one or a stop request; 1 if another worker already listens there, else 0."""
    from ._place import address

    path = Path(path) if path is not None else address(create=True)
    if path.exists():
        if _listening(path):
            print(f"armctl worker: another worker listens at {path}", file=sys.stderr)
            return 1
        path.unlink()  # a worker that died without removing its socket
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    old = os.umask(0o177)  # the socket is created with mode 0600
    try:
        sock.bind(str(path))
    finally:
        os.umask(old)
    inode = path.stat().st_ino
    sock.listen(8)
    if threading.current_thread() is threading.main_thread():  # (a test serves in a thread)
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    since, served = time.time(), 0
    try:
        if warm:
            _warm()
        while True:
            ready, _, _ = select.select([sock], [], [], idle)
            if not ready:
                return 0
            conn, _ = sock.accept()
            with conn:
                try:
                    if not _same_user(conn):
                        continue
                    request = _wire.receive(conn)
                    if request.get("stop"):
                        _wire.send(conn, {"rc": 0})
                        return 0
                    if request.get("ping"):
                        _wire.send(conn, {"pid": os.getpid(), "since": since, "served": served,
                                          "idle": idle, "path": str(path)})  # fmt: skip
                        continue
                    served += 1
                    rc = _run_one(conn, request, entry)
                    _reply(conn, {"rc": rc})
                except (OSError, ValueError, KeyError, TypeError):
                    continue  # a client that went away or sent nonsense: the next one
                except KeyboardInterrupt:
                    continue  # a client's interrupt that came after its command had ended
    finally:
        sock.close()
        try:
            if path.stat().st_ino == inode:
                path.unlink()
        except OSError:
            pass


def _reply(conn: socket.socket, message: dict) -> None:
    """The last message of a command, to a client that may have gone."""
    try:
        _wire.send(conn, message)
    except OSError:
        pass
