"""A resident worker for the ``armctl`` command: one process that keeps JAX imported and
the programs it ran loaded, so that a command handed to it skips the start-up (Python, the
imports, the programs' loading) of a process of its own.

``armctl worker start`` starts one, ``armctl worker status`` shows it, ``armctl worker
stop`` stops it; it also stops after idling (``--idle``, default :data:`IDLE` s).  While it
runs, ``armctl run`` hands its work to it and prints what it prints, with the same files
written and the same exit status; ``ARMCTL_RESIDENT=0`` runs a command in its own process
anyway.  Without a worker everything runs as it always did.

The worker listens on a Unix socket (mode 0600) in a folder that only its user may enter
(mode 0700, checked), and refuses a peer of another user.  The socket's name is a key of
armctl's version, its source files and the environment that shapes a run
(:func:`source_key`): a changed install or another cache folder is never served by a
worker that runs the earlier code.  A user's law file is imported by its content (a
changed file is imported anew); a module named ``package.module:Class`` is imported once
per worker, as in any one process.
"""

from ._client import OFF_ENV, ask, hand_over
from ._control import WorkerError, command, describe, start, status, stop
from ._place import DIR_ENV, IDLE, NotPrivate, address, folder, source_key
from ._server import serve

__all__ = ["DIR_ENV", "IDLE", "OFF_ENV", "NotPrivate", "WorkerError", "address", "ask",
           "command", "describe", "folder", "hand_over", "serve", "source_key", "start",
           "status", "stop"]  # fmt: skip
