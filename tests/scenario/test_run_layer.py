"""``armctl.run``: every shipped scenario from its name to a result that explains itself.

Each shipped scenario runs shortened (a short duration; one method and offset for a
drawing) and its summary must hold no NaN and the metrics its kind is judged by.  The
library's record is the file the command line writes, for one scenario of each kind.

By default the scenarios of :data:`SIBLINGS` are left to ``--long``: each has a sibling in
the default run with the same robot, law and kind that differs only in numbers (a target,
a start, the swept values), so the default run keeps one of each structure at a fraction
of the cold-cache compile time.
"""

import json
import math
import re

import pytest

import armctl
from armctl.cli.main import main
from armctl.errors import ArmctlError, ScenarioError, UnknownNameError
from armctl.scenario import Result, load_scenario, scenario_names
from armctl.scenario.parts import VOLATILE_KEYS
from regression.metrics_baseline import differences
from regression.metrics_baseline import short_overrides as short

#: The metrics each kind (or law) must report, by where they show in the summary.
TASK_KEYS = ("max_path_deviation_m", "final_distance_m", "max_abs_work_check")
JOINT_KEYS = ("max_abs_error", "settle_time", "lyapunov_nonincreasing")
DRAWING_KEYS = ("coverage", "chamfer_m", "force_mean_n")


def _no_nan(text: str) -> bool:
    return re.search(r"\bnan\b|\binf\b", text, flags=re.IGNORECASE) is None


def _records(result: Result) -> list[dict]:
    return result.metrics.get("runs", [result.metrics])


#: Scenarios whose structure a sibling in the default run has: ``name: sibling``.
SIBLINGS = {
    "pera5-circle-sim": "pera5-thesis-circle-sim",  # the same run on the derived model
    "wam7-gyro-axis": "wam7-gyro-pose",
    "wam7-tj-axis": "wam7-tj-pose",
    "planar3-tj-initials": "planar3-tj-vs-gyro-initials",  # and its own sweep test below
    "planar3-gyro-initials": "planar3-tj-vs-gyro-initials",
    "planar3-se2-tj-vs-gyro-x475": "planar3-se2-tj-vs-gyro",
    "planar2-gyro-rho-sweep": "planar2-gyro-kg-sweep",
    "pera3-draw-heart": "pera3-draw-circle",
    "pera3-draw-lemniscate": "pera3-draw-circle",
    "pera3-draw-lemniscate-passive": "pera3-draw-circle",  # its short run is the force method's
    "planar3-gyro-circle-kg300": "planar3-gyro-circle",
    "planar3-se2-gyro-x475-k12": "planar3-se2-tj-vs-gyro",
}


def _every_scenario():
    names = scenario_names()
    assert all(s in names and SIBLINGS[s] in names for s in SIBLINGS)
    return [pytest.param(n, marks=pytest.mark.long) if n in SIBLINGS else n for n in names]


@pytest.mark.parametrize("name", _every_scenario())
def test_every_shipped_scenario_summarises_itself(name):
    r = armctl.run(name, overrides=short(name))
    r.check()  # a run that diverged or stopped says so here, not as a plausible summary
    # the numbers are those of the baseline written before the last change of structure
    assert not differences(name, "short", r), differences(name, "short", r)
    text = r.summary()
    assert text.startswith(name) and _no_nan(text), text
    scn = r.scenario
    for rec in _records(r):
        if scn.kind == "drawing":
            assert all(k in rec for k in DRAWING_KEYS)
            assert "Chamfer" in text and "drawn" in text
        elif scn.data["controller"]["type"] == "transpose_jacobian":
            assert all(k in rec for k in TASK_KEYS) and rec["max_path_deviation_m"] is not None
            assert "path deviation" in text
        elif scn.data["controller"]["type"] == "joint_gyroscopic":
            assert rec["theta_min_deg"] is not None and rec["theta_max_deg"] is not None
            assert "theta band" in text or "direction error band" in text
        elif scn.kind == "experiment":
            assert "table_5_1" in rec or "drift_rad" in rec
        else:
            assert all(k in rec for k in JOINT_KEYS)
            assert "max |e|" in text
    assert r.figures(), "every kind draws its figures"


#: One scenario of each kind, shortened, through the library and through the command line.
ONE_OF_EACH = (
    "pera3-circle-sim",
    "pera3-circle-sampled",
    "pera3-spr",
    "planar2-gyro-kg-sweep",
    "pera3-draw-circle",
)


