"""The studio without a browser: its controls are the law's declared parameters, its form
refuses bad numbers, a saved file names its law from its own folder, a run of the page is
``armctl.run(throw=False)`` (a divergence is data, shown as a divergence and not as
numbers), a saved scenario runs to the page's record bit for bit, and the server listens on
127.0.0.1 only and refuses a websocket without the session's token.

The runs are the PERA-3 circle under the Theorem 4.2 law shortened to 2 s with RK4 steps
(one program for the divergence and the completed run); the browser test
(``test_studio_browser.py``) drives the same properties through the page.
"""

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import armctl
from armctl.control import parameters
from armctl.scenario.parts import VOLATILE_KEYS, scenario_path
from armctl.studio._controls import bound_warning, check_number, gain_controls
from armctl.studio._document import open_document, relocated, save, scenario_of, to_toml, with_value
from armctl.studio._panels import KEEP_RANGE_SHARE, metrics_table, next_range, range_holds
from armctl.studio._runs import preview_run, single_run
from helpers import ALGEBRAIC

ROOT = Path(__file__).resolve().parents[2]
SHORT = {"duration": 2.0, "solver": "rk4", "peak_refine": 1}
#: what differs between the page's run and the saved file's: the file's name
NAMED = ("scenario_name", "scenario_file")


def _short_copy(name: str, folder: Path, stem: str) -> Path:
    raw = tomllib.loads(scenario_path(name).read_text(encoding="utf-8"))
    raw["simulation"].update(SHORT)
    path = folder / f"{stem}.toml"
    path.write_text(to_toml(raw), encoding="utf-8")
    return path


# -- charts --------------------------------------------------------------------------------


def test_a_chart_keeps_its_y_range_for_data_inside_it_and_not_much_smaller():
    shown = (-1.0, 1.0)
    assert range_holds(shown, (-0.8, 0.9))  # a slider's next run: the data alone changes
    assert range_holds(shown, shown)
    assert not range_holds(shown, (-0.8, 1.2))  # beyond it: a new range
    assert not range_holds(shown, (-1.2, 0.5))
    small = KEEP_RANGE_SHARE * 2.0
    assert range_holds(shown, (0.0, small)) and not range_holds(shown, (0.0, 0.99 * small))


def test_a_chart_going_back_and_forth_between_two_runs_shows_both_on_one_scale():
    a, b = (-0.3, 0.14), (-0.1, 0.2)  # neither inside the other
    assert not range_holds(a, b)
    hull = next_range(a, b)
    assert hull == (-0.3, 0.2)
    assert next_range(hull, a) == hull and next_range(hull, b) == hull  # no new range after
    assert next_range(None, a) == a
    # a run far smaller than both: its own range, not the hull
    tiny = (0.0, 0.01)
    assert next_range(hull, tiny) == tiny
    # far beyond: its own range, not a hull it would fill too little of
    big = (5.0, 6.0)
    assert next_range(hull, big) == big


# -- controls ------------------------------------------------------------------------------


def test_a_users_own_law_gets_a_control_per_joint_from_its_declaration():
    doc = open_document(ROOT / "examples" / "own_controller" / "slotine_li_circle.toml")
    scn = scenario_of(doc, doc.raw)
    declared = parameters(scn.controller_type.cls)
    controls = gain_controls(scn, doc.raw)
    assert [c.label for c in controls] == ["K_1", "K_2", "K_3", "Lambda_1", "Lambda_2", "Lambda_3"]
    for c in controls:
        p = declared[c.key]
        assert c.unit == p.unit and c.unit
        assert (c.lo, c.hi) == tuple(map(float, p.search)) and c.log
        assert not c.static  # a gain is an array of the program: no recompilation


def test_the_saturated_gain_reaches_past_its_bound_with_a_warning():
    doc = open_document("pera3-circle-sim")
    scn = scenario_of(doc, doc.raw)
    bounds = [2.0, 1.5, 4.0]
    alpha = [c for c in gain_controls(scn, doc.raw, bounds) if c.key == "alpha"]
    assert [c.bound for c in alpha] == bounds
    for c in alpha:
        assert c.hi is not None and c.hi > c.bound
        assert bound_warning(c, c.bound) == ""
        assert "saturation bound" in bound_warning(c, 1.01 * c.bound)
    others = [c for c in gain_controls(scn, doc.raw, bounds) if c.key != "alpha"]
    assert others and all(c.bound is None for c in others)


def test_the_form_refuses_non_finite_and_out_of_range_numbers():
    doc = open_document("pera3-circle-sim")
    beta = next(c for c in gain_controls(scenario_of(doc, doc.raw), doc.raw) if c.key == "beta")
    assert beta.positive and beta.lo is not None and beta.hi is not None
    assert check_number(beta, 0.5 * (beta.lo + beta.hi)) == ""
    for bad in ("abc", math.nan, math.inf, -1.0, 0.0, 2 * beta.hi):
        assert check_number(beta, bad), bad


