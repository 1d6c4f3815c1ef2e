"""``armctl draw``: one clean run on a short horizon, and bad input -> one line, non-zero exit."""

import json

import pytest

from helpers import assert_one_line_error, run_main


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    out = tmp_path_factory.mktemp("draw") / "circle"
    # a 2 s lap (the thesis's is 15 s): 800 samples at 200 Hz, then force control
    code, stdout, stderr = run_main(
        [
            "draw",
            "circle",
            "--period",
            "2",
            "--method",
            "force",
            "--canvas-offset",
            "3mm",
            "--out",
            str(out),
            "-q",
        ]
    )
    return out, code, stdout, stderr


def test_a_clean_run_writes_the_drawing_and_its_metrics(drawn):
    out, code, stdout, stderr = drawn
    assert code == 0, stderr
    assert stderr == ""
    for name in ("metrics.json", "drawing.npz", "drawings.png", "signals-force.png"):
        assert (out / name).is_file(), name
    rec = json.loads((out / "metrics.json").read_text())
    assert rec["robot"] == "pera3" and rec["shape"] == "circle" and rec["fit"] == "fourier"
    (run,) = rec["runs"]
    assert run["method"] == "force" and run["canvas_offset_m"] == pytest.approx(0.003)
    assert run["coverage"] > 0.8  # force control finds a canvas 3 mm too far
    assert "drawn" in stdout and "force" in stdout


def test_an_existing_results_folder_is_refused_without_force(drawn):
    out = drawn[0]
    code, _, err = run_main(["draw", "circle", "--period", "2", "--out", str(out), "-q"])
    assert_one_line_error(code, err, "already holds results", "--force")


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["draw", "square"], ("unknown shape 'square'", "circle")),
        (["draw", "hart"], ("did you mean 'heart'",)),
        (["draw", "circle", "--robot", "pera4"], ("unknown robot 'pera4'",)),
        (
            ["draw", "circle", "--method", "forced"],
            ("unknown drawing method", "did you mean 'force'"),
        ),
        (
            ["draw", "circle", "--canvas-offset", "3 inches"],
            ("cannot read '3 inches' as a length",),
        ),
        (
            ["draw", "circle", "--canvas-offset", "0.2"],
            ("not a misplacement of a few millimetres",),
        ),
        (["draw", "circle", "--periods", "1"], ("--periods: at least 2",)),
        (["draw", "circle", "--periods", "two"], ("invalid int value",)),
        (["draw", "circle", "--period", "0.1"], ("--period",)),
        (["draw"], ("give a SHAPE",)),
        (["draw", "circle", "--scenario", "pera3-draw-circle"], ("not both",)),
        (["draw", "--scenario", "pera3-draw-circle", "--robot", "pera5"], ("does not combine",)),
        (["draw", "--scenario", "no-such-scenario"], ("unknown scenario",)),
        (["draw", "circle", "--fit", "spline"], ("unknown fit 'spline'",)),
        (["draw", "lemniscate", "--fit", "thesis"], ("pera5's circle only",)),
    ],
)
def test_bad_input_is_one_line_and_non_zero(args, needles, tmp_path):
    code, _, err = run_main([*args, "--out", str(tmp_path / "x"), "-q"] if len(args) > 1 else args)
    assert_one_line_error(code, err, *needles)


def test_an_unreachable_shape_is_a_clean_error(tmp_path):
    bad = tmp_path / "big.toml"
    bad.write_text(
        'description = "a circle too big to reach"\n[robot]\nname = "pera3"\n'
        '[shape]\ntype = "circle"\nradius = 0.5\n'
    )
    code, _, err = run_main(["draw", "--scenario", str(bad), "--out", str(tmp_path / "o"), "-q"])
    assert_one_line_error(code, err, "big.toml", "out of reach", "mm away")


def test_a_scenario_mistake_names_the_file_and_line(tmp_path):
    bad = tmp_path / "s.toml"
    bad.write_text(
        'description = "x"\n[robot]\nname = "pera3"\n[shape]\ntype = "circle"\nradus = 0.1\n'
    )
    code, _, err = run_main(["draw", "--scenario", str(bad), "-q"])
    assert_one_line_error(code, err, "s.toml:6", "unknown key 'radus'", "did you mean 'radius'")
