"""The PERA as hardware: actuation chain (000 section 3.6, 5.3.8) and sensors (section 3.7).

See ``docs/hardware.md`` for the chain, the decisions the thesis leaves open (how negative
currents are commanded, encoder offsets, force-sensor calibration) and the torque limits
computed from it next to (3.14) and (5.39).
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from . import checks as checks
from ._actuation import JOINT_ALIASES as JOINT_ALIASES
from ._actuation import AbstractAmplifier as AbstractAmplifier
from ._actuation import ActuationChain as ActuationChain
from ._actuation import Drive as Drive
from ._actuation import LinearAmplifier as LinearAmplifier
from ._actuation import Motor as Motor
from ._actuation import QuadraticAmplifier as QuadraticAmplifier
from ._actuation import current_from_torque as current_from_torque
from ._actuation import effective_kd as effective_kd
from ._backend_sim import SimulatedPeraBackend as SimulatedPeraBackend
from ._interface import TABLE_3_1_DEG as TABLE_3_1_DEG
from ._interface import AbstractBackend as AbstractBackend
from ._interface import JointMap as JointMap
from ._interface import Reading as Reading
from ._interface import SensorDropout as SensorDropout
from ._interface import end_stops as end_stops
from ._interface import joint_map as joint_map
from ._pera_chain import GRIPPER_HOLD_COUNTS as GRIPPER_HOLD_COUNTS
from ._pera_chain import TABLE_3_5_KD as TABLE_3_5_KD
from ._pera_chain import pera_chain as pera_chain
from ._period import PlantPeriod as PlantPeriod
from ._period import RunningPeriod as RunningPeriod
from ._run_loop import LoopResult as LoopResult
from ._run_loop import run_loop as run_loop
from ._safety import Fault as Fault
from ._safety import SafetyLayer as SafetyLayer
from ._sensors import DEFAULT_OFFSET_BAND_DEG as DEFAULT_OFFSET_BAND_DEG
from ._sensors import HALL_LSB_DEG as HALL_LSB_DEG
from ._sensors import TABLE_3_7_DEG_PER_COUNT as TABLE_3_7_DEG_PER_COUNT
from ._sensors import Encoders as Encoders
from ._sensors import WristForceSensors as WristForceSensors
from ._sensors import backward_difference as backward_difference
from ._sensors import default_offset_band as default_offset_band
from ._sensors import pera_encoders as pera_encoders
from ._sensors import startup_offset as startup_offset
