"""A law's parameters, declared once on its fields (:mod:`armctl._params`)."""

from typing import ClassVar

import equinox as eqx
import pytest
from jaxtyping import Array, Float

from armctl.control import (
    REQUIRED,
    AbstractController,
    Param,
    SaturatedPBC,
    StateMeasurement,
    VariableGainPBC,
    param,
    parameters,
)
from armctl.robots import AbstractRobot


class _Undeclared(AbstractController):
    """A law written without any metadata: shapes from the annotations alone."""

    robot: AbstractRobot
    Kp: Float[Array, "n n"]
    Kd: Float[Array, " n"]
    k: Float[Array, ""]
    window: Float[Array, "3"]
    flag: bool = eqx.field(static=True, default=False)
    name: str = "x"
    count: int = 2
    anything: object = None
    measurement: ClassVar = StateMeasurement

    def __call__(self, t, measurement, reference, state):
        return measurement.q, state


def test_an_undeclared_field_takes_its_kind_and_shape_from_its_annotation():
    p = parameters(_Undeclared)
    assert list(p) == ["Kp", "Kd", "k", "window", "flag", "name", "count", "anything"]
    assert (p["Kp"].kind, p["Kp"].dims, p["Kp"].per_joint) == ("matrix", "n n", True)
    assert (p["Kd"].kind, p["Kd"].dims, p["Kd"].per_joint) == ("vector", "n", True)
    assert (p["k"].kind, p["k"].dims, p["k"].shape(4)) == ("number", "", ())
    assert (p["window"].kind, p["window"].per_joint, p["window"].shape(7)) == (
        "vector",
        False,
        (3,),
    )
    assert p["Kp"].shape(4) == (4, 4) and p["Kd"].shape(4) == (4,)
    assert (p["flag"].kind, p["flag"].static, p["flag"].default) == ("bool", True, False)
    assert (p["name"].kind, p["count"].kind, p["anything"].kind) == ("str", "int", "free")
    # no declaration, no search range: the tuner has to be told one
    assert all(v.search is None for v in p.values())
    assert p["Kp"].required and not p["flag"].required
    assert [k for k, v in p.items() if v.is_gain] == ["Kp", "Kd", "k", "window"]


def test_a_declared_field_keeps_its_unit_sign_and_range_and_the_robot_is_not_a_parameter():
    p = parameters(SaturatedPBC)
    assert "robot" not in p
    assert p["alpha"].unit == "N m" and p["alpha"].positive and p["alpha"].search == (0.05, 1.0)
    assert p["Kc"].kind == "matrix" and p["Kc"].positive and p["Kc"].search_hardware is not None
    assert SaturatedPBC.saturated_gain == "alpha"
    # a builder key that is not a field, declared beside the builder
    assert p["elbow_yaw_compensation"].kind == "bool"
    assert p["elbow_yaw_compensation"].default is False


def test_a_builder_key_replaces_the_field_of_the_same_name():
    p = parameters(VariableGainPBC)
    assert p["error_scale"].kind == "number_or_vector" and p["error_scale"].default == 0.1
    assert p["alpha_min"].default is None  # filled by from_table: alpha / 10
    assert p["beta_shape"].choices == ("tanh", "gaussian") and p["beta_shape"].static


def test_a_bad_declaration_is_refused_when_the_class_is_written():
    with pytest.raises(ValueError, match="search range"):
        param(search=(2.0, 1.0))
    with pytest.raises(ValueError, match="unknown parameter kind"):
        Param("tensor")
    assert repr(REQUIRED) == "REQUIRED"
