"""W4: time to the first result, whole processes cold and warm, and a second run."""

import atexit
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from armctl.bench import Entry, Measured, Skip, Workload


def _armctl_command() -> list[str]:
    script = Path(sys.executable).with_name("armctl")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", "armctl.cli.main"]


def run_process(cmd: list[str], env: dict[str, str], timeout: float | None = None) -> Measured:
    """``cmd`` as a process: its wall time and peak memory; a non-zero exit raises
    RuntimeError, a process still running after ``timeout`` s is killed (TimeoutError)."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=env)
        timer = threading.Timer(timeout, proc.kill) if timeout is not None else None
        if timer is not None:
            timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if timer is not None:
            timer.cancel()
            if wall >= timeout:  # type: ignore[operator]
                raise TimeoutError(f"{' '.join(cmd)}: over {timeout:g} s")
        if proc.returncode != 0:
            err.seek(0)
            tail = err.read().decode(errors="replace").strip().splitlines()
            raise RuntimeError(f"exit {proc.returncode}: {tail[-1] if tail else ''}")
    return Measured(value=None, seconds=wall, peak_rss_mb=usage.ru_maxrss / 1024.0)


#: W4's 7-DoF URDF arm: the stock Panda of example-robot-data to its hand (fingers locked),
#: saturated PBC to a set point.  ``{urdf}`` is the wheel's file.
PANDA_SCENARIO = """\
description = "stock Panda to panda_hand, saturated PBC to a set point"
[robot]
file = "{urdf}"
tip = "panda_hand"
locked = {{ panda_finger_joint1 = 0.02 }}
[plant]
saturate = true
[controller]
type = "saturated_pbc"
alpha = [2, 2, 2, 2, 2, 2, 2]
beta = [20, 20, 20, 20, 20, 20, 20]
Kc = [1, 1, 1, 1, 1, 1, 1]
Rc = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
[reference]
type = "setpoint"
q = [0.1, -0.2, 0.1, -1.9, 0.1, 1.9, 0.9]
[initial]
q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
[simulation]
duration = 5
"""


def _panda_urdf() -> Path:
    import sysconfig

    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
    urdf = root / "robots/panda_description/urdf/panda.urdf"
    if not urdf.is_file():
        raise Skip("example-robot-data is not installed (pip install example-robot-data)")
    return urdf


class StartCaches:
    """One W4 command's folders: each cold run gets an empty cache; the last one filled
    serves the warm runs."""

    def __init__(self, args: list[str]):
        self.work = Path(tempfile.mkdtemp(prefix="armctl-bench-w4-"))
        atexit.register(shutil.rmtree, self.work, ignore_errors=True)
        self.args = args
        self.filled: Path | None = None

    def command(self) -> list[str]:
        return [*_armctl_command(), *self.args]

    def run(self, cache: Path) -> Measured:
        env = dict(os.environ, ARMCTL_CACHE_DIR=str(cache))
        return run_process(self.command(), env)

    def cold(self) -> Measured:
        cache = Path(tempfile.mkdtemp(prefix="cache-", dir=self.work))
        result = self.run(cache)
        if self.filled is not None:
            shutil.rmtree(self.filled, ignore_errors=True)
        self.filled = cache
        return result

    def warm(self) -> Measured:
        if self.filled is None:
            self.cold()
        assert self.filled is not None
        return self.run(self.filled)


def _run_args(scenario: str, *flags: str) -> Callable[[Path], list[str]]:
    def args(work: Path) -> list[str]:
        return ["run", scenario, "--out", str(work / "out"), "--force", *flags]

    return args


def _panda_args(work: Path) -> list[str]:
    path = work / "panda7-sat-pbc.toml"
    path.write_text(PANDA_SCENARIO.format(urdf=_panda_urdf()))
    return ["run", str(path), "--allow-outside", "--out", str(work / "out"), "--force"]


#: W4's commands: name -> (arguments, what it is); each is timed cold and warm.
W4_COMMANDS: dict[str, tuple[Callable[[Path], list[str]], str]] = {
    "pera3": (_run_args("pera3-circle-sim"), "`armctl run pera3-circle-sim` with its figures"),
    "pera3_no_plots": (
        _run_args("pera3-circle-sim", "--no-plots"),
        "`armctl run pera3-circle-sim --no-plots`",
    ),
    "pera5": (_run_args("pera5-circle-sim"), "`armctl run pera5-circle-sim` with its figures"),
    "urdf7": (_panda_args, "a 7-DoF URDF arm (Panda), saturated PBC, 5 s, with its figures"),
}
#: W4's start-up commands (nothing computed): timed warm only.
W4_STARTUP = {"help": ["--help"], "version": ["--version"], "list": ["list"]}
#: W4's single-state queries: `armctl model` at one state, each with an empty cache
W4_MODEL_CHAIN = 64


def _model_panda(work: Path) -> list[str]:
    return ["model", str(_panda_urdf()), "--tip", "panda_hand", "--locked",
            "panda_finger_joint1=0.02", "--q", "0.1,-0.2,0.1,-1.9,0.1,1.9,0.9"]  # fmt: skip


def _model_chain(work: Path) -> list[str]:
    from armctl.robots import robot_to_urdf

    from ._common import synthetic_chain

    path = work / f"chain{W4_MODEL_CHAIN}.urdf"
    path.write_text(robot_to_urdf(synthetic_chain(W4_MODEL_CHAIN)))
    q = ",".join(f"{0.1 * (-1) ** i:g}" for i in range(W4_MODEL_CHAIN))
    return ["model", str(path), "--q", q]


W4_MODEL = {
    "model_urdf7": (_model_panda, "`armctl model` on the 7-DoF URDF (Panda) at one state"),
    "model_chain64": (_model_chain, f"`armctl model` on a {W4_MODEL_CHAIN}-link chain URDF"),
}


def _second_run():
    """``armctl.run`` of pera3-circle-sim again in the same process with other gains."""
    import armctl

    armctl.run("pera3-circle-sim")  # the first run: traces and compiles (not timed)
    calls = {"k": 0}

    def run():
        calls["k"] += 1
        alpha = [11.0 * (1 + 1e-3 * calls["k"]), 1.7, 6.0]  # new gains, same structure
        r = armctl.run("pera3-circle-sim", overrides=[f"controller.alpha={alpha}"])
        return np.asarray(r.trajectory.q)

    return run


def _in_process(args: list[str]) -> float:
    """``armctl ARGS`` run as its console script runs it, but in this process (its output
    discarded); the wall time, s.  A non-zero exit is the command's failure."""
    import contextlib
    import io
    import runpy

    argv, sys.argv = sys.argv, ["armctl", *args]
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            runpy.run_module("armctl.cli.main", run_name="__main__")
    except SystemExit as exit_:
        if exit_.code:
            raise RuntimeError(f"armctl {' '.join(args)}: exit {exit_.code}") from None
    finally:
        sys.argv = argv
    return time.perf_counter() - t0


