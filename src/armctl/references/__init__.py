"""References: joint-space trajectories (and, later, Cartesian shapes and velocity fields)."""

from ._joint import AbstractJointReference as AbstractJointReference
from ._joint import CircleReference as CircleReference
from ._joint import JointSample as JointSample
from ._joint import PhasedReference as PhasedReference
from ._joint import SetPoint as SetPoint
