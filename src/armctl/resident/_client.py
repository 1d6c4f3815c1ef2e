"""The client's side: hand a command to the resident worker that serves this armctl and
environment, if one is listening, and relay what it writes.  Imports nothing heavy."""

import os
import socket
import sys
import time
from pathlib import Path

from . import _wire
from ._place import address

#: ``ARMCTL_RESIDENT=0`` runs every command in its own process, a worker listening or not
OFF_ENV = "ARMCTL_RESIDENT"
#: the environment a command may read besides ``ARMCTL_*`` (it is set for the command)
PASSED = ("COLUMNS", "NO_COLOR", "MPLBACKEND")


def _connect(path: Path | None = None) -> socket.socket | None:
    if path is None:
        try:
            path = address()
        except OSError:  # no folder, or one that is not private: no worker
            return None
    if not path.exists():
        return None
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.settimeout(2.0)
    try:
        sock.connect(str(path))
    except OSError:  # a socket left by a worker that died
        sock.close()
        return None
    sock.settimeout(None)
    return sock


def ask(message: dict, path: Path | None = None) -> dict | None:
    """One request and its one answer (``ping``, ``stop``) to the worker at ``path``
    (default: the one serving this armctl and environment); None if none listens."""
    sock = _connect(path)
    if sock is None:
        return None
    with sock:
        try:
            _wire.send(sock, message)
            return _wire.receive(sock)
        except (OSError, ValueError):
            return None


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def hand_over(argv: list[str], t0: float | None = None) -> int | None:
    """Run the command line ``argv`` in the resident worker and relay its output; its exit
    status, or None where no worker listens (or ``ARMCTL_RESIDENT=0``): then it is to run
    here.  ``t0``: when the user's wait started (``time.time()``)."""
    if os.environ.get(OFF_ENV, "").strip() in ("0", "off", "no", "false"):
        return None
    sock = _connect()
    if sock is None:
        return None
    env = {k: v for k, v in os.environ.items() if k.startswith("ARMCTL_") or k in PASSED}
    request = {"argv": list(argv), "cwd": os.getcwd(), "env": env, "t0": t0 or time.time(),
               "tty": [_isatty(sys.stdout), _isatty(sys.stderr)]}  # fmt: skip
    interrupted = False
    with sock:
        try:
            _wire.send(sock, request)
        except OSError:
            return None  # it went away before the command began: run it here
        while True:
            try:
                message = _wire.receive(sock)
            except KeyboardInterrupt:
                if interrupted:  # a second Ctrl-C: stop waiting
                    print("armctl: interrupted", file=sys.stderr)
                    return 130
                interrupted = True
                try:
                    _wire.send(sock, {"interrupt": True})
                except OSError:
                    pass
                continue
            except (OSError, ValueError):
                print("armctl: error: the resident worker stopped before the command ended "
                      "(ARMCTL_RESIDENT=0 runs it without the worker)", file=sys.stderr)  # fmt: skip
                return 1
            if "rc" in message:
                return int(message["rc"])
            for key, stream in (("o", sys.stdout), ("e", sys.stderr)):
                if key in message:
                    stream.write(message[key])
                    stream.flush()
