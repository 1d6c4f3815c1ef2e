"""What the run layer does with runs that go wrong: nothing computed is lost, nothing mixed,
nothing too large started, one line per mistake."""

import json
import os
import subprocess
import sys

import pytest

import armctl
from armctl._io import LOCK_NAME, results_lock
from armctl.cli.main import main
from armctl.errors import ArmctlError, RunInterrupted
from armctl.scenario import LIMITS, ResourceLimit, RunStatus, SimulationResult, load_scenario
from armctl.scenario.parts import check_resources


def one_line_error(capsys, code, *needles):
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0 and len(err) == 1 and err[0].startswith("armctl: error: "), err
    for n in needles:
        assert n in err[0], err[0]


# ---------------------------------------------------------------- the results folder lock


def test_a_folder_in_use_is_refused(tmp_path, capsys):
    out = tmp_path / "busy"
    out.mkdir()
    (out / LOCK_NAME).write_text("1\n")  # process 1 is alive: a run is writing there
    code = main(["run", "pera3-circle-sim", "--out", str(out), "-q"])
    one_line_error(capsys, code, "another armctl run", "process 1")
    assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]  # nothing written


def test_a_stale_lock_is_taken_over_and_every_exit_releases_it(tmp_path):
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    dead = int(done.stdout)  # a process that has exited
    out = tmp_path / "stale"
    out.mkdir()
    (out / LOCK_NAME).write_text(f"{dead}\n")
    with results_lock(out):
        assert (out / LOCK_NAME).read_text().split()[0] == str(os.getpid())
    assert not (out / LOCK_NAME).exists()
    with pytest.raises(RuntimeError), results_lock(out):
        raise RuntimeError("a crash inside the run")
    assert not (out / LOCK_NAME).exists()


