"""Checksums of the artefacts armctl keeps on disk: traced programs, bound values, compiled
C libraries.

Each artefact ``X`` gets a sidecar ``X.sha256`` holding the SHA-256 of its bytes, written
(atomically) after the artefact itself, and checked before the artefact is used.  An
artefact without its sidecar, or whose bytes do not match it, is rebuilt and rewritten,
and a :class:`~armctl.errors.CacheWarning` says so once per artefact and process.

The threat is corruption: a file cut short (a full disk, a killed process, a copy that
stopped), a write that never finished, bit rot, an accidental edit.  A truncated shared
library loaded as it is would kill the process (SIGBUS); a kept program with one constant
changed would give other numbers without a word.  A local attacker who can rewrite both an
artefact and its sidecar is outside this model: the checksum is not a signature, and the
cache folder is as trusted as armctl's own source.  JAX's compilation cache
(``$ARMCTL_CACHE_DIR/xla``) is JAX's: armctl does not check its entries, and a corrupt one
is compiled again by JAX.
"""

import hashlib
import warnings
from pathlib import Path

from ._io import atomic_write
from .errors import CacheWarning

#: The suffix of an artefact's checksum file.
SUFFIX = ".sha256"

_reported: set[str] = set()


def sidecar(path: Path) -> Path:
    """Where the checksum of ``path`` is kept."""
    path = Path(path)
    return path.with_name(path.name + SUFFIX)


def sha256_of(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def seal(path: Path, data: bytes | None = None) -> None:
    """Write the checksum of ``path`` (its bytes, or ``data`` when the caller has them)
    beside it; an unwritable folder is skipped (the artefact is then rebuilt next time)."""
    path = Path(path)
    try:
        digest = sha256_of(path.read_bytes() if data is None else data)
        atomic_write(sidecar(path), lambda f: f.write(f"{digest}  {path.name}\n".encode()))
    except OSError:
        pass


def verify(path: Path, data: bytes | None = None) -> str | None:
    """None when ``path`` (or ``data``, its bytes already read) matches its checksum, else
    why not (``"has no checksum"``, ``"does not match its checksum"``, ...)."""
    path = Path(path)
    try:
        text = sidecar(path).read_text(encoding="ascii")
    except FileNotFoundError:
        return "has no checksum"
    except (OSError, UnicodeDecodeError):
        return "has an unreadable checksum"
    try:
        actual = sha256_of(path.read_bytes() if data is None else data)
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    want = text.split()[0] if text.split() else ""
    return None if want == actual else "does not match its checksum"


def discard(path: Path) -> None:
    """Remove an artefact and its checksum (before it is rebuilt); missing files are fine."""
    for p in (Path(path), sidecar(path)):
        try:
            p.unlink()
        except FileNotFoundError:
            pass
        except OSError:
            pass


def warn_once(what: str, path: Path, reason: str, action: str = "rebuilt") -> None:
    """One :class:`~armctl.errors.CacheWarning` per artefact and process."""
    key = str(path)
    if key in _reported:
        return
    _reported.add(key)
    warnings.warn(f"the kept {what} {Path(path).name} {reason}: {action}", CacheWarning,
                  stacklevel=3)  # fmt: skip
