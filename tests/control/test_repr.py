"""Reprs of controllers and references show their parameters: the robot by name and joint
count, small gains by value, diagonal gains as diag([...]); big or traced arrays by shape."""

import jax
import jax.numpy as jnp
import numpy as np

from armctl.control import PBC, SaturatedPBC
from armctl.references import CircleReference, PhasedReference, SetPoint, Sinusoid
from armctl.robots import get_robot


def _pbc():
    robot = get_robot("pera3-thesis")
    return SaturatedPBC(
        robot=robot, alpha=[11, 1.7, 6], beta=[40, 30, 30], Kc=[1, 2, 0.1], Rc=[0.4, 0.11, 0.5]
    )


def test_a_controller_shows_its_robot_and_gains():
    assert repr(_pbc()) == (
        "SaturatedPBC(robot=PrintedPera3('pera3-thesis', n=3), alpha=[11, 1.7, 6], "
        "beta=[40, 30, 30], Kc=diag([1, 2, 0.1]), Rc=diag([0.4, 0.11, 0.5]))"
    )
    assert str(_pbc()) == repr(_pbc())


def test_a_full_matrix_gain_is_shown_by_rows():
    robot = get_robot("pera3")
    K = np.array([[2.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 1.0]])
    text = repr(PBC(robot=robot, KI=K, Kc=K, Rc=np.eye(3)))
    assert text.startswith(
        "PBC(robot=DHRobot('pera3', n=3), KI=[[2, 0.5, 0], [0.5, 2, 0], [0, 0, 1]]"
    )
    assert "Rc=diag([1, 1, 1])" in text


def test_references_show_their_parameters():
    assert repr(SetPoint(q=jnp.array([0.5, -0.8]))) == "SetPoint(q=[0.5, -0.8])"
    assert repr(CircleReference()).startswith("CircleReference(radius=0.2, period=15, length=0.48")
    phased = PhasedReference(
        phases=(Sinusoid(amplitude=[0, 0, 1.14], omega=[0.31] * 3), CircleReference()),
        starts=(0.0, 5.0),
    )
    text = repr(phased)
    assert "Sinusoid(amplitude=[0, 0, 1.14], omega=[0.31, 0.31, 0.31]" in text
    assert "CircleReference(radius=0.2" in text and "starts=(0.0, 5.0)" in text


def test_large_and_traced_arrays_show_their_shape():
    assert "q=f64[20]" in repr(SetPoint(q=jnp.zeros(20)))
    seen = []

    @jax.jit
    def f(ctrl):
        seen.append(repr(ctrl))
        return ctrl.beta

    np.testing.assert_array_equal(f(_pbc()), [40, 30, 30])
    assert "alpha=f64[3]" in seen[0] and "Kc=f64[3,3]" in seen[0]
