"""The saturation warning (000 eq 5.7) prints alpha and its bound with enough digits to
tell them apart."""

import re
import warnings

import numpy as np

from armctl.control._gains import warn_saturation


def _message(alpha, bound) -> str:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert warn_saturation("saturated_pbc", np.array(alpha), np.array(bound))
    return str(caught[0].message)


def test_an_alpha_just_over_its_bound_reads_as_over():
    msg = _message([6.1485 + 1e-6, 1.0], [6.1485, 2.0])
    a, b = (float(x) for x in re.search(r"alpha_1 = (\S+) > (\S+):", msg).groups())
    assert a > b  # the printed numbers themselves say "over"
    assert "alpha_2" not in msg


def test_a_clear_excess_keeps_four_digits():
    assert "alpha_2 = 2 > 1.718:" in _message([1.0, 2.0], [11.03, 1.71809])
