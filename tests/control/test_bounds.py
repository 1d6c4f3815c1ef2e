"""gravity_bound against a brute-force search of the joint box; its cache.

The bound is a largest-value-found estimate of max_q |dV/dq_i| (000 eq 5.7): it can never
exceed the true maximum, and it must reach the maximum of a dense grid refined around its
best point.  The boxes are chosen so that the maxima lie away from the candidates tried
before the ascent (random samples, corners, centre and axis points): without the ascent
the bound falls short, which the test checks as well.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl import _memo
from armctl.control import gravity_bound
from armctl.control._bounds import _box, _candidates
from armctl.robots import get_robot, gravity_torque

#: relative: the bound may fall short of the brute-force maximum by round-off only (the
#: ascent converges to 1e-12 N m; the grid can only under-estimate the true maximum)
TOL_BELOW_GRID = 1e-9
#: relative: how far the true maximum may lie above the refined grid's (spacing 2e-4 rad at
#: the last level, curvature of a few N m / rad^2): the bound can never exceed that
TOL_ABOVE_GRID = 1e-6
#: relative: the candidates alone (no ascent) fall short by more than this on these boxes
SHORT_WITHOUT_ASCENT = 1e-5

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
    np.testing.assert_allclose(other_seed, computed, rtol=1e-9)
    _memo.clear_memory()
