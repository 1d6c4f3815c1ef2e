"""Every artefact armctl keeps carries a checksum (``armctl._integrity``): a damaged one is
rebuilt with one warning, never used; JAX's own compilation cache is survived as it is.

The artefacts: traced programs (``programs/``), bound values (``gravity_bound/`` and the
other ``armctl._memo`` kinds) and compiled C libraries (``codegen/``).  The damage: a file cut
short, emptied, one byte changed at the same size (an accidental edit, bit rot), its checksum
missing.  The numbers after a rebuild are those of a fresh computation.
"""

import subprocess
import sys
import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl import _memo
from armctl._integrity import sidecar, verify
from armctl._programs import KEYED_MODULES, SUFFIX, compiled
from armctl.errors import CacheWarning


def _flip(path):
    """One byte changed in the middle, the size kept (an edited constant, bit rot)."""
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))


DAMAGE = {
    "truncated": lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),
    "empty": lambda p: p.write_bytes(b""),
    "same size, one byte changed": _flip,
    "no checksum": lambda p: sidecar(p).unlink(),
}


def _warned(caught) -> list[str]:
    return [str(w.message) for w in caught if issubclass(w.category, CacheWarning)]


class Gain(eqx.Module):
    k: jax.Array

    def __call__(self, x):
        return {"y": self.k * x + 1.0}


def _f(g, x):
    return g(x)


@pytest.mark.parametrize("damage", DAMAGE, ids=list(DAMAGE))
def test_a_damaged_program_is_traced_again_with_one_warning(tmp_path, monkeypatch, damage):
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("ARMCTL_PROGRAM_CACHE", "1")
    monkeypatch.setattr("armctl._programs.KEYED_MODULES", KEYED_MODULES | {__name__})
    x = jnp.arange(3.0)
    compiled(_f, "integrity.f")(Gain(jnp.asarray(2.0)), x)
    (path,) = sorted((tmp_path / "programs").glob(f"*{SUFFIX}"))
    assert verify(path) is None
    DAMAGE[damage](path)
    call = compiled(_f, "integrity.f")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = call(Gain(jnp.asarray(3.0)), x)
        call(Gain(jnp.asarray(3.0)), x)
    said = _warned(caught)
    assert len(said) == 1 and "traced again" in said[0], said
    np.testing.assert_array_equal(out["y"], 3.0 * np.arange(3.0) + 1.0)
    assert verify(path) is None  # rewritten with its checksum


@pytest.mark.parametrize("damage", DAMAGE, ids=list(DAMAGE))
def test_a_damaged_bound_is_computed_again_with_one_warning(tmp_path, monkeypatch, damage):
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    _memo.clear_memory()
    value = [7.74336, 1.5696, 1.0 / 3.0]
    parts = (np.linspace(0.0, 1.0, 5), 3)
    _memo.cached("gravity_bound", parts, lambda: value, 3)
    (path,) = sorted((tmp_path / "gravity_bound").glob("*.json"))
    if damage == "same size, one byte changed":  # a digit of a bound: the same JSON, 1 off
        path.write_text(path.read_text().replace("7.74336", "7.74337"))
    else:
        DAMAGE[damage](path)
    _memo.clear_memory()
    calls = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = _memo.cached("gravity_bound", parts, lambda: calls.append(1) or value, 3)
    assert calls == [1] and len(_warned(caught)) == 1, _warned(caught)
    np.testing.assert_array_equal(got, value)
    assert verify(path) is None
    _memo.clear_memory()


TINY_PD = {
    "description": "tiny: planar2 joint PD",
    "robot": {"name": "planar2"},
    "controller": {"type": "joint_pd", "Kp": [10.0, 10.0], "Kd": [1.0, 1.0]},
    "reference": {"type": "setpoint", "q": [0.5, 0.5]},
    "simulation": {"duration": 0.1, "dt": 0.01, "solver": "rk4"},
}

LIB_DAMAGE = ("truncated", "empty", "same size, one byte changed")


def test_a_damaged_compiled_library_is_compiled_again_never_loaded(tmp_path, monkeypatch):
    """A truncated library loaded as it is kills the process (SIGBUS); an empty one made
    every later run fail.  One library is built (sealed, not loaded); each damage puts a
    damaged copy, with the library's checksum, where another prefix's library is kept,
    before anything loads it (a library this process has loaded stays mapped)."""
    from armctl import codegen
    from armctl.cgen import _compile
    from armctl.scenario import scenario_from_dict

    if codegen.compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    scn = scenario_from_dict(TINY_PD, name="tiny")

    def where(prefix):
        gen = codegen.generate(scn, tmp_path / prefix, prefix=prefix)
        sources = {f.name: f.read_bytes() for f in (gen.c, gen.h)}
        lib = _compile._library_path(gen, sources)
        _compile._refresh(lib.parent, sources)
        return gen, lib

    gen, built = where("integrity_built")
    _compile._build_into(built, _compile._staged(gen, built.parent))  # sealed, not loaded
    assert verify(built) is None
    for damage in LIB_DAMAGE:
        prefix = "integrity_" + damage.split()[0].replace(",", "")
        _, lib = where(prefix)
        lib.write_bytes(built.read_bytes())
        sidecar(lib).write_bytes(sidecar(built).read_bytes())
        DAMAGE[damage](lib)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            loaded = codegen.load(scn, prefix=prefix)
        said = _warned(caught)
        assert len(said) == 1 and "compiled again" in said[0], (damage, said)
        st, u, *_ = loaded.period(0.0, 0.01, [0.1, 0.0], [0.1, 0.0], [0.1, 0.0],
                                  [0.5, 0.5], [0, 0], [0, 0], [])  # fmt: skip
        assert st == 0 and np.allclose(u, [4.0, 5.0])
        assert verify(lib) is None


def test_a_corrupt_xla_cache_is_survived(tmp_path):
    """JAX's compilation cache is JAX's: every entry cut short, the run gives the same
    numbers (JAX compiles again)."""
    code = (
        "import armctl\narmctl.configure()\n"
        "from armctl._precision import configure_jax\nconfigure_jax()\n"
        "import jax, jax.numpy as jnp\n"
        "print(float(jax.jit(lambda x: jnp.sin(x) * 3.0 + x ** 2)(jnp.asarray(0.7))))\n"
    )
    env = {"ARMCTL_CACHE_DIR": str(tmp_path), "PATH": "/usr/bin:/bin"}
    import os

    env.update({k: v for k, v in os.environ.items() if k in ("PYTHONPATH", "HOME")})
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, timeout=300)  # fmt: skip
    assert first.returncode == 0, first.stderr
    entries = [p for p in (tmp_path / "xla").rglob("*") if p.is_file()]
    assert entries
    for p in entries:
        p.write_bytes(p.read_bytes()[:7])
    again = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, timeout=300)  # fmt: skip
    assert again.returncode == 0, again.stderr
    assert again.stdout == first.stdout
