"""Property-based fuzzing of the URDF and robot-TOML loaders: one ArmctlError or a robot, fast.

Each example takes a valid file and replaces attribute values (URDF) or key values (TOML) by
drawn text or numbers: the loader must return a robot or raise :class:`ArmctlError`, never
another exception, within :data:`FAST` seconds.  Budget: :data:`EXAMPLES` examples per loader,
derandomised; set ``ARMCTL_FUZZ_EXAMPLES`` for a longer run.
"""

import os
import re
import time

import hypothesis.strategies as st
import pytest
from hypothesis import HealthCheck, given, settings
from test_urdf_chain import PRISMATIC_URDF

from armctl.errors import ArmctlError
from armctl.robots import robot_from_dict, robot_from_urdf

EXAMPLES = int(os.environ.get("ARMCTL_FUZZ_EXAMPLES", "150"))
FAST = 5.0  # s per example
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)

ATTRIBUTES = list(re.finditer(r'="([^"]*)"', PRISMATIC_URDF))
VALUES = st.one_of(
    st.sampled_from(["", "nan", "inf", "-inf", "1e309", "0", "-1", "0 0 0", "1 0", "x", "&amp;"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=4).map(lambda v: " ".join(map(repr, v))),
    st.text(alphabet="abc_ 0.1-e", max_size=8),
)


@SETTINGS
@given(st.lists(st.tuples(st.integers(0, len(ATTRIBUTES) - 1), VALUES), min_size=1, max_size=4))
# a fuzzed file may be odd without being wrong: its warnings are not what is tested
@pytest.mark.filterwarnings("ignore::armctl.errors.DescriptionWarning")
def test_urdf_loader_fuzz(changes):
    text = PRISMATIC_URDF
    for index, value in sorted(changes, reverse=True):
        m = ATTRIBUTES[index]
        if m.end() <= len(text):
            text = text[: m.start(1)] + value.replace('"', "") + text[m.end(1) :]
    start = time.perf_counter()
    try:
        robot_from_urdf(text, "fuzz.urdf", check=False)
    except ArmctlError as err:
        assert "\n" not in str(err)
    assert time.perf_counter() - start < FAST


GOOD = {
    "name": "fuzz",
    "joint": [
        {"dh": [0, 0, 0, 0], "mass": 1.0, "cuboid": [0.1, 0.1, 0.1]},
        {
            "dh": [0, 0.3, 0, 0],
            "mass": 0.5,
            "com": [0.1, 0, 0],
            "inertia": [0.01, 0.01, 0.01, 0, 0, 0],
        },
    ],
}
KEYS = [
    "dh",
    "mass",
    "com",
    "inertia",
    "cuboid",
    "limits",
    "torque_limit",
    "gear_ratio",
    "rotor_inertia",
    "viscous",
]
TOML_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.text(max_size=6),
    st.lists(st.floats(allow_nan=True), max_size=7),
    st.lists(st.text(max_size=3), max_size=4),
    st.none(),
)


@SETTINGS
@given(
    st.lists(
        st.tuples(st.integers(0, 1), st.sampled_from(KEYS), TOML_VALUES), min_size=1, max_size=3
    )
)
def test_robot_toml_loader_fuzz(changes):
    data = {"name": "fuzz", "joint": [dict(j) for j in GOOD["joint"]]}
    for joint, key, value in changes:
        if value is None:
            data["joint"][joint].pop(key, None)
        else:
            data["joint"][joint][key] = value
    start = time.perf_counter()
    try:
        robot_from_dict(data)
    except ArmctlError as err:
        assert "\n" not in str(err)
    assert time.perf_counter() - start < FAST