# -- saving --------------------------------------------------------------------------------


def test_a_saved_file_names_the_law_file_from_its_own_folder(tmp_path):
    source = tmp_path / "a" / "circle.toml"
    raw = {"controller": {"type": "laws/my_laws.py:SlotineLi"}, "robot": {"file": "arm.toml"}}
    beside, warnings = relocated(raw, source, tmp_path / "a" / "saved.toml")
    assert beside == raw and warnings == []
    below, warnings = relocated(raw, source, tmp_path / "a" / "runs" / "saved.toml")
    assert below["controller"]["type"] == "../laws/my_laws.py:SlotineLi"
    assert below["robot"]["file"] == "../arm.toml"
    # the files lie outside the saved file's folder tree: armctl run needs --allow-outside
    assert len(warnings) == 2 and all("--allow-outside" in w for w in warnings)
    elsewhere, _ = relocated(raw, source, tmp_path / "b" / "saved.toml")
    assert elsewhere["controller"]["type"] == "../a/laws/my_laws.py:SlotineLi"


def test_numbers_are_written_as_their_shortest_round_trip_decimals():
    raw = {"controller": {"type": "pbc", "KI": [0.1 + 0.2, 1e-300, 440.0], "on": True}}
    assert tomllib.loads(to_toml(raw)) == raw


# -- runs ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def nonsat(tmp_path_factory):
    folder = tmp_path_factory.mktemp("studio-runs")
    return open_document(_short_copy("pera3-circle-nonsat-sim", folder, "nonsat"))


def _edited(doc, **entries):
    """``doc``'s table with controller entries ``key=(index, value)`` set."""
    raw, resolved = doc.raw, scenario_of(doc, doc.raw).data
    for key, (i, v) in entries.items():
        raw = with_value(raw, resolved, "controller", key, i, v)
    return raw


def test_a_diverging_run_is_data_and_shows_as_a_divergence_not_as_numbers(nonsat):
    raw = _edited(nonsat, KI=(1, 1000.0), Rc=(1, 2.0))
    # armctl.run(throw=True) would raise SimulationDiverged, an ArmctlError: the page's
    # run would then read as refused input
    ans = single_run(nonsat.name, str(nonsat.path), raw)
    assert "refused" not in ans
    assert ans["status"] == "diverged" and not ans["ok"]
    assert "diverged at t =" in ans["error"]
    m = ans["metrics"]
    assert 0 < m["diverged_at"] < SHORT["duration"]
    assert ans["frames"] is not None  # the samples up to the divergence are drawn
    table = metrics_table(m)
    assert f"diverged at t = {m['diverged_at']:.4g} s" in table
    shown = {line.split("|")[1].strip() for line in table.splitlines() if line.startswith("| ")}
    assert shown == {"metric", "status", "samples"}
    # a completed run's table shows its metrics
    ok = single_run(nonsat.name, str(nonsat.path), nonsat.raw)
    assert ok["ok"] and "| max_abs_error |" in metrics_table(ok["metrics"])


def test_a_saved_scenario_runs_to_the_pages_record_bit_for_bit(nonsat, tmp_path):
    raw = _edited(nonsat, KI=(0, 400.0))
    shown = single_run(nonsat.name, str(nonsat.path), raw)
    assert shown["ok"]
    dest, warnings = save(nonsat, raw, tmp_path / "saved.toml")
    assert warnings == []
    assert tomllib.loads(dest.read_text(encoding="utf-8"))["controller"]["KI"][0] == 400.0
    again = armctl.run(dest).metrics
    drop = (*VOLATILE_KEYS, *NAMED)
    mine = {k: v for k, v in shown["metrics"].items() if k not in drop}
    assert {k: v for k, v in again.items() if k not in drop} == mine
    assert (
        mine["max_abs_error"]
        != single_run(nonsat.name, str(nonsat.path), nonsat.raw)["metrics"]["max_abs_error"]
    )  # the edit reached the saved file's run


# -- the preview ---------------------------------------------------------------------------


def _needs_cc():
    from armctl import codegen

    if codegen.compiler() is None:
        pytest.skip("no C compiler (cc) on this machine: the studio has no preview")


