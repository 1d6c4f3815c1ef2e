"""Runs in a worker process, newest request first: a running XLA call cannot be interrupted,
so the studio computes in a separate process that it can stop.

A :class:`Runner` owns one warm worker process (armctl and JAX imported, the programs it ran
compiled) and hands it one job at a time.  Jobs are queued per *lane* (a browser tab and a
kind of work); a newer job in a lane supersedes the older one:

* a pending older job is dropped (its callback gets ``{"superseded": True}``);
* a running older job finishes and its answer is dropped, unless it has run longer than
  :data:`KILL_AFTER` s: then the worker is stopped and a fresh one (started in advance, so
  its imports are done) takes the newer job.  A warm run of a 20 s PERA-3 circle takes a
  fraction of a second, so dragging a slider never kills the worker; a cold compilation
  of a minute does not hold up the next request.

Progress lines of a job (``armctl.run``'s phases) reach its ``progress`` callback.
"""

import itertools
import os
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

#: a superseded job still running after this many seconds stops the worker, s
KILL_AFTER = 2.0
#: how long the runner waits for a worker's next message before it looks again, s
POLL = 0.05


def _serve_jobs(conn) -> None:
    """The worker process: answer ``(job id, job name, kwargs)`` messages until ``None``."""
    import armctl  # noqa: F401  (float64 before anything else)
    from armctl.studio import _runs

    conn.send(("ready", None, None))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        job_id, name, kwargs = msg

        def say(text: str, job_id=job_id) -> None:
            conn.send(("progress", job_id, text))

        try:
            kw = dict(kwargs)
            if name == "run":
                kw["progress"] = say
            job: Any = _runs.JOBS[name]
            answer = job(**kw)
            conn.send(("done", job_id, answer))
        except Exception:  # an armctl defect: the page says so, the worker goes on
            conn.send(("failed", job_id, traceback.format_exc(limit=8)))


def child(address: str, key: str) -> None:
    """The worker's entry: connect back to the studio at ``address`` and serve jobs."""
    from multiprocessing.connection import Client

    with Client(address, family="AF_UNIX", authkey=bytes.fromhex(key)) as conn:
        _serve_jobs(conn)


class _Process:
    """One worker process (``python -c``: it runs none of the caller's main module, unlike
    multiprocessing's spawn) and the studio's end of its connection (a Unix socket with a
    random key)."""

    def __init__(self) -> None:
        import secrets
        import subprocess
        import sys
        import tempfile
        from multiprocessing.connection import Listener

        key = secrets.token_bytes(16)
        folder = tempfile.mkdtemp(prefix="armctl-studio-")
        address = os.path.join(folder, "worker")
        self._folder = folder
        listener = Listener(address, family="AF_UNIX", authkey=key)
        code = f"from armctl.studio._worker import child; child({address!r}, {key.hex()!r})"
        import armctl

        # the worker imports the armctl this process runs, wherever it was found
        env = dict(os.environ)
        src = os.path.dirname(os.path.dirname(os.path.abspath(armctl.__file__)))
        env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
        self.proc = subprocess.Popen(
            [sys.executable, "-c", code], stdin=subprocess.DEVNULL, env=env
        )
        try:
            self.conn = _accept(listener, self.proc)
        finally:
            listener.close()
        self.ready = False

    def alive(self) -> bool:
        return self.proc.poll() is None

    def wait_ready(self) -> None:
        while not self.ready:
            if not self.conn.poll(1.0):
                if not self.alive():
                    raise RuntimeError("the studio's worker process exited while starting")
                continue
            kind, _, _ = self.conn.recv()
            self.ready = kind == "ready"

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except (OSError, BrokenPipeError):
            pass
        try:
            self.proc.wait(timeout=2.0)
        except Exception:  # noqa: BLE001
            self.kill()
            return
        self._cleanup()

    def kill(self) -> None:
        self.proc.kill()
        self.proc.wait(timeout=5.0)
        self._cleanup()

    def _cleanup(self) -> None:
        import shutil

        self.conn.close()
        shutil.rmtree(self._folder, ignore_errors=True)


