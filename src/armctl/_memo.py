"""A small result cache for pure numeric functions: in memory, and on disk beside the XLA cache.

A value (one 1-D float array) is stored under the SHA-256 digest of what it was computed
from: the numbers of its arguments (the dtypes, shapes and bytes of their pytree leaves),
their tree structure with its static fields, the module and name of every class in it, the
armctl, JAX and NumPy versions and a fingerprint of armctl's source code, so that an edited
model or algorithm never reads a value computed by another one.

On disk an entry is one JSON file, ``$ARMCTL_CACHE_DIR/<kind>/<digest>.json`` (default
``~/.cache/armctl/<kind>/``, beside the compilation cache ``~/.cache/armctl/xla``;
``ARMCTL_CACHE_DIR=""`` keeps nothing on disk), written atomically.  Only arguments built
from armctl's own classes and the built-in containers go to disk: the source fingerprint
covers their code, not that of a class defined elsewhere (a user's reference), whose values
stay in this process's memory.  Each entry has a checksum beside it (:mod:`armctl._integrity`):
an entry without it or that does not match it (an edited number, a file cut short), or
that cannot be read, does not parse or has the wrong shape, is computed again and
rewritten, never an error, and a :class:`~armctl.errors.CacheWarning` says so once; a
cache folder that cannot be written is skipped.
"""

import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ._integrity import seal, verify, warn_once
from ._io import atomic_write

#: digest -> (the classes the key names, the value).  Holding the classes keeps them alive,
#: so the id of a class outside armctl, part of its key, is never reused by another class.
_MEMORY: dict[str, tuple[tuple[type, ...], np.ndarray]] = {}

_fingerprint: str | None = None


def cache_folder(kind: str) -> Path | None:
    """Where entries of ``kind`` are kept on disk, or None when ``ARMCTL_CACHE_DIR=""``."""
    env = os.environ.get("ARMCTL_CACHE_DIR")
    if env == "":
        return None
    try:
        base = Path(env) if env else Path.home() / ".cache" / "armctl"
    except RuntimeError:  # no home folder to be found: nothing on disk
        return None
    return base / kind


def source_fingerprint() -> str:
    """SHA-256 of armctl's Python source files (their paths and bytes), once per process."""
    global _fingerprint
    if _fingerprint is None:
        root = Path(__file__).resolve().parent
        h = hashlib.sha256()
        for p in sorted(root.rglob("*.py")):
            h.update(str(p.relative_to(root).as_posix()).encode())
            h.update(p.read_bytes())
        _fingerprint = h.hexdigest()
    return _fingerprint


def user_source(module: str) -> str | None:
    """The digest of a user module's source that armctl's loader of user code put on it
    (``__armctl_source__``: ``type = "my_laws.py:MyLaw"`` in a scenario), or None."""
    import sys

    found = sys.modules.get(module)
    digest = getattr(found, "__armctl_source__", None) if found is not None else None
    return digest if isinstance(digest, str) else None


def _own(cls: type) -> bool:
    """Whether the source fingerprint (or Python itself) fixes what ``cls`` computes, or the
    digest of the user file it comes from (folded into the key by :func:`_feed`)."""
    module = cls.__module__
    return (
        module in ("builtins", "armctl")
        or module.startswith("armctl.")
        or user_source(module) is not None
    )


def _feed(h: "hashlib._Hash", x: Any, classes: list[type]) -> None:
    """Hash one pytree: its classes, its structure, then each leaf's dtype, shape and bytes.

    Appends the classes of its nodes to ``classes``.  Raises TypeError for a leaf that is
    not numeric (the caller then does not cache)."""
    import jax

    leaves, treedef = jax.tree_util.tree_flatten(x)
    stack: list[Any] = [treedef]  # PyTreeDef, whose stubs lack node_data and children
    while stack:
        node = stack.pop()
        data = node.node_data()
        if data is not None:
            cls = data[0]
            classes.append(cls)
            # the tree structure names a class by its bare name only
            h.update(f"{cls.__module__}.{cls.__qualname__}".encode())
            source = user_source(cls.__module__)
            if source is not None:
                h.update(f"#{source}".encode())
            elif not _own(cls):
                h.update(f"@{id(cls)}".encode())
        stack.extend(node.children())
    h.update(str(treedef).encode())
    for leaf in leaves:
        a = np.asarray(leaf)
        if a.dtype == object:
            raise TypeError(f"not a numeric leaf: {type(leaf).__name__}")
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())


def digest(kind: str, *parts: Any) -> tuple[str, tuple[type, ...]] | None:
    """The key of ``parts`` (pytrees of numbers) and the classes in them, or None if one
    cannot be hashed."""
    import jax

    from . import __version__

    h = hashlib.sha256()
    versions = f"{kind}\0{__version__}\0{jax.__version__}\0{np.__version__}"
    h.update(f"{versions}\0{source_fingerprint()}".encode())
    classes: list[type] = []
    try:
        for p in parts:
            h.update(b"\0part")
            _feed(h, p, classes)
    except (TypeError, ValueError):
        return None
    return h.hexdigest(), tuple(dict.fromkeys(classes))


def _read(path: Path, size: int) -> np.ndarray | None:
    """The array of one entry, or None if it is missing, damaged, unreadable or malformed
    (a warning, once, for an entry that is there but cannot be used)."""
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as err:
        warn_once("value", path, f"cannot be read ({err.strerror or err})", "computed again")
        return None
    damaged = verify(path, blob)
    if damaged is not None:
        warn_once("value", path, damaged, "computed again")
        return None
    try:
        value = np.asarray(json.loads(blob.decode("utf-8"))["value"], dtype=float)
    except (ValueError, KeyError, TypeError, IndexError, UnicodeDecodeError):
        warn_once("value", path, "does not parse", "computed again")
        return None
    if value.shape != (size,) or not np.all(np.isfinite(value)):
        warn_once("value", path, "has the wrong shape", "computed again")
        return None
    return value


def _write(path: Path, value: np.ndarray) -> None:
    """Store one entry (floats written exactly, by repr); an unwritable folder is skipped."""
    blob = json.dumps({"value": [float(x) for x in value]}).encode()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, lambda f: f.write(blob))
        seal(path, blob)
    except OSError:
        pass


def cached(kind: str, parts: tuple[Any, ...], compute: Callable[[], Any], size: int) -> np.ndarray:
    """``compute()``, a float array of shape ``(size,)``, through the memory and disk caches.

    The key is :func:`digest` of ``parts``; arguments that cannot be hashed are computed
    every time.  The returned array is a copy: changing it changes no cache entry."""
    key = digest(kind, *parts)
    if key is None:
        return np.asarray(compute(), dtype=float)
    name, classes = key
    entry = _MEMORY.get(name)
    if entry is None:
        folder = cache_folder(kind) if all(_own(c) for c in classes) else None
        path = None if folder is None else folder / f"{name}.json"
        value = None if path is None else _read(path, size)
        if value is None:
            value = np.array(compute(), dtype=float)
            if value.shape != (size,):
                raise ValueError(f"{kind}: computed shape {value.shape}, expected ({size},)")
            if path is not None and np.all(np.isfinite(value)):
                _write(path, value)
        entry = (classes, value)
        _MEMORY[name] = entry
    return entry[1].copy()


def clear_memory() -> None:
    """Forget the in-process copies (the disk entries stay)."""
    _MEMORY.clear()
