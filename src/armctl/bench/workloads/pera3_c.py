"""Peer: :file:`pera3_c.c` (the PERA-3 circle loop written by hand in C), compiled with the
system's ``cc -O2`` into a temporary directory and called through ctypes."""

import ctypes
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from .pera3_numpy import Pera3Params

SOURCE = Path(__file__).with_name("pera3_c.c")


def load() -> ctypes.CDLL:
    cc = shutil.which("cc")
    if cc is None:
        raise RuntimeError("no C compiler (cc)")
    out = Path(tempfile.mkdtemp(prefix="armbench-c-")) / "pera3_c.so"
    cmd = [cc, "-std=gnu99", "-O2", "-shared", "-fPIC", str(SOURCE), "-o", str(out), "-lm"]
    subprocess.run(cmd, check=True, capture_output=True)
    lib = ctypes.CDLL(str(out))
    D = ctypes.POINTER(ctypes.c_double)
    lib.pera3_simulate_rk4.argtypes = [D, D, ctypes.c_double, ctypes.c_long, D]
    lib.pera3_simulate_rk4.restype = None
    return lib


def params_array(p: Pera3Params) -> np.ndarray:
    head = [p.m11, p.m11s, p.m13, p.m22, p.m33, p.v1, p.v2]
    gains = [np.asarray(g, dtype=float).reshape(3) for g in (p.alpha, p.beta, p.Kc, p.Rc)]
    return np.concatenate([head, *gains, [p.radius, p.period, p.length]])


def simulate_rk4(lib, params: np.ndarray, q0, t1: float, dt: float) -> np.ndarray:
    """q(t) at every step, shape (n + 1, 3)."""
    n = int(round(t1 / dt))
    out = np.empty((n + 1, 9))
    D = ctypes.POINTER(ctypes.c_double)
    q0 = np.ascontiguousarray(q0, dtype=float)
    lib.pera3_simulate_rk4(
        params.ctypes.data_as(D), q0.ctypes.data_as(D), float(dt), n, out.ctypes.data_as(D)
    )
    return out[:, :3]
