"""Resource limits: what a run would cost, estimated before anything is compiled.

A scenario's steps, saved samples, real-time periods, memory and joints are estimated
from its resolved table; a run beyond a limit is refused with one line that says what was
asked, the estimate and the limit (``armctl run --limit memory_gib=32`` raises it).  The
estimates are upper bounds of the arrays a run keeps (the trajectory of every member of a
batch, with a factor for the intermediates XLA holds), not measurements.
"""

import math
from collections.abc import Iterable, Mapping
from typing import Any

from ...errors import InputError

#: The default limits: integrator steps per run, saved samples per run, real-time loop
#: periods, memory of a run's arrays (GiB), joints of a robot, members of one batch, the
#: tuner's candidates, a sweep's members (counted before any member is built).
LIMITS: dict[str, float] = {
    "steps": 5e7,
    "samples": 2e7,
    "periods": 2e7,
    "memory_gib": 4.0,
    "joints": 64,
    "batch": 4096,
    "budget": 1e6,
    "members": 1e4,
}
#: Bytes per float, and the factor for the intermediates of a compiled run.
_FLOAT = 8
_WORKSPACE = 3.0


class ResourceLimit(InputError):
    """A run whose estimated cost is beyond a limit (see :data:`LIMITS`)."""


def check_limits(limits: Any, fn: str = "run") -> dict[str, float]:
    """The limits a library call gives (``limits={"steps": 1e9}``: any of the keys of
    :data:`LIMITS`, each a positive finite number) over the defaults; None: the defaults."""
    from ..._safe_eval import shown_value
    from ...errors import did_you_mean

    if limits is None:
        return dict(LIMITS)
    if not isinstance(limits, Mapping):
        raise InputError(
            f"{fn}: limits must be a dict of {', '.join(LIMITS)} to numbers, got "
            f"{type(limits).__name__}"
        )
    out = dict(LIMITS)
    for key, value in limits.items():
        if key not in LIMITS:
            hint = did_you_mean(key, LIMITS) if isinstance(key, str) else ""
            raise InputError(
                f"{fn}: limits: unknown key {shown_value(key)}{hint}; allowed: {', '.join(LIMITS)}"
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"{fn}: limits['{key}'] must be a number, got {shown_value(value)}")
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{fn}: limits['{key}'] must be a positive finite number, got {value}")
        out[key] = float(value)
    return out


def check_members(count: int, where: str, limits: Mapping[str, float] | None = None) -> None:
    """Refuse a sweep of more members than the ``members`` limit, before any is built."""
    _check(where, f"[sweep] of {count} values", float(count), "members",
           LIMITS if limits is None else limits)  # fmt: skip


def parse_limits(texts: Iterable[str]) -> dict[str, float]:
    """``["memory_gib=32", "steps=1e9"]`` -> the limits with those raised."""
    out = dict(LIMITS)
    for text in texts:
        key, sep, value = text.partition("=")
        key = key.strip()
        if not sep or key not in LIMITS:
            raise InputError(
                f"--limit '{text}': expected KEY=VALUE with KEY one of {', '.join(LIMITS)}"
            )
        try:
            v = float(value)
        except ValueError:
            raise InputError(f"--limit {key}: '{value}' is not a number") from None
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"--limit {key}: must be a positive finite number, got {value}")
        out[key] = v
    return out


def _check(what: str, asked: str, estimate: float, key: str, limits: Mapping[str, float]):
    if not math.isfinite(estimate) or estimate > limits[key]:
        est = "unbounded" if not math.isfinite(estimate) else f"{estimate:.3g}"
        raise ResourceLimit(
            f"{what}: {asked} gives {est} {key.replace('_', ' ')}, beyond the limit of "
            f"{limits[key]:.3g} (raise it with --limit {key}=...)"
        )


def _finite(where: str, name: str, value: float) -> float:
    if not math.isfinite(value):
        raise ResourceLimit(f"{where}: {name} = {value} is not finite")
    return value


def _sim_cost(sim: dict[str, Any]) -> tuple[float, float, str]:
    """(integrator steps, saved samples, what was asked) of a ``[simulation]`` table."""
    T = sim["duration"]
    if sim["mode"] == "continuous":
        steps = T / sim["dt"]
        asked = f"duration {T:g} s at dt = {sim['dt']:g} s"
        samples = steps / sim["save_every"]
    else:
        periods = T * sim["rate"]
        steps = periods * sim["substeps"]
        asked = f"duration {T:g} s at {sim['rate']:g} Hz x {sim['substeps']} substeps"
        samples = periods / sim["save_every"]
    return steps, samples, asked


def check_resources(scn, limits: Mapping[str, float] | None = None) -> dict[str, float]:
    """Refuse a scenario whose estimated cost is beyond ``limits``; the estimates."""
    limits = LIMITS if limits is None else limits
    where = scn.path.name if scn.path else scn.name
    n = scn.robot.n
    _check(where, f"robot '{scn.robot.name}'", float(n), "joints", limits)
    members = max(len(scn.members), 1)
    if scn.kind == "drawing":
        d = scn.data
        T = _finite(where, "[shape] period", d["shape"]["period"]) * d["drawing"]["periods"]
        rate = _finite(where, "[simulation] rate", d["simulation"]["rate"])
        samples = T * rate
        runs = len(d["drawing"]["methods"]) * len(d["drawing"].get("offsets", [0.0]))
        _check(where, f"{T:g} s at {rate:g} Hz", samples, "samples", limits)
        memory = samples * runs * (12 * n + 40) * _FLOAT * _WORKSPACE / 2**30
        _check(where, f"{runs} runs of {samples:.3g} samples", memory, "memory_gib", limits)
        return {"samples": samples, "memory_gib": memory}
    sim = scn.data["simulation"]
    for key in ("duration", "dt", "rate"):
        _finite(where, f"[simulation] {key}", sim[key])
    steps, samples, asked = _sim_cost(sim)
    if scn.kind == "experiment":
        _check(where, asked, sim["duration"] * sim["rate"], "periods", limits)
    _check(where, asked, steps, "steps", limits)
    _check(where, asked, samples, "samples", limits)
    m = 2 * n  # controller state: at most the size of the robot's state
    per_sample = (10 * n + m + 16) * _FLOAT
    memory = samples * per_sample * members * _WORKSPACE / 2**30
    what = f"{members} runs of {samples:.3g} samples" if members > 1 else f"{samples:.3g} samples"
    _check(where, what, memory, "memory_gib", limits)
    return {"steps": steps, "samples": samples, "memory_gib": memory}


def check_tuning_resources(
    scn, budget: int, batch: int, plants: int, limits: Mapping[str, float] | None = None
) -> None:
    """Refuse a tuning run whose batches would not fit (or whose budget is absurd)."""
    limits = LIMITS if limits is None else limits
    where = scn.path.name if scn.path else scn.name
    _check(where, f"--budget {budget}", float(budget), "budget", limits)
    _check(where, f"--batch {batch}", float(batch), "batch", limits)
    est = check_resources(scn, limits)
    memory = est["memory_gib"] * min(batch, budget) * max(plants, 1)
    _check(where, f"--batch {batch} x {max(plants, 1)} plant(s)", memory, "memory_gib", limits)
