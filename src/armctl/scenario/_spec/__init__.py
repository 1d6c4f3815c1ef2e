"""The scenario file: its sections and keys per kind, reading, overrides, the robot table,
sweep expansion, the drawing kind's tables, and the resource limits of a run."""

from ..._catalogue import scenario_names as scenario_names
from ._drawing import ALL_DRAWING_METHODS as ALL_DRAWING_METHODS
from ._drawing import SHAPES as SHAPES
from ._drawing import build_shape as build_shape
from ._drawing import drawing_scenario_data as drawing_scenario_data
from ._drawing import scenario_runs as scenario_runs
from ._keys import SECTIONS as SECTIONS
from ._keys import Section as Section
from ._limits import LIMITS as LIMITS
from ._limits import ResourceLimit as ResourceLimit
from ._limits import check_resources as check_resources
from ._limits import check_tuning_resources as check_tuning_resources
from ._limits import parse_limits as parse_limits
from ._load import load_scenario as load_scenario
from ._load import resolve as resolve
from ._load import scenario_from_dict as scenario_from_dict
from ._overrides import apply_overrides as apply_overrides
from ._overrides import parse_override as parse_override
from ._read import is_path as is_path
from ._read import read_toml as read_toml
from ._read import scenario_path as scenario_path
from ._relocate import relocate_files as relocate_files
from ._robot_table import check_robot as check_robot
from ._scenario import KINDS as KINDS
from ._scenario import Scenario as Scenario
