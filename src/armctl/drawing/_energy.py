"""A drawing run's energy record (:func:`armctl.sim.energy_record`) from its samples.

The phases are the drawing's timeline: ``air`` (the first lap, before the canvas starts to
arrive), ``arrival`` (the canvas moving in) and ``drawing`` (the canvas in place).  The
storage function is the law's own where the energy record can balance it (the inverse-free
law, whose terms and their roles are :data:`armctl.drawing.TERM_ROLES`); a joint-reference
method's controller is one ``supply`` term and its storage (the PBC's H~_d, which its
reference moves) is left out.
"""

import numpy as np

from ..sim import EnergyRecord, energy_record
from ._loop import LOOP_ROLES, DrawingRun


def drawing_phases(run: DrawingRun) -> list[tuple[str, float, float]]:
    """The timeline's phases ``(name, start, stop)``, s (module docstring)."""
    s = run.setup
    arrive = float(s.canvas.present_from) - float(s.canvas.arrival)
    return [
        ("air", 0.0, arrive),
        ("arrival", arrive, float(s.canvas.present_from)),
        ("drawing", float(s.canvas.present_from), float(s.duration)),
    ]


def energy_of(run: DrawingRun) -> EnergyRecord:
    """The energy record of ``run`` over its holds (the last sample ends the last hold)."""
    storage = run.storage if run.method == "inverse_free" else None
    return energy_record(
        run.t,
        run.energy,
        run.term_work,
        LOOP_ROLES,
        work_end=run.term_work_end,
        dissipation=run.friction_work,
        external=run.contact_work,
        storage=storage,
        bound=run.workless_bound[:, None],
        supply={"set_depth": np.append(run.storage_supply[1:], 0.0)},
        phases=drawing_phases(run),
    )
