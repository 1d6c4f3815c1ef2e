"""``pera5-thesis``, the printed 5-DoF model of thesis 000 Appendix G, against the thesis's
symbolic M(q) and v1 ... v5 (transcribed in tests/_appendix_g.py) and the derived ``pera5``.

* M(q) is Appendix G's, symmetric and positive definite on random states;
* its V's gradient is Appendix G's v1 ... v5, and equals ``pera5``'s gravity (both put the
  CoMs at a third of each link, (2.33)): there the two models must agree;
* its M is the frame-origin recipe (the hand counted twice), not ``pera5``'s M;
* the parameters are forced by Appendix G's substituted constants (I4 = I5);
* J(q, p) != 0, as 000 section 5.3.8 says of the five-DoF model.
"""

import math
import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from jaxtyping import TypeCheckError

from _appendix_g import (
    I1,
    I2,
    I3,
    I4,
    I5,
    L3,
    M1,
    M2,
    M3,
    appendix_g_gravity,
    appendix_g_mass_matrix,
    frame_origin_recipe,
)
from _dynamics_helpers import fast_jit, max_abs
from armctl import hamiltonian as ham
from armctl.errors import DescriptionError
from armctl.robots import PrintedPera5, get_robot, gravity_torque, robot_names
from armctl.robots._printed5 import (
    APPENDIX_G_SUBSTITUTED,
    LENGTHS,
    MASSES,
    printed_pera5,
    substituted_constants,
)
from helpers import ALGEBRAIC, ROUNDOFF

#: the library's factored M against the term-by-term transcription: round-off only
TOL_TRANSCRIPTION = 1e-15
#: gravity of the two models and Appendix G's v (N m): round-off of a few terms
TOL_GRAVITY = 1e-13


@pytest.fixture(scope="module")
def printed():
    return get_robot("pera5-thesis")


@pytest.fixture(scope="module")
def states(printed):
    lo, hi = np.asarray(printed.joint_limits).T
    rng = np.random.default_rng(50)
    inside = rng.uniform(lo, hi, size=(500, 5))
    anywhere = rng.uniform(-math.pi, math.pi, size=(500, 5))
    return jnp.asarray(np.concatenate([np.zeros((1, 5)), inside, anywhere]))


def test_pera5_thesis_is_built_in(printed):
    assert "pera5-thesis" in robot_names()
    assert isinstance(printed, PrintedPera5) and printed.n == 5
    assert printed.joint_names == get_robot("pera5").joint_names
    np.testing.assert_array_equal(printed.torque_limits, get_robot("pera5").torque_limits)


def test_mass_matrix_is_appendix_g_symmetric_positive_definite(printed, states):
    M = np.asarray(fast_jit(jax.vmap(printed.mass_matrix))(states))
    MG = np.asarray(jax.vmap(appendix_g_mass_matrix)(states))
    assert max_abs(M - MG) < TOL_TRANSCRIPTION
    assert np.all(M == np.swapaxes(M, 1, 2))
    eig = np.linalg.eigvalsh(M)
    # positive definite everywhere, and least at q = 0 to 1e-9 relative: the construction
    # check at q = 0 stands for all states
    assert eig[:, 0].min() > 0.99 * eig[0, 0] > 7e-4
    # the printed zeros m34 = m35 = 0 and the wrist block [[m44, I5], [I5, I5]]
    assert np.all(M[:, 2, 3:] == 0)
    np.testing.assert_allclose(M[:, 4, 4], I5, rtol=ROUNDOFF, atol=0)


def test_gravity_is_appendix_g_and_the_derived_pera5s(printed, states):
    N = np.asarray(fast_jit(jax.vmap(lambda q: gravity_torque(printed, q)))(states))
    want = np.array([appendix_g_gravity(np.asarray(q)) for q in states])
    assert max_abs(N - want) < TOL_GRAVITY
    derived = get_robot("pera5")
    Nd = np.asarray(fast_jit(jax.vmap(lambda q: gravity_torque(derived, q)))(states))
    assert max_abs(N - Nd) < TOL_GRAVITY
    # V itself: the same up to its zero (both are 0 where the CoMs are at the shoulder's height)
    V = np.asarray(jax.vmap(printed.potential_energy)(states))
    Vd = np.asarray(jax.vmap(derived.potential_energy)(states))
    assert np.ptp(V - Vd) < TOL_GRAVITY


def test_mass_matrix_is_the_frame_origin_recipe_not_pera5s(printed):
    derived = get_robot("pera5")
    moments = [I1, I2, I3, I4, I5]
    for q in np.random.default_rng(51).uniform(-math.pi, math.pi, size=(4, 5)):
        q = jnp.asarray(q)
        M = np.asarray(printed.mass_matrix(q))
        twice = np.asarray(frame_origin_recipe(derived, q, [0, M1, M2, M3, M3], moments))
        np.testing.assert_allclose(M, twice, rtol=0, atol=ROUNDOFF)
        # where they differ: pera5's hand turns about the wrist with its CoM L3/3 off the axis
        Md = np.asarray(derived.mass_matrix(q))
        assert Md[4, 4] == pytest.approx(I5 + M3 * (L3 / 3) ** 2, rel=ALGEBRAIC)
        assert abs(Md[4, 4] - M[4, 4]) > 8e-4


def test_substituted_constants_force_the_parameters():
    got = substituted_constants(MASSES, LENGTHS, (I1, I2, I3, I4, I5))
    for key, (printed, digits) in APPENDIX_G_SUBSTITUTED.items():
        assert round(got[key], digits) == printed, key
    # m44 = 0.033 needs the hand's moment on frame 4 too: with I4 = 0 it would print 0.032
    no_i4 = substituted_constants(MASSES, LENGTHS, (I1, I2, I3, 0.0, I5))
    assert round(no_i4["m44: 2 m3 L2^2 + I4 + I5"], 3) == 0.032


def test_construction_refuses_other_lengths(printed):
    kin = get_robot("pera5")
    longer = kin.replace(tool=kin.tool.at[0, 3].set(0.25))  # a 0.25 m hand
    with pytest.raises(DescriptionError, match="Table 5.2"):
        printed_pera5(longer)
    fields = {k: getattr(printed, k) for k in ("joint_limits", "torque_limits", "mass", "g")}
    refused = pytest.raises(DescriptionError, match="'moment' has shape")
    if os.environ.get("ARMCTL_STRICT_TYPES") == "1":  # the annotation's check refuses it first
        refused = pytest.raises(TypeCheckError, match="moment")
    with refused:
        PrintedPera5(
            name="x", kinematics=kin, length=jnp.asarray(LENGTHS), moment=jnp.ones(4), **fields
        )


def test_gyroscopic_matrix_is_nonzero(printed):
    # 5.3.8: "the gyroscopic forces matrix for the five DoF model, which is non-zero"
    q = jnp.array([0.1, 0.4, 1.3, 0.3, -0.2])
    p = printed.mass_matrix(q) @ jnp.array([0.3, -0.5, 0.4, 0.2, 0.1])
    J = np.asarray(ham.gyroscopic_matrix(printed, q, p))
    assert max_abs(J + J.T) < 1e-12 * max_abs(J)
    assert max_abs(J) > 0.1 * max_abs(np.asarray(p))