def test_two_runs_into_one_folder_do_not_mix(tmp_path, capsys):
    out = tmp_path / "one"
    holder = subprocess.Popen(  # another process holding the folder while it "runs"
        [sys.executable, "-c",
         "import sys, time; from armctl._io import results_lock\n"
         "with results_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(60)",
         str(out)],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "held"
        code = main(["run", "pera3-circle-sim", "--out", str(out), "-q"])
        one_line_error(capsys, code, "another armctl run", f"process {holder.pid}")
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()
    assert not (out / "metrics.json").exists()


# ------------------------------------------------------------------ runs cut short


def test_an_experiment_cut_short_keeps_its_run_and_its_table_window(tmp_path, capsys):
    """A run shortened into its last phase keeps everything and a Table 5.1 row over the part
    of the window it reached; one shortened before the last phase starts is refused first."""
    out = tmp_path / "short"
    code = main(["run", "pera3-circle-exp", "--out", str(out), "-q", "--no-plots",
                 "--set", "simulation.duration=5.2"])  # fmt: skip
    assert code == 0
    rec = json.loads((out / "metrics.json").read_text())
    assert rec["table_5_1"] is not None and "table_5_1_missing" not in rec
    assert (out / "trajectory.npz").is_file()
    capsys.readouterr()
    before = tmp_path / "before"
    code = main(["run", "pera3-circle-exp", "--out", str(before), "-q", "--no-plots",
                 "--set", "simulation.duration=0.5"])  # fmt: skip
    one_line_error(capsys, code, "phases #2] start", "not before the end of the run")
    assert not before.exists()


def test_an_experiment_interrupted_before_its_window_keeps_its_run(tmp_path, monkeypatch):
    """Ctrl-C before Table 5.1's window opens: the run so far is kept, the missing row says
    why instead of failing the whole record."""
    import armctl.scenario._run._hardware as experiment

    real = experiment.build_backend

    def build_backend(scn, setup):
        backend, safety = real(scn, setup)
        read, calls = backend.read, {"n": 0}

        def interrupting_read():
            calls["n"] += 1
            if calls["n"] == 100:  # period 99, t = 0.495 s: long before the window at 5 s
                raise KeyboardInterrupt
            return read()

        backend.read = interrupting_read
        return backend, safety

    monkeypatch.setattr(experiment, "build_backend", build_backend)
    with pytest.raises(RunInterrupted) as info:  # by default the interruption is an error ...
        armctl.run("pera3-circle-exp", overrides=["simulation.duration=5.2"])
    assert info.value.result.metrics["interrupted"]  # ... that carries the run so far
    r = armctl.run("pera3-circle-exp", overrides=["simulation.duration=5.2"], throw=False)
    assert r.status is RunStatus.INTERRUPTED
    rec = r.metrics
    assert rec["interrupted"] and rec["status"].startswith("interrupted at t = 0.49")
    assert rec["table_5_1"] is None
    assert "before Table 5.1's window (5, 5.2] s opens" in rec["table_5_1_missing"]
    assert rec["table_5_1_missing"] in r.summary()
    assert r.trajectory.t.size == 99
    written = r.save(tmp_path / "cut")
    assert "trajectory.npz" in written
    assert json.loads((tmp_path / "cut" / "metrics.json").read_text())["table_5_1"] is None


def test_resume_reuses_members_with_null_metrics_and_reruns_a_truncated_one(tmp_path, capsys):
    out = tmp_path / "gc"
    args = ["run", "pera3-gravity-comp", "--out", str(out), "-q", "--no-plots",
            "--set", "simulation.duration=0.2"]  # fmt: skip
    assert main(args) == 0
    m0 = out / "members" / "000" / "metrics.json"
    rec = json.loads(m0.read_text())
    assert rec["settle_time"] is None  # a metric saved as null (no reference: NaN)
    npz = out / "members" / "001" / "trajectory.npz"
    npz.write_bytes(npz.read_bytes()[:100])  # a truncated member file
    capsys.readouterr()
    assert main([*args, "--resume"]) == 0
    text = capsys.readouterr().out
    assert text.count("[start") == 5 or text.count("drift") == 5, text
    again = json.loads((out / "metrics.json").read_text())
    assert [r.get("resumed", False) for r in again["runs"]] == [True, False, True, True, True]


def test_resume_of_a_plain_run_is_refused(capsys):
    code = main(["run", "pera3-circle-sim", "--resume", "-q"])
    one_line_error(capsys, code, "--resume applies to [sweep] scenarios")


# ------------------------------------------------------------------ resource limits


@pytest.mark.parametrize(
    ("name", "override", "key"),
    [
        ("pera3-circle-sim", "simulation.dt=1e-12", "steps"),
        ("pera3-circle-sim", "simulation.duration=1e308", "steps"),
        ("pera3-circle-exp", "simulation.rate=1e9", "periods"),
        ("pera3-circle-sampled", "simulation.rate=1e12", "steps"),
    ],
)
def test_a_run_beyond_a_limit_is_refused_before_it_starts(name, override, key, capsys, tmp_path):
    code = main(["run", name, "--set", override, "--out", str(tmp_path / "x")])
    one_line_error(capsys, code, "beyond the limit", f"--limit {key}=")
    assert not (tmp_path / "x").exists()


def test_a_limit_can_be_raised(tmp_path):
    scn = load_scenario("pera3-circle-sim", ["simulation.dt=1e-6"])
    with pytest.raises(ResourceLimit):
        check_resources(scn)
    est = check_resources(scn, {**LIMITS, "steps": 1e8, "samples": 1e8, "memory_gib": 64})
    assert est["steps"] == pytest.approx(2e7)


@pytest.mark.parametrize(
    ("flags", "needle"),
    [(["--batch", "1000000000"], "--batch 1000000000"), (["--budget", "1000000000"], "--budget")],
)
def test_tuning_beyond_a_limit_is_refused(flags, needle, capsys, tmp_path):
    argv = ["tune", "pera3-circle-sim", "--budget", "8", *flags, "--out", str(tmp_path / "t")]
    one_line_error(capsys, main(argv), needle, "beyond the limit")


def test_a_bad_limit_is_one_line(capsys):
    code = main(["run", "pera3-circle-sim", "--limit", "speed=2"])
    one_line_error(capsys, code, "--limit 'speed=2'", "memory_gib")


def test_tune_refuses_a_negative_seed(capsys, tmp_path):
    code = main(["tune", "pera3-circle-sim", "--budget", "8", "--seed", "-1",
                 "--out", str(tmp_path / "t")])  # fmt: skip
    one_line_error(capsys, code, "--seed must be >= 0")


# JAX warns of any fork; this child only closes its stdout and starts a new interpreter
@pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning")
def test_a_closed_stdout_is_an_error_not_a_silent_success():
    cmd = [
        sys.executable,
        "-c",
        "import sys; from armctl.cli.main import main; sys.exit(main(['robots']))",
    ]
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          close_fds=True, preexec_fn=lambda: os.close(1))  # fmt: skip
    assert done.returncode != 0 and "standard output is closed" in done.stderr


