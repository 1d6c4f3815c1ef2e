"""Results on disk: atomic writes, JSON with NaN as null, the results-folder check.

Every file a run writes goes through :func:`atomic_write` (a temporary file beside the
target, then a rename), so an interrupted write never leaves half a file.
"""

import contextlib
import json
import math
import os
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np

from .errors import InputError


def to_jsonable(x: Any) -> Any:
    """Arrays to nested lists; NaN/Inf to None (JSON has neither)."""
    if isinstance(x, dict):
        return {k: to_jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [to_jsonable(v) for v in x]
    if hasattr(x, "shape") or isinstance(x, np.generic):
        return to_jsonable(np.asarray(x).tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def json_roundtrip(x: Any) -> Any:
    """``x`` as it reads back from JSON (tuples as lists, NaN as None)."""
    return json.loads(json.dumps(to_jsonable(x)))


def atomic_write(path: Path, write: Callable[[IO[bytes]], Any]) -> None:
    """Write through ``write(file)`` into a temporary file beside ``path``, then rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path: Path, obj: Any) -> None:
    """``obj`` as indented JSON (NaN/Inf as null), atomically."""
    text = json.dumps(to_jsonable(obj), indent=2) + "\n"
    atomic_write(path, lambda f: f.write(text.encode()))


def write_text(path: Path, text: str) -> None:
    """A text file, atomically."""
    atomic_write(path, lambda f: f.write(text.encode()))


def write_npz(path: Path, arrays: dict[str, Any]) -> None:
    """Named arrays as an ``.npz`` file, atomically."""
    atomic_write(path, lambda f: np.savez(f, **arrays))


def existing_results(out: Path, names: Iterable[str]) -> list[str]:
    """The result files among ``names`` already in ``out`` (sorted); ``[]`` if none."""
    out = Path(out)
    if not out.exists():
        return []
    if not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    wanted = set(names)
    return sorted(p.name for p in out.iterdir() if p.name in wanted)


def check_out(out: Path, names: Iterable[str], force: bool) -> None:
    """Refuse, in one line, a folder that already holds results (unless ``force``)."""
    existing = existing_results(out, names)
    if existing and not force:
        raise InputError(
            f"--out {out} already holds results ({', '.join(existing)}); "
            "use --force to overwrite them"
        )


def check_creatable(out: Path) -> None:
    """Refuse, in one line, a results folder that could not be created or written, without
    creating anything (so a run whose input is refused leaves no empty folder behind)."""
    out = Path(out)
    if out.exists():
        if not out.is_dir():
            raise InputError(f"--out {out}: exists and is not a folder")
        if not os.access(out, os.W_OK):
            raise InputError(f"--out {out}: the folder is not writable")
        return
    parent = out.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"--out {out}: cannot create the folder ({parent} is not writable)")


def make_out(out: Path) -> Path:
    """Create the results folder, or raise a one-line :class:`InputError`."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"--out {out}: cannot create the folder: {err.strerror}") from None
    if not os.access(out, os.W_OK):
        raise InputError(f"--out {out}: the folder is not writable")
    return out


#: The lock file a run keeps in its results folder while it writes there.
LOCK_NAME = ".armctl.lock"
#: lock path -> (the thread that holds it, its depth), for this process; a second thread is
#: refused as a second process is (the lock file names only the process)
_HELD: dict[str, tuple[int, int]] = {}
_HELD_GUARD = threading.Lock()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def _busy(out: Path, who: str) -> InputError:
    return InputError(
        f"--out {out}: another armctl run ({who}) is writing there; "
        "wait for it or choose another folder"
    )


def _take(out: Path, lock: Path) -> None:
    """Create the lock file for this process, or raise :func:`_busy`."""
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                pid = int(lock.read_text(encoding="utf-8").split()[0])
            except (OSError, ValueError, IndexError):
                pid = -1
            if pid > 0 and pid != os.getpid() and _alive(pid):
                raise _busy(out, f"process {pid}") from None
            with contextlib.suppress(FileNotFoundError):  # stale: its process is gone
                lock.unlink()
            continue
        with os.fdopen(fd, "w") as f:
            f.write(f"{os.getpid()}\n")
        return
    raise InputError(f"--out {out}: cannot take the folder's lock {lock}")  # a race lost twice


@contextlib.contextmanager
def results_lock(out: Path) -> Iterator[None]:
    """Hold ``out`` for this thread while a run writes there: a second run into the same
    folder (another process, or another thread of this one) is refused with one line.  The
    lock is released on every way out of the block; a lock left by a process that no longer
    exists (killed) is detected and taken over.  Nested use within one thread is allowed;
    a folder the block created and left empty (the run was refused) is removed again."""
    created = not Path(out).exists()
    out = make_out(Path(out))
    lock = out / LOCK_NAME
    key = str(lock.resolve())
    me = threading.get_ident()
    with _HELD_GUARD:
        holder = _HELD.get(key)
        if holder is not None and holder[0] != me:
            raise _busy(out, f"thread {holder[0]} of this process")
        if holder is None:
            _take(out, lock)
        _HELD[key] = (me, 1 if holder is None else holder[1] + 1)
    try:
        yield
    finally:
        with _HELD_GUARD:
            depth = _HELD[key][1] - 1
            if depth:
                _HELD[key] = (me, depth)
            else:
                del _HELD[key]
                with contextlib.suppress(FileNotFoundError):
                    lock.unlink()
        if created and not depth:
            with contextlib.suppress(OSError):  # only if empty
                out.rmdir()
