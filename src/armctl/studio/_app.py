"""The studio's server: viser on 127.0.0.1, a per-session token, one :class:`Session` per tab.

viser serves its own client (a prebuilt page that ships inside the package: no script,
font or picture is fetched from elsewhere) and talks to it over one websocket.  The page
is opened at ``http://127.0.0.1:PORT/?websocket=ws://127.0.0.1:PORT/TOKEN``: the page
itself holds nothing, and the websocket, which carries the scenario and takes the edits,
is refused unless its path is the session's token and its ``Origin`` (where a browser
sends one) is this server.  So neither another user of the machine nor a web page open
in the same browser can drive the studio.
"""

import contextlib
import io
import secrets
import socket
import threading
import time
from pathlib import Path

from ..errors import InputError

HOST = "127.0.0.1"
#: the kinds of scenario the studio runs (a sweep or a drawing is not one run)
SINGLE_KINDS = ("simulation", "sampled", "experiment")


def _check_port(port: int) -> None:
    if not 0 < port < 65536:
        raise InputError(f"studio: --port {port} is not a port number (1 to 65535)")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((HOST, port))
        except OSError:
            raise InputError(f"studio: port {port} on {HOST} is in use; choose another "
                             "or leave --port out for a free one") from None  # fmt: skip


class Studio:
    """A running studio (:func:`armctl.studio`): :attr:`url` to open, :meth:`close` to
    stop.  ``scenario``: what a new tab opens; ``folder``: where its ``.toml`` files are
    listed and where it saves by default."""

    def __init__(self, scenario: str = "pera3-circle-sim", *, port: int | None = None,
                 folder: str | Path | None = None) -> None:  # fmt: skip
        import viser

        from ._document import open_document
        from ._worker import Runner

        self.folder = Path.cwd() if folder is None else Path(folder)
        self.scenario = str(scenario)
        open_document(self.scenario)  # a bad name or file fails here, before any server
        if port is not None:
            _check_port(port)
        self.token = secrets.token_urlsafe(18)
        self.runner = Runner()
        self.sessions: dict[int, object] = {}
        self.refused = 0
        self.closing = False
        # viser prints its own banner on stdout, with an address that has no token (a page
        # opened there is refused): the studio says its address itself
        with contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host=HOST, port=0 if port is None else port,
                                            label="armctl studio", verbose=False)  # fmt: skip
        self.port = self.server.get_port()
        self.server.gui.configure_theme(show_share_button=False, show_logo=False,
                                        control_width="medium")  # fmt: skip
        # viser serves HDR environment maps from its package; none is needed here
        self.server.scene.configure_environment_map(hdri=None)
        # the token and origin check, before viser sends the connection anything
        ws = self.server._websock_server  # viser's websocket server (pinned in pyproject)
        ws.on_client_connect(self._admit)
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    @property
    def url(self) -> str:
        """The page's address, with the session's token."""
        return f"http://{HOST}:{self.port}/?websocket=ws://{HOST}:{self.port}/{self.token}"

    async def _admit(self, conn) -> None:
        raw = self.server._websock_server._live_connections.get(conn.client_id)
        if raw is None or raw.request is None:
            return
        path = raw.request.path.split("?")[0].rstrip("/")
        origin = raw.request.headers.get("Origin")
        own = (f"http://{HOST}:{self.port}", f"http://localhost:{self.port}")
        token_ok = secrets.compare_digest(path, f"/{self.token}")
        if self.closing or not token_ok or (origin and origin not in own):
            self.refused += 1
            await raw.close(1008, "armctl studio: this page's address has no valid token")

    def _connect(self, client) -> None:
        from ._session import Session

        try:
            self.sessions[client.client_id] = Session(self, client, self.scenario)
        except Exception as err:  # noqa: BLE001  (the tab says why; the server goes on)
            client.add_notification("armctl studio", f"cannot open: {err}", color="red")

    def _disconnect(self, client) -> None:
        s = self.sessions.pop(client.client_id, None)
        if s is not None:
            s.close()  # type: ignore[attr-defined]

    # -- the scenario picker ------------------------------------------------------------

    def scenario_choices(self) -> tuple[str, ...]:
        """The shipped single-run scenarios (simulation, sampled, experiment) and the
        closed-loop ``.toml`` files of :attr:`folder` (as ``./name.toml``)."""
        from ..scenario import shipped_scenarios
        from ._document import local_scenarios

        shipped = [s.name for s in shipped_scenarios() if s.kind in SINGLE_KINDS]
        local = [f"./{p.name}" for p in local_scenarios(self.folder)]
        return tuple(local + shipped)

    def choice_of(self, doc) -> str:
        choices = self.scenario_choices()
        local = f"./{doc.path.name}"
        if self.is_local(doc.path) and local in choices:
            return local
        return doc.name if doc.name in choices else choices[0]

    def scenario_of_choice(self, choice: str) -> str:
        return str(self.folder / choice[2:]) if choice.startswith("./") else choice

    def is_local(self, path: Path) -> bool:
        try:
            path.resolve().relative_to(self.folder.resolve())
        except ValueError:
            return False
        return True

    # -- running -------------------------------------------------------------------------

    def serve_forever(self, stop: threading.Event | None = None) -> None:
        """Serve until Ctrl-C (or ``stop`` is set), then stop the server and the worker."""
        try:
            while stop is None or not stop.is_set():
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self) -> None:
        """Stop serving and stop the worker process.  The open tabs are disconnected first
        (and none is admitted again): viser runs their disconnect callbacks on a pool that
        its ``stop`` shuts, and one arriving after that is a traceback."""
        self.closing = True
        self.server._websock_server.disconnect_all_clients()
        end = time.monotonic() + 2.0
        while self.server.get_clients() and time.monotonic() < end:
            time.sleep(0.05)
        for s in list(self.sessions.values()):
            s.close()  # type: ignore[attr-defined]
        self.sessions.clear()
        with contextlib.redirect_stdout(io.StringIO()):  # viser's "Server stopped"
            self.server.stop()
        self.runner.close()
