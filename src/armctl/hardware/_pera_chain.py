"""The PERA's actuation chain, from its data file (``hardware/data/pera_chain.toml``).

The numbers are the thesis's (000 Tables 3.4, 3.6, B.1; eqs (3.11)-(3.13), (5.36)), each
motor with the lines of the thesis text they come from; this module only builds the chain
of :mod:`armctl.hardware._actuation` from them.
"""

import tomllib
from functools import cache
from importlib import resources
from typing import Any

from ..errors import InputError
from ._actuation import (
    ActuationChain,
    Drive,
    LinearAmplifier,
    Motor,
    Negative,
    QuadraticAmplifier,
)

#: Table 3.5 (L0771-L0776) as printed, for comparison with :func:`effective_kd`; and the
#: wrist's k_d = 2 (L1763).  The chain does not use these numbers.
TABLE_3_5_KD = {"S1": 2.0, "S2": -2.0, "S3": 1.0, "E1": 2.0, "E2": 2.0}

#: Eq (4.43) (L1258): the constant gripper command that holds the marker, counts.
GRIPPER_HOLD_COUNTS = 18000.0


@cache
def _data() -> dict[str, Any]:
    text = (resources.files("armctl") / "hardware" / "data" / "pera_chain.toml").read_text()
    return tomllib.loads(text)


def _motor(name: str, m: dict[str, Any], limits: dict[str, float], negative: Negative) -> Motor:
    amp = m["amplifier"]
    limit = limits[amp["limit"]]
    if amp["kind"] == "quadratic":
        amplifier: Any = QuadraticAmplifier(
            amp["a2"], amp["a1"], amp["a0"], limit, negative=negative
        )
    else:
        amplifier = LinearAmplifier(amp["gain"], limit)
    return Motor(
        name,
        torque_constant=m["torque_constant"],
        gear_ratio=m["gear_ratio"],
        efficiency=m["efficiency"],
        amplifier=amplifier,
        nominal_voltage=m.get("nominal_voltage", float("nan")),
        board=m["board"],
        channel=m["channel"],
        source=m["source"],
    )


def pera_chain(negative: Negative = "symmetric") -> ActuationChain:
    """The PERA's full actuation chain: 7 joints and the gripper, 8 motors.

    Joints ``R_S P_S Y_S P_E Y_E P_W Y_W gripper`` (in this order); motors
    ``S1 S2 S3 E1 E2 W1 W2 G``.  Thesis joint q1 = P_S, q2 = Y_S, q3 = P_E (3 DoF) and
    q4 = P_W, q5 = Y_W (5 DoF: (5.37) gives W1 the sum u4 + u5, i.e. q4 is the wrist
    drive's first output).  ``negative``: how the amplifiers' fits extend to negative
    currents (:class:`QuadraticAmplifier`).
    """
    if negative not in ("symmetric", "literal"):
        raise InputError(f"negative must be 'symmetric' or 'literal', not '{negative}'")
    data = _data()
    motors = {k: _motor(k, m, data["limits"], negative) for k, m in data["motor"].items()}
    return ActuationChain(
        tuple(
            Drive(d["name"], d["kind"], tuple(d["joints"]), tuple(motors[k] for k in d["motors"]))
            for d in data["drive"]
        )
    )
