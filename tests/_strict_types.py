"""The run-time type checker of ``ARMCTL_STRICT_TYPES=1`` (tests/conftest.py): beartype on
every function and class of armctl, through jaxtyping's import hook."""

from beartype import BeartypeConf, beartype
from beartype.roar import BeartypeDecorHintPep673Exception

#: an int is a float, as for mypy (PEP 484's numeric tower)
_CHECK = beartype(conf=BeartypeConf(is_pep484_tower=True))


def typechecker(obj):
    """``obj`` checked by beartype; a method returning ``Self`` unchecked (beartype checks
    ``Self`` only in a class it decorates whole, and jaxtyping decorates methods one by one)."""
    try:
        return _CHECK(obj)
    except BeartypeDecorHintPep673Exception:
        return obj
