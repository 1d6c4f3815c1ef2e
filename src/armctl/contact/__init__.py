"""Contact with a canvas: the compliant plane, the marker holder's spring, forces on the arm, ink.

See :mod:`armctl.contact._model` for the contact law and ``docs/drawing.md`` for the
design and the assumed numbers.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._canvas import Canvas as Canvas
from ._canvas import MarkerHolder as MarkerHolder
from ._ink import Ink as Ink
from ._ink import deposit as deposit
from ._model import Contact as Contact
from ._model import contact_dynamics as contact_dynamics
from ._model import contact_torque as contact_torque
from ._model import marker_contact as marker_contact
from ._model import tool_contact as tool_contact
