"""The inverse-free comparison in docs/drawing.md is what its generator renders from the
measured numbers (docs/img/drawing/inverse-free.json), and the claims file reads metrics
that the drawing runs record.  The re-measurement is a long test."""

import importlib.util
import json
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "docs" / "img" / "drawing" / "inverse-free.json"
CLAIMS = ROOT / "src" / "armctl" / "report" / "claims" / "000-drawing-inverse-free.toml"


def _generator():
    spec = importlib.util.spec_from_file_location(
        "make_inverse_free_doc", Path(__file__).with_name("make_inverse_free_doc.py")
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_doc_block_is_rendered_from_the_measured_numbers():
    gen = _generator()
    data = json.loads(DATA.read_text())
    text = (ROOT / "docs" / "drawing.md").read_text()
    block = text.split(gen.BEGIN, 1)[1].split(gen.END, 1)[0].strip()
    assert block == gen.render(data).strip()
    for shape in data["shapes"].values():
        assert len(shape["runs"]) == len(gen.METHODS) * len(gen.OFFSETS)
        assert (ROOT / "docs" / shape["image"]).exists()


def test_the_claims_file_names_shipped_scenarios_and_recorded_metrics():
    from armctl._catalogue import scenario_names
    from armctl.scenario import load_scenario

    gen = _generator()
    topic = tomllib.loads(CLAIMS.read_text())
    assert topic["thesis"] in ("000", "001")
    shipped = set(scenario_names())
    assert set(topic["scenarios"]) <= shipped
    ids = [c["id"] for c in topic["claim"]]
    assert len(ids) == len(set(ids))
    for c in topic["claim"]:
        assert c["scenario"] in topic["scenarios"]
        runs, index, key = c["metric"].split(".", 2)
        d = load_scenario(c["scenario"]).data["drawing"]
        methods, offsets = d["methods"], d["offsets"]
        assert runs == "runs" and 0 <= int(index) < len(methods) * len(offsets)
        assert methods[int(index) % len(methods)] == "inverse_free"  # the run it is about
        assert key in gen.KEEP or key.split(".")[0] == "energy"  # the run's energy record
        assert c["check"]["op"] in ("approx", "<=", ">=", "<", ">", "argmax", "none")
        assert isinstance(c["thesis_value"], str) and isinstance(c["explanation"], str)


@pytest.mark.long
def test_the_measured_numbers_are_current():
    gen = _generator()
    data = json.loads(DATA.read_text())
    label = "circle (PERA-5)"
    gen.SHAPES = {label: gen.SHAPES[label]}
    gen.IMG = ROOT / "out" / "inverse-free-doc-check"
    fresh = gen.measure()["shapes"][label]["runs"]
    for run, rec in data["shapes"][label]["runs"].items():
        for key in ("coverage", "chamfer_m", "force_mean_n", "time_to_draw_s"):
            assert fresh[run][key] == pytest.approx(rec[key], rel=1e-6, nan_ok=True), (run, key)
