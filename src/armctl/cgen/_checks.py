"""What the generated entry points check before they compute: the tables of the C checks.

Every public function of a generated file checks its inputs and returns a status code
(the header lists them): non-finite values; a period, step or ``1/rate`` outside (0, 1] s;
counts below 1; measured angles outside their joint's range widened by
:data:`ANGLE_MARGIN` (:data:`NO_LIMIT_RANGE` where the arm declares no limit); gains that
their declaration says are positive (a vector: every entry > 0; a matrix, declared
symmetric positive definite: every diagonal entry > 0, which positive definiteness needs);
and for a PERA experiment the safety layer's own reading checks (end stops with its
tolerance, encoder jumps above its largest speed).  This module computes those tables.
"""

from typing import Any

import jax
import numpy as np

from ..robots import AbstractRobot

#: How far beyond its limits a joint may be measured before a call is refused (rad or m):
#: the divergence margin of :func:`armctl.sim.simulate`, so a run the simulation calls
#: diverged is refused by the C runs at the same point.
ANGLE_MARGIN = 1.0
#: The range of a joint whose limits the arm does not declare (infinite), rad or m.
NO_LIMIT_RANGE = 100.0


def declared_positive(cls: type) -> set[str]:
    """The fields of a controller (or a part of one) that its declaration says are positive
    (:func:`armctl.control.parameters`; joint PD's gains may have either sign)."""
    from ..control import parameters

    try:
        return {name for name, p in parameters(cls).items() if p.positive}
    except (TypeError, ValueError):  # not a declared class (a container, a plain object)
        return set()


def _owner(root: Any, path: tuple) -> Any:
    """The object that holds the leaf at ``path`` (a key path of ``jax.tree_util``)."""
    obj = root
    for key in path[:-1]:
        if isinstance(key, jax.tree_util.GetAttrKey):
            obj = getattr(obj, key.name)
        elif isinstance(key, jax.tree_util.SequenceKey):
            obj = obj[key.idx]
        elif isinstance(key, jax.tree_util.DictKey):
            obj = obj[key.key]
        else:  # pragma: no cover - flattened or other keys: no declaration to read
            return None
    return obj


def positive_indices(controller, layout) -> tuple[list[int], list[str]]:
    """The flat indices into ``gains`` that must be > 0, and the names of their gains."""
    import equinox as eqx

    spec = jax.tree_util.tree_map(
        lambda x: False if isinstance(x, AbstractRobot) else eqx.is_inexact_array(x),
        controller,
        is_leaf=lambda x: isinstance(x, AbstractRobot),
    )
    dyn, _ = eqx.partition(controller, spec)
    leaves = jax.tree_util.tree_flatten_with_path(dyn)[0]
    index, names = [], []
    for (path, _leaf), gain in zip(leaves, layout):
        last = path[-1] if path else None
        owner = _owner(controller, path)
        if not isinstance(last, jax.tree_util.GetAttrKey) or owner is None:
            continue
        if last.name not in declared_positive(type(owner)):
            continue
        names.append(gain.name)
        shape = gain.shape
        if len(shape) == 2 and shape[0] == shape[1]:  # positive definite: its diagonal
            index += [gain.offset + i * shape[1] + i for i in range(shape[0])]
        else:
            index += list(range(gain.offset, gain.offset + gain.size))
    return index, names


def joint_ranges(limits) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of the accepted angles: the limits widened by :data:`ANGLE_MARGIN`,
    ``-+NO_LIMIT_RANGE`` where a limit is not finite."""
    lim = np.asarray(limits, dtype=float).reshape(-1, 2)
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0] - ANGLE_MARGIN, -NO_LIMIT_RANGE)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1] + ANGLE_MARGIN, NO_LIMIT_RANGE)
    return lo, hi


def measured_ranges(hardware, model_limits) -> tuple[np.ndarray, np.ndarray, float]:
    """(lower, upper, largest speed rad/s or 0) of the measured angles: a PERA experiment's
    end stops widened by the safety layer's tolerance and its encoder-jump speed; else the
    model's joint ranges and no jump check."""
    if hardware is None:
        lo, hi = joint_ranges(model_limits)
        return lo, hi, 0.0
    from ..hardware import end_stops

    safety = hardware.safety
    stops = np.asarray(end_stops(hardware.chain), dtype=float)
    lo = np.where(np.isfinite(stops[:, 0]), stops[:, 0] - safety.tol, -NO_LIMIT_RANGE)
    hi = np.where(np.isfinite(stops[:, 1]), stops[:, 1] + safety.tol, NO_LIMIT_RANGE)
    return lo, hi, float(safety.max_step / safety.Ts)
