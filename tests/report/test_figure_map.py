"""The figure map (src/armctl/report/figures.toml): every entry names a shipped scenario and a
file that scenario's run writes (read from the scenario alone: nothing is run)."""

import tomllib
from pathlib import Path

import armctl
from armctl._catalogue import raw_kind
from armctl.scenario import load_scenario, scenario_names

MAP = Path(armctl.__file__).parent / "report" / "figures.toml"
#: the figures each kind of run writes (SimulationResult, ExperimentResult, SweepResult, ...)
JOINT = {"positions.png", "positions_first_second.png", "errors.png", "inputs.png", "arm3d.png"}


def _files(name: str) -> set[str]:
    """The files the run of a shipped scenario writes beside its data."""
    scn = load_scenario(name)
    if raw_kind(scn.data) == "drawing":
        return {"drawings.png"}
    law = scn.data["controller"]["type"]
    own = {"transpose_jacobian": "path.png", "joint_gyroscopic": "direction.png"}.get(law)
    if scn.members:
        if scn.kind == "experiment" or own is None:
            return {"positions.png"}
        return {own} | ({"comparison.png"} if scn.data["sweep"].get("panels") else set())
    if scn.kind == "experiment":
        return JOINT | {"counts.png"}
    if own is None or scn.data["reference"]["type"] != "none":
        return JOINT
    return {own, "positions.png", "inputs.png"} | ({"arm3d.png"} if own == "path.png" else set())


def test_every_entry_names_a_shipped_scenario_and_a_file_its_run_writes():
    entries = tomllib.loads(MAP.read_text())["figure"]
    names = set(scenario_names())
    seen = set()
    for e in entries:
        assert set(e) == {"thesis", "number", "scenario", "file", "caption"}, e
        assert e["thesis"] in ("000", "001") and e["number"].startswith("Figure")
        assert e["scenario"] in names, e["scenario"]
        assert e["file"] in _files(e["scenario"]), (e["scenario"], e["file"])
        assert e["caption"] and "\n" not in e["caption"]
        seen.add((e["thesis"], e["number"]))
    assert len(seen) == len(entries)  # one entry per thesis figure
    # the thesis figures the review asked for are there, the comparison among them
    for want in ("Figure 3.2", "Figure 3.8", "Figure 4.2(b)", "Figure A.2", "Figure 5.9"):
        assert any(n == want for _, n in seen), want
    assert any(e["file"] == "comparison.png" for e in entries)
