"""armctl studio: design a controller by hand in the browser, and watch the arm answer.

``armctl studio [SCENARIO]`` (or ``armctl.studio(SCENARIO)``) serves a page on 127.0.0.1
that shows the scenario's arm in 3-D and its run (joint errors, torques against their
limits, the storage function and the power balance, the tool's path, the metrics and the
thesis's numbers), with every declared gain of the law as a control; an edit re-runs the
scenario in a warm worker process and every panel follows.  See ``docs/studio.md``.

The studio needs the optional extra ``armctl[studio]`` (viser).  ``armctl.studio`` is this
module, and calling it calls :func:`studio`.
"""

import sys
import types
from pathlib import Path
from typing import Any

__all__ = ["studio"]


def studio(
    scenario: str | Path = "pera3-circle-sim",
    *,
    port: int | None = None,
    open_browser: bool = True,
    folder: str | Path | None = None,
    block: bool = True,
    say: Any = print,
) -> Any:
    """Serve the studio on 127.0.0.1 and (``open_browser``) open it in the browser.

    ``scenario``: the scenario a new tab opens (a shipped name or a ``.toml`` path);
    ``port``: the port (default: a free one); ``folder``: where the picker lists ``.toml``
    files and where a scenario is saved (default: the current folder).  With ``block``
    it serves until Ctrl-C and returns None; else it returns the running
    :class:`~armctl.studio._app.Studio` (``.url``, ``.close()``).
    """
    try:
        import viser  # noqa: F401
    except ImportError:
        from ..errors import InputError

        raise InputError("the studio needs viser: pip install 'armctl[studio]'") from None
    from ._app import Studio

    app = Studio(str(scenario), port=port, folder=folder)
    say(f"armctl studio: {app.url}")
    say("armctl studio: Ctrl-C stops it")
    if open_browser:
        import webbrowser

        webbrowser.open(app.url)
    if not block:
        return app
    app.serve_forever()
    say("armctl studio: stopped")
    return None


class _Callable(types.ModuleType):
    """``armctl.studio(...)`` calls :func:`studio`."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return studio(*args, **kwargs)


sys.modules[__name__].__class__ = _Callable
