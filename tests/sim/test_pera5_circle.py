"""000 section 5.3.8, 'Simulations (5 DoF)': Figures 5.34-5.36 with gains (5.44)/(5.45).

The thesis: "the simulations smoothly converge to the desired trajectory. Considerable
overshoots, like that of the elbow pitch joint (q3), are especially undesirable" and
(Figure 5.36) "after the first second, the system indeed converges".  This is the derived
``pera5`` model (the thesis's own 5-DoF model, ``pera5-thesis``, double-counts the hand mass
in M; docs/models.md section 6), so the figures are pinned as armctl measures them; the
thesis's run on its printed model is tests/scenario/test_pera5_thesis_circle.py.
"""

import jax.numpy as jnp
import numpy as np

from armctl.analysis import max_abs_error, overshoot, settle_time
from armctl.control import SaturatedPBC
from armctl.references import CircleReference
from armctl.robots import get_robot
from armctl.sim import Plant, simulate

#: gains (5.44) and (5.45); (5.45) prints six betas for five joints, the first five are used.
GAINS = dict(
    alpha=[11.0, 2.0, 6.0, 0.85, 0.85],
    beta=[40.0, 40.0, 30.0, 30.0, 30.0],
    Kc=[30.0, 10.0, 5.3, 1.8, 1.8],
    Rc=[0.2, 0.23, 1.22, 1.5, 1.5],
)
#: tolerance on pinned measured values (rad, s): integration is deterministic to ~1e-10.
TOL_PIN = 2e-3


def test_pera5_circle_converges_within_a_second_with_an_elbow_overshoot():
    robot = get_robot("pera5")
    ref = CircleReference(radius=0.14, length=0.28, n=5, wrist=True)
    run = simulate(Plant(robot), SaturatedPBC(robot=robot, **GAINS), ref, jnp.zeros(5), t1=4.0)
    ts = settle_time(run)
    assert ts < 1.0  # "after the first second, the system indeed converges": holds
    assert abs(ts - 0.54) < 0.03
    over = overshoot(run)
    assert abs(over[2] - 0.116) < 0.01  # the elbow pitch overshoot the thesis describes
    assert over[3] > 0.9  # and a larger one on the wrist pitch (~1.05 rad)
    late = max_abs_error(run, 1.0)
    assert np.all(late < 1e-3), late
    L = np.asarray(run.lyapunov)
    assert np.max(np.diff(L)) <= 1e-8
