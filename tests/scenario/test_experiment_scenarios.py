"""Experiment scenarios (mode "experiment"): loading, validation, the friction defaults,
and short runs of ``armctl run`` and ``armctl compare`` through the hardware loop."""

import json

import numpy as np
import pytest
from scipy.linalg import expm

import armctl  # noqa: F401
from armctl.cli.main import main
from armctl.errors import ScenarioError
from armctl.scenario import load_scenario, scenario_from_dict

EXPERIMENTS = (
    "pera3-gravity-comp",
    "pera3-spr",
    "pera3-circle-exp",
    "pera3-circle-exp-nonsat",
    "pera5-circle-exp",
)


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_scenarios_load(name):
    scn = load_scenario(name)
    assert scn.data["simulation"]["mode"] == "experiment"
    assert scn.data["simulation"]["rate"] == 200.0
    assert scn.data["hardware"]["offset"] == "random"


def _spectral_radius(m, b, k, Rc, Kc, Ts):
    """The sampled linear loop of one joint: m q'' + b q' = -k (q + x_c) held for Ts,
    x_c+ = x_c - Ts Rc (k (q + x_c) + Kc x_c) (the saturated law linearised at z = 0)."""
    A = np.array([[0.0, 1.0], [0.0, -b / m]])
    B = np.array([[0.0], [1.0 / m]])
    E = expm(np.block([[A, B], [np.zeros((1, 3))]]) * Ts)
    Ad, Bd = E[:2, :2], E[:2, 2:]
    F = np.zeros((3, 3))
    F[:2, :2] = Ad - Bd @ np.array([[k, 0.0]])
    F[:2, 2:] = -Bd * k
    F[2, 0] = -Ts * Rc * k
    F[2, 2] = 1 - Ts * Rc * (k + Kc)
    return max(abs(np.linalg.eigvals(F)))


def test_friction_defaults_stabilise_the_thesis_gains_at_200_hz():
    """docs/hardware.md: the default viscous damping of q1, q2 exceeds the smallest damping
    for which gains (5.14) are stable at 200 Hz (the thesis ran them without shaking), and
    q3's x_c Euler step is unstable at any damping (the input oscillation of Figure 5.9)."""
    import jax.numpy as jnp

    scn = load_scenario("pera3-circle-exp")
    c = scn.data["controller"]
    k = np.asarray(c["alpha"]) * np.asarray(c["beta"])
    Rc, Kc = np.asarray(c["Rc"]), np.asarray(c["Kc"])  # diagonals, as written
    b = np.asarray(scn.data["plant"]["viscous"])
    M = np.diag(np.asarray(scn.robot.mass_matrix(jnp.array([0.0, 0.0, 1.14]))))
    for i in (0, 1):
        assert _spectral_radius(M[i], b[i], k[i], Rc[i], Kc[i], 0.005) < 1.0
        assert _spectral_radius(M[i], b[i] / 2, k[i], Rc[i], Kc[i], 0.005) > 1.0  # not lavish
    assert 0.005 * Rc[2] * (k[2] + Kc[2]) > 2.0
    assert _spectral_radius(M[2], 100.0, k[2], Rc[2], Kc[2], 0.005) > 1.0


def _raw(**extra):
    raw = {
        "description": "x",
        "robot": {"name": "pera3"},
        "controller": {"type": "gravity_compensation"},
        "reference": {"type": "none"},
        "simulation": {"duration": 1.0, "mode": "experiment"},
    }
    raw.update(extra)
    return raw


def test_hardware_section_only_for_experiments():
    scenario_from_dict(_raw(hardware={"seed": 3}))
    bad = _raw(hardware={"seed": 3})
    bad["simulation"] = {"duration": 1.0, "mode": "sampled"}
    with pytest.raises(ScenarioError, match=r"\[hardware\] applies to mode 'experiment'"):
        scenario_from_dict(bad)
    with pytest.raises(ScenarioError, match="offst"):
        scenario_from_dict(_raw(hardware={"offst": "none"}))


def test_phased_controller_phases_are_validated():
    raw = _raw(
        controller={
            "type": "phased",
            "phases": [
                {"start": 0, "type": "gravity_compensation"},
                {"start": 0, "type": "gravity_compensation"},
            ],
        }
    )
    with pytest.raises(ScenarioError, match="begin at 0 and increase"):
        scenario_from_dict(raw)
    raw["controller"]["phases"][1] = {"start": 2, "type": "saturated_pbc", "alpha": [1, 1]}
    with pytest.raises(ScenarioError):
        scenario_from_dict(raw)


@pytest.mark.slow
def test_run_and_compare_through_the_loop(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(
        [
            "run",
            "pera3-circle-exp-nonsat",
            "--out",
            str(out),
            "--set",
            "simulation.duration=5.2",
            "--no-plots",
            "-q",
        ]
    )
    assert rc == 0
    rec = json.loads((out / "metrics.json").read_text())
    tab = rec["table_5_1"]
    assert tab["window"] == [5.0, 5.2] and tab["samples"] == 39
    assert rec["mode"] == "run" and rec["status"] == "completed"
    assert max(tab["max_counts"]) <= 16000
    assert max(tab["max_error"]) < 0.05  # the 5 s initialisation brings the arm to the circle
    assert len(rec["encoder_offset_rad"]) == 8
    cmp_out = tmp_path / "cmp"
    rc = main(
        [
            "compare",
            "pera3-circle-exp",
            "pera3-circle-exp-nonsat",
            "--set",
            "simulation.duration=5.2",
            "--out",
            str(cmp_out),
            "-q",
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "thesis saturated" in text and "| max input [counts] | q1 |" in text
    data = json.loads((cmp_out / "table5_1.json").read_text())
    assert set(data["armctl"]) == {"pera3-circle-exp", "pera3-circle-exp-nonsat"}
    # the non-saturated run's first 5 s are the saturated initialisation: same as the
    # saturated run's up to t = 5, so the two tables differ only through the last 0.2 s
    assert data["armctl"]["pera3-circle-exp-nonsat"]["max_counts"] == tab["max_counts"]


def test_compare_refuses_non_experiments(capsys):
    assert main(["compare", "pera3-circle-sim", "pera3-circle-exp"]) != 0
    err = capsys.readouterr().err
    assert err.startswith("armctl: error: compare: 'pera3-circle-sim' is not an experiment")
    assert err.count("\n") == 1
