"""A validated scenario: what :func:`armctl.scenario.load` returns and :func:`armctl.run` runs."""

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...robots import AbstractRobot
from .._types import TypeEntry

#: The kinds of scenario: what a run of it is (:func:`armctl.scenario.run` dispatches on it).
KINDS = ("simulation", "sampled", "experiment", "drawing")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    - ``name``: the file's stem; ``path``: the file (None for one built from a dict).
    - ``data``: the resolved table (what ``metrics.json`` echoes).
    - ``robot``: the plant's robot as described (before ``mass_scale``);
      ``model``: the controller's internal model.
    - ``types``: the registry's entries of the types it names (:attr:`controller_type`,
      :attr:`reference_type`, and their phases'); ``code``: the user files or modules they
      were imported from.
    - ``kind``: one of :data:`KINDS` -- ``"simulation"`` (control inside the integrator),
      ``"sampled"`` (sampled-data, zero-order hold), ``"experiment"`` (the real-time loop
      against the simulated arm) or ``"drawing"`` (a shape on a canvas).  A ``[sweep]``
      scenario has the kind of its members.
    """

    name: str
    path: Path | None
    data: dict[str, Any]
    robot: AbstractRobot
    model: AbstractRobot
    #: for a ``[sweep]`` file: one validated scenario per swept value, and their labels
    members: tuple["Scenario", ...] = ()
    labels: tuple[str, ...] = ()
    kind: str = "simulation"
    #: the registry's entries of every type it names, by (section, type) (closed loop)
    types: Mapping[tuple[str, str], TypeEntry] = field(default_factory=dict, repr=False)
    #: where the user code it imported lives: the files (or modules) of its types
    code: tuple[str, ...] = ()

    @property
    def description(self) -> str:
        return self.data["description"]

    @property
    def controller_type(self) -> TypeEntry:
        """The entry of the ``[controller] type`` (a closed-loop scenario)."""
        return self.types[("controller", self.data["controller"]["type"])]

    @property
    def reference_type(self) -> TypeEntry:
        """The entry of the ``[reference] type`` (a closed-loop scenario)."""
        return self.types[("reference", self.data["reference"]["type"])]

    def finder(self, section: str):
        """``find(type, where) -> entry`` over the types this scenario names."""
        return lambda name, where="": self.types[(section, name)]

    @property
    def is_sweep(self) -> bool:
        return bool(self.members)

    @property
    def kind_label(self) -> str:
        """``"simulation"``, ``"sweep of 5 (simulation)"``, ...: what ``armctl list`` prints."""
        if self.members:
            return f"sweep of {len(self.members)} ({self.kind})"
        return self.kind
