"""A sweep never hides a diverged member: its status, the sweep's exit code and its metrics.

Property (hypothesis, derandomized): for any sweep of 2-4 members, each of which completes
or diverges (NaN, an infinite value, or a joint more than 1 rad beyond its limits, from any
saved sample on), run by ``armctl run`` batched (one vmapped batch), with ``--batch 1`` or
member by member (members that cannot share one compiled batch):

- each diverging member's record says ``status: "diverged"`` and the time it diverged;
- every other number or flag of its record is null (no metric of it reads as a finite,
  good number that a ranking of the members could pick);
- the sweep's status is not ``completed`` and the command exits non-zero, with one error
  line naming the member; a sweep whose members all complete exits 0.

The integrator is replaced by a stand-in that writes the chosen fate of each member (coded
in its gains) into otherwise smooth states: everything after it, the divergence checks of
``simulate``/``simulate_batch``, the records, the statuses and the exit code, is armctl's
own.  The same sweep on the real integrator is the catalogue case ``sweep-member-diverges``.
"""

import json
import math
import os
from datetime import timedelta

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import armctl.sim._batch as batch_mod
import armctl.sim._simulate as sim_mod
from armctl.cli.main import main
from armctl.scenario._run._run_simulation import DIVERGED_KEEP

SCALE = int(os.environ.get("ARMCTL_FUZZ_SCALE", "1"))
#: each member's fate: None (completes) or (how, the first bad sample)
HOW = ("nan", "inf", "beyond")
DT, DURATION = 0.01, 0.05
SAMPLES = round(DURATION / DT) + 1

SCENARIO = """\
description = "a sweep whose members may diverge"
[robot]
name = "planar2"
[controller]
type = "joint_pd"
Kp = [10, 10]
Kd = [1, 1]
[reference]
type = "setpoint"
q = [0.5, 0.5]
[initial]
q = [0, 0]
[simulation]
duration = {duration}
dt = {dt}
solver = "rk4"
peak_refine = 1
[sweep]
set = {keys}
values = {values}
"""


def _kp(fate) -> list[float]:
    """The gains that code a fate: Kp = [10, 10] completes, Kp = [-(1 + how), sample]
    diverges (joint PD takes gains of any sign)."""
    return [10.0, 10.0] if fate is None else [-(1.0 + HOW.index(fate[0])), float(fate[1])]


def _states(kp, q0, t):
    """Smooth states towards the set point, broken from the fate's sample on."""
    kp = np.asarray(kp, dtype=float).reshape(-1)
    q_ref = np.array([0.5, 0.5])
    decay = np.exp(-t)[:, None]
    q = q_ref + (np.asarray(q0) - q_ref) * decay
    qd = -(np.asarray(q0) - q_ref) * decay
    if kp[0] < 0:
        how, k = HOW[int(-kp[0]) - 1], int(kp[1])
        q[k:] = {"nan": np.nan, "inf": np.inf, "beyond": 2 * math.pi + 5.0}[how]
    u = -np.abs(kp) * (q - q_ref)
    n = len(t)
    return dict(
        t=t, q=q, qd=qd, p=qd, u=u, u_applied=u, x_c=np.zeros((n, 0)),
        power=np.sum(qd * u, axis=-1), P=qd, q_ref=np.broadcast_to(q_ref, q.shape),
        qd_ref=np.zeros_like(q), qdd_ref=np.zeros_like(q), ee=np.zeros((n, 3)),
        ee_rotation=np.broadcast_to(np.eye(3), (n, 3, 3)), energy=0.5 * np.sum(qd**2, -1),
        lyapunov=0.5 * np.sum(qd**2, -1), work_checks=np.zeros((n, 0)),
    )  # fmt: skip


#: the saved samples' times (every step of the scenario's grid)
GRID = np.arange(SAMPLES) * DT


def _grid_of(cfg):
    return np.arange(round(cfg.t1 / cfg.dt) + 1)


@pytest.fixture
def stand_in(monkeypatch):
    """``simulate`` and ``simulate_batch`` on the stand-in integrator."""
    import jax.numpy as jnp

    def states(plant, controller, reference, q0, qd0, x_c0, cfg, unrolled=False):
        assert len(_grid_of(cfg)) == SAMPLES
        return {k: jnp.asarray(v) for k, v in _states(controller.Kp, q0, GRID).items()}

    def derived(plant, controller, reference, t, q, qd, p, x):  # every field is given
        raise AssertionError("the stand-in gives the derived fields")

    def run_batch(one, axes, controllers, q0, qd0):
        kps = np.asarray(controllers.Kp)
        q0s = np.broadcast_to(np.asarray(q0), (len(kps), 2))
        outs = [_states(kp, q, GRID) for kp, q in zip(kps, q0s)]
        return {k: jnp.asarray(np.stack([o[k] for o in outs])) for k in outs[0]}

    monkeypatch.setattr(sim_mod, "_states_jit", states)
    monkeypatch.setattr(sim_mod, "_derived_jit", derived)
    monkeypatch.setattr(batch_mod, "_run_batch", run_batch)


def _leaves(x):
    if isinstance(x, dict):
        for v in x.values():
            yield from _leaves(v)
    elif isinstance(x, list):
        for v in x:
            yield from _leaves(v)
    else:
        yield x


fates = st.one_of(
    st.none(), st.tuples(st.sampled_from(HOW), st.integers(min_value=1, max_value=SAMPLES - 1))
)


@settings(
    max_examples=12 * SCALE,
    deadline=timedelta(seconds=20),
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    phases=[Phase.explicit, Phase.generate],
)
@given(
    members=st.lists(fates, min_size=2, max_size=4),
    path=st.sampled_from(["batched", "batch 1", "one by one"]),
)
def test_a_sweep_reports_every_diverged_member(stand_in, tmp_path_factory, capsys, members, path):
    tmp = tmp_path_factory.mktemp("sweep")
    if path == "one by one":  # a different qd0 per member: not one compiled batch
        keys = '["controller.Kp", "initial.qd"]'
        values = [[_kp(f), [0.0, 1e-3 * i]] for i, f in enumerate(members)]
    else:
        keys, values = '"controller.Kp"', [_kp(f) for f in members]
    text = SCENARIO.format(duration=DURATION, dt=DT, keys=keys, values=json.dumps(values))
    (tmp / "s.toml").write_text(text)
    argv = ["run", str(tmp / "s.toml"), "--out", str(tmp / "o"), "--no-plots", "-q"]
    argv += ["--batch", "1"] if path == "batch 1" else []
    capsys.readouterr()
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    record = json.loads((tmp / "o" / "metrics.json").read_text())
    assert record["batched"] is (path != "one by one")
    runs = record["runs"]
    assert len(runs) == len(members)
    for fate, run in zip(members, runs):
        if fate is None:
            assert run["status"] == "completed", run
            continue
        assert run["status"] == "diverged", run
        assert run["diverged_at"] == pytest.approx(fate[1] * DT)
        for key, value in run.items():
            if key not in DIVERGED_KEEP:
                assert all(v is None for v in _leaves(value)), (key, value)
    diverged = any(f is not None for f in members)
    assert (rc != 0) is diverged
    if diverged:
        assert len(err) == 1 and err[0].startswith("armctl: error: "), err
        assert all(f"[{r['label']}] the run diverged" in err[0] for r in runs
                   if r["status"] == "diverged")  # fmt: skip
    else:
        assert err == []
    assert (record["status"] == "completed") is not diverged
