"""docs/tutorial.md runs: its files load and build now; its Python blocks run, in order, in
one namespace, once ``armctl.run`` exists."""

import re
from pathlib import Path

import numpy as np
import pytest

import armctl

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"
TEXT = TUTORIAL.read_text()
#: ```toml and ```python blocks introduced by "... as `NAME`:" are files the tutorial saves
FILES = dict(re.findall(r"as `([^`]+)`:\n\n```(?:toml|python)\n(.*?)```", TEXT, flags=re.S))
#: the other ```python blocks run, in order
PYTHON = [
    block
    for before, block in re.findall(r"(.{0,40})```python\n(.*?)```", TEXT, flags=re.S)
    if not re.search(r"as `[^`]+`:\n\n$", before)
]


def _write_files(folder: Path) -> None:
    for name, body in FILES.items():
        (folder / name).write_text(body)


def test_the_tutorial_has_its_parts():
    assert set(FILES) == {"two-link.toml", "hold.toml", "pd_gravity.py", "own-law.toml"}
    assert len(PYTHON) >= 5
    for block in PYTHON:
        compile(block, str(TUTORIAL), "exec")
    # every run is shortened, so that the test stays quick
    runs = [line for block in PYTHON for line in block.splitlines() if "armctl.run(" in line]
    assert runs and all("simulation.duration=1" in line for line in runs), runs


def test_the_tutorial_robot_and_scenario_load_build_and_hold(tmp_path):
    from armctl.robots import load_robot_file
    from armctl.scenario import build, load_scenario
    from armctl.sim import simulate

    _write_files(tmp_path)
    arm = load_robot_file(tmp_path / "two-link.toml")
    assert arm.n == 2 and arm.joint_names == ("shoulder", "elbow")
    setup = build(load_scenario(str(tmp_path / "hold.toml"), ["simulation.duration=1"]))
    run = simulate(
        setup.plant, setup.controller, setup.reference, setup.q0, setup.qd0,
        t1=1.0, dt=0.002, solver="rk4",
    )  # fmt: skip
    # PD with gravity compensation reaches the set point (0.5, -0.8) rad within a second
    np.testing.assert_allclose(np.asarray(run.q)[-1], [0.5, -0.8], atol=2e-3)


def test_the_tutorial_python_blocks_run(tmp_path, monkeypatch):
    if not hasattr(armctl, "run"):
        pytest.skip("armctl.run (the library run layer) is not in this tree yet")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _write_files(tmp_path)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "tutorial"}
    try:
        for block in PYTHON:
            exec(compile(block, str(TUTORIAL), "exec"), namespace)
    finally:
        plt.close("all")
    summary = namespace["r"].summary()
    assert "nan" not in summary.lower()
    assert list(tmp_path.glob("se2-line-*.png"))
    np.testing.assert_allclose(namespace["final_q"], [0.5, -0.8], atol=2e-3)
    # the law of one's own: its storage function is monitored and does not rise
    own = namespace["own"]
    assert own.metrics["law"].startswith("PD + gravity compensation")
    assert own.metrics["lyapunov_nonincreasing"] is True
