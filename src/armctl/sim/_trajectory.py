"""The result of a run: :class:`Trajectory`.  Analysis and plots read it; it knows nothing of them."""

import weakref
from collections.abc import Callable
from typing import Any

import equinox as eqx
import numpy as np
from jaxtyping import Array, ArrayLike, Float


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

    A trajectory read back from its files (``trajectory.npz``) holds NumPy arrays; one of a
    batch of runs (a vmapped sweep) has the batch's axes first.
    """

    t: Float[Array, " k"]
    q: Float[Array, "k n"]
    qd: Float[Array, "k n"]
    p: Float[Array, "k n"]
    u: Float[Array, "k n"]
    u_applied: Float[Array, "k n"]
    x_c: Float[Array, "k m"]
    power: Float[Array, " k"]
    diverged_at: Float[Array, ""]
    # the derived quantities: arrays, or None until first read when ``derive`` is given
    _P: Float[Array, "k n"] | None
    _q_ref: Float[Array, "k n"] | None
    _qd_ref: Float[Array, "k n"] | None
    _qdd_ref: Float[Array, "k n"] | None
    _ee: Float[Array, "k 3"] | None
    _ee_rotation: Float[Array, "k 3 3"] | None
    _energy: Float[Array, " k"] | None
    _lyapunov: Float[Array, " k"] | None
    _work_checks: Float[Array, "k g"] | None
    robot: str = eqx.field(static=True, default="")
    law: str = eqx.field(static=True, default="")
    mode: str = eqx.field(static=True, default="")
    _derive: Callable[..., dict[str, Any]] | None = eqx.field(static=True, default=None)

    def __init__(
        self,
        t,
        q,
        qd,
        p,
        u,
        u_applied,
        x_c,
        power,
        diverged_at,
        P=None,
        q_ref=None,
        qd_ref=None,
        qdd_ref=None,
        ee=None,
        ee_rotation=None,
        energy=None,
        lyapunov=None,
        work_checks=None,
        robot: str = "",
        law: str = "",
        mode: str = "",
        derive: Callable[..., dict[str, Any]] | None = None,
    ):
        self.t, self.q, self.qd, self.p = t, q, qd, p
        self.u, self.u_applied, self.x_c, self.power = u, u_applied, x_c, power
        self.diverged_at = diverged_at
        given = dict(
            P=P,
            q_ref=q_ref,
            qd_ref=qd_ref,
            qdd_ref=qdd_ref,
            ee=ee,
            ee_rotation=ee_rotation,
            energy=energy,
            lyapunov=lyapunov,
            work_checks=work_checks,
        )
        missing = [k for k, v in given.items() if v is None]
        if missing and derive is None:
            raise TypeError(f"Trajectory: missing {', '.join(missing)} (and no derive function)")
        for k, v in given.items():
            object.__setattr__(self, "_" + k, v)
        self.robot, self.law, self.mode = robot, law, mode
        self._derive = derive

    def _get(self, name: str):
        v = getattr(self, "_" + name)
        if v is not None:
            return v
        # ``derive(t, q, qd, p, x_c)`` -> every derived field; computed once, on the first
        # read of any of them, from this Trajectory's own (possibly sliced) states, and kept
        # beside the instance (never in it: its pytree stays what it was built as)
        key = id(self)
        out = _DERIVED_MEMO.get(key)
        if out is None:
            assert self._derive is not None
            out = self._derive(self.t, self.q, self.qd, self.p, self.x_c)
            _DERIVED_MEMO[key] = out
            weakref.finalize(self, _DERIVED_MEMO.pop, key, None)
        return out[name]

    @property
    def P(self) -> Float[ArrayLike, "... k n"]:
        return self._get("P")

    @property
    def q_ref(self) -> Float[ArrayLike, "... k n"]:
        return self._get("q_ref")

    @property
    def qd_ref(self) -> Float[ArrayLike, "... k n"]:
        return self._get("qd_ref")

    @property
    def qdd_ref(self) -> Float[ArrayLike, "... k n"]:
        return self._get("qdd_ref")

    @property
    def ee(self) -> Float[ArrayLike, "... k 3"]:
        return self._get("ee")

    @property
    def ee_rotation(self) -> Float[ArrayLike, "... k 3 3"]:
        return self._get("ee_rotation")

    @property
    def energy(self) -> Float[ArrayLike, "... k"]:
        return self._get("energy")

    @property
    def lyapunov(self) -> Float[ArrayLike, "... k"]:
        return self._get("lyapunov")

    @property
    def work_checks(self) -> Float[ArrayLike, "... k g"]:
        return self._get("work_checks")

    @property
    def error(self) -> Float[ArrayLike, "... k n"]:
        """Joint position error q - q_ref, rad."""
        return self.q - self.q_ref

    def arrays(self) -> dict[str, np.ndarray]:
        """All array fields as NumPy arrays (for ``np.savez``)."""
        return {name: np.asarray(getattr(self, name)) for name in ARRAYS}

    def __len__(self) -> int:
        return int(np.asarray(self.t).shape[-1])

    def slice(self, stop: int) -> "Trajectory":
        """The first ``stop`` samples (used to keep the finite part of a diverged run)."""
        import jax

        return jax.tree_util.tree_map(lambda a: a[:stop] if getattr(a, "ndim", 0) >= 1 else a, self)


#: derived fields of lazily derived trajectories, by ``id`` of the instance (an entry goes
#: with its instance)
_DERIVED_MEMO: dict[int, dict[str, Any]] = {}

#: the quantities derived from the saved states (computed on first read for a simulated run)
DERIVED = (
    "P",
    "q_ref",
    "qd_ref",
    "qdd_ref",
    "ee",
    "ee_rotation",
    "energy",
    "lyapunov",
    "work_checks",
)
#: every array a Trajectory holds, in the order of ``arrays()`` (the keys of trajectory.npz)
ARRAYS = (
    "t",
    "q",
    "qd",
    "p",
    "P",
    "u",
    "u_applied",
    "x_c",
    "q_ref",
    "qd_ref",
    "qdd_ref",
    "ee",
    "ee_rotation",
    "energy",
    "lyapunov",
    "power",
    "work_checks",
    "diverged_at",
)

#: the keys of ``trajectory.npz`` (a public name for :data:`ARRAYS`)
TRAJECTORY_ARRAYS = ARRAYS
