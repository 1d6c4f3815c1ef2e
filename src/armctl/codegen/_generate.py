"""``generate``: a scenario (or its built objects) as one C99 ``.c`` and one ``.h``."""

import dataclasses
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ._checks import ANGLE_MARGIN, NO_LIMIT_RANGE, joint_ranges, measured_ranges, positive_indices
from ._emit import literal
from ._function import Arg, c_function
from ._model import Functions, Gain, Hardware
from ._templates import HEADER, SOURCE_HEAD, SOURCE_TAIL


@dataclasses.dataclass(frozen=True)
class Generated:
    """What :func:`generate` wrote, and the sizes and gain layout of its C interface."""

    c: Path
    h: Path
    prefix: str
    n: int
    m: int
    n_q: int
    n_cmd: int
    gains: tuple[Gain, ...]
    gains_default: np.ndarray
    cmd_limits: np.ndarray
    needs_velocity: bool
    counts: bool
    resets: tuple[float, ...]
    sim: dict[str, Any]
    statements: int
    #: the scenario's start (rad, rad/s): where :func:`~armctl.codegen._checks.first_step` runs
    q0: np.ndarray | None = None
    qd0: np.ndarray | None = None

    @property
    def n_gains(self) -> int:
        return int(self.gains_default.size)


def _hardware(model, rate: float) -> Hardware:
    from ..hardware import SafetyLayer, joint_map, pera_chain

    chain = pera_chain()
    jmap = joint_map(model, chain)
    return Hardware(chain=chain, jmap=jmap, safety=SafetyLayer(chain, jmap, rate=rate))


def _resolve(source, member: int | None = None) -> tuple[str, str, Any, Any]:
    """(name, description, setup, controller model) of a scenario name/path, Scenario or
    Setup; of a sweep, its member ``member`` (a sweep without one is refused)."""
    from ..scenario import Scenario, Setup, build, load_scenario

    if isinstance(source, (str, Path)):
        source = load_scenario(str(source))
    if isinstance(source, Scenario) and source.members and member is None:
        if same_code(source):  # a sweep of start states: one code for every member
            return source.name, source.description, build(source), source.model
    if isinstance(source, Scenario) and source.members:
        n = len(source.members)
        if member is None:
            raise InputError(
                f"codegen: {source.name} is a sweep of {n} runs, each with its own gains: "
                f"choose one with --member 0..{n - 1} (member=...)"
            )
        if isinstance(member, bool) or not isinstance(member, int) or not 0 <= member < n:
            raise InputError(f"codegen: member must be one of 0..{n - 1}, got {member!r}")
        one = source.members[member]
        what = f"{source.description} (member {member}: {source.labels[member]})"
        return one.name, what, build(one), one.model
    if member is not None:
        raise InputError("codegen: member chooses a sweep's run; this scenario is not a sweep")
    if isinstance(source, Scenario):
        return source.name, source.description, build(source), source.model
    if isinstance(source, Setup):
        model = getattr(source.controller, "robot", source.plant.robot)
        return "setup", "", source, model
    raise InputError(f"codegen: expected a scenario or a Setup, got {type(source).__name__}")


def same_code(scn) -> bool:
    """Whether a sweep's members differ only in their start (``[initial]``), which is no
    part of the generated code: then the code of the sweep is that of every member."""
    keys = scn.data["sweep"]["set"]
    keys = keys if isinstance(keys, list) else [keys]
    return all(k.split(".")[0] == "initial" for k in keys)


def prefix_of(name: str) -> str:
    """The C prefix of a scenario name: ``pera3-circle-exp`` -> ``armctl_pera3_circle_exp``."""
    return "armctl_" + re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_").lower()


def _array(values) -> str:
    vals = [literal(float(v)) for v in np.asarray(values, dtype=float).reshape(-1)]
    return ", ".join(vals) if vals else "0.0"


