"""The types armctl ships, as one literal table per section.

Each entry is made from its class alone, by the same functions that make a user's entry
(:func:`~._entry.controller_type`, :func:`~._entry.reference_type`), and is found by the same
lookup (:func:`~._registry.lookup`).
"""

from ...control import (
    PBC,
    PDPBC,
    GravityCompensation,
    JointGyroscopicControl,
    JointPD,
    PhasedController,
    SaturatedPBC,
    TransposeJacobian,
    VariableGainPBC,
)
from ...references import CircleReference, PhasedReference, SetPoint, Sinusoid
from ._entry import TypeEntry, controller_type, no_reference, reference_type

#: ``[controller] type`` -> entry.
BUILTIN_CONTROLLERS: dict[str, TypeEntry] = {
    "saturated_pbc": controller_type(SaturatedPBC, "saturated_pbc"),
    "variable_gain_pbc": controller_type(VariableGainPBC, "variable_gain_pbc"),
    "pbc": controller_type(PBC, "pbc"),
    "pd_pbc": controller_type(PDPBC, "pd_pbc"),
    "joint_pd": controller_type(JointPD, "joint_pd"),
    "gravity_compensation": controller_type(GravityCompensation, "gravity_compensation"),
    "phased": controller_type(PhasedController, "phased"),
    "transpose_jacobian": controller_type(TransposeJacobian, "transpose_jacobian"),
    "joint_gyroscopic": controller_type(JointGyroscopicControl, "joint_gyroscopic"),
}

#: ``[reference] type`` -> entry.
BUILTIN_REFERENCES: dict[str, TypeEntry] = {
    "circle": reference_type(CircleReference, "circle"),
    "setpoint": reference_type(SetPoint, "setpoint"),
    "sinusoid": reference_type(Sinusoid, "sinusoid"),
    "phased": reference_type(PhasedReference, "phased"),
    "none": no_reference("none"),
}
