"""``generate``: a closed loop (its plant, law and reference) as one C99 ``.c`` and one ``.h``."""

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


@dataclasses.dataclass(frozen=True)
class ClosedLoop:
    """The closed loop that :func:`generate` writes as C: the simulated ``plant``, the
    ``controller`` and its internal ``model``, the ``reference``, the start (``q0``, ``qd0``:
    where the code's first-step check runs) and ``sim`` (``simulate``'s keyword arguments:
    ``mode``, ``dt``, ``rate``, ``substeps``, ...; ``mode = "experiment"`` gives the PERA's
    actuation chain).  ``name`` makes the C prefix, ``description`` the header's first line."""

    plant: Any
    controller: Any
    reference: Any
    sim: dict[str, Any]
    model: Any = None
    q0: Any = None
    qd0: Any = None
    name: str = "setup"
    description: str = ""


def _parts(source) -> tuple[str, str, Any, Any]:
    """(name, description, the loop, the controller's model) of a :class:`ClosedLoop`."""
    if not isinstance(source, ClosedLoop):
        raise InputError(
            f"codegen: expected a closed loop (armctl.cgen.ClosedLoop), got {type(source).__name__}"
        )
    model = source.model
    if model is None:
        model = source.controller.internal_model or source.plant.robot
    return source.name, source.description, source, model


def prefix_of(name: str) -> str:
    """The C prefix of a scenario name: ``pera3-circle-exp`` -> ``armctl_pera3_circle_exp``."""
    return "armctl_" + re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_").lower()


def _array(values) -> str:
    vals = [literal(float(v)) for v in np.asarray(values, dtype=float).reshape(-1)]
    return ", ".join(vals) if vals else "0.0"


def generate(source: ClosedLoop, out_dir, *, prefix: str | None = None) -> Generated:
    """Write ``<prefix>.c`` and ``<prefix>.h`` for a closed loop into ``out_dir``.

    **Arguments:** ``source``: the :class:`ClosedLoop` (:func:`armctl.codegen.generate`
    takes a scenario); ``prefix``: the C name prefix (default ``armctl_`` + its name).

    An experiment scenario (``mode = "experiment"``) gets the PERA's actuation chain: the
    period's command is board counts, with the safety layer's hold law and gripper; any
    other scenario's command is the law's torque clipped to the model's torque limits.
    The robot models, plant, reference and chain are constants of the code; the gains
    are an argument (layout in the header and :attr:`Generated.gains`).

    **Returns:** a :class:`Generated` with the two paths.
    """
    import armctl

    name, description, setup, model = _parts(source)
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
        q0=np.zeros(n) if setup.q0 is None else np.asarray(setup.q0, dtype=float),
        qd0=np.zeros(n) if setup.qd0 is None else np.asarray(setup.qd0, dtype=float),
    )
