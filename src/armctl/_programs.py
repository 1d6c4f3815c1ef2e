"""Serialised programs: a traced JAX function kept on disk, so a later process skips tracing.

The XLA compilation cache skips XLA's compilation, not the tracing and lowering that come
before it (about a second for a diffrax run).  :func:`compiled` wraps a function the way
``equinox.filter_jit`` does (array leaves are runtime arguments, everything else is part of
the program) and keeps each program it traces as a ``jax.export`` serialisation in
``$ARMCTL_CACHE_DIR/programs/<digest>.jaxexport`` (default ``~/.cache/armctl/programs``).

The digest is that of the program's *structure*: the wrapped function's name, the classes
and non-array values of its arguments (their pickle, which names every class and function
by module and name), the dtype and shape of every array leaf, the armctl, JAX, jaxlib,
equinox, diffrax and NumPy versions, a fingerprint of armctl's source and the JAX backend.
Gains, references and initial states are arrays: a new gain set or a sweep member of the
same structure reuses one program.  Arguments that name a class or function from outside
armctl and those libraries, or that cannot be pickled, are not kept on disk (the source
fingerprint does not cover their code); they are traced as usual.  The exception is a user's
law or reference loaded from a scenario (``type = "my_laws.py:MyLaw"``): the digest of its
file's content is part of the key.

Each entry has a checksum beside it (:mod:`armctl._integrity`, written after the entry and
checked before it is read): an entry without it or that does not match it (cut short,
edited, bit rot), or one that cannot be read or used (corrupt, written by another version
under the same name, for other argument shapes) is traced again and rewritten;
:class:`~armctl.errors.ProgramCacheWarning`
says so once per entry.  A function whose program cannot be exported (a host callback) is
traced as usual.  ``ARMCTL_CACHE_DIR=""`` keeps nothing on disk; ``ARMCTL_PROGRAM_CACHE=0``
keeps no programs (the other caches stay).
"""

import functools
import hashlib
import io
import os
import pickle
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ._integrity import seal, verify
from ._io import atomic_write
from ._memo import cache_folder, source_fingerprint, user_source
from .errors import ProgramCacheWarning

#: The top-level modules whose classes and functions may appear in a kept program's
#: arguments: armctl's own (the source fingerprint) and libraries whose versions are keyed.
KEYED_MODULES = frozenset(
    {"armctl", "builtins", "copyreg", "functools", "numpy", "jax", "jaxlib", "equinox",
     "diffrax", "lineax", "optimistix"}
)  # fmt: skip
#: The file suffix of an entry.
SUFFIX = ".jaxexport"


class _Names(pickle.Pickler):
    """A pickler that records the module of every class and function it writes by name."""

    def __init__(self, file: io.BytesIO):
        super().__init__(file, protocol=5)
        self.modules: set[str] = set()

    def reducer_override(self, obj: Any) -> Any:
        if isinstance(obj, type) or callable(obj):
            self.modules.add(getattr(obj, "__module__", None) or "?")
        self.modules.add(type(obj).__module__)
        return NotImplemented


def _versions() -> str:
    import diffrax
    import equinox
    import jax
    import jaxlib
    import numpy as np

    from . import __version__

    libs = (__version__, jax.__version__, jaxlib.__version__, equinox.__version__,
            diffrax.__version__, np.__version__)  # fmt: skip
    return "\0".join((*libs, source_fingerprint(), jax.default_backend()))


def program_digest(name: str, leaves: list[Any], treedef: Any, static: Any) -> str | None:
    """The structure digest of a call (see the module docstring), or None when the call's
    arguments cannot be keyed for the disk."""
    buf = io.BytesIO()
    pickler = _Names(buf)
    try:
        pickler.dump(static)
    except Exception:  # noqa: BLE001 -- any object pickle refuses: not kept on disk
        return None
    users = sorted(m for m in pickler.modules if m.split(".")[0] not in KEYED_MODULES)
    sources = [user_source(m) for m in users]
    if any(s is None for s in sources):
        return None
    h = hashlib.sha256()
    for module, source in zip(users, sources):  # a user's law: keyed by its file's content
        h.update(f"{module}#{source}\0".encode())
    for part in (name, _versions(), str(treedef)):
        h.update(part.encode() + b"\0")
    h.update(buf.getvalue())
    for leaf in leaves:
        h.update(f"\0{leaf.dtype.str}{tuple(leaf.shape)}".encode())
    return h.hexdigest()


