"""The result of a run: :class:`Trajectory`.  Analysis and plots read it; it knows nothing of them."""

import equinox as eqx
import numpy as np
from jaxtyping import Array, Float


class Trajectory(eqx.Module):
    """A closed-loop run sampled at times ``t`` (k samples, n joints, m controller states).

    - ``t`` (k,) s; ``q``, ``qd`` (k, n) rad, rad/s; ``p`` (k, n) canonical momenta;
      ``P`` (k, n) PLvCC momenta Psi^T p (of the plant's model);
    - ``u`` (k, n) commanded torque, ``u_applied`` after actuator saturation, N m;
    - ``x_c`` (k, m) controller state; ``q_ref``, ``qd_ref``, ``qdd_ref`` (k, n) reference
      (NaN where the controller has no joint reference);
    - ``ee`` (k, 3) end-effector position, m; ``ee_rotation`` (k, 3, 3);
    - ``energy`` (k,) plant Hamiltonian H(q, p), J; ``lyapunov`` (k,) the controller
      theorem's storage function evaluated on the true state (NaN if none);
    - ``power`` (k,) q_dot^T u_applied, W; ``work_checks`` (k, g) q_dot^T tau_g of each
      gyroscopic term a controller reports (empty if none);
    - ``diverged_at`` time of divergence (NaN if the run completed).
    """

    t: Float[Array, " k"]
    q: Float[Array, "k n"]
    qd: Float[Array, "k n"]
    p: Float[Array, "k n"]
    P: Float[Array, "k n"]
    u: Float[Array, "k n"]
    u_applied: Float[Array, "k n"]
    x_c: Float[Array, "k m"]
    q_ref: Float[Array, "k n"]
    qd_ref: Float[Array, "k n"]
    qdd_ref: Float[Array, "k n"]
    ee: Float[Array, "k 3"]
    ee_rotation: Float[Array, "k 3 3"]
    energy: Float[Array, " k"]
    lyapunov: Float[Array, " k"]
    power: Float[Array, " k"]
    work_checks: Float[Array, "k g"]
    diverged_at: Float[Array, ""]
    robot: str = eqx.field(static=True, default="")
    law: str = eqx.field(static=True, default="")
    mode: str = eqx.field(static=True, default="")

    @property
    def error(self) -> Float[Array, "k n"]:
        """Joint position error q - q_ref, rad."""
        return self.q - self.q_ref

    def arrays(self) -> dict[str, np.ndarray]:
        """All array fields as NumPy arrays (for ``np.savez``)."""
        return {
            name: np.asarray(getattr(self, name))
            for name in self.__dataclass_fields__
            if name not in ("robot", "law", "mode")
        }

    def __len__(self) -> int:
        return int(np.asarray(self.t).shape[-1])

    def slice(self, stop: int) -> "Trajectory":
        """The first ``stop`` samples (used to keep the finite part of a diverged run)."""
        import jax

        return jax.tree_util.tree_map(lambda a: a[:stop] if getattr(a, "ndim", 0) >= 1 else a, self)
