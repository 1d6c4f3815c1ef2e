"""The parts of the scenario layer that the layers above it use (tuning, codegen, report,
bench, the command line): reading and overriding files, the records' volatile keys and the
results folder's files, the plant's perturbation, the experiment's backend, and the resource
checks.  Users start from :mod:`armctl.scenario`."""

from .._catalogue import raw_kind as raw_kind
from ._after._compare import COMPARE_FILES as COMPARE_FILES
from ._results._result import VOLATILE_KEYS as VOLATILE_KEYS
from ._run._build import scale_mass as scale_mass
from ._run._hardware import build_backend as build_backend
from ._run._run import RESULT_FILES as RESULT_FILES
from ._run._run import RUNNERS as RUNNERS
from ._spec import apply_overrides as apply_overrides
from ._spec import check_resources as check_resources
from ._spec import check_tuning_resources as check_tuning_resources
from ._spec import drawing_scenario_data as drawing_scenario_data
from ._spec import parse_limits as parse_limits
from ._spec import parse_override as parse_override
from ._spec import read_toml as read_toml
from ._spec import relocate_files as relocate_files
from ._spec import scenario_path as scenario_path
from ._spec._limits import check_limits as check_limits
from ._types import family_of as family_of
from ._types import lookup as lookup
