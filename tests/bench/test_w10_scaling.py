"""W10's parts: the generated chain's scenario, its Pinocchio peer, the process limit."""

import sys

import numpy as np
import pytest

from armctl.bench.workloads import w10_scaling as w10
from armctl.bench.workloads.targets import TOL_KERNEL
from armctl.bench.workloads.w4_first_run import run_process


def test_the_chain_scenario_builds_and_pinocchio_steps_as_armctl_does():
    pytest.importorskip("pinocchio")
    chain = w10._Chain(3)
    s = chain.setup()
    assert s.plant.robot.n == 3
    mine = w10._armctl_step(chain)().output()
    peer = w10._pinocchio_step(chain)().output()
    assert mine.shape == peer.shape == (16, 6)
    assert np.max(np.abs(mine - peer)) <= TOL_KERNEL * np.max(np.abs(mine))
    assert np.max(np.abs(mine[:, :3])) > 0.01  # the torques are not trivially zero


def test_every_chain_is_a_workload_of_its_own():
    ws = w10.w10(quick=True)
    assert [w.size for w in ws] == [f"n{n}" for n in w10.JOINTS]
    assert all([e.name for e in w.entries if e.kind == "armctl"] == ["armctl"] for w in ws)


def test_a_process_past_its_limit_is_stopped():
    with pytest.raises(TimeoutError, match="over 0.5 s"):
        run_process([sys.executable, "-c", "import time; time.sleep(30)"], {}, timeout=0.5)
