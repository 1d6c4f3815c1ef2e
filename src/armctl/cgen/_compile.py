"""Compile a generated file with the system's C compiler and call it from Python (ctypes).

The shared library goes into the cache, ``~/.cache/armctl/codegen/<prefix>-<hash>/``
(``$ARMCTL_CACHE_DIR/codegen`` when that is set; ``ARMCTL_CACHE_DIR=""`` compiles into a
temporary directory instead), keyed by the hash of the generated source, so a second
:func:`load` of the same scenario reuses it.  ``CC`` names the compiler (default ``cc``).

The library has a checksum beside it (:mod:`armctl._integrity`), written after the library
and checked before it is loaded: a library cut short, emptied or edited is never loaded
(a truncated one would kill the process with SIGBUS); it is compiled again, and a
:class:`~armctl.errors.CacheWarning` says so once.
"""

import ctypes
import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from .._integrity import discard, seal, verify, warn_once
from .._io import atomic_write
from ..errors import ArmctlError
from ._generate import Generated, generate

#: The flags the generated code must compile with (warnings are errors).
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-fPIC")


class CompileError(ArmctlError):
    """No C compiler, or the generated code did not compile."""


def compiler() -> str | None:
    """The C compiler's path (``$CC``, else ``cc``), or ``None`` if there is none."""
    return shutil.which(os.environ.get("CC", "cc"))


def cache_dir() -> Path:
    """Where compiled controllers are kept (see the module docstring)."""
    env = os.environ.get("ARMCTL_CACHE_DIR")
    if env == "":
        return Path(tempfile.mkdtemp(prefix="armctl-codegen-"))
    base = Path(env) if env else Path.home() / ".cache" / "armctl"
    return base / "codegen"


def build_shared(gen: Generated, out: Path, flags=CFLAGS) -> Path:
    """Compile ``gen`` into the shared library ``out``; :class:`CompileError` on failure."""
    cc = compiler()
    if cc is None:
        raise CompileError("codegen: no C compiler found (set CC or install cc)")
    cmd = [cc, *flags, "-shared", str(gen.c), "-o", str(out), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        first = (res.stderr.strip().splitlines() or ["(no output)"])[0]
        raise CompileError(f"codegen: {Path(cc).name} failed on {gen.c.name}: {first}")
    return out


_D = ctypes.POINTER(ctypes.c_double)

#: The status codes of the generated entry points (the header's ARMCTL_*), by value.
STATUS = {
    0: "ARMCTL_OK",
    1: "ARMCTL_NONFINITE_INPUT",
    2: "ARMCTL_NONFINITE_OUTPUT",
    3: "ARMCTL_BAD_PERIOD",
    4: "ARMCTL_BAD_COUNT",
    5: "ARMCTL_OUT_OF_RANGE",
    6: "ARMCTL_BAD_GAIN",
    7: "ARMCTL_ENCODER_JUMP",
}


class StatusError(ArmctlError):
    """A generated entry point refused its inputs or its result (``status``: the code)."""

    def __init__(self, name: str, status: int):
        super().__init__(f"codegen: {name} returned {STATUS.get(status, status)} ({status})")
        self.status = status


def checked(name: str, status: int) -> None:
    """Raise :class:`StatusError` unless ``status`` is ARMCTL_OK."""
    if status != 0:
        raise StatusError(name, int(status))


def _ptr(a: np.ndarray | None):
    return None if a is None else a.ctypes.data_as(_D)


def _vec(x, size: int, what: str) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1))
    if a.size != size:
        raise ArmctlError(f"codegen: {what} needs {size} values, got {a.size}")
    return a if a.size else np.zeros(1)