def _rel(a, b) -> float:
    """max |a - b| relative to max |b| (the chart's scale)."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


def test_the_preview_is_the_generated_c_of_the_run_and_waits_for_its_compilation(nonsat):
    _needs_cc()
    # not compiled yet: a preview that may not compile says so, and draws nothing
    first = preview_run(nonsat.name, str(nonsat.path), nonsat.raw, compile=False)
    if "later" in first:  # (another test of this process may have compiled it)
        assert "signals" not in first
    shown = single_run(nonsat.name, str(nonsat.path), nonsat.raw)
    ans = preview_run(nonsat.name, str(nonsat.path), nonsat.raw)
    assert "unavailable" not in ans and "metrics" not in ans
    assert ans["label"].startswith("preview: the generated C, RK4")
    # an RK4 scenario is previewed at its own step: the exact run to round-off
    for key in ("error", "u", "lyapunov", "supplied"):
        assert _rel(ans["signals"][key], shown["signals"][key]) < ALGEBRAIC
    assert _rel(ans["frames"]["tool"], shown["frames"]["tool"]) < ALGEBRAIC
    # a new gain reuses the compiled loop
    raw = _edited(nonsat, KI=(0, 400.0))
    again = preview_run(nonsat.name, str(nonsat.path), raw, compile=False)
    assert "unavailable" not in again
    exact = single_run(nonsat.name, str(nonsat.path), raw)
    assert _rel(again["signals"]["error"], exact["signals"]["error"]) < ALGEBRAIC
    assert _rel(again["signals"]["error"], ans["signals"]["error"]) > 1e-6


def test_a_diverging_preview_and_an_experiment_have_none(nonsat):
    _needs_cc()
    raw = _edited(nonsat, KI=(1, 1000.0), Rc=(1, 2.0))
    ans = preview_run(nonsat.name, str(nonsat.path), raw)
    # the C run stops at a state out of range (or simulate finds it diverged): nothing is
    # drawn, the exact run reports it, and the next run has its preview again
    assert "signals" not in ans and not ans.get("never") and not ans.get("later")
    assert "ARMCTL_OUT_OF_RANGE" in ans["unavailable"] or "diverged" in ans["unavailable"]
    exp = open_document("pera3-circle-exp")
    ans = preview_run(exp.name, str(exp.path), exp.raw)
    assert ans["never"] and "experiment scenario has no preview" in ans["unavailable"]


@pytest.mark.long  # the 20 s dopri8 run: its own program, tens of seconds to compile cold
def test_a_dopri8_scenario_is_previewed_at_a_quarter_step_within_1e_4_rad(monkeypatch):
    _needs_cc()
    from armctl.studio import _preview

    doc = open_document("pera3-circle-sim")
    shown = single_run(doc.name, str(doc.path), doc.raw)["signals"]["error"]
    ans = preview_run(doc.name, str(doc.path), doc.raw)
    assert "a 4th of the scenario's step" in ans["label"]
    # the saturated torque's corners limit both methods' order: 5.3e-5 rad measured
    assert np.max(np.abs(ans["signals"]["error"] - shown)) < 1e-4
    # why a quarter: RK4 at the scenario's own step is 1.1e-2 rad off (measured)
    monkeypatch.setattr(_preview, "REFINE", 1)
    coarse = preview_run(doc.name, str(doc.path), doc.raw)
    assert np.max(np.abs(coarse["signals"]["error"] - shown)) > 1e-3


# -- the server ----------------------------------------------------------------------------


def _listening(port: int) -> list[str]:
    """The local addresses listening on ``port`` (Linux's /proc/net/tcp, tcp6; hex)."""
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            address, _, hexport = local.partition(":")
            if state == "0A" and int(hexport, 16) == port:  # 0A: LISTEN
                out.append(address)
    return out


def test_the_server_listens_on_loopback_only_and_refuses_a_websocket_without_the_token(capsys):
    viser = pytest.importorskip("viser", reason="viser is not installed (armctl[studio])")
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    from armctl.studio._app import Studio

    app = Studio("pera3-circle-sim")
    try:
        if sys.platform.startswith("linux"):
            assert _listening(app.port) == ["0100007F"]  # 127.0.0.1, and nothing else
        assert app.url.startswith(f"http://127.0.0.1:{app.port}/?websocket=ws://127.0.0.1:")
        protocol = [f"viser-v{viser.__version__}"]
        own = f"http://127.0.0.1:{app.port}"
        refused = (("/" + "x" * len(app.token), own), ("", own), (f"/{app.token}", "http://example.org"))  # fmt: skip
        for path, origin in refused:
            with connect(f"ws://127.0.0.1:{app.port}{path}", subprotocols=protocol,
                         additional_headers={"Origin": origin}) as ws:  # fmt: skip
                with pytest.raises(ConnectionClosed):
                    while True:
                        ws.recv(timeout=10)
        assert app.refused == len(refused)
        # with the token the connection is admitted and stays open (a tab's session, and
        # its first run, begin only once the page sends its camera: not here)
        with connect(f"ws://127.0.0.1:{app.port}/{app.token}", subprotocols=protocol,
                     additional_headers={"Origin": own}) as ws:  # fmt: skip
            assert ws.recv(timeout=10)
            assert ws.ping().wait(10)
        assert app.refused == len(refused)
    finally:
        app.close()
    # the studio prints its own address (with the token); viser's banner has none
    assert capsys.readouterr().out == ""
