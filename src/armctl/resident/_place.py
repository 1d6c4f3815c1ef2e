"""Where a resident worker listens: a Unix socket in a folder only its user can enter,
named by a key of armctl's version, its source and the environment that shapes a run.

A changed install (another version, an edited source file) or another environment (its
cache folder, XLA's flags, the Python environment) gives another key, so a client never
reaches a worker that runs other code, or the same code with other settings.  Nothing here
imports anything heavy: the client runs this before every handed command.
"""

import hashlib
import os
import re
import tempfile
from pathlib import Path

#: seconds without a request after which a worker stops (``armctl worker start --idle``)
IDLE = 1800.0
#: the environment variable that names the workers' folder (default below)
DIR_ENV = "ARMCTL_RESIDENT_DIR"
#: the environment variables that shape what a run computes or where it keeps programs
KEYED_ENV = ("ARMCTL_CACHE_DIR", "XLA_FLAGS", "JAX_ENABLE_X64", "JAX_PLATFORMS",
             "JAX_PLATFORM_NAME", "ARMCTL_CPU_DEVICES", "PYTHONPATH")  # fmt: skip
#: set by the command line itself (one XLA device per core), not by the user
_DEVICE_FLAG = re.compile(r"--xla_force_host_platform_device_count=\d+")


class NotPrivate(OSError):
    """The workers' folder is not the user's alone (its owner or its mode)."""


def folder(create: bool = False) -> Path:
    """The workers' folder: ``$ARMCTL_RESIDENT_DIR``, else ``$XDG_RUNTIME_DIR/armctl``, else
    ``armctl-UID`` in the temporary folder; mode 0700 and owned by this user, or
    :class:`NotPrivate`."""
    given = os.environ.get(DIR_ENV)
    if given:
        path = Path(given)
    elif os.environ.get("XDG_RUNTIME_DIR"):
        path = Path(os.environ["XDG_RUNTIME_DIR"]) / "armctl"
    else:
        path = Path(tempfile.gettempdir()) / f"armctl-{os.getuid()}"
    if create:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
    st = path.lstat()
    if not path.is_dir() or path.is_symlink():
        raise NotPrivate(f"{path} is not a folder")
    if st.st_uid != os.getuid() or st.st_mode & 0o077:
        raise NotPrivate(f"{path} is not private to this user (owner and mode 0700)")
    return path


def source_key() -> str:
    """The key of this armctl and environment (16 hex digits)."""
    import armctl

    root = Path(armctl.__file__).resolve().parent
    h = hashlib.sha256(armctl.__version__.encode())
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
        for name in sorted(filenames):
            if name.endswith((".py", ".c", ".h", ".toml", ".json")):
                p = os.path.join(dirpath, name)
                st = os.stat(p)
                h.update(f"{os.path.relpath(p, root)}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    import sys

    h.update(sys.prefix.encode())  # the environment (a venv), whichever of its pythons runs
    for name in KEYED_ENV:
        value = os.environ.get(name)
        if name == "XLA_FLAGS" and value:
            value = _DEVICE_FLAG.sub("", value).strip() or None
        h.update(f"{name}={value}\n".encode())
    return h.hexdigest()[:16]


def address(create: bool = False) -> Path:
    """The socket of the worker that would serve this armctl and environment."""
    return folder(create) / f"worker-{source_key()}.sock"