class Compiled:
    """A compiled scenario: the C functions of its header, with NumPy arguments.

    ``gains`` default to the scenario's (:attr:`Generated.gains_default`).
    """

    def __init__(self, gen: Generated, library: Path):
        self.gen, self.path = gen, library
        self.lib = ctypes.CDLL(str(library))
        P, d, L, i = gen.prefix, ctypes.c_double, ctypes.c_long, ctypes.c_int
        sig = {
            "reference": (i, [d, _D, _D, _D]),
            "law": (i, [d] + [_D] * 9),
            "period": (i, [d, d] + [_D] * 11 + [ctypes.POINTER(ctypes.c_ulong)]),
            "hold": (i, [d, _D, _D, _D, _D]),
            "plant_input": (i, [_D, _D]),
            "plant_rhs": (i, [_D] * 5),
            "plant_velocity": (i, [_D] * 3),
            "plant_momentum": (i, [_D] * 3),
            "plant_step": (i, [d, L, _D, _D, _D]),
            "simulate_sampled": (i, [d, L, L] + [_D] * 8),
            "simulate_continuous": (i, [d, L] + [_D] * 8),
        }
        self.fn = {}
        for k, (res, args) in sig.items():
            f = getattr(self.lib, f"{P}_{k}")
            f.restype, f.argtypes = res, args
            self.fn[k] = f
        self.gains_default = _vec(gen.gains_default, gen.n_gains, "gains")

    def _gains(self, gains):
        return self.gains_default if gains is None else _vec(gains, self.gen.n_gains, "gains")

    def reference(self, t: float):
        n = self.gen.n
        out = [np.zeros(n) for _ in range(3)]
        checked("reference", self.fn["reference"](float(t), *map(_ptr, out)))
        return tuple(out)

    def law(self, t, q, qd, q_d, qd_d, qdd_d, x_c, gains=None):
        n, m = self.gen.n, self.gen.m
        u, xd = np.zeros(n), np.zeros(max(m, 1))
        ins = [_vec(a, n, "q") for a in (q, qd, q_d, qd_d, qdd_d)] + [_vec(x_c, m, "x_c")]
        st = self.fn["law"](float(t), *map(_ptr, ins), _ptr(self._gains(gains)), _ptr(u), _ptr(xd))
        checked("law", st)
        return u, xd[:m]

    def period(self, t, Ts, q, q_prev, q_hold, q_d, qd_d, qdd_d, x_c, gains=None):
        """``(status, u, x_c_next, cmd, saturated mask)``."""
        n, m, nq, nc = self.gen.n, self.gen.m, self.gen.n_q, self.gen.n_cmd
        ins = [_vec(a, nq, "q") for a in (q, q_prev, q_hold)]
        ins += [_vec(a, n, "reference") for a in (q_d, qd_d, qdd_d)] + [_vec(x_c, m, "x_c")]
        u, x, c = np.zeros(n), np.zeros(max(m, 1)), np.zeros(nc)
        mask = ctypes.c_ulong(0)
        st = self.fn["period"](
            float(t),
            float(Ts),
            *map(_ptr, ins),
            _ptr(self._gains(gains)),
            _ptr(u),
            _ptr(x),
            _ptr(c),
            ctypes.byref(mask),
        )
        return int(st), u, x[:m], c, int(mask.value)

    def hold(self, Ts, q, q_prev, q_hold):
        """The hold command (see the header) for measured angles ``q`` (NQ)."""
        nq = self.gen.n_q
        ins = [_vec(a, nq, "q") for a in (q, q_prev, q_hold)]
        cmd = np.zeros(self.gen.n_cmd)
        checked("hold", self.fn["hold"](float(Ts), *map(_ptr, ins), _ptr(cmd)))
        return cmd

    def plant_input(self, cmd):
        u = np.zeros(self.gen.n)
        checked(
            "plant_input", self.fn["plant_input"](_ptr(_vec(cmd, self.gen.n_cmd, "cmd")), _ptr(u))
        )
        return u

    def plant_rhs(self, q, p, u):
        n = self.gen.n
        qd, pdot = np.zeros(n), np.zeros(n)
        ins = [_vec(a, n, "q") for a in (q, p, u)]
        checked("plant_rhs", self.fn["plant_rhs"](*map(_ptr, ins), _ptr(qd), _ptr(pdot)))
        return qd, pdot

    def plant_velocity(self, q, p):
        qd = np.zeros(self.gen.n)
        ins = [_vec(a, self.gen.n, "q") for a in (q, p)]
        checked("plant_velocity", self.fn["plant_velocity"](*map(_ptr, ins), _ptr(qd)))
        return qd

    def plant_step(self, h, steps, u, q, p):
        n = self.gen.n
        q1, p1 = _vec(q, n, "q").copy(), _vec(p, n, "p").copy()
        st = self.fn["plant_step"](float(h), int(steps), _ptr(_vec(u, n, "u")), _ptr(q1), _ptr(p1))
        checked("plant_step", st)
        return q1, p1

    def _run(self, name, head, rows, q0, qd0, x_c0, gains):
        n, m = self.gen.n, self.gen.m
        out = dict(q=np.zeros((rows, n)), p=np.zeros((rows, n)), u=np.zeros((rows, n)))
        out["x_c"] = np.zeros((rows, max(m, 1)))
        x0 = np.zeros(m) if x_c0 is None else x_c0
        st = self.fn[name](
            *head,
            _ptr(_vec(q0, n, "q0")),
            _ptr(_vec(np.zeros(n) if qd0 is None else qd0, n, "qd0")),
            _ptr(_vec(x0, m, "x_c0")),
            _ptr(self._gains(gains)),
            _ptr(out["q"]),
            _ptr(out["p"]),
            _ptr(out["x_c"]),
            _ptr(out["u"]),
        )
        checked(name, st)
        out["x_c"] = out["x_c"][:, :m]
        return out

    def simulate_sampled(self, rate, substeps, periods, q0, qd0=None, x_c0=None, gains=None):
        """Arrays q, p, u, x_c of (periods + 1) rows."""
        head = (float(rate), int(substeps), int(periods))
        return self._run("simulate_sampled", head, periods + 1, q0, qd0, x_c0, gains)

    def simulate_continuous(self, dt, steps, q0, qd0=None, x_c0=None, gains=None):
        """Arrays q, p, u, x_c of (steps + 1) rows."""
        return self._run(
            "simulate_continuous", (float(dt), int(steps)), steps + 1, q0, qd0, x_c0, gains
        )


