"""Scale out: ``armctl tune`` and sweeps on a Ray cluster give the
single-machine results bit for bit; Ray missing, an address that does not answer and a
cluster lost mid-run are one-line errors that keep what finished.

One run on a local Ray cluster is in the default suite (a batched sweep in two chunks,
bit for bit the local run; Ray is in the ``dev`` extra, about 40 s here); the others (and
the tune and batched stand-ins, which compile runs of their own when run alone) are
``long``: each compiles in the driver and again in every Ray worker.  They skip without
Ray (``pip install 'armctl[cluster]'``)."""

import json
import socket
import sys

import numpy as np
import pytest

import armctl.cluster as cluster_mod
from armctl.cli.main import main
from armctl.cluster import Cluster, ClusterError

TINY = """\
description = "tiny: planar2 saturated PBC to a set point"
[robot]
name = "planar2"
[controller]
type = "saturated_pbc"
alpha = [1, 1]
beta = [1, 1]
Kc = [1, 1]
Rc = [1, 1]
[reference]
type = "setpoint"
q = [0.5, 0.5]
[simulation]
duration = 0.2
dt = 0.01
solver = "rk4"
"""
#: members differing in array values only: one vmapped batch, here in chunks of 2
BATCHED = TINY + '[sweep]\nset = "controller.Kc"\nvalues = [[1, 1], [2, 2], [3, 3]]\n'
#: members differing in the step: run one after another
MEMBERS = TINY + '[sweep]\nset = "simulation.dt"\nvalues = [0.01, 0.02]\n'
QUIET = ["--no-plots", "-q"]
TUNE = ["--window", "0.1", "--budget", "4", "--batch", "2", *QUIET]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("scenarios")
    out = {}
    for name, text in (("tiny", TINY), ("batched", BATCHED), ("members", MEMBERS)):
        (d / f"{name}.toml").write_text(text)
        out[name] = str(d / f"{name}.toml")
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("armctl: error: ") and "Traceback" not in err[0]
    return err[0]


# --- errors: no Ray needed ------------------------------------------------------------


