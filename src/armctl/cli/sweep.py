"""``armctl sweep SCENARIO``: ``armctl run`` of a ``[sweep]`` scenario, and what the sweep
path of ``armctl run`` sends to a cluster (``--cluster``, ``--batch``; issue 10 item 5).

A sweep is one vmapped batch when its members differ only in array values, else members
one after another (``cli/_members.py``).  The unit of work is the same with and without
``--cluster``: a chunk of ``--batch`` members (default: all of them, one batch) or one
member, computed by the functions below, so a cluster run's results are bit-for-bit
those of the single-machine run.  A worker returns plain arrays (:func:`_ship`): a
:class:`~armctl.sim.Trajectory` derives some fields lazily through a closure, which does
not pickle.
"""

import argparse

from ..errors import InputError, ScenarioError, SimulationDiverged

SIM_KEYS = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a [sweep] scenario (as armctl run), optionally sharded over a Ray cluster",
        description=(
            "Run every member of a [sweep] scenario, as 'armctl run' does; with --cluster "
            "the members (or --batch chunks of them) run on a Ray cluster with results "
            "identical to the single-machine run."
        ),
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/NAME)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="SECTION.KEY=VALUE",
                   help="override one entry, the value as TOML; repeatable")  # fmt: skip
    p.add_argument("--force", action="store_true", help="overwrite results already in DIR")
    p.add_argument("--resume", action="store_true",
                   help="reuse the runs an earlier, interrupted run finished in DIR")  # fmt: skip
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    add_sweep_arguments(p)
    p.set_defaults(func=cmd_sweep)


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    """``--cluster`` and ``--batch``, shared by ``armctl run`` and ``armctl sweep``."""
    from .tune import add_cluster_argument

    add_cluster_argument(p, "a sweep's members")
    p.add_argument("--batch", type=int, metavar="B",
                   help="a sweep batched with vmap: B members per batch (default: all)")  # fmt: skip


def cmd_sweep(args: argparse.Namespace) -> int:
    from ..scenario import read_toml, scenario_path
    from .run import cmd_run

    raw, _ = read_toml(scenario_path(args.scenario))
    if "sweep" not in raw:
        raise ScenarioError(
            f"armctl sweep: {args.scenario} has no [sweep] table; run it with 'armctl run'"
        )
    return cmd_run(args)


def check_sweep_options(args: argparse.Namespace, scn) -> None:
    """``--cluster``/``--batch`` apply to simulated ``[sweep]`` scenarios only (``scn``
    None: a drawing scenario)."""
    cluster, batch = getattr(args, "cluster", None), getattr(args, "batch", None)
    if cluster is None and batch is None:
        return
    opt = "--cluster" if cluster is not None else "--batch"
    if scn is None or not scn.members:
        raise InputError(
            f"{opt} applies to [sweep] scenarios (and --cluster to armctl tune); "
            f"{args.scenario} is not a sweep"
        )
    if scn.data["simulation"]["mode"] == "experiment":
        raise InputError(
            f"{opt}: an experiment-mode sweep runs through the real-time loop, member by "
            "member on this machine"
        )
    if batch is not None and batch < 1:
        raise InputError(f"--batch must be at least 1, got {batch}")


def _ship(tr) -> tuple:
    """A Trajectory as plain arrays (every derived field computed) and its names."""
    return tr.arrays(), tr.robot, tr.law, tr.mode


def unship(payload: tuple):
    """The Trajectory back from :func:`_ship`."""
    import jax.numpy as jnp

    from ..sim import Trajectory

    arrays, robot, law, mode = payload
    return Trajectory(
        **{k: jnp.asarray(v) for k, v in arrays.items()}, robot=robot, law=law, mode=mode
    )


def run_member(shared, member: tuple) -> dict:
    """One member of a member-by-member sweep: ``(plant, controller, reference, q0, qd0,
    sim)``.  A diverged run comes back as its message and partial run."""
    from ..sim import simulate

    plant, controller, reference, q0, qd0, sim = member
    try:
        tr = simulate(plant, controller, reference, q0, qd0, **sim)
    except SimulationDiverged as err:
        partial = None if err.partial is None else _ship(err.partial)
        return {"diverged": str(err), "partial": partial}
    return {"run": _ship(tr)}


def member_result(out: dict):
    """The Trajectory of :func:`run_member`'s result, or its SimulationDiverged raised."""
    if "diverged" in out:
        partial = None if out["partial"] is None else unship(out["partial"])
        raise SimulationDiverged(out["diverged"], partial=partial)
    return unship(out["run"])


def run_batch(shared: tuple, chunk: tuple) -> list[tuple]:
    """One vmapped batch: ``shared = (plant, reference, sim keywords)``, ``chunk =
    (stacked controllers, q0 (B, n), qd0 (B, n), m)``; the first ``m`` members, shipped."""
    import jax

    from ..sim import simulate_batch

    plant, reference, kw = shared
    ctrls, q0, qd0, m = chunk
    batch = simulate_batch(plant, ctrls, reference, q0, qd0, **kw)
    return [_ship(jax.tree_util.tree_map(lambda a, i=i: a[i], batch)) for i in range(m)]


def batch_chunks(setups, size: int | None) -> list[tuple]:
    """The members in chunks of ``size`` (all by default), the last padded with its last
    member so every chunk is the same compiled batch."""
    import jax.numpy as jnp

    from ..sim import stack

    n = len(setups)
    size = n if size is None else min(size, n)
    chunks = []
    for start in range(0, n, size):
        part = list(setups[start : start + size])
        m = len(part)
        part += [part[-1]] * (size - m)
        q0 = jnp.stack([jnp.asarray(s.q0) for s in part])
        qd0 = jnp.stack([jnp.asarray(s.qd0) for s in part])
        chunks.append((stack([s.controller for s in part]), q0, qd0, m))
    return chunks


def keep_batches(err, scn, out):
    """After a cluster failure in a batched sweep: save the members of the batches that
    finished (``OUT/members``, as a member-by-member sweep does); the error to raise."""
    from ..cluster import ClusterError
    from ._members import MemberStore
    from .run import _make_out, _sweep_record

    store = MemberStore(out, resume=False)
    done = [p for part in err.done for p in part]
    if done:
        _make_out(out)
    for i, payload in enumerate(done):
        tr = unship(payload)
        record = {"label": scn.labels[i], **_sweep_record(scn.members[i], tr)}
        store.save(i, record, tr.arrays(), scn.members[i].data)
    return ClusterError(
        f"{err}; {len(done)} of {len(scn.members)} runs finished"
        + (f", kept in {out}/members" if done else "")
    )
