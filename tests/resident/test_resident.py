"""The resident worker (armctl.resident): its private folder and key, its messages, its
life (ping, stop, idle, a stale socket), and ``armctl run`` handed to it from a process of
its own: the same output, files and exit status as a run in its own process."""

import json
import os
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import armctl
from armctl import resident
from armctl.resident import _wire
from armctl.resident._server import serve
from armctl.scenario.parts import VOLATILE_KEYS

SHORT = ["--set", "simulation.duration=0.05", "--no-plots", "-q"]


@pytest.fixture
def place(tmp_path, monkeypatch) -> Path:
    path = tmp_path / "w"
    monkeypatch.setenv(resident.DIR_ENV, str(path))
    return path


def test_the_folder_is_private_and_a_shared_one_is_refused(place):
    assert stat.S_IMODE(resident.folder(create=True).stat().st_mode) == 0o700
    place.chmod(0o755)
    with pytest.raises(resident.NotPrivate, match="not private"):
        resident.folder()
    assert resident.hand_over(["run", "pera3-circle-sim"]) is None  # runs in its own process
    with pytest.raises(resident.WorkerError, match="not private"):
        resident.start([sys.executable, "-c", "pass"])


def test_the_key_follows_the_version_and_the_environment(monkeypatch):
    monkeypatch.delenv("XLA_FLAGS", raising=False)
    key = resident.source_key()
    monkeypatch.setenv("XLA_FLAGS", "--xla_force_host_platform_device_count=2")
    assert resident.source_key() == key  # the command line's own flag
    monkeypatch.setenv("ARMCTL_CACHE_DIR", "/somewhere/else")
    other = resident.source_key()
    assert other != key
    monkeypatch.setattr(armctl, "__version__", "0.0.0-other")
    assert resident.source_key() not in (key, other)


def test_every_python_of_one_environment_has_one_key(monkeypatch):
    key = resident.source_key()
    monkeypatch.setattr(sys, "executable", sys.executable + "3")  # a venv's python3 beside python
    assert resident.source_key() == key


def test_messages_are_json_objects_and_an_oversized_one_is_refused():
    a, b = socket.socketpair()
    with a, b:
        _wire.send(a, {"o": "x\n", "n": [1, 2]})
        assert _wire.receive(b) == {"o": "x\n", "n": [1, 2]}
        a.sendall((_wire.LARGEST + 1).to_bytes(4, "big"))
        with pytest.raises(ValueError, match="over the limit"):
            _wire.receive(b)
        a.close()
        with pytest.raises(_wire.Closed):
            _wire.receive(b)


def _serving(path: Path, idle: float):
    out: list[int] = []
    t = threading.Thread(target=lambda: out.append(serve(lambda argv, started: 0, path, idle, warm=False)),
                         daemon=True)  # fmt: skip
    t.start()
    end = time.monotonic() + 10
    while not resident.ask({"ping": True}, path) and time.monotonic() < end:
        time.sleep(0.02)
    return t, out


def test_a_worker_answers_stops_and_removes_its_socket(place):
    path = resident.address(create=True)
    t, out = _serving(path, idle=30)
    info = resident.status()
    assert info is not None and info["pid"] == os.getpid() and info["served"] == 0
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert resident.stop() == 1
    t.join(5)
    assert out == [0] and not path.exists() and resident.status() is None
    assert resident.stop() == 0


def test_an_idle_worker_stops_and_a_stale_socket_is_replaced(place):
    path = resident.address(create=True)
    dead = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    dead.bind(str(path))
    dead.close()  # the file stays: a worker that died
    assert resident.status() is None
    assert resident.hand_over(["run", "pera3-circle-sim"]) is None
    t, out = _serving(path, idle=0.5)
    t.join(10)
    assert out == [0] and not path.exists()


def _armctl(args: list[str], env: dict, cwd: Path) -> subprocess.CompletedProcess:
    script = Path(sys.executable).with_name("armctl")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "armctl.cli.main"]
    return subprocess.run([*cmd, *args], env=env, cwd=cwd, capture_output=True, text=True,
                          timeout=300)  # fmt: skip


def _metrics(folder: Path) -> dict:
    m = json.loads((folder / "metrics.json").read_text())
    return {k: v for k, v in m.items() if k not in VOLATILE_KEYS}


def test_a_run_handed_to_the_worker_is_the_run_of_its_own_process(place, tmp_path):
    env = dict(os.environ)
    env.pop(resident.OFF_ENV, None)
    started = _armctl(["worker", "start", "--idle", "120"], env, tmp_path)
    assert started.returncode == 0, started.stderr
    assert "armctl worker: started: pid" in started.stdout
    try:
        again = _armctl(["worker", "start"], env, tmp_path)
        assert "already running" in again.stdout
        args = ["run", "pera3-circle-nonsat-sim", *SHORT, "--out"]
        handed = _armctl([*args, "handed"], env, tmp_path)
        own = _armctl([*args, "own"], dict(env, **{resident.OFF_ENV: "0"}), tmp_path)
        assert handed.returncode == own.returncode == 0, handed.stderr + own.stderr
        # the summary, and the files it wrote (into its own folder)
        assert handed.stdout.replace("wrote handed/", "wrote own/") == own.stdout
        assert _metrics(tmp_path / "handed") == _metrics(tmp_path / "own")
        bad = _armctl(["run", "no-such-scenario"], env, tmp_path)
        assert bad.returncode == 2 and bad.stdout == ""
        assert bad.stderr.startswith("armctl: error: unknown scenario 'no-such-scenario'")
        assert len(bad.stderr.splitlines()) == 1
        status = _armctl(["worker", "status"], env, tmp_path)
        assert status.returncode == 0 and "2 command(s) served" in status.stdout
    finally:
        stopped = _armctl(["worker", "stop"], env, tmp_path)
    assert stopped.stdout.strip() == "armctl worker: stopped 1"
    gone = _armctl(["worker", "status"], env, tmp_path)
    assert gone.returncode == 1 and "none is running" in gone.stdout