def test_run_rejects_a_non_scenario(capsys):
    with pytest.raises(ArmctlError):
        armctl.run(3.5)  # type: ignore[arg-type]


def test_a_target_out_of_reach_is_refused_before_anything_is_compiled(capsys, tmp_path):
    code = main(["run", "wam7-tj-pose", "--set", "controller.target=[3.0, 0.0, 0.5]",
                 "--out", str(tmp_path / "far")])  # fmt: skip
    one_line_error(capsys, code, "[controller] target", "beyond its reach")
    assert not (tmp_path / "far").exists()


def test_model_refuses_q_beyond_the_joint_limits(capsys):
    code = main(["model", "pera3", "--q", "0,10,0"])
    one_line_error(capsys, code, "--q: joint 2 at 10", "outside its limits")


def test_bench_refuses_an_empty_only(capsys):
    one_line_error(capsys, main(["bench", "--only", ""]), "--only: unknown workload")


def test_a_full_disk_is_one_line_and_keeps_what_was_written(tmp_path, monkeypatch, capsys):
    import armctl.scenario._results._result as result

    def full(path, arrays):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(result, "write_npz", full)
    code = main(["run", "pera3-circle-sim", "--out", str(tmp_path / "o"), "-q", "--no-plots",
                 "--set", "simulation.duration=0.2"])  # fmt: skip
    one_line_error(capsys, code, "cannot write", "No space left on device")


def test_an_experiment_warns_of_alpha_above_the_saturation_bound(tmp_path, capsys):
    code = main(["run", "pera3-spr", "--out", str(tmp_path / "a"), "-q", "--no-plots",
                 "--set", "simulation.duration=0.2",
                 "--set", "controller.alpha=[100, 100, 100]"])  # fmt: skip
    assert code == 0
    err = capsys.readouterr().err
    assert "armctl: warning:" in err and "alpha" in err
    rec = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert rec["warnings"] and "alpha" in rec["warnings"][0]


def test_an_unknown_robot_file_key_lists_the_allowed_keys(tmp_path, capsys):
    p = tmp_path / "r.toml"
    p.write_text(
        'name = "x"\nconvention = "modified"\n[[joint]]\ndh = [0, 0, 0, 0]\nmass = 1\nbogus = 2\n'
    )
    one_line_error(
        capsys, main(["model", str(p), "--q", "0"]), "unknown key 'bogus'", "allowed:", "mass"
    )


def test_two_threads_into_one_folder_one_is_refused_and_nothing_mixes(tmp_path):
    """Threads of one process share its process id: the second is refused as a second
    process is (no KeyError when the first lets go; the lock goes with the first)."""
    import threading

    import armctl

    out = tmp_path / "one"
    held, release, seen = threading.Event(), threading.Event(), {}

    def holder():
        with results_lock(out):
            held.set()
            release.wait(30)

    t = threading.Thread(target=holder)
    t.start()
    try:
        assert held.wait(30)

        def second():
            try:
                armctl.run("pera3-circle-sim", out=out)
            except Exception as err:  # noqa: BLE001 - the kind is checked below
                seen["err"] = err

        other = threading.Thread(target=second)
        other.start()
        other.join(60)
        err = seen["err"]
        assert type(err).__name__ == "InputError" and "another armctl run (thread" in str(err)
        assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]
    finally:
        release.set()
        t.join()
    assert not out.exists()  # the holder made the folder and left it empty


def test_result_save_refuses_another_runs_folder_without_force(tmp_path):
    import numpy as np

    from armctl.errors import InputError
    from armctl.scenario import load

    other = tmp_path / "other"
    other.mkdir()
    (other / "metrics.json").write_text('{"status": "completed"}\n')
    r = SimulationResult(scenario=load("planar2-joint-gyro"), metrics={"status": "completed"},
               arrays={"t": np.zeros(2)})  # fmt: skip
    with pytest.raises(InputError, match="already holds another run's results"):
        r.save(other)
    assert (other / "metrics.json").read_text() == '{"status": "completed"}\n'
    assert r.save(other, force=True) == ["metrics.json", "trajectory.npz"]
    mine = tmp_path / "mine"
    r.save(mine)
    assert r.save(mine, data=False) == []  # its own folder: saved again without force
    assert not (mine / LOCK_NAME).exists()