def _strip(x):
    if isinstance(x, dict):
        return {k: _strip(v) for k, v in x.items() if k not in VOLATILE_KEYS}
    if isinstance(x, list):
        return [_strip(v) for v in x]
    return x


@pytest.mark.parametrize("name", ONE_OF_EACH)
def test_the_library_record_is_the_file_the_cli_writes(name, tmp_path):
    out = tmp_path / "cli"
    sets = [a for o in short(name) for a in ("--set", o)]
    assert main(["run", name, "--out", str(out), "--no-plots", "-q", *sets]) == 0
    written = json.loads((out / "metrics.json").read_text())
    lib = armctl.run(name, overrides=short(name))
    assert _strip(lib.metrics) == _strip(written)
    assert lib.metrics["kind"] == lib.kind and lib.kind == load_scenario(name).kind
    # the volatile keys are there and only they were left out
    assert "wall_time_s" in json.dumps(written) or lib.kind == "drawing"


def test_a_result_saves_itself_atomically_and_is_immutable(tmp_path):
    r = armctl.run("planar3-se2-line", overrides=["simulation.duration=0.5"])
    written = r.save(tmp_path / "r")
    assert {"metrics.json", "trajectory.npz", "path.png"} <= set(written)
    assert json.loads((tmp_path / "r" / "metrics.json").read_text()) == r.metrics
    with pytest.raises(AttributeError):
        r.metrics = {}  # type: ignore[misc]
    assert "orientation error" in r.summary() and "path deviation" in r.summary()
    # the peaks are read on the dense grid (5 points per 5 ms step), never below the saved one
    m = r.metrics
    assert m["peak_step_s"] == pytest.approx(0.001)
    assert all(a >= b for a, b in zip(m["max_abs_u"], m["max_abs_u_saved"]))
    assert m["max_abs_torque"] == pytest.approx(max(m["max_abs_u"]))


def test_the_tj_initials_sweep_exits_0_with_its_four_path_deviations(tmp_path, capsys):
    out = tmp_path / "tj"
    code = main(["run", "planar3-tj-initials", "--out", str(out), "-q",
                 "--set", "simulation.duration=1"])  # fmt: skip
    text = capsys.readouterr().out
    assert code == 0
    lines = [ln for ln in text.splitlines() if ln.startswith("planar3-tj-initials [x0=")]
    assert len(lines) == 4 and all("path deviation" in ln for ln in lines)
    rec = json.loads((out / "metrics.json").read_text())
    assert all(math.isfinite(r["max_path_deviation_m"]) for r in rec["runs"])
    assert (out / "path.png").is_file()


def test_the_joint_gyroscopic_sweep_prints_five_bands_and_draws_figure_a2(tmp_path, capsys):
    out = tmp_path / "jg"
    assert main(["run", "planar2-joint-gyro", "--out", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    bands = [ln for ln in text.splitlines() if "theta band after 20 s" in ln]
    assert len(bands) == 5
    assert (out / "direction.png").is_file()
    rec = json.loads((out / "metrics.json").read_text())
    assert [r["label"] for r in rec["runs"]] == ["kg=0.5", "kg=1", "kg=2", "kg=4", "kg=20"]
    # the band narrows as k_g grows (Table A.1)
    widths = [r["theta_max_deg"] - r["theta_min_deg"] for r in rec["runs"]]
    assert widths == sorted(widths, reverse=True)


def test_a_folder_named_like_a_shipped_scenario_does_not_hide_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pera3-circle-sim").mkdir()
    assert load_scenario("pera3-circle-sim").name == "pera3-circle-sim"
    (tmp_path / "mine.toml").write_text("not toml [")
    with pytest.raises(ScenarioError, match="TOML syntax error"):
        load_scenario("mine.toml")
    with pytest.raises(ScenarioError, match="is a folder"):
        load_scenario("./pera3-circle-sim")
    with pytest.raises(UnknownNameError, match=r"write \./mine"):
        (tmp_path / "mine").write_text("")
        load_scenario("mine")
    with pytest.raises(ArmctlError, match="no scenario given"):
        load_scenario(" ")


def test_run_refuses_options_that_do_not_apply():
    with pytest.raises(ArmctlError, match="not a sweep"):
        armctl.run("pera3-circle-sim", resume=True)
    with pytest.raises(ArmctlError, match="not a sweep"):
        armctl.run("pera3-circle-sim", batch=2)
    with pytest.raises(ArmctlError, match="expected a scenario name"):
        armctl.run(42)  # type: ignore[arg-type]
