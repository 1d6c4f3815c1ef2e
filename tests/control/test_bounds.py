"""gravity_bound against dense searches of the joint box; the kept bounds and their keys.

The bound is a largest-value-found estimate of max_q |dV/dq_i| (000 eq 5.7): it can never
exceed the true maximum, and it must reach the maximum of a dense search of the box.  On
PERA-3 boxes the dense search is a grid refined around its best point; the boxes are chosen
so that the maxima lie away from the candidates tried before the Newton ascent (random
samples, corners, centre and axis points): without the ascent the bound falls short, which
the test checks as well.  On arms of up to 7 joints (the WAM, whose wrist a gradient ascent
once left 1.1e-7 short) and a random chain with a prismatic joint the dense search is a
quasi-Newton method (L-BFGS-B on JAX's gradient of the JAX kernel) from the best of 100,000
other random states and of the lattice {lo, centre, hi}^n: the bound is never below it.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl import _memo
from armctl.control import alpha_bound, gravity_bound
from armctl.control._bounds import _box, _candidates
from armctl.references import CircleReference
from armctl.robots import ChainRobot, get_robot, gravity_torque

#: relative: the bound may fall short of the brute-force maximum by round-off only (the
#: Newton ascent converges to round-off; the grid can only under-estimate the true maximum)
TOL_BELOW_GRID = 1e-9
#: relative: how far the true maximum may lie above the refined grid's (spacing 2e-4 rad at
#: the last level, curvature of a few N m / rad^2): the bound can never exceed that
TOL_ABOVE_GRID = 1e-6
#: relative: the candidates alone (no ascent) fall short by more than this on these boxes
SHORT_WITHOUT_ASCENT = 1e-5
#: relative: from other random starts the ascent reaches the same maxima, to where it stops
OTHER_SEED_RTOL = 1e-9

SAMPLES = 200
#: boxes (rad) whose maxima sit inside or on a face, off every candidate
BOXES = {
    "pera3": [[-1.1, 0.7], [-0.9, 1.3], [-0.6, 1.7]],
    "pera3-thesis": [[-0.4, 1.2], [-1.3, 0.45], [0.3, 2.9]],
}


@eqx.filter_jit
def _abs_gravity(robot, qs):
    return jnp.abs(jax.vmap(lambda q: gravity_torque(robot, q))(qs))


def _grid(lo, hi, points):
    axes = [np.linspace(a, b, points) for a, b in zip(lo, hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(lo))


def brute_force(robot, lo, hi, points=41, levels=4):
    """max |dV/dq_i| on a grid of points^n states, then on grids zoomed around each joint's
    best state, ``levels`` times (each spacing 1/20 of the one before)."""
    n = len(lo)
    out = np.zeros(n)
    coarse = _grid(lo, hi, points)
    vals = np.asarray(_abs_gravity(robot, jnp.asarray(coarse)))
    for i in range(n):
        best, q = vals[:, i].max(), coarse[vals[:, i].argmax()]
        half = (hi - lo) / (points - 1)
        for _ in range(levels):
            fine = _grid(np.maximum(q - half, lo), np.minimum(q + half, hi), points)
            v = np.asarray(_abs_gravity(robot, jnp.asarray(fine)))[:, i]
            if v.max() > best:
                best, q = v.max(), fine[v.argmax()]
            half = half / 20
        out[i] = best
    return out


@pytest.fixture
def no_cache(monkeypatch):
    """Compute every bound (nothing on disk, nothing in memory)."""
    monkeypatch.setenv("ARMCTL_CACHE_DIR", "")
    _memo.clear_memory()
    yield
    _memo.clear_memory()


@pytest.mark.parametrize("name", sorted(BOXES))
def test_gravity_bound_reaches_the_brute_force_maximum(name, no_cache):
    robot = get_robot(name)
    robot = eqx.tree_at(lambda r: r.joint_limits, robot, jnp.asarray(BOXES[name]))
    lo, hi = _box(robot)
    brute = brute_force(robot, lo, hi)
    bound = gravity_bound(robot, samples=SAMPLES)
    assert np.all(bound >= brute * (1 - TOL_BELOW_GRID)), (bound, brute)
    assert np.all(bound <= brute * (1 + TOL_ABOVE_GRID)), (bound, brute)
    # the test tells: the candidates alone fall short on every joint
    cand = _candidates(lo, hi, SAMPLES, 0)
    alone = np.asarray(_abs_gravity(robot, jnp.asarray(cand))).max(axis=0)
    assert np.all(alone < brute * (1 - SHORT_WITHOUT_ASCENT)), (alone, brute)


def _entries(folder):
    """The kept values of a cache folder (each has a checksum file beside it)."""
    from armctl._integrity import SUFFIX

    return [p for p in folder.iterdir() if not p.name.endswith(SUFFIX)]


def test_gravity_bound_from_the_cache_equals_the_computed_one(tmp_path, monkeypatch):
    robot = get_robot("pera3")
    monkeypatch.setenv("ARMCTL_CACHE_DIR", "")
    _memo.clear_memory()
    computed = gravity_bound(robot, samples=SAMPLES)
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    _memo.clear_memory()
    assert gravity_bound(robot, samples=SAMPLES).tobytes() == computed.tobytes()  # written
    (entry,) = _entries(tmp_path / "gravity_bound")  # beside it, its checksum
    _memo.clear_memory()
    assert gravity_bound(robot, samples=SAMPLES).tobytes() == computed.tobytes()  # read
    other_seed = gravity_bound(robot, samples=SAMPLES, seed=1)
    assert len(_entries(tmp_path / "gravity_bound")) == 2
    np.testing.assert_allclose(other_seed, computed, rtol=OTHER_SEED_RTOL)
    _memo.clear_memory()


#: relative: the dense multistart search may not beat the bound by more than round-off
TOL_BELOW_DENSE = 1e-12
DENSE_SAMPLES = 100_000
DENSE_STARTS = 16


def dense_multistart(robot, lo, hi):
    """max |dV/dq_i| over DENSE_SAMPLES random states (seed 123, not the bound's) and the
    lattice {lo, centre, hi}^n, then by L-BFGS-B on -|dV/dq_i| (JAX's gradient of the JAX
    kernel) from each joint's DENSE_STARTS best states of either set."""
    from scipy.optimize import minimize

    n = len(lo)
    qs = np.random.default_rng(123).uniform(lo, hi, (DENSE_SAMPLES, n))
    levels = np.stack([lo, 0.5 * (lo + hi), hi])  # (3, n)
    index = np.array(np.meshgrid(*[np.arange(3)] * n)).reshape(n, -1)
    lattice = levels[index, np.arange(n)[:, None]].T
    vals = np.asarray(_abs_gravity(robot, jnp.asarray(qs)))
    lattice_vals = np.asarray(_abs_gravity(robot, jnp.asarray(lattice)))
    out = np.maximum(vals.max(axis=0), lattice_vals.max(axis=0))
    value_grad = jax.jit(jax.value_and_grad(lambda q, i: -jnp.abs(gravity_torque(robot, q)[i])))
    for i in range(n):
        best = [qs[np.argsort(-vals[:, i])[:DENSE_STARTS]]]
        best.append(lattice[np.argsort(-lattice_vals[:, i])[:DENSE_STARTS]])
        for q0 in np.concatenate(best):

            def fun(q, i=i):
                v, g = value_grad(jnp.asarray(q), i)
                return float(v), np.asarray(g, dtype=float)

            options = {"ftol": 1e-15, "gtol": 1e-13, "maxiter": 500}
            res = minimize(fun, q0, jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                           options=options)  # fmt: skip
            out[i] = max(out[i], -float(res.fun))
    return out


def _random_chain():
    """Six joints on random axes and offsets, the third prismatic."""
    rng = np.random.default_rng(11)
    n = 6
    axes = rng.standard_normal((n, 3))
    origin = np.tile(np.eye(4), (n, 1, 1))
    origin[:, :3, 3] = rng.uniform(-0.3, 0.3, (n, 3))
    return ChainRobot(
        name="random-chain",
        joint_types=("revolute", "revolute", "prismatic", "revolute", "revolute", "revolute"),
        origin=jnp.asarray(origin),
        axis=jnp.asarray(axes / np.linalg.norm(axes, axis=1, keepdims=True)),
        tool=jnp.eye(4),
        base=jnp.eye(4),
        mass=jnp.asarray(rng.uniform(0.5, 3.0, n)),
        com=jnp.asarray(rng.normal(size=(n, 3)) * 0.1),
        inertia=jnp.broadcast_to(0.01 * jnp.eye(3), (n, 3, 3)),
        joint_limits=jnp.asarray(
            [[-2.0, 1.5], [-1.0, 2.5], [-0.2, 0.3], [-3.0, 3.0], [-2.0, 2.0], [-1.0, 1.0]]
        ),
        torque_limits=jnp.full(n, 10.0),
        velocity_limits=jnp.full(n, jnp.inf),
        armature=jnp.zeros(n),
        viscous=jnp.zeros(n),
        coulomb=jnp.zeros(n),
        gravity=jnp.array([0.0, 0.0, -9.81]),
    )


#: name: (robot, in the long suite only)
DENSE_ROBOTS = {
    "wam7": (lambda: get_robot("wam7"), False),
    "pera5": (lambda: get_robot("pera5"), True),
    "puma560": (lambda: get_robot("puma560"), True),
    "pera5-thesis": (lambda: get_robot("pera5-thesis"), True),
    "random-chain": (_random_chain, True),
}


@pytest.mark.parametrize(
    "name",
    [pytest.param(k, marks=pytest.mark.long if v[1] else ()) for k, v in DENSE_ROBOTS.items()],
)
def test_gravity_bound_is_never_below_a_dense_search(name, no_cache):
    robot = DENSE_ROBOTS[name][0]()
    lo, hi = _box(robot)
    dense = dense_multistart(robot, lo, hi)
    bound = gravity_bound(robot)
    short = (dense - bound) / np.maximum(dense, 1e-300)
    assert np.all(short <= TOL_BELOW_DENSE), short


def test_a_kept_bound_follows_the_robot_the_reference_and_armctl(tmp_path, monkeypatch):
    """alpha_bound keeps the gravity and the gamma maxima; a change of the robot's numbers
    computes both again, of the reference the gamma maximum only, of armctl (its version or
    its source) both."""
    import armctl

    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    robot = get_robot("pera3")
    circle = CircleReference(radius=0.2, period=15.0, length=0.48)
    t = np.linspace(0.0, 15.0, 31)

    def entries():
        return {k: len(_entries(tmp_path / k)) for k in ("gravity_bound", "gamma_bound")}

    def fresh(*args):
        _memo.clear_memory()
        return alpha_bound(*args)

    first = fresh(robot, circle, t)
    assert entries() == {"gravity_bound": 1, "gamma_bound": 1}
    again = fresh(robot, circle, t)  # read back: nothing new
    assert entries() == {"gravity_bound": 1, "gamma_bound": 1}
    assert all(again[k].tobytes() == first[k].tobytes() for k in first)
    heavier = eqx.tree_at(lambda r: r.mass, robot, robot.mass.at[2].multiply(1.5))
    moved = fresh(heavier, circle, t)
    assert entries() == {"gravity_bound": 2, "gamma_bound": 2}
    assert moved["gravity"][2] > first["gravity"][2]
    assert moved["gamma"][2] > first["gamma"][2]
    smaller = fresh(robot, CircleReference(radius=0.15, period=15.0, length=0.48), t)
    assert entries() == {"gravity_bound": 2, "gamma_bound": 3}
    assert smaller["gravity"].tobytes() == first["gravity"].tobytes()
    assert np.all(smaller["gamma"] < first["gamma"])
    monkeypatch.setattr(armctl, "__version__", "0.0.0+other")
    fresh(robot, circle, t)
    assert entries() == {"gravity_bound": 3, "gamma_bound": 4}
    monkeypatch.setattr(_memo, "_fingerprint", "edited source")
    fresh(robot, circle, t)
    assert entries() == {"gravity_bound": 4, "gamma_bound": 5}
    _memo.clear_memory()