@pytest.mark.parametrize("command", ["sweep", "tune"])
def test_without_ray_one_line(command, files, monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    name = "batched" if command == "sweep" else "tiny"
    argv = [command, files[name], "--out", str(tmp_path / "o"), "--cluster", *QUIET]
    if command == "tune":
        argv += ["--budget", "2"]
    assert main(argv) == 2
    assert _one_error_line(capsys) == (
        "armctl: error: --cluster needs Ray: pip install 'armctl[cluster]'"
    )


@pytest.mark.parametrize("address", ["ray://127.0.0.1:{port}", "127.0.0.1:{port}", "ray://nohost"])
def test_an_address_that_does_not_answer_is_one_line(address, files, capsys, tmp_path):
    addr = address.format(port=_free_port())
    out = tmp_path / "o"
    assert main(["sweep", files["batched"], "--out", str(out), "--cluster", addr, *QUIET]) == 2
    line = _one_error_line(capsys)
    assert f"--cluster {addr}" in line
    assert not (out / "metrics.json").exists()


@pytest.mark.parametrize(
    "argv, words",
    [
        (["run", "{tiny}", "--cluster"], "applies to [sweep] scenarios"),
        (["run", "{tiny}", "--batch", "2"], "applies to [sweep] scenarios"),
        (["sweep", "{tiny}"], "has no [sweep] table"),
        (["sweep", "{batched}", "--batch", "0"], "--batch must be at least 1"),
    ],
)
def test_sweep_options_errors(argv, words, files, capsys, tmp_path):
    argv = [a.format(**files) for a in argv] + ["--out", str(tmp_path / "o"), *QUIET]
    assert main(argv) == 2
    assert words in _one_error_line(capsys)


# --- on a local Ray cluster -----------------------------------------------------------


@pytest.fixture(scope="module")
def ray_cluster():
    pytest.importorskip("ray")
    with Cluster("local", num_cpus=2) as c:  # the commands below use this connection
        yield c


def _same_npz(a, b) -> None:
    with np.load(a) as x, np.load(b) as y:
        assert sorted(x.files) == sorted(y.files)
        for k in x.files:
            same = np.array_equal(x[k], y[k], equal_nan=x[k].dtype.kind == "f")
            assert same, (k, np.nanmax(np.abs(x[k] - y[k])) if x[k].dtype.kind == "f" else None)


@pytest.mark.parametrize(
    "name, argv",
    [("batched", ["--batch", "2"]), pytest.param("members", [], marks=pytest.mark.long)],
)
def test_sweep_on_ray_is_identical(name, argv, ray_cluster, files, tmp_path):
    outs = [tmp_path / "here", tmp_path / "ray"]
    assert main(["sweep", files[name], *argv, "--out", str(outs[0]), *QUIET]) == 0
    assert main(["sweep", files[name], *argv, "--out", str(outs[1]), "--cluster", *QUIET]) == 0
    _same_npz(outs[0] / "trajectory.npz", outs[1] / "trajectory.npz")
    runs = [json.loads((o / "metrics.json").read_text())["runs"] for o in outs]
    assert runs[0] == runs[1] and len(runs[0]) == (3 if name == "batched" else 2)


@pytest.mark.long
def test_tune_on_ray_is_identical(ray_cluster, files, tmp_path):
    outs = [tmp_path / "here", tmp_path / "ray"]
    assert main(["tune", files["tiny"], *TUNE, "--out", str(outs[0])]) == 0
    assert main(["tune", files["tiny"], *TUNE, "--out", str(outs[1]), "--cluster"]) == 0
    _same_npz(outs[0] / "samples.npz", outs[1] / "samples.npz")
    recs = [json.loads((o / "tuning.json").read_text()) for o in outs]
    assert recs[0]["best"] == recs[1]["best"] and recs[0]["baseline"] == recs[1]["baseline"]


# --- a cluster lost mid-run (a stand-in cluster; reuses the runs compiled above) -----


class _Failing(Cluster):
    """Computes ``ok`` chunks here, then loses the cluster."""

    def __init__(self, ok: int):
        super().__init__(None)
        self.address, self.ok, self.calls = "ray://lost:1", ok, 0

    def __enter__(self):
        return self

    def submit(self, fn, chunks, shared=None):
        def run(c):
            self.calls += 1
            if self.calls > self.ok:
                raise ClusterError(f"--cluster {self.address}: the node died")
            return fn(shared, c)

        return [
            cluster_mod.Pending(self, i, thunk=lambda c=c: run(c)) for i, c in enumerate(chunks)
        ]


@pytest.mark.long
def test_tune_keeps_the_finished_candidates_when_the_cluster_is_lost(
    files, monkeypatch, capsys, tmp_path
):
    # the baseline (1 chunk), then 4 candidates in chunks of 2: the second chunk is lost
    monkeypatch.setattr(cluster_mod, "Cluster", lambda address: _Failing(ok=2))
    out = tmp_path / "t"
    assert main(["tune", files["tiny"], *TUNE, "--out", str(out), "--cluster", "x:1"]) == 2
    line = _one_error_line(capsys)
    assert "the node died" in line and "2 candidates finished are kept" in line
    rec = json.loads((out / "tuning.json").read_text())
    assert rec["status"] == "incomplete" and rec["evaluations"] == 2
    assert rec["baseline_cost"] is not None
    with np.load(out / "samples.npz") as z:
        assert len(z["cost"]) == 2


@pytest.mark.parametrize(
    "name, argv",
    [("members", []), pytest.param("batched", ["--batch", "2"], marks=pytest.mark.long)],
)
def test_sweep_keeps_the_finished_members_when_the_cluster_is_lost(
    name, argv, files, monkeypatch, capsys, tmp_path
):
    monkeypatch.setattr(cluster_mod, "Cluster", lambda address: _Failing(ok=1))
    out = tmp_path / "s"
    rc = main(["sweep", files[name], *argv, "--out", str(out), "--cluster", "x:1", *QUIET])
    assert rc == 2
    line = _one_error_line(capsys)
    kept = 1 if name == "members" else 2  # one member, or the first batch of 2
    assert f"{kept} of" in line and "runs finished" in line
    for i in range(kept):
        saved = json.loads((out / "members" / f"{i:03d}" / "metrics.json").read_text())
        assert saved["status"] == "completed"
    assert not (out / "members" / f"{kept:03d}").exists()


def test_a_worker_with_other_sources_refuses():
    with pytest.raises(ClusterError, match="other armctl sources"):
        cluster_mod._call("0" * 16, lambda shared, chunk: chunk, None, 1)
    assert cluster_mod._call(cluster_mod.SOURCES, lambda shared, chunk: chunk + 1, None, 1) == 2


#: a vmapped member against the same run alone: different XLA programs, rounding only
VMAP_ATOL = 1e-12


@pytest.mark.long
def test_a_batched_sweep_starts_from_the_initial_velocity(files, tmp_path):
    text = TINY.replace("[simulation]", "[initial]\nq = [0, 0]\nqd = [0.3, -0.2]\n[simulation]")
    (tmp_path / "one.toml").write_text(text)
    (tmp_path / "sw.toml").write_text(
        text + '[sweep]\nset = "controller.Kc"\nvalues = [[1, 1], [2, 2]]\n'
    )
    assert main(["run", str(tmp_path / "one.toml"), "--out", str(tmp_path / "a"), *QUIET]) == 0
    assert main(["sweep", str(tmp_path / "sw.toml"), "--out", str(tmp_path / "b"), *QUIET]) == 0
    with (
        np.load(tmp_path / "a" / "trajectory.npz") as a,
        np.load(tmp_path / "b" / "trajectory.npz") as b,
    ):
        # qd(0) is recovered from p(0) = M(q0) qd0: equal up to rounding
        np.testing.assert_allclose(b["run0_qd"][0], [0.3, -0.2], rtol=0, atol=VMAP_ATOL)
        np.testing.assert_allclose(b["run0_q"], a["q"], rtol=0, atol=VMAP_ATOL)