def load(source, *, prefix: str | None = None) -> Compiled:
    """Generate, compile (into the cache) and load a closed loop's C code.

    ``source`` (a :class:`~armctl.cgen.ClosedLoop`) and ``prefix`` as for :func:`generate`.
    Raises :class:`CompileError` without a compiler.
    """
    if compiler() is None:
        raise CompileError("codegen: no C compiler found (set CC or install cc)")
    tmp = Path(tempfile.mkdtemp(prefix="armctl-gen-"))
    gen = generate(source, tmp, prefix=prefix)
    sources = {f.name: f.read_bytes() for f in (gen.c, gen.h)}
    lib = _library_path(gen, sources)
    where = lib.parent
    staged = _staged(gen, where)
    try:
        _refresh(where, sources)
        damaged = verify(lib) if lib.exists() else None
        if damaged is not None:
            warn_once("compiled library", lib, damaged, "compiled again")
            discard(lib)
        for _ in range(2):
            if not lib.exists():
                _build_into(lib, staged)
            try:
                return Compiled(staged, lib)
            except OSError as err:  # checked, yet not loadable (another system's library)
                warn_once("compiled library", lib, f"cannot be loaded ({err})", "compiled again")
                discard(lib)
        raise CompileError(f"codegen: the compiled library {lib} cannot be loaded")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _library_path(gen: Generated, sources: dict[str, bytes]) -> Path:
    """Where the library of these sources is kept: ``<cache>/<prefix>-<hash>/<prefix>.so``."""
    digest = hashlib.sha256(b"".join(sources.values())).hexdigest()[:16]
    return cache_dir() / f"{gen.prefix}-{digest}" / f"{gen.prefix}.so"


def _staged(gen: Generated, where: Path) -> Generated:
    """``gen`` with its sources in the cache folder ``where``."""
    return Generated(**{**gen.__dict__, "c": where / gen.c.name, "h": where / gen.h.name})


def _put(data: bytes, f) -> None:
    f.write(data)


def _refresh(where: Path, sources: dict[str, bytes]) -> None:
    """The generated sources in the cache folder, rewritten where they differ (damaged)."""
    where.mkdir(parents=True, exist_ok=True)
    for name, data in sources.items():
        target = where / name
        if not target.is_file() or target.read_bytes() != data:
            atomic_write(target, functools.partial(_put, data))


def _build_into(lib: Path, staged: Generated) -> None:
    """Compile the staged sources into ``lib`` (atomically), then write its checksum."""
    part = lib.with_name(f".{staged.prefix}.{os.getpid()}.so")
    try:
        build_shared(staged, part)
        os.replace(part, lib)
    finally:
        if part.exists():
            part.unlink()
    seal(lib)
