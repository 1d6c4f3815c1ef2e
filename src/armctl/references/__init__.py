"""References: joint-space trajectories and task-space desired velocity fields."""

from ._fields import AbstractVelocityField as AbstractVelocityField
from ._fields import AffineField as AffineField
from ._fields import Circular as Circular
from ._fields import Rectilinear as Rectilinear
from ._fields import circle_field as circle_field
from ._fields import ellipse_field as ellipse_field
from ._fields import rectilinear_field as rectilinear_field
from ._fields import rotation_to_x1 as rotation_to_x1
from ._joint import AbstractJointReference as AbstractJointReference
from ._joint import CircleReference as CircleReference
from ._joint import JointSample as JointSample
from ._joint import PhasedReference as PhasedReference
from ._joint import SetPoint as SetPoint
from ._joint import Sinusoid as Sinusoid