def _resident(name: str):
    """The command of ``name`` a second time in one process: what a resident process that
    keeps JAX imported and the programs compiled would take, its client's start aside."""

    def prepare():
        caches = StartCaches([])
        caches.args = W4_COMMANDS[name][0](caches.work)
        _in_process(caches.args)  # the first run in this process: compiles (not timed)
        return lambda: Measured(seconds=_in_process(caches.args))

    return prepare


#: the resident workers of the `*_worker` entries: one with the figures' helper process, one
#: without (``ARMCTL_FIGURE_PROCESS=0``: every figure in the worker itself)
_WORKERS: dict[bool, dict] = {}
#: the commands also timed with every figure saved in the command's own process
SERIAL_FIGURES = ("pera5", "urdf7")


def _worker(serial: bool) -> dict:
    if serial not in _WORKERS:
        work = Path(tempfile.mkdtemp(prefix="armctl-bench-w4-worker-"))
        atexit.register(shutil.rmtree, work, ignore_errors=True)
        env = dict(os.environ, ARMCTL_CACHE_DIR=str(work / "cache"),
                   ARMCTL_RESIDENT_DIR=str(work / "w"))  # fmt: skip
        env.pop("ARMCTL_RESIDENT", None)
        if serial:
            env["ARMCTL_FIGURE_PROCESS"] = "0"
        run_process([*_armctl_command(), "worker", "start", "--idle", "900"], env)
        _WORKERS[serial] = dict(work=work, env=env)
        atexit.register(_stop_workers)
    return _WORKERS[serial]


def _through_worker(name: str, serial: bool = False):
    """The command of ``name`` as a process that hands its work to a resident worker
    (``armctl worker start``; one for every such entry, with one cache), after a first run of
    it there (not timed): the client's start, the transfer and the warm worker's run."""

    def prepare():
        worker = _worker(serial)
        (worker["work"] / name).mkdir(exist_ok=True)
        args = W4_COMMANDS[name][0](worker["work"] / name)
        cmd = [*_armctl_command(), *args]
        run_process(cmd, worker["env"])
        return lambda: run_process(cmd, worker["env"])

    return prepare


