"""The types a scenario names: the one registry of controllers and references (built-in and
a user's own, :mod:`._registry`), the entries made from their classes (:mod:`._entry`), the
one place that imports user code (:mod:`._plugins`), and the task-space laws' metric and
figure families (:mod:`._task_space`)."""

from ._entry import TypeEntry as TypeEntry
from ._entry import controller_type as controller_type
from ._entry import reference_type as reference_type
from ._plugins import NO_CODE_ENV as NO_CODE_ENV
from ._plugins import CodePolicy as CodePolicy
from ._plugins import code_allowed as code_allowed
from ._registry import CONTROLLERS as CONTROLLERS
from ._registry import REFERENCES as REFERENCES
from ._registry import ControllerType as ControllerType
from ._registry import ReferenceType as ReferenceType
from ._registry import family_of as family_of
from ._registry import lookup as lookup
from ._registry import register_controller as register_controller
from ._registry import register_reference as register_reference
