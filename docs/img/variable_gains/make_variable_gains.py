"""Fixed gains (5.9) against variable gains on the PERA-3 circle (docs/variable_gains.md).

Runs pera3-circle-sim (Theorem 4.3, gains (5.9)), pera3-circle-variable-gains, and the two
schedules one at a time, 20 s each, and writes ``comparison.json`` and ``comparison.png``
next to this file::

    .venv/bin/python docs/img/variable_gains/make_variable_gains.py
"""

import json
from pathlib import Path

import jax
import jax.numpy as jnp
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armctl.analysis import overshoot, settle_time  # noqa: E402
from armctl.scenario import build, load_scenario  # noqa: E402
from armctl.sim import simulate  # noqa: E402

HERE = Path(__file__).parent
#: The window of the tracking metrics: after start-up, as `armctl tune --window` (1 s).
WINDOW = 1.0

VARIANTS = {
    "fixed (5.9)": ("pera3-circle-sim", []),
    "beta(z) only": (
        "pera3-circle-variable-gains",
        ['controller.alpha_schedule="fixed"', "controller.alpha=[11.0, 1.7, 6.0]"],
    ),
    "alpha(t) only": (
        "pera3-circle-variable-gains",
        ["controller.beta=[40, 30, 30]", "controller.beta_min=[40, 30, 30]"],
    ),
    "beta(z) + alpha(t)": ("pera3-circle-variable-gains", []),
}


def metrics(tr, limits) -> dict:
    t, e, u = np.asarray(tr.t), np.asarray(tr.error), np.asarray(tr.u)
    V = np.asarray(tr.lyapunov)
    w = t >= WINDOW
    du = np.diff(u, axis=0) / np.diff(t)[:, None]
    return {
        "max_error_rad": np.abs(e[w]).max(axis=0).tolist(),
        "max_error_all_rad": float(np.abs(e[w]).max()),
        "max_error_after_5s_rad": np.abs(e[t >= 5.0]).max(axis=0).tolist(),
        "rms_error_rad": float(np.sqrt(np.mean(e[w] ** 2))),
        "transient_max_error_rad": np.abs(e[~w]).max(axis=0).tolist(),
        "transient_rms_error_rad": float(np.sqrt(np.mean(e[~w] ** 2))),
        "settle_time_s": float(settle_time(tr)),
        "overshoot_rad": np.asarray(overshoot(tr)).tolist(),
        "max_torque_Nm": np.abs(u).max(axis=0).tolist(),
        "max_torque_over_limit": (np.abs(u).max(axis=0) / limits).tolist(),
        "max_du_Nm_per_s": np.abs(du).max(axis=0).tolist(),
        "max_du_after_window_Nm_per_s": np.abs(du[w[1:]]).max(axis=0).tolist(),
        "total_variation_u_Nm": np.abs(np.diff(u, axis=0)).sum(axis=0).tolist(),
        "lyapunov_max_increase": float(np.max(np.diff(V))),
        "lyapunov_final_over_initial": float(V[-1] / V[0]),
    }


def main() -> None:
    runs, out = {}, {"window_s": WINDOW}
    for name, (scenario, overrides) in VARIANTS.items():
        setup = build(load_scenario(scenario, overrides))
        tr = simulate(setup.plant, setup.controller, setup.reference, setup.q0, **setup.sim)
        limits = np.asarray(setup.plant.robot.torque_limits)
        runs[name] = (setup, tr)
        out[name] = metrics(tr, limits)
        print(name, json.dumps({k: out[name][k] for k in ("max_error_all_rad", "rms_error_rad")}))
    (HERE / "comparison.json").write_text(json.dumps(out, indent=1) + "\n")

    fig, ax = plt.subplots(2, 3, figsize=(13, 6.5), sharex="col")
    colours = {"fixed (5.9)": "k", "beta(z) + alpha(t)": "tab:red"}
    for name in colours:
        setup, tr = runs[name]
        t = np.asarray(tr.t)
        k = t <= 2.0
        for j in range(3):
            ax[0, j].plot(t[k], np.asarray(tr.error)[k, j], colours[name], label=name)
            ax[1, j].plot(t[k], np.asarray(tr.u)[k, j], colours[name], label=name)
            lim = float(setup.plant.robot.torque_limits[j])
            ax[1, j].axhline(lim, color="grey", ls=":")
            ax[1, j].axhline(-lim, color="grey", ls=":")
    setup = runs["beta(z) + alpha(t)"][0]
    law = setup.controller
    ts = jnp.linspace(0.0, 15.0, 301)
    alpha = np.asarray(jax.vmap(lambda s: law.alpha_at(setup.reference.sample(s)))(ts))
    for j in range(3):
        ax[0, j].set_title(f"joint {j + 1}")
        ax[0, j].set_ylabel("q - q_d (rad)")
        ax[1, j].set_ylabel("u (N m)")
        ax[1, j].set_xlabel("t (s)")
        ax[0, j].grid(alpha=0.3)
        ax[1, j].grid(alpha=0.3)
        inset = ax[0, j].inset_axes([0.55, 0.55, 0.42, 0.4])
        zs = np.linspace(-0.5, 0.5, 401)
        be = np.asarray(jax.vmap(law.effective_beta)(jnp.tile(zs[:, None], (1, 3))))
        inset.plot(zs, be[:, j], "tab:red")
        inset.set_title("beta(z)", fontsize=7)
        inset.tick_params(labelsize=6)
        ax[1, j].text(
            0.98,
            0.04,
            f"alpha(t) in [{alpha[:, j].min():.3f}, {alpha[:, j].max():.3f}]",
            transform=ax[1, j].transAxes,
            ha="right",
            fontsize=7,
        )
    ax[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle("PERA-3 circle, first 2 s: fixed gains (5.9) and variable gains")
    fig.tight_layout()
    fig.savefig(HERE / "comparison.png", dpi=110)


if __name__ == "__main__":
    main()
