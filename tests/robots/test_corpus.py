"""Every arm of the example-robot-data wheel imports as written and agrees with Pinocchio.

M, g, C qd, the tip Jacobian and the tip pose at 100 random states each, to
:data:`CORPUS_RTOL` relative (see :func:`_corpus.compare`); branched trees with a chosen tip,
their other joints locked at 0 by both.
"""

import pytest
from _corpus import CORPUS, compare, package_root

#: relative agreement with Pinocchio required of every quantity of every corpus arm
CORPUS_RTOL = 1e-10
N_STATES = 100


# an arm listed without a tip ends where every moving joint reaches, as the loader warns
@pytest.mark.filterwarnings("ignore:.*no tip given:armctl.errors.DescriptionWarning")
@pytest.mark.parametrize(("file", "tip", "what"), CORPUS, ids=[c[0].split("/")[-1] for c in CORPUS])
def test_corpus_arm_matches_pinocchio(file, tip, what):
    pin = pytest.importorskip("pinocchio")
    root = package_root()
    if root is None:
        pytest.skip("example-robot-data is not installed (pip install -e '.[dev]')")
    robot, worst = compare(pin, root / file, tip, n=N_STATES)
    assert robot.n >= 2
    bad = {k: v for k, v in worst.items() if not v < CORPUS_RTOL}
    assert not bad, f"{what}: {bad}"


#: storage-function increase allowed between samples of an RK4 run at 5 ms, J
TOL_STORAGE_INCREASE = 1e-9
PBC_ARMS = [
    ("panda_description/urdf/panda.urdf", "panda_hand"),
    ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    ("baxter_description/urdf/baxter.urdf", "left_gripper"),
]


@pytest.mark.long
@pytest.mark.parametrize(("file", "tip"), PBC_ARMS, ids=["panda", "ur5", "baxter"])
def test_corpus_arm_runs_saturated_pbc(file, tip):
    """Saturated PBC for 2 s to a set point 0.2 rad (m) from mid-range: the storage decreases."""
    import jax.numpy as jnp
    import numpy as np

    from armctl.control import SaturatedPBC
    from armctl.references import SetPoint
    from armctl.robots import joint_friction, load_urdf
    from armctl.sim import Plant, simulate

    root = package_root()
    if root is None:
        pytest.skip("example-robot-data is not installed")
    robot = load_urdf(root / file, tip=tip, check=False)
    lo, hi = np.asarray(robot.joint_limits).T
    q0 = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
    # the file's damping; its Coulomb friction, smoothed over 1e-3 rad/s by the plant, is too
    # stiff for RK4 at 5 ms on light wrist links, as are these gains on TIAGo's 4e-6 kg m^2
    # wrist (sqrt(alpha beta / M_ii) = 3000 rad/s): such arms need an adaptive solver
    viscous, _ = joint_friction(robot)
    plant = Plant(robot, viscous=viscous, saturate=True)
    n = robot.n
    ctrl = SaturatedPBC(
        robot=robot, alpha=np.full(n, 2.0), beta=np.full(n, 20.0), Kc=np.eye(n), Rc=0.5 * np.eye(n)
    )
    ref = SetPoint(jnp.asarray(q0 + np.minimum(0.2, 0.25 * (hi - lo))))
    run = simulate(plant, ctrl, ref, jnp.asarray(q0), t1=2.0, dt=0.005, solver="rk4")
    L = np.asarray(run.lyapunov)
    assert np.isnan(float(run.diverged_at))
    assert np.max(np.diff(L)) <= TOL_STORAGE_INCREASE and L[-1] < L[0]
