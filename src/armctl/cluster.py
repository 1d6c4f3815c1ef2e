"""Run a pure function over chunks of work, here or on a Ray cluster.

One concept: ``Cluster(address).map(fn, chunks, shared)`` returns
``[fn(shared, chunk) for chunk in chunks]``, in chunk order.

* ``address=None``: in this process, one chunk after another (the single-machine run).
* ``"local"``: a Ray cluster started on this machine for the command's lifetime.
* ``"ray://host:port"`` (Ray client) or ``"host:port"`` (a head node's GCS): an existing
  Ray cluster whose nodes have the same armctl installed.
* A process already connected to Ray (``ray.init`` called) uses that connection, whatever
  the address, and leaves it open.

The unit of work is the chunk the single-machine run uses (a ``--batch`` of tuning
candidates, a sweep member or a chunk of members), so each remote task compiles and runs
the same XLA program on the same inputs, and the results are bit-for-bit those of the
local run.  ``fn`` must be a module-level function of armctl (pickled by reference, so a
worker imports armctl, which turns on float64); ``shared`` and the chunks must pickle
(armctl's robots, plants, controllers and references do).

Errors are one line: Ray not installed, a cluster that does not answer, a worker whose
armctl differs, a task lost with its node (:class:`ClusterError`, with the results of the
chunks finished before it in ``done``).  An :class:`~armctl.errors.ArmctlError` raised by
``fn`` in a worker is raised here as it would be locally.
"""

import hashlib
import logging
import socket
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from .errors import ArmctlError

#: Seconds to wait for a cluster address to accept a connection before giving up.
CONNECT_TIMEOUT_S = 5.0
NEEDS_RAY = "--cluster needs Ray: pip install 'armctl[cluster]'"


class ClusterError(ArmctlError, RuntimeError):
    """The cluster could not be used or failed; ``done`` holds the results of the chunks
    that finished before the failure, in chunk order (``partial``: what a caller made of
    them)."""

    def __init__(self, message: str, done: Sequence[Any] = ()):
        super().__init__(message)
        self.done = list(done)
        self.partial: Any = None


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ClusterError(NEEDS_RAY) from None
    return ray


def _check_answers(address: str) -> None:
    """One line, quickly, when nothing listens at ``host:port`` (Ray itself retries for
    a long time before failing)."""
    split = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = split.hostname, split.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        raise ClusterError(
            f"--cluster {address}: not a cluster address; give 'local', 'ray://HOST:PORT' "
            "or 'HOST:PORT'"
        )
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise ClusterError(
            f"--cluster {address}: no Ray cluster answers there ({reason})"
        ) from None


def _fingerprint() -> str:
    """A hash of armctl's sources and data files (``*.py``, ``*.toml``) as found now."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted([*root.rglob("*.py"), *root.rglob("*.toml")]):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


#: armctl's sources when this process imported this module (a worker's are compared).
SOURCES = _fingerprint()


def _call(sources: str, fn: Callable, shared: Any, chunk: Any) -> Any:
    """What a worker runs: check it computes as the driver does, then ``fn``."""
    import armctl

    armctl.check_float64()
    if sources != SOURCES:
        raise ClusterError(
            f"a cluster worker runs other armctl sources than this machine (armctl "
            f"{armctl.__version__}; sources {SOURCES} there, {sources} here): results would "
            "not be identical; install the same armctl on every node"
        )
    return fn(shared, chunk)


class Pending:
    """One submitted chunk; :meth:`result` waits for it (locally: computes it now)."""

    def __init__(self, cluster: "Cluster", index: int, ref: Any = None, thunk=None):
        self._cluster, self.index, self._ref, self._thunk = cluster, index, ref, thunk

    def result(self) -> Any:
        if self._thunk is not None:
            return self._thunk()
        return self._cluster._get(self._ref)


class Cluster:
    """Where chunks run (see the module docstring).  Use as a context manager: a Ray
    connection is opened on entry and closed (a local cluster stopped) on exit."""

    def __init__(self, address: str | None = None, num_cpus: int | None = None):
        self.address = address
        self.num_cpus = num_cpus
        self._ray: Any = None
        self._owned = False

    @property
    def remote(self) -> bool:
        return self.address is not None

    def __enter__(self) -> "Cluster":
        if self.address is None:
            return self
        if self.address != "local":
            _check_answers(self.address)
        ray = _import_ray()
        if ray.is_initialized():  # this process is connected already: use that, leave it open
            self._ray, self._owned = ray, False
            return self
        kw: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": False,
            "logging_level": logging.ERROR,
        }
        if self.address == "local":
            kw["num_cpus"] = self.num_cpus
        try:
            with warnings.catch_warnings():  # Ray starts its processes by fork + exec
                warnings.filterwarnings("ignore", message="os.fork", category=RuntimeWarning)
                ray.init(address=self.address, **kw)
        except Exception as err:  # Ray raises ConnectionError, RuntimeError, ...
            msg = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise ClusterError(f"--cluster {self.address}: cannot connect: {msg}") from None
        self._ray, self._owned = ray, True
        return self

    def __exit__(self, *exc) -> None:
        if self._ray is not None and self._owned:
            self._ray.shutdown()
        self._ray = None

    def submit(self, fn: Callable, chunks: Sequence[Any], shared: Any = None) -> list[Pending]:
        """Start every chunk (on Ray: as one task each, ``shared`` sent once)."""
        if self._ray is None:
            if self.remote:
                raise ClusterError("the cluster is not open (use 'with Cluster(...)')")
            return [Pending(self, i, thunk=lambda c=c: fn(shared, c)) for i, c in enumerate(chunks)]
        ray = self._ray
        task = ray.remote(num_cpus=1)(_call)  # pure: Ray may rerun a task lost with its node
        try:
            ref = ray.put(shared)
            fn_ref = ray.put(fn)
            return [
                Pending(self, i, ref=task.remote(SOURCES, fn_ref, ref, c))
                for i, c in enumerate(chunks)
            ]
        except Exception as err:
            raise ClusterError(f"--cluster {self.address}: cannot submit work: {err}") from None

    def _get(self, ref: Any) -> Any:
        ray = self._ray
        try:
            return ray.get(ref)
        except ray.exceptions.RayTaskError as err:
            cause = getattr(err, "cause", None)
            if isinstance(cause, ArmctlError):
                raise cause from None
            raise ClusterError(f"--cluster {self.address}: a task failed: {cause!r}") from None
        except ray.exceptions.RayError as err:
            first = (str(err).strip().splitlines() or [type(err).__name__])[0]
            raise ClusterError(f"--cluster {self.address}: {first}") from None

    def map(
        self,
        fn: Callable,
        chunks: Sequence[Any],
        shared: Any = None,
        each: Callable[[int], None] | None = None,
    ) -> list[Any]:
        """``[fn(shared, c) for c in chunks]`` in order; a :class:`ClusterError` carries
        the results finished before it in ``done``.  ``each(i)`` is called once chunk
        ``i``'s result is here (to report progress)."""
        out: list[Any] = []
        for p in self.submit(fn, chunks, shared):
            try:
                out.append(p.result())
            except ClusterError as err:
                raise ClusterError(str(err), done=out) from None
            if each is not None:
                each(p.index)
        return out


#: The single-machine run: every chunk here, in order.
LOCAL = Cluster(None)
