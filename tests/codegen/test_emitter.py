"""The jaxpr-to-C emitter on small functions: each primitive family, control flow, the
floating-point details that make the generated code equal JAX, and its refusals."""

import ctypes

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _codegen_helpers import EQUAL_RTOL, rel_err

from armctl import codegen
from armctl.cgen._templates import SOURCE_HEAD
from armctl.codegen import Arg, CodegenError, c_function
from armctl.errors import InputError

_D = ctypes.POINTER(ctypes.c_double)


def _helpers() -> str:
    head = SOURCE_HEAD.template
    start = head.index("static inline double armctl_max")
    end = head.index("const double ${P}_gains_default")
    return "#include <math.h>\n" + head[start:end]


def f_cond(t, x):  # a phased law's switch: a run-time index
    k = jnp.sum(jnp.asarray([1.0, 2.0]) <= t)
    return (jax.lax.switch(k, [lambda v: jnp.sin(v), lambda v: v**3, lambda v: -v], x),)


def f_loops(t, x):  # fori_loop with constant bounds and a scan: unrolled
    y = jax.lax.fori_loop(0, 3, lambda i, v: v * 0.5 + jnp.tanh(v) * i, x)
    _, ys = jax.lax.scan(lambda c, v: (c + v, c * v), 0.0, x)
    return (y, ys)


def f_elementwise(t, x):
    a = jnp.maximum(x, 0.1) + jnp.minimum(x, -0.2) + jnp.clip(x, -0.5, 0.5)
    b = jnp.where(x > 0, jnp.exp(x), jnp.log1p(x * x)) + x**-2 + jnp.sqrt(jnp.abs(x))
    c = jnp.arctan2(x, t) + jnp.power(jnp.abs(x) + 1.0, t) + jnp.sign(x) * jnp.cos(x)
    return (a, b, c)


def f_movement(t, x):
    m = jnp.outer(x, x)[::-1, 1:] @ jnp.arange(1.0, 3.0)  # rev, slice, dot_general, iota
    y = jnp.pad(x, (1, 2)).at[jnp.array([0, 4])].set(t)  # pad, scatter
    z = jnp.concatenate([x[jnp.array([2, 0])], jnp.sum(x)[None], jnp.prod(x)[None]])  # gather
    return (m, y, z, jnp.max(x)[None])


CASES = [(f_cond, [(3,)]), (f_loops, [(3,), (3,)]), (f_elementwise, [(3,)] * 3)]
CASES += [(f_movement, [(3,), (6,), (4,), (1,)])]


@pytest.fixture(scope="module")
def lib(tmp_path_factory, needs_cc):
    import subprocess

    srcs = [_helpers()]
    for fn, outs in CASES:
        ins = [Arg("t", ()), Arg("x", (3,))]
        srcs.append(
            c_function(fn.__name__, fn, ins, [Arg(f"o{i}", s) for i, s in enumerate(outs)])[0]
        )
    d = tmp_path_factory.mktemp("emitter")
    (d / "f.c").write_text("\n".join(srcs))
    cmd = [
        codegen.compiler(),
        *codegen.CFLAGS,
        "-shared",
        str(d / "f.c"),
        "-o",
        str(d / "f.so"),
        "-lm",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return ctypes.CDLL(str(d / "f.so"))


@pytest.mark.parametrize("fn, outs", CASES, ids=[c[0].__name__ for c in CASES])
def test_small_functions(lib, fn, outs):
    f = getattr(lib, fn.__name__)
    f.argtypes = [ctypes.c_double] + [_D] * (1 + len(outs))
    rng = np.random.default_rng(2)
    jf = jax.jit(fn)
    for _ in range(200):
        t, x = float(rng.uniform(0.0, 3.0)), rng.uniform(-1.0, 1.0, 3)
        res = [np.zeros(s) for s in outs]
        f(t, x.ctypes.data_as(_D), *(r.ctypes.data_as(_D) for r in res))
        for c, j in zip(res, jf(t, x)):
            assert rel_err(c, j) <= EQUAL_RTOL


def test_max_propagates_nan(lib):
    """lax.max returns NaN when either side is NaN (C's fmax would not)."""
    f = lib.f_elementwise
    f.argtypes = [ctypes.c_double] + [_D] * 4
    x = np.array([np.nan, 0.3, -0.3])
    res = [np.zeros(3) for _ in range(3)]
    f(1.0, x.ctypes.data_as(_D), *(r.ctypes.data_as(_D) for r in res))
    assert np.isnan(res[0][0]) and np.isfinite(res[0][1])


def test_unsupported_primitive_is_named():
    def solve(t, x):
        return (jnp.linalg.solve(jnp.eye(3) * t + jnp.outer(x, x), x),)

    with pytest.raises(CodegenError, match="primitive 'lu'"):
        c_function("solve", solve, [Arg("t", ()), Arg("x", (3,))], [Arg("y", (3,))])


def test_runtime_while_is_refused():
    def loop(t, x):
        return (jax.lax.while_loop(lambda v: v[0] < t, lambda v: v * 2.0, x),)

    with pytest.raises(CodegenError, match="run-time condition"):
        c_function("loop", loop, [Arg("t", ()), Arg("x", (3,))], [Arg("y", (3,))])


def test_generate_refuses_bad_prefix(tmp_path):
    with pytest.raises(InputError, match="not a C identifier"):
        codegen.generate("pera3-gravity-comp", tmp_path, prefix="9bad-name")


def test_cache_dir_follows_armctl_cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path))
    assert codegen.cache_dir() == tmp_path / "codegen"
    monkeypatch.setenv("ARMCTL_CACHE_DIR", "")
    assert codegen.cache_dir() != tmp_path / "codegen"  # a fresh temporary directory
    monkeypatch.delenv("ARMCTL_CACHE_DIR")
    assert str(codegen.cache_dir()).endswith(".cache/armctl/codegen")
