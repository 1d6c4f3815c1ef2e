"""The search space from a law's declaration: declared ranges, the saturation bound, matrix
diagonals, positivity, the law's own checks, undeclared gains, ``ranges`` and ``hold``; and
no gain name written anywhere in the tuner."""

import keyword
import re
from pathlib import Path
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
from jaxtyping import Array, Float

import armctl
import armctl.control as control
from armctl.control import (
    PBC,
    PDPBC,
    AbstractController,
    JointPD,
    SaturatedPBC,
    StateMeasurement,
    VariableGainPBC,
    param,
    parameters,
)
from armctl.errors import InputError
from armctl.robots import AbstractRobot, get_robot
from armctl.tuning import declared_space, parse_ranges, sample_unit
from armctl.tuning._space import law_accepts

ROBOT = get_robot("planar2")
BOUND = np.array([2.0, 0.5])


def _sat() -> SaturatedPBC:
    return SaturatedPBC(robot=ROBOT, alpha=[1.5, 0.4], beta=[2.0, 3.0], Kc=[1.0, 2.0],
                        Rc=[0.5, 0.25])  # fmt: skip


class _Bare(AbstractController):
    """A law as a user might write it: ``Kp`` undeclared, ``Kd`` with a range, ``k`` declared
    without one (held)."""

    robot: AbstractRobot
    Kp: Float[Array, " n"]
    Kd: Float[Array, " n"] = param(unit="N m s/rad", search=(0.1, 10.0))
    k: Float[Array, ""] = param(unit="1", default=1.0)
    measurement: ClassVar = StateMeasurement

    def __call__(self, t, measurement, reference, state):
        e = measurement.q - reference.q
        return -self.k * (self.Kp * e + self.Kd * measurement.qd), state


def test_saturated_pbc_space_scales_its_saturated_gain_by_the_bound():
    c = _sat()
    space = declared_space(c, bound=BOUND)
    assert space.names == ("alpha", "beta", "Kc", "Rc") and space.dim == 8
    a = space.axes[0]
    assert a.saturated and a.log and a.positive and space.saturated is a
    np.testing.assert_allclose(a.lo, 0.05 * BOUND)
    np.testing.assert_array_equal(a.hi, BOUND)
    assert space.axes[2].shape == "matrix" and space.axes[2].size == 2
    pts = space.from_unit(sample_unit("sobol", 64, space.dim, seed=3))
    alpha = np.array([g["alpha"] for g in pts])
    assert np.all(alpha <= BOUND * (1 + 1e-12)) and np.all(alpha > 0)
    for ax in space.axes:
        v = np.array([g[ax.name] for g in pts])
        assert np.all(v >= ax.lo * (1 - 1e-12)) and np.all(v <= ax.hi * (1 + 1e-12))
    # the unit-cube map inverts
    np.testing.assert_allclose(space.to_unit(pts[5]), sample_unit("sobol", 64, space.dim, 3)[5])
    with pytest.raises(InputError, match="not positive"):
        declared_space(c, bound=np.array([1.0, -0.2]))


def test_candidates_are_set_on_the_controller_its_matrix_gains_as_diagonals():
    c = _sat()
    space = declared_space(c, bound=BOUND)
    g = space.read(c)
    np.testing.assert_array_equal(g["Kc"], [1.0, 2.0])  # the diagonal
    g["Kc"] = np.array([3.0, 4.0])
    g["beta"] = np.array([5.0, 6.0])
    new = space.apply(c, g)
    assert type(new) is SaturatedPBC and eqx.tree_equal(new.robot, c.robot)
    np.testing.assert_array_equal(np.asarray(new.Kc), np.diag([3.0, 4.0]))
    np.testing.assert_array_equal(np.asarray(new.beta), [5.0, 6.0])
    np.testing.assert_array_equal(np.asarray(new.Rc), np.asarray(c.Rc))  # unchanged
    # traced values too (the refinement differentiates through this)
    out = space.apply(c, space.gains_at(jnp.full(space.dim, 0.5), jnp))
    assert np.asarray(out.Kc).shape == (2, 2)