def generate(source, out_dir, *, prefix: str | None = None, member: int | None = None) -> Generated:
    """Write ``<prefix>.c`` and ``<prefix>.h`` for a scenario into ``out_dir``.

    **Arguments:** ``source``: a scenario name or file, a loaded
    :class:`~armctl.scenario.Scenario` or a built :class:`~armctl.scenario.Setup`;
    ``prefix``: the C name prefix (default ``armctl_`` + the scenario's name);
    ``member``: of a ``[sweep]`` scenario, the member whose gains the code holds (a sweep
    without one is refused, its members' gains differ, unless it sweeps only ``[initial]``).

    An experiment scenario (``mode = "experiment"``) gets the PERA's actuation chain: the
    period's command is board counts, with the safety layer's hold law and gripper; any
    other scenario's command is the law's torque clipped to the model's torque limits.
    The robot models, plant, reference and chain are constants of the code; the gains
    are an argument (layout in the header and :attr:`Generated.gains`).

    **Returns:** a :class:`Generated` with the two paths.
    """
    import armctl

    name, description, setup, model = _resolve(source, member)
    P = prefix or prefix_of(name)
    if not re.fullmatch(r"[A-Za-z_][0-9A-Za-z_]*", P):
        raise InputError(f"codegen: prefix '{P}' is not a C identifier")
    sim = dict(setup.sim)
    hw = (
        _hardware(model, float(sim.get("rate", 200.0))) if sim.get("mode") == "experiment" else None
    )
    F = Functions(setup.plant, setup.controller, setup.reference, hw, model)
    if F.n_cmd > 32:
        raise InputError(f"codegen: {F.n_cmd} commands do not fit the saturation bit mask")
    n, m, nq, ncmd, ng = F.n, F.m, F.n_q, F.n_cmd, int(F.gains_default.size)
    t, Ts = Arg("t", ()), Arg("Ts", ())
    q, qd, p, u = Arg("q", (n,)), Arg("qd", (n,)), Arg("p", (n,)), Arg("u", (n,))
    ref = [Arg("q_d", (n,)), Arg("qd_d", (n,)), Arg("qdd_d", (n,))]
    x_c, gains = Arg("x_c", (m,)), Arg("gains", (ng,))
    specs = [
        (f"{P}_reference_raw", F.reference_fn, [t], ref, True),
        (f"{P}_law_raw", F.law, [t, q, qd, *ref, x_c, gains], [u, Arg("x_c_dot", (m,))], True),
        (
            f"{P}_period_raw",
            F.period,
            [t, Ts, Arg("q", (nq,)), Arg("q_prev", (nq,)), Arg("q_hold", (nq,)), *ref, x_c, gains],
            [u, Arg("x_c_next", (m,)), Arg("cmd", (ncmd,))],
            True,
        ),
        (
            f"{P}_hold_raw",
            F.hold,
            [Ts, Arg("q", (nq,)), Arg("q_prev", (nq,)), Arg("q_hold", (nq,))],
            [Arg("cmd", (ncmd,))],
            True,
        ),
        (f"{P}_plant_input_raw", F.plant_input, [Arg("cmd", (ncmd,))], [u], True),
        (f"{P}_plant_rhs_raw", F.plant_rhs, [q, p, u], [qd, Arg("pdot", (n,))], True),
        (f"{P}_plant_velocity_raw", F.plant_velocity, [q, p], [qd], True),
        (f"{P}_plant_momentum_raw", F.plant_momentum, [q, qd], [p], True),
        (
            f"{P}_closed_loop",
            F.closed_loop,
            [t, q, p, x_c, gains],
            [qd, Arg("pdot", (n,)), Arg("x_c_dot", (m,)), u],
            True,
        ),
        (
            f"{P}_sampled_control",
            F.sampled_control,
            [t, q, p, x_c, gains],
            [u, Arg("x_c_dot", (m,))],
            True,
        ),
    ]
    bodies, count = [], 0
    for fname, fn, ins, outs, static in specs:
        src, k = c_function(fname, fn, ins, outs, static=static)
        bodies.append(src)
        count += k
    U = P.upper()
    positive, positive_names = positive_indices(setup.controller, F.gains)
    q_lower, q_upper = joint_ranges(model.joint_limits)
    plant_lower, plant_upper = joint_ranges(setup.plant.robot.joint_limits)
    measured_lower, measured_upper, max_speed = measured_ranges(hw, model.joint_limits)
    gain_doc = "\n".join(
        f" *   {g.name}: offset {g.offset}, shape {g.shape or '()'}" for g in F.gains
    )
    gain_macros = "\n".join(f"#define {U}_GAIN_{g.name.upper()} {g.offset}" for g in F.gains)
    subst = dict(
        P=P,
        U=U,
        version=armctl.__version__,
        source=name,
        description=description or f"scenario {name}",
        n=n,
        m=m,
        n_q=nq,
        n_cmd=ncmd,
        n_gains=ng,
        needs_qd=int(F.needs_qd),
        counts=int(hw is not None),
        gain_doc=gain_doc or " *   (none)",
        gain_macros=gain_macros,
        gains_default=_array(F.gains_default),
        cmd_limits=_array(F.cmd_limits),
        n_resets=len(F.resets),
        resets=_array(F.resets),
        joint_index=", ".join(str(i) for i in F.joint_index),
        joint_offset=_array(F.joint_offset),
        model_names=", ".join(getattr(model, "joint_names", ()) or ("(unnamed)",)),
        q_names=", ".join(hw.chain.joints) if hw else "the model joints",
        cmd_names=", ".join(hw.chain.motor_names) + " (counts)" if hw else "torques, N m",
        rate=literal(float(sim.get("rate", 200.0))),
        substeps=int(sim.get("substeps", 4)),
        duration=literal(float(sim["t1"])),
        angle_margin=literal(ANGLE_MARGIN),
        no_limit_range=literal(NO_LIMIT_RANGE),
        n_positive=len(positive),
        positive_index=", ".join(str(i) for i in positive) or "0",
        positive_names=", ".join(positive_names) or "none",
        q_lower=_array(q_lower),
        q_upper=_array(q_upper),
        plant_q_lower=_array(plant_lower),
        plant_q_upper=_array(plant_upper),
        measured_lower=_array(measured_lower),
        measured_upper=_array(measured_upper),
        max_speed=literal(max_speed),
    )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    h, c = out / f"{P}.h", out / f"{P}.c"
    h.write_text(HEADER.substitute(subst))
    c.write_text(SOURCE_HEAD.substitute(subst) + "\n".join(bodies) + SOURCE_TAIL.substitute(subst))
    return Generated(
        c=c,
        h=h,
        prefix=P,
        n=n,
        m=m,
        n_q=nq,
        n_cmd=ncmd,
        gains=tuple(F.gains),
        gains_default=F.gains_default,
        cmd_limits=F.cmd_limits,
        needs_velocity=F.needs_qd,
        counts=hw is not None,
        resets=F.resets,
        sim=sim,
        statements=count,
        q0=np.asarray(setup.q0, dtype=float),
        qd0=np.asarray(setup.qd0, dtype=float),
    )
