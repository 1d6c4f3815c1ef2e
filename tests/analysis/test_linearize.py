"""Linearisation by autodiff and Lyapunov's first method."""

import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.analysis import (
    INCONCLUSIVE,
    STABLE,
    UNSTABLE,
    damping_ratios,
    linearize,
    stability_verdict,
)
from armctl.control import PDPBC, SaturatedPBC
from armctl.references import CircleReference, SetPoint
from armctl.robots import get_robot
from armctl.sim import Plant
from armctl.tuning import appendix_d as ad

#: Two exact Jacobians (autodiff, closed form) differ by eigen-solver round-off only.
EIG_RTOL = 1e-8


def sorted_eigs(lam):
    lam = np.asarray(lam)
    return lam[np.lexsort((np.round(lam.imag, 9), np.round(lam.real, 9)))]


def test_full_closed_loop_at_rest_matches_appendix_d():
    """The whole loop (printed PERA-3 plant, saturated PBC with gravity compensation and
    feed-forward) about q_d = 0 has the eigenvalues of the script's error system: the
    change (q, p) -> (q~, P~) is a similarity at p = 0."""
    robot = get_robot("pera3-thesis")
    g = ad.TRIAL_GAINS
    ctrl = SaturatedPBC(robot=robot, alpha=g["alpha"], beta=g["beta"], Kc=g["Kc"], Rc=g["Rc"])
    lin = linearize(Plant(robot=robot), ctrl, SetPoint(q=jnp.zeros(3)), t=0.0)
    assert lin.A.shape == (9, 9)
    assert lin.equilibrium
    assert lin.verdict == STABLE
    np.testing.assert_allclose(
        sorted_eigs(lin.eigenvalues), sorted_eigs(ad.eigenvalues(**g)), rtol=EIG_RTOL
    )


def test_pd_pbc_matches_the_hand_built_linear_system():
    """PD-PBC at a set point: q' = M^-1 p, p' = -Kp q~ - Kd M^-1 p (gravity cancels)."""
    robot = get_robot("pera3-thesis")
    qd = jnp.array([0.4, -0.7, 1.2])
    Kp, Kd = np.diag([20.0, 5.0, 8.0]), np.diag([3.0, 0.5, 1.0])
    ctrl = PDPBC(robot=robot, Kp=Kp, Kd=Kd)
    lin = linearize(Plant(robot=robot), ctrl, SetPoint(q=qd))
    Minv = np.linalg.inv(np.asarray(robot.mass_matrix(qd)))
    Z = np.zeros((3, 3))
    A = np.block([[Z, Minv], [-Kp, -Kd @ Minv]])
    np.testing.assert_allclose(lin.A, A, rtol=1e-10, atol=1e-10)
    assert lin.verdict == STABLE and lin.equilibrium
    np.testing.assert_allclose(
        sorted_eigs(lin.eigenvalues), sorted_eigs(np.linalg.eigvals(A)), rtol=EIG_RTOL
    )


def test_heavier_plant_is_not_an_equilibrium_of_the_reference():
    """Gravity compensated with a lighter model leaves a residual torque at q_d."""
    from armctl.scenario._run._build import scale_mass

    robot = get_robot("pera3-thesis")
    g = ad.TRIAL_GAINS
    ctrl = SaturatedPBC(robot=robot, alpha=g["alpha"], beta=g["beta"], Kc=g["Kc"], Rc=g["Rc"])
    qd = jnp.array([0.5, 0.3, 1.0])
    lin = linearize(Plant(robot=scale_mass(robot, 1.2)), ctrl, SetPoint(q=qd))
    assert not lin.equilibrium
    assert np.linalg.norm(lin.residual) > 0.1


def test_moving_reference_is_frozen_time_not_equilibrium():
    robot = get_robot("pera3-thesis")
    ctrl = SaturatedPBC(
        robot=robot, alpha=[11, 1.7, 6], beta=[40, 30, 30], Kc=[1, 2, 0.1], Rc=[0.4, 0.11, 0.5]
    )
    ref = CircleReference(radius=0.2, period=15.0, length=0.48)
    lin = linearize(Plant(robot=robot), ctrl, ref, t=2.0)
    assert not lin.equilibrium
    # the reference is a solution of the loop (exact model and feed-forward)
    np.testing.assert_allclose(lin.residual, 0.0, atol=1e-9)
    assert lin.eigenvalues.shape == (9,)


def test_verdicts_and_damping():
    assert stability_verdict([-1 + 2j, -1 - 2j, -0.1]) == STABLE
    assert stability_verdict([-1, 1e-3]) == UNSTABLE
    assert stability_verdict([-1, 2j, -2j]) == INCONCLUSIVE
    # m x'' + c x' + k x: zeta = c / (2 sqrt(k m)), omega_n = sqrt(k/m)
    m, c, k = 2.0, 1.2, 8.0
    lam = np.linalg.eigvals(np.array([[0, 1], [-k / m, -c / m]]))
    zeta, w = damping_ratios(lam)
    np.testing.assert_allclose(zeta, c / (2 * np.sqrt(k * m)), rtol=1e-12)
    np.testing.assert_allclose(w, np.sqrt(k / m), rtol=1e-12)


def test_bad_point_is_a_one_line_error():
    from armctl.errors import InputError

    robot = get_robot("planar2")
    ctrl = PDPBC(robot=robot, Kp=np.eye(2), Kd=np.eye(2))
    with pytest.raises(InputError, match="q must have 2"):
        linearize(Plant(robot=robot), ctrl, SetPoint(q=jnp.zeros(2)), q=[0.0, 0.0, 0.0])


def test_cli_linearize_json_and_errors(capsys):
    import json

    from armctl.cli.main import main

    assert main(["linearize", "pera3-circle-sim", "--at", "2", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["verdict"] == STABLE and rec["equilibrium"] is False
    assert len(rec["eigenvalues_real"]) == 9 and max(rec["eigenvalues_real"]) < 0
    assert main(["linearize", "pera3-gravity-comp"]) != 0
    err = capsys.readouterr().err
    assert err.startswith("armctl: error:") and err.count("\n") == 1
    assert main(["linearize", "pera3-circle-sim", "--at", "nan"]) != 0
    assert "--at" in capsys.readouterr().err
    assert main(["linearize", "pera3-circle-sim", "--q", "0.1,0.2"]) != 0
    assert "expected 3 values" in capsys.readouterr().err