def test_other_laws_give_their_own_spaces():
    pbc = PBC(robot=ROBOT, KI=[10.0, 10.0], Kc=[1.0, 1.0], Rc=[0.5, 0.5])
    assert declared_space(pbc).names == ("KI", "Kc", "Rc")
    pd = PDPBC(robot=ROBOT, Kp=[10.0, 10.0], Kd=[1.0, 1.0])
    assert declared_space(pd).names == ("Kp", "Kd")
    jpd = declared_space(JointPD(robot=ROBOT, Kp=[10.0, 10.0], Kd=[1.0, 1.0]))
    assert jpd.names == ("Kp", "Kd") and not jpd.axes[0].positive and jpd.axes[0].log
    assert jpd.saturated is None
    # a range through zero is searched uniformly, and only where no sign is declared
    lin = declared_space(JointPD(robot=ROBOT, Kp=[1.0, 1.0], Kd=[1.0, 1.0]),
                         ranges={"Kp": (-1.0, 1.0)})  # fmt: skip
    assert not lin.axes[0].log
    np.testing.assert_allclose(lin.from_unit(np.full((1, 4), 0.25))[0]["Kp"], [-0.5, -0.5])
    with pytest.raises(InputError, match="declared positive"):
        declared_space(pd, ranges={"Kp": (-1.0, 10.0)})
    # a law whose declarations give no range to anything
    vg = VariableGainPBC.from_table(ROBOT, {"alpha": [1.0, 1.0], "beta": [2.0, 2.0],
            "Kc": [1.0, 1.0], "Rc": [1.0, 1.0], "error_scale": 0.1, "torque_margin": 0.0,
            "smoothing": 0.05, "beta_shape": "tanh", "alpha_schedule": "fixed"})  # fmt: skip
    assert declared_space(vg).names == ("beta", "Kc", "Rc")


def test_an_undeclared_gain_needs_a_range_or_a_hold():
    law = _Bare(robot=ROBOT, Kp=jnp.ones(2), Kd=jnp.ones(2))
    with pytest.raises(InputError, match=r"no search range for Kp; give one with --range Kp="):
        declared_space(law)
    space = declared_space(law, ranges={"Kp": (1.0, 100.0)})
    assert space.names == ("Kp", "Kd")  # k is declared without a range: held
    assert declared_space(law, hold=("Kp",)).names == ("Kd",)
    assert declared_space(law, ranges={"Kp": (1.0, 10.0), "k": (0.5, 2.0)}).names == (
        "Kp", "Kd", "k")  # fmt: skip
    with pytest.raises(InputError, match="no tunable parameter 'Kq'; choose from Kp, Kd, k"):
        declared_space(law, ranges={"Kq": (1.0, 2.0)})
    with pytest.raises(InputError, match="LO < HI"):
        declared_space(law, ranges={"Kp": (2.0, 1.0)})
    with pytest.raises(InputError, match="fraction of the saturation bound"):
        declared_space(_sat(), bound=BOUND, ranges={"alpha": (0.5, 2.0)})


def test_the_laws_own_checks_refuse_a_candidate():
    c = _sat()
    space = declared_space(c, bound=BOUND)
    g = space.read(c)
    assert law_accepts(space.apply(c, g))
    assert not law_accepts(space.apply(c, {**g, "Kc": np.array([1.0, -1.0])}))  # not SPD
    vg = VariableGainPBC.from_table(ROBOT, {"alpha": [1.0, 1.0], "beta": [2.0, 2.0],
            "beta_min": [1.5, 1.5], "Kc": [1.0, 1.0], "Rc": [1.0, 1.0], "error_scale": 0.1,
            "torque_margin": 0.0, "smoothing": 0.05, "beta_shape": "tanh",
            "alpha_schedule": "fixed"})  # fmt: skip
    vs = declared_space(vg)
    assert not law_accepts(vs.apply(vg, {**vs.read(vg), "beta": np.array([1.0, 1.0])}))


def test_range_arguments():
    assert parse_ranges(["Kp=1:1e3", " beta = 0.5:2"]) == {"Kp": (1.0, 1e3), "beta": (0.5, 2.0)}
    for bad in ("Kp", "Kp=1", "=1:2", "Kp=a:b"):
        with pytest.raises(InputError, match="expected NAME=LO:HI"):
            parse_ranges([bad])


def _shipped_gain_names() -> set[str]:
    names = set()
    for obj in vars(control).values():
        if isinstance(obj, type) and issubclass(obj, AbstractController):
            names |= {k for k, p in parameters(obj).items() if p.is_gain}
    return names - set(keyword.kwlist)  # "lambda" is a gain's key, and Python's keyword


def test_no_gain_name_is_written_in_the_tuner():
    """The tuner reads gains from the declarations only: none of the shipped laws' gain
    names appears in its modules or in ``armctl tune`` (the Appendix D script, a
    reproduction of the thesis's own loop over the saturated PBC's gains, aside)."""
    names = _shipped_gain_names()
    assert {"alpha", "beta", "Kc", "Rc", "KI", "Kp", "Kd", "kg"} <= names  # not vacuous
    src = Path(armctl.__file__).parent
    files = [p for p in (src / "tuning").glob("*.py") if p.name != "_appendix_d.py"]
    files.append(src / "cli" / "tune.py")
    pattern = re.compile(r"\b(" + "|".join(sorted(names)) + r")\b")
    found = {
        f"{p.name}:{i + 1}: {m.group(0)}"
        for p in files
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines())
        for m in pattern.finditer(line)
    }
    assert not found, sorted(found)