def _accept(listener, proc):
    """The worker's connection, or an error if it exits first."""
    result: list = []
    t = threading.Thread(target=lambda: result.append(listener.accept()), daemon=True)
    t.start()
    while t.is_alive():
        t.join(0.2)
        if proc.poll() is not None and not result:
            raise RuntimeError("the studio's worker process exited while starting")
    return result[0]


@dataclass
class Job:
    """One request: ``name`` of :data:`armctl.studio._runs.JOBS` with its ``kwargs``."""

    lane: tuple
    name: str
    kwargs: dict[str, Any]
    done: Callable[[dict], None]
    progress: Callable[[str], None] | None = None
    id: int = 0
    started: float | None = None
    superseded: bool = False
    submitted: float = field(default_factory=time.monotonic)


class Runner:
    """The worker and its queue (see the module docstring).  Thread-safe."""

    def __init__(self) -> None:
        self._ids = itertools.count(1)
        self._lock = threading.Condition()
        self._pending: dict[tuple, Job] = {}
        self._running: Job | None = None
        self._closed = False
        self._worker: _Process | None = None
        self._spare: _Process | None = None
        #: how many workers were stopped to serve a newer request (for the page and tests)
        self.kills = 0
        self._thread = threading.Thread(target=self._loop, name="armctl-studio-runner", daemon=True)
        self._thread.start()

    def submit(self, job: Job) -> Job:
        """Queue ``job``; an older job of its lane is superseded."""
        with self._lock:
            job.id = next(self._ids)
            old = self._pending.pop(job.lane, None)
            if old is not None:
                old.superseded = True
                _call(old.done, {"superseded": True})
            if self._running is not None and self._running.lane == job.lane:
                self._running.superseded = True
            self._pending[job.lane] = job
            self._lock.notify_all()
        return job

    def busy(self) -> bool:
        with self._lock:
            return self._running is not None or bool(self._pending)

    def close(self) -> None:
        """Stop the worker processes (pending jobs are dropped)."""
        with self._lock:
            self._closed = True
            self._pending.clear()
            self._lock.notify_all()
        self._thread.join(timeout=5.0)
        for w in (self._worker, self._spare):
            if w is not None:
                w.stop()
        self._worker = self._spare = None

    # -- the runner's thread ------------------------------------------------------------

    def _next(self) -> Job | None:
        with self._lock:
            while not self._pending and not self._closed:
                self._lock.wait(0.5)
            if self._closed:
                return None
            lane = min(self._pending, key=lambda k: self._pending[k].submitted)
            job = self._pending.pop(lane)
            self._running = job
            return job

    def _fresh_worker(self) -> _Process:
        if self._spare is not None:
            w, self._spare = self._spare, None
        else:
            w = _Process()
        w.wait_ready()
        return w

    def _loop(self) -> None:
        while True:
            job = self._next()
            if job is None:
                return
            try:
                answer = self._serve(job)
            except Exception:  # noqa: BLE001  (the page shows it; the runner goes on)
                answer = {"failed": traceback.format_exc(limit=8)}
            with self._lock:
                self._running = None
                superseded = job.superseded
            _call(job.done, {"superseded": True} if superseded else answer)

    def _serve(self, job: Job) -> dict:
        if self._worker is None:
            self._worker = self._fresh_worker()
        w = self._worker
        job.started = time.monotonic()
        w.conn.send((job.id, job.name, job.kwargs))
        while True:
            if w.conn.poll(POLL):
                try:
                    kind, job_id, body = w.conn.recv()
                except (EOFError, OSError):
                    self._worker = None
                    return {"failed": "the studio's worker process stopped"}
                if job_id != job.id:
                    continue
                if kind == "progress":
                    if job.progress is not None and not job.superseded:
                        _call(job.progress, body)
                    continue
                if kind == "failed":
                    return {"failed": body}
                if self._spare is None and not self._closed:
                    self._spare = _Process()  # started after a first answer: no competition
                return body
            if not w.alive():
                self._worker = None
                return {"failed": "the studio's worker process stopped"}
            if job.superseded and time.monotonic() - job.started > KILL_AFTER:
                w.kill()
                self.kills += 1
                self._worker = None
                return {"superseded": True}


def _call(f: Callable, arg: Any) -> None:
    try:
        f(arg)
    except Exception:  # a callback's error must not stop the runner  # noqa: BLE001
        traceback.print_exc()