def _specs(leaves: list[Any]) -> list[Any]:
    import jax

    return [jax.ShapeDtypeStruct(leaf.shape, leaf.dtype) for leaf in leaves]


def _export(fn: Callable, treedef: Any, static: Any, leaves: list[Any]):
    """``fn`` traced as a function of the flat array leaves: a ``jax.export.Exported``."""
    import equinox as eqx
    import jax

    def flat(*xs):
        return fn(*eqx.combine(jax.tree_util.tree_unflatten(treedef, xs), static))

    return jax.export.export(jax.jit(flat))(*_specs(leaves))


def _load(path: Path, leaves: list[Any]):
    """The program kept in ``path`` for these leaves; None if missing, a reason if unusable."""
    import jax

    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    damaged = verify(path, blob)
    if damaged is not None:
        return damaged
    try:
        exp = jax.export.deserialize(bytearray(blob))
    except Exception:  # noqa: BLE001 -- a corrupt flatbuffer raises anything
        return "does not parse"
    want = [(tuple(s.shape), s.dtype) for s in _specs(leaves)]
    if [(tuple(a.shape), a.dtype) for a in exp.in_avals] != want:
        return "was written for other arguments"
    return exp


def _warn_once(reported: set[str], path: Path, reason: str) -> None:
    if str(path) not in reported:
        reported.add(str(path))
        warnings.warn(
            f"the kept program {path.name[:12]}... {reason}: traced again",
            ProgramCacheWarning,
            stacklevel=4,
        )


def compiled(fn: Callable, name: str | None = None) -> Callable:
    """``fn`` jitted like ``equinox.filter_jit``, its traced programs kept on disk.

    ``fn`` must return a pytree of arrays in built-in containers (dicts, tuples, lists).
    ``name`` (default the function's module and name) is part of the key."""
    import equinox as eqx

    jitted = eqx.filter_jit(fn)
    key_name = name or f"{fn.__module__}.{fn.__qualname__}"
    programs: dict[str, Callable] = {}  # digest -> the program's jitted call
    reported: set[str] = set()

    @functools.wraps(fn)
    def call(*args):
        import jax

        folder = cache_folder("programs")
        if folder is None or os.environ.get("ARMCTL_PROGRAM_CACHE") == "0":
            return jitted(*args)
        dyn, static = eqx.partition(args, eqx.is_array)
        leaves, treedef = jax.tree_util.tree_flatten(dyn)
        digest = program_digest(key_name, leaves, treedef, static)
        if digest is None:
            return jitted(*args)
        program = programs.get(digest)
        if program is not None:
            return program(*leaves)
        path = folder / f"{digest}{SUFFIX}"
        found = _load(path, leaves)
        if not isinstance(found, str) and found is not None:
            program = jax.jit(found.call)
            try:
                out = program(*leaves)
            except Exception as err:  # noqa: BLE001 -- a kept program that does not run
                found = f"does not run ({type(err).__name__})"
            else:
                programs[digest] = program
                return out
        if isinstance(found, str):
            _warn_once(reported, path, found)
        try:
            exp = _export(fn, treedef, static, leaves)
            blob = exp.serialize()
        except Exception:  # noqa: BLE001 -- not exportable (a host callback): trace as usual
            return jitted(*args)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(path, lambda f: f.write(bytes(blob)))
            seal(path, bytes(blob))  # after the entry: a crash between the two rebuilds it
        except OSError:  # an unwritable cache folder: kept in memory only
            pass
        programs[digest] = jax.jit(exp.call)
        return programs[digest](*leaves)

    call.uncached = jitted  # type: ignore[attr-defined]
    return call
