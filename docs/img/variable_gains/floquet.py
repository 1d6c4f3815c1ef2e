"""Floquet multipliers of the closed loop linearised along the PERA-3 circle (docs/variable_gains.md).

The reference (q_d, p_d = M(q_d) qd_d, x_c = 0) is an exact periodic solution of both
closed loops (z = 0 there, so u is the inverse dynamics).  The linearisation about it is a
T-periodic linear system y' = A(t) y; its monodromy matrix Phi(T) (RK4, 1 ms steps, the
Jacobians by autodiff) has eigenvalues (the Floquet multipliers) inside the unit circle iff
the periodic solution is locally exponentially stable.  Writes ``floquet.json``::

    .venv/bin/python docs/img/variable_gains/floquet.py
"""

import json
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from armctl.analysis._linearize import closed_loop_rhs
from armctl.scenario import build, load_scenario

HERE = Path(__file__).parent
STEP = 1e-3  # s; R_c alpha beta reaches 540 1/s, RK4 needs h |lambda| < 2.78


@eqx.filter_jit
def monodromy(plant, controller, reference, period, steps: int):
    f = closed_loop_rhs(plant, controller, reference)
    n = plant.n
    h = period / steps

    def y_ref(t):
        r = reference.sample(t)
        return jnp.concatenate([r.q, plant.robot.mass_matrix(r.q) @ r.qd, jnp.zeros(n)])

    def A(t):
        return jax.jacfwd(f, argnums=1)(t, y_ref(t))

    def step(Phi, k):
        t = k * h
        A0, Am, A1 = A(t), A(t + h / 2), A(t + h)
        k1 = A0 @ Phi
        k2 = Am @ (Phi + h / 2 * k1)
        k3 = Am @ (Phi + h / 2 * k2)
        k4 = A1 @ (Phi + h * k3)
        return Phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), None

    Phi, _ = jax.lax.scan(step, jnp.eye(3 * n), jnp.arange(steps, dtype=float))
    return Phi


def main() -> None:
    out = {"step_s": STEP}
    for name in ("pera3-circle-sim", "pera3-circle-variable-gains"):
        s = build(load_scenario(name))
        period = float(s.period)
        Phi = np.asarray(
            monodromy(s.plant, s.controller, s.reference, period, round(period / STEP))
        )
        mu = np.linalg.eigvals(Phi)
        out[name] = {
            "period_s": period,
            "max_abs_multiplier": float(np.max(np.abs(mu))),
            "multipliers_abs_sorted": sorted(np.abs(mu).tolist(), reverse=True),
            "slowest_rate_per_s": float(np.log(np.max(np.abs(mu))) / period),
        }
        print(name, out[name]["max_abs_multiplier"], out[name]["slowest_rate_per_s"])
    (HERE / "floquet.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
