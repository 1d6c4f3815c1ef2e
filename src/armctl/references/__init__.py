"""References: joint-space trajectories and task-space desired velocity fields."""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from .._params import REQUIRED as REQUIRED
from .._params import Param as Param
from .._params import param as param
from .._params import parameters as parameters
from ._curve_field import ClosedCurveField as ClosedCurveField
from ._curve_field import CurvePoint as CurvePoint
from ._fields import AbstractVelocityField as AbstractVelocityField
from ._fields import AffineField as AffineField
from ._fields import Circular as Circular
from ._fields import Rectilinear as Rectilinear
from ._fields import circle_field as circle_field
from ._fields import ellipse_field as ellipse_field
from ._fields import rectilinear_field as rectilinear_field
from ._fields import rotation_to_x1 as rotation_to_x1
from ._fit import APPENDIX_F as APPENDIX_F
from ._fit import FourierReference as FourierReference
from ._fit import PolynomialReference as PolynomialReference
from ._fit import ShapeFit as ShapeFit
from ._fit import cartesian_error as cartesian_error
from ._fit import fit_fourier as fit_fourier
from ._fit import fit_polynomial as fit_polynomial
from ._fit import fit_shape as fit_shape
from ._fit import polyfit_like_matlab as polyfit_like_matlab
from ._ik import IKReport as IKReport
from ._ik import UnreachableError as UnreachableError
from ._ik import solve_ik as solve_ik
from ._joint import AbstractJointReference as AbstractJointReference
from ._joint import CircleReference as CircleReference
from ._joint import JointSample as JointSample
from ._joint import PhasedReference as PhasedReference
from ._joint import SetPoint as SetPoint
from ._joint import Sinusoid as Sinusoid
from ._shapes import AbstractShape as AbstractShape
from ._shapes import CanvasFrame as CanvasFrame
from ._shapes import Circle as Circle
from ._shapes import Heart as Heart
from ._shapes import Lemniscate as Lemniscate
from ._shapes import ParametricShape as ParametricShape
from ._shapes import PolylineShape as PolylineShape
from ._shapes import shape_names as shape_names
from ._shapes import thesis_shape as thesis_shape