def _stop_workers() -> None:
    for serial in list(_WORKERS):
        worker = _WORKERS.pop(serial)
        subprocess.run([*_armctl_command(), "worker", "stop"], env=worker["env"],
                       capture_output=True, timeout=60)  # fmt: skip


def w4() -> Workload:
    states: dict[str, StartCaches] = {}

    def state(name: str) -> StartCaches:
        if name not in states:
            caches = StartCaches([])
            caches.args = W4_COMMANDS[name][0](caches.work)
            states[name] = caches
        return states[name]

    def cold(name: str):
        return lambda: state(name).cold

    def warm(name: str, serial: bool = False):
        def prepare():
            s = state(name)
            if s.filled is None:
                s.cold()  # fill a cache first (not timed)
            if not serial:
                return s.warm
            env = dict(os.environ, ARMCTL_CACHE_DIR=str(s.filled), ARMCTL_FIGURE_PROCESS="0")
            return lambda: run_process(s.command(), env)

        return prepare

    def startup(args: list[str]):
        def prepare():
            env = dict(os.environ)
            return lambda: run_process([*_armctl_command(), *args], env)

        return prepare

    entries = []
    for name, (_, what) in W4_COMMANDS.items():
        # "armctl" and "armctl_cold" keep the names of earlier records (pera3, figures)
        warm_name = "armctl" if name == "pera3" else f"{name}_warm"
        cold_name = "armctl_cold" if name == "pera3" else f"{name}_cold"
        entries.append(Entry(cold_name, cold(name), kind="armctl-variant",
                             first_call_counts=True, note=f"{what}, cold: a new, empty "
                             "ARMCTL_CACHE_DIR every run"))  # fmt: skip
        entries.append(Entry(warm_name, warm(name), kind="armctl" if name == "pera3"
                             else "armctl-variant", first_call_counts=True,
                             note=f"{what}, warm: the caches a cold run filled"))  # fmt: skip
    for name in SERIAL_FIGURES:
        what = W4_COMMANDS[name][1]
        entries.append(Entry(f"{name}_warm_serial_figures", warm(name, serial=True),
                             kind="armctl-variant", first_call_counts=True,
                             note=f"{what}, warm, every figure saved in the command's own "
                             "process (ARMCTL_FIGURE_PROCESS=0)"))  # fmt: skip
    for name, (_, what) in W4_COMMANDS.items():
        entries.append(Entry(f"{name}_resident", _resident(name), kind="armctl-variant",
                             first_call_counts=True, repeats=1,
                             note=f"{what}, a second time in one process (a resident process's "
                             "warm run, its client's start not included)"))  # fmt: skip
    for name, (_, what) in W4_COMMANDS.items():
        entries.append(Entry(f"{name}_worker", _through_worker(name), kind="armctl-variant",
                             first_call_counts=True, repeats=3,
                             note=f"{what}, handed to a resident worker (`armctl worker start`) "
                             "that ran it once before: the client's whole process"))  # fmt: skip
    for name in SERIAL_FIGURES:
        what = W4_COMMANDS[name][1]
        entries.append(Entry(f"{name}_worker_serial_figures", _through_worker(name, True),
                             kind="armctl-variant", first_call_counts=True, repeats=3,
                             note=f"{what}, handed to a resident worker that saves every "
                             "figure itself (ARMCTL_FIGURE_PROCESS=0)"))  # fmt: skip
    for name, (make, what) in W4_MODEL.items():

        def model(make=make):
            def prepare():
                caches = StartCaches([])
                caches.args = make(caches.work)
                return caches.cold

            return prepare

        entries.append(Entry(name, model(), kind="armctl-variant", first_call_counts=True,
                             note=f"{what}, an empty ARMCTL_CACHE_DIR"))  # fmt: skip
    for name, args in W4_STARTUP.items():
        entries.append(Entry(name, startup(args), kind="armctl-variant", first_call_counts=True,
                             note=f"`armctl {' '.join(args)}` as a process"))  # fmt: skip
    entries.append(Entry("second_run", _second_run, kind="armctl-variant",
                         note="`armctl.run('pera3-circle-sim')` again in one process, other "
                         "alpha (same structure): no figures"))  # fmt: skip
    return Workload(
        "W4",
        "time to the first result: `armctl run` of pera3-circle-sim (with and without "
        "figures), pera5-circle-sim and a 7-DoF URDF arm as processes, cold (empty "
        "ARMCTL_CACHE_DIR) and warm (the caches a cold run filled); `armctl --help`, "
        "`--version`, `list`; a second `armctl.run` in one process",
        entries,
        close=_stop_workers,
    )
