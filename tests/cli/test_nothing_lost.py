"""Nothing finished is lost: an interrupted or failing sweep keeps every
finished run on disk, says what was lost and resumes; writes are atomic; Ctrl-C in the
hardware loop keeps the finished periods."""

import json

import numpy as np
import pytest

import armctl  # noqa: F401
import armctl.scenario._run._run_experiment as experiment
from armctl.cli.main import main
from armctl.errors import SimulationDiverged

pytestmark = pytest.mark.slow

SHORT = ["--set", "simulation.duration=0.05", "--no-plots", "-q"]


def _failing_after(monkeypatch, n, exc):
    real = experiment.run_one
    calls = {"n": 0}

    def run_one(scn, progress=None):
        calls["n"] += 1
        if calls["n"] > n:
            raise exc
        return real(scn, progress)

    monkeypatch.setattr(experiment, "run_one", run_one)
    return calls


def test_interrupted_sweep_keeps_finished_runs_and_resumes(tmp_path, monkeypatch, capsys):
    out = tmp_path / "gc"
    _failing_after(monkeypatch, 2, KeyboardInterrupt())
    rc = main(["run", "pera3-gravity-comp", "--out", str(out), *SHORT])
    assert rc == 130
    err = capsys.readouterr().err
    assert "2 of 5 runs finished" in err and "not run:" in err and "--resume" in err
    rec = json.loads((out / "metrics.json").read_text())
    assert rec["status"] == "incomplete" and len(rec["runs"]) == 2 and len(rec["not_run"]) == 3
    assert sorted(p.name for p in (out / "members").iterdir()) == ["000", "001"]
    # without --resume or --force the results are not overwritten
    monkeypatch.undo()
    assert main(["run", "pera3-gravity-comp", "--out", str(out), *SHORT]) != 0
    # --resume runs only what is missing
    calls = _failing_after(monkeypatch, 10, RuntimeError("unreachable"))
    assert main(["run", "pera3-gravity-comp", "--out", str(out), "--resume", *SHORT]) == 0
    assert calls["n"] == 3
    rec = json.loads((out / "metrics.json").read_text())
    assert rec["status"] == "completed" and [r.get("resumed", False) for r in rec["runs"]] == [
        True,
        True,
        False,
        False,
        False,
    ]
    with np.load(out / "trajectory.npz") as z:
        assert {f"run{i}_q" for i in range(5)} <= set(z.files)
    # every result is inside --out: nothing escapes it
    assert all(
        p.resolve().is_relative_to(out.resolve()) for p in tmp_path.rglob("*") if p.is_file()
    )


def test_a_failing_member_does_not_lose_the_others(tmp_path, monkeypatch, capsys):
    out = tmp_path / "gc"
    _failing_after(monkeypatch, 1, SimulationDiverged("diverged at t = 0.01 s"))
    rc = main(["run", "pera3-gravity-comp", "--out", str(out), *SHORT])
    assert rc != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "1 of 5 runs finished" in err[0] and "failed:" in err[0]
    rec = json.loads((out / "metrics.json").read_text())
    assert [r["status"] for r in rec["runs"]] == ["completed"] + ["failed"] * 4


def test_atomic_write_leaves_no_half_file(tmp_path, monkeypatch):
    from armctl._io import atomic_write as _atomic_write

    target = tmp_path / "trajectory.npz"

    def crash(f):
        f.write(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError):
        _atomic_write(target, crash)
    assert list(tmp_path.iterdir()) == []
    _atomic_write(target, lambda f: f.write(b"whole"))
    with pytest.raises(OSError):
        _atomic_write(target, crash)
    assert target.read_bytes() == b"whole"  # the old result survives a crashed rewrite


def test_ctrl_c_in_the_loop_keeps_the_finished_periods():
    from armctl.control import GravityCompensation
    from armctl.hardware import SimulatedPeraBackend, run_loop
    from armctl.robots import get_robot
    from armctl.sim import Plant

    robot = get_robot("pera3")
    inner = SimulatedPeraBackend(Plant(robot, sensors="position"), [0.0, 0.0, 0.5])
    stopped = {"n": 0}

    backend = inner
    real_read, k = backend.read, {"n": 0}

    def read():
        k["n"] += 1
        if k["n"] == 30:
            raise KeyboardInterrupt
        return real_read()

    real_stop = backend.stop

    def stop():
        stopped["n"] += 1
        real_stop()

    backend.read, backend.stop = read, stop
    res = run_loop(backend, GravityCompensation(robot), None, duration=1.0)
    # read 1 is start()'s, reads 2..29 are periods 1..28: Ctrl-C in period 29
    assert res.interrupted and res.t.size == 29 and stopped["n"] == 1
    assert res.faults[-1].kind == "interrupted" and np.all(np.isfinite(res.counts))
