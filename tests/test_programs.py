"""The serialised-program cache (``armctl._programs``): the same numbers as a fresh trace,
one entry per program structure, a safe fall-back for entries that cannot be used."""

import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import armctl
from armctl._integrity import sidecar
from armctl._programs import KEYED_MODULES, SUFFIX, compiled, program_digest
from armctl.control import SaturatedPBC
from armctl.errors import ProgramCacheWarning
from armctl.references import SetPoint
from armctl.robots import get_robot
from armctl.sim import Plant, simulate
from armctl.sim._simulate import run_states

#: A kept program is the same XLA computation: its results equal a fresh trace's.
TOL_SAME_PROGRAM = 1e-12


class Gain(eqx.Module):
    """A module with an array (a runtime argument) and a static field (part of the program)."""

    k: jax.Array
    power: int = eqx.field(static=True)

    def __call__(self, x):
        return {"y": self.k * x**self.power, "n": jnp.sum(x)}


def _f(g, x):
    return g(x)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache folder; this test module's classes keyed like armctl's own."""
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("ARMCTL_PROGRAM_CACHE", "1")  # the suite runs with it off (conftest.py)
    monkeypatch.setattr("armctl._programs.KEYED_MODULES", KEYED_MODULES | {__name__.split(".")[0]})
    return tmp_path / "programs"


def _entries(folder):
    return sorted(folder.glob(f"*{SUFFIX}")) if folder.exists() else []


def test_a_kept_program_gives_the_numbers_of_a_fresh_trace(cache):
    x = jnp.linspace(0.0, 1.0, 5)
    first = compiled(_f, "t.f")(Gain(jnp.asarray(2.0), 3), x)
    assert len(_entries(cache)) == 1
    again = compiled(_f, "t.f")(Gain(jnp.asarray(2.0), 3), x)  # a new process's wrapper
    fresh = eqx.filter_jit(_f)(Gain(jnp.asarray(2.0), 3), x)
    for k in fresh:
        np.testing.assert_allclose(first[k], fresh[k], rtol=0, atol=TOL_SAME_PROGRAM)
        np.testing.assert_allclose(again[k], fresh[k], rtol=0, atol=TOL_SAME_PROGRAM)


def test_new_values_reuse_the_program_and_a_new_structure_does_not(cache):
    call = compiled(_f, "t.f")
    x = jnp.ones(3)
    call(Gain(jnp.asarray(2.0), 2), x)
    out = call(Gain(jnp.asarray(5.0), 2), 2 * x)  # other gain, other state: same program
    assert len(_entries(cache)) == 1
    np.testing.assert_allclose(out["y"], 5.0 * 4.0 * np.ones(3), rtol=0, atol=TOL_SAME_PROGRAM)
    call(Gain(jnp.asarray(2.0), 3), x)  # a static field changed
    call(Gain(jnp.asarray(2.0), 2), jnp.ones(4))  # a shape changed
    assert len(_entries(cache)) == 3


def test_the_key_changes_with_the_armctl_version_and_the_source(cache, monkeypatch):
    g = Gain(jnp.asarray(1.0), 2)
    dyn, static = eqx.partition((g, jnp.ones(2)), eqx.is_array)
    leaves, treedef = jax.tree_util.tree_flatten(dyn)
    key = program_digest("t.f", leaves, treedef, static)
    assert key is not None and key == program_digest("t.f", leaves, treedef, static)
    monkeypatch.setattr(armctl, "__version__", armctl.__version__ + ".post1")
    assert program_digest("t.f", leaves, treedef, static) != key
    monkeypatch.undo()
    monkeypatch.setattr("armctl._memo._fingerprint", "an edited source tree")
    assert program_digest("t.f", leaves, treedef, static) != key
    assert program_digest("t.other", leaves, treedef, static) != key


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        (lambda p: p.write_bytes(b"\x00garbage" * 10), "does not match its checksum"),
        (
            lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),
            "does not match its checksum",
        ),  # fmt: skip
        (None, "was written for other arguments"),
    ],
)
def test_an_entry_that_cannot_be_used_is_traced_again_and_said_once(cache, damage, reason):
    x = jnp.ones(3)
    compiled(_f, "t.f")(Gain(jnp.asarray(2.0), 2), x)
    (path,) = _entries(cache)
    if damage is None:  # another program under this entry's name (another version wrote it)
        compiled(_f, "t.g")(Gain(jnp.asarray(2.0), 2), jnp.ones(7))
        (other,) = [p for p in _entries(cache) if p != path]
        path.write_bytes(other.read_bytes())  # with its checksum: whole, yet not this program
        sidecar(path).write_bytes(sidecar(other).read_bytes())
    else:
        damage(path)
    call = compiled(_f, "t.f")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = call(Gain(jnp.asarray(3.0), 2), x)
        call(Gain(jnp.asarray(3.0), 2), x)
    said = [w for w in caught if issubclass(w.category, ProgramCacheWarning)]
    assert len(said) == 1 and reason in str(said[0].message), [str(w.message) for w in caught]
    np.testing.assert_allclose(out["y"], 3.0 * np.ones(3), rtol=0, atol=TOL_SAME_PROGRAM)
    with warnings.catch_warnings():  # rewritten: a new wrapper reads it without a word
        warnings.simplefilter("error", ProgramCacheWarning)
        compiled(_f, "t.f")(Gain(jnp.asarray(3.0), 2), x)


class Outside:
    """A class from outside armctl: its code is not in the source fingerprint."""

    def __init__(self, k):
        self.k = k


def _scaled(x, scale):
    return {"y": x * scale.k}


def test_what_cannot_be_keyed_is_traced_and_not_kept(cache, monkeypatch):
    monkeypatch.setattr("armctl._programs.KEYED_MODULES", KEYED_MODULES)  # as for a user
    out = compiled(_scaled, "t.outside")(jnp.ones(2), Outside(3.0))
    np.testing.assert_allclose(out["y"], 3.0 * np.ones(2), rtol=0, atol=TOL_SAME_PROGRAM)
    # a static value pickle refuses (a local function): traced every process, never kept
    local = eqx.Partial(lambda x: {"y": 2 * x})
    out = compiled(lambda fn, x: fn(x), "t.local")(local, jnp.ones(2))
    np.testing.assert_allclose(out["y"], 2.0 * np.ones(2), rtol=0, atol=TOL_SAME_PROGRAM)
    assert _entries(cache) == []
    monkeypatch.setenv("ARMCTL_PROGRAM_CACHE", "0")
    compiled(_f, "t.f")(Gain(jnp.asarray(2.0), 2), jnp.ones(2))
    assert _entries(cache) == []
    monkeypatch.setenv("ARMCTL_PROGRAM_CACHE", "1")
    monkeypatch.setenv("ARMCTL_CACHE_DIR", "")
    compiled(_f, "t.f")(Gain(jnp.asarray(2.0), 2), jnp.ones(2))
    assert _entries(cache) == []


def test_a_program_with_a_host_callback_runs_traced(cache):
    def f(x):
        y = jax.pure_callback(
            lambda v: np.asarray(v) * 2, jax.ShapeDtypeStruct(x.shape, x.dtype), x
        )
        return {"y": y}

    out = compiled(f, "t.callback")(jnp.ones(2))
    np.testing.assert_allclose(out["y"], 2 * np.ones(2), rtol=0, atol=TOL_SAME_PROGRAM)
    assert _entries(cache) == []


def test_simulate_and_its_dense_output_through_kept_programs_equal_a_fresh_trace(cache):
    robot = get_robot("planar2")
    plant = Plant(robot, sensors="position")
    ref = SetPoint(jnp.asarray([0.1, 0.2]))
    ctrl = SaturatedPBC(robot=robot, alpha=[2.0, 2.0], beta=[10.0, 10.0], Kc=[1.0, 1.0],
                        Rc=[0.5, 0.5])  # fmt: skip
    run = dict(t1=0.5, dt=0.005, solver="rk4")
    kept = simulate(plant, ctrl, ref, jnp.zeros(2), **run)
    assert len(_entries(cache)) == 1  # the run's states; the derived quantities when read
    kept.P  # noqa: B018 -- reads the derived quantities through their own kept program
    assert len(_entries(cache)) == 2
    fresh = eqx.filter_jit(run_states)
    args = (plant, ctrl, ref, jnp.zeros(2), jnp.zeros(2), kept.x_c[0])
    from armctl.sim._simulate import SimConfig

    cfg = SimConfig(t1=0.5, dt=0.005, mode="continuous", rate=200.0, substeps=4, solver="rk4",
                    adaptive=False, rtol=1e-8, atol=1e-10, save_every=1, divergence_margin=1.0)  # fmt: skip
    want = fresh(*args, cfg)
    for k in ("q", "p", "u", "x_c"):
        np.testing.assert_allclose(getattr(kept, k), want[k], rtol=0, atol=TOL_SAME_PROGRAM)

    # the metrics' dense output of the run (:func:`armctl.sim.dense_trajectory`): kept too
    from armctl.sim import dense_trajectory
    from armctl.sim._dense import _dense

    dense = dense_trajectory(plant, ctrl, ref, kept, dt=0.005, refine=3)
    assert len(_entries(cache)) == 3
    reset = jnp.zeros(len(kept) - 1, dtype=bool)
    want = eqx.filter_jit(_dense)(plant, ctrl, ref, kept.t, kept.q, kept.p, kept.x_c, reset, 3)
    for k in ("t", "q", "p", "u", "ee"):
        np.testing.assert_allclose(getattr(dense, k), want[k], rtol=0, atol=TOL_SAME_PROGRAM)
