"""A scenario's generated C: the closed loop a scenario (or its built ``Setup``) describes,
written and compiled by the core (:mod:`armctl.cgen`)."""

from pathlib import Path
from typing import Any

from .. import cgen, scenario
from ..errors import InputError
from ..scenario import Scenario, Setup, build


def same_code(scn: Scenario) -> bool:
    """Whether a sweep's members differ only in their start (``[initial]``), which is no
    part of the generated code: then the code of the sweep is that of every member."""
    keys = scn.data["sweep"]["set"]
    keys = keys if isinstance(keys, list) else [keys]
    return all(k.split(".")[0] == "initial" for k in keys)


def _loop(setup: Setup, model: Any, name: str, description: str) -> cgen.ClosedLoop:
    return cgen.ClosedLoop(
        setup.plant, setup.controller, setup.reference, dict(setup.sim), model=model,
        q0=setup.q0, qd0=setup.qd0, name=name, description=description,
    )  # fmt: skip


def closed_loop(source: Any, member: int | None = None) -> cgen.ClosedLoop:
    """The closed loop of a scenario name or path, a :class:`~armctl.scenario.Scenario`, a
    built :class:`~armctl.scenario.Setup` (or a :class:`~armctl.cgen.ClosedLoop`); of a
    ``[sweep]``, its member ``member`` (a sweep whose members' gains differ needs one)."""
    if isinstance(source, cgen.ClosedLoop):
        return source
    if isinstance(source, str | Path):
        source = scenario.load(str(source))
    if isinstance(source, Setup):
        if member is not None:
            raise InputError("codegen: member chooses a sweep's run; a Setup is one run")
        return _loop(source, source.controller.internal_model, "setup", "")
    if not isinstance(source, Scenario):
        raise InputError(f"codegen: expected a scenario or a Setup, got {type(source).__name__}")
    if source.members and member is None:
        if not same_code(source):
            n = len(source.members)
            raise InputError(
                f"codegen: {source.name} is a sweep of {n} runs, each with its own gains: "
                f"choose one with --member 0..{n - 1} (member=...)"
            )
    elif source.members:
        n = len(source.members)
        if isinstance(member, bool) or not isinstance(member, int) or not 0 <= member < n:
            raise InputError(f"codegen: member must be one of 0..{n - 1}, got {member!r}")
        one = source.members[member]
        what = f"{source.description} (member {member}: {source.labels[member]})"
        return _loop(build(one), one.model, one.name, what)
    elif member is not None:
        raise InputError("codegen: member chooses a sweep's run; this scenario is not a sweep")
    return _loop(build(source), source.model, source.name, source.description)


def generate(source: Any, out_dir, *, prefix: str | None = None, member: int | None = None):
    """Write ``<prefix>.c`` and ``<prefix>.h`` for a scenario into ``out_dir``.

    ``source``: a scenario name or file, a loaded :class:`~armctl.scenario.Scenario`, a
    built :class:`~armctl.scenario.Setup` or a :class:`~armctl.cgen.ClosedLoop`; ``prefix``:
    the C name prefix (default ``armctl_`` + the scenario's name); ``member``: of a
    ``[sweep]`` scenario, the member whose gains the code holds (a sweep without one is
    refused when its members' gains differ).  An experiment scenario gets the PERA's
    actuation chain (the period's command is board counts).  **Returns:** the
    :class:`~armctl.cgen.Generated` files and layout.
    """
    return cgen.generate(closed_loop(source, member), out_dir, prefix=prefix)


def load(source: Any, *, prefix: str | None = None, member: int | None = None):
    """Generate, compile (into the cache) and load a scenario's C code (``source``,
    ``prefix``, ``member`` as for :func:`generate`)."""
    return cgen.load(closed_loop(source, member), prefix=prefix)


def refuse_diverging(source: Any, *, prefix: str | None = None, member: int | None = None):
    """Refuse, in one line, a scenario whose own run diverges in its first step."""
    return cgen.refuse_diverging(closed_loop(source, member), prefix=prefix)
