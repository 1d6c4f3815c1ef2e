"""Robust tuning's plant families: the nominal plant and perturbed copies.

``--robust K`` scores every candidate on a family of K plants and keeps the worst member's
cost.  :func:`plant_family` adds viscous damping (``--viscous-max``), :func:`scaled_family`
scales the plant's own damping (``--viscous-scale``: the friction of an experiment scenario
is an estimate, docs/hardware.md); both scale the link masses by ``1 +- --mass-range``
(:func:`armctl.scenario.scale_mass`), the controller's model unchanged.
"""

import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ..scenario.parts import scale_mass
from ..sim import Plant
from ._metrics import sample_unit

#: A family: its plants (the nominal one first) and each one's (mass scale, viscous term).
Family = tuple[list[Plant], list[tuple[float, float]]]


def plant_family(
    plant: Plant, count: int, mass_range: float, viscous_max: float, seed: int
) -> Family:
    """The nominal plant and ``count - 1`` perturbed ones: mass scale in
    ``[1 - mass_range, 1 + mass_range]`` and viscous damping in ``[0, viscous_max]``
    (every joint the same, N m s/rad) drawn by Sobol, the box's two extreme corners first."""
    if count < 1:
        raise InputError(f"--robust must be at least 1, got {count}")
    if not (0 <= mass_range < 1) or viscous_max < 0:
        raise InputError("--mass-range must be in [0, 1) and --viscous-max non-negative")
    n = plant.n
    corners = [(1 - mass_range, viscous_max), (1 + mass_range, 0.0), (1 + mass_range, viscous_max)]
    pts = [(1.0, None)] + corners
    if count > len(pts):
        u = sample_unit("sobol", count - len(pts), 2, seed + 7)
        pts += [(1 - mass_range + 2 * mass_range * a, viscous_max * b) for a, b in u]
    base_visc = np.broadcast_to(np.asarray(plant.viscous, dtype=float), (n,))
    fam = []
    for s, v in pts[:count]:
        if v is None:
            fam.append(
                Plant(
                    robot=plant.robot,
                    viscous=jnp.asarray(base_visc),
                    coulomb=jnp.broadcast_to(plant.coulomb, (n,)),
                    coulomb_velocity=plant.coulomb_velocity,
                    saturate=plant.saturate,
                    sensors=plant.sensors,
                )
            )
            continue
        fam.append(
            Plant(
                robot=scale_mass(plant.robot, float(s)),
                viscous=jnp.asarray(base_visc + v),
                coulomb=jnp.broadcast_to(plant.coulomb, (n,)),
                coulomb_velocity=plant.coulomb_velocity,
                saturate=plant.saturate,
                sensors=plant.sensors,
            )
        )
    return fam, [(1.0, 0.0)] + [(float(s), float(v)) for s, v in pts[1:count]]


def scaled_family(
    plant: Plant, count: int, mass_range: float, viscous_range: float, seed: int
) -> Family:
    """The nominal plant and ``count - 1`` perturbed ones with mass scale in
    ``1 +- mass_range`` and the plant's own viscous damping *scaled* by ``1 +- viscous_range``
    (``armctl tune --viscous-scale``: the damping of an experiment scenario is an estimate,
    docs/hardware.md); the box's four corners first, then Sobol points.  Returns the plants
    and their (mass scale, viscous scale)."""
    if count < 1:
        raise InputError(f"--robust must be at least 1, got {count}")
    if not (0 <= mass_range < 1) or not (0 <= viscous_range < 1):
        raise InputError("--mass-range and --viscous-scale must be in [0, 1)")
    m, v = mass_range, viscous_range
    pts = [(1.0, 1.0), (1 - m, 1 - v), (1 - m, 1 + v), (1 + m, 1 - v), (1 + m, 1 + v)]
    if count > len(pts):
        u = sample_unit("sobol", count - len(pts), 2, seed + 7)
        pts += [(1 - m + 2 * m * a, 1 - v + 2 * v * b) for a, b in u]
    n = plant.n
    visc = np.broadcast_to(np.asarray(plant.viscous, dtype=float), (n,))
    fam = [
        Plant(
            robot=plant.robot if s == 1.0 else scale_mass(plant.robot, float(s)),
            viscous=jnp.asarray(visc * vs),
            coulomb=jnp.broadcast_to(plant.coulomb, (n,)),
            coulomb_velocity=plant.coulomb_velocity,
            saturate=plant.saturate,
            sensors=plant.sensors,
        )
        for s, vs in pts[:count]
    ]
    return fam, [(float(s), float(vs)) for s, vs in pts[:count]]
