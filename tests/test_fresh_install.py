"""armctl installed with its runtime dependencies only (``pip install .``, no extras) runs,
from a folder outside the checkout: ``--help``, ``list``, ``robots``, ``model``, ``run`` and
``linearize`` of ``pera3-circle-sim`` (1 s), ``tune pera3-circle-sim --budget 8`` and
``bench --quick --only W1`` (armctl and its NumPy and SciPy peers).

The checkout's tracked and untracked-but-not-ignored files are copied first, so a stale
``build/`` folder or an ignored file cannot reach the wheel; pip's cache makes the install
quick after the first time.  The XLA compilation cache is a new empty folder: every command
compiles cold, as after a first install.
"""

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.long


def _sources(dest: Path) -> Path:
    """Copy the files git knows (tracked, or untracked and not ignored) to ``dest``."""
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout: nothing to install from")
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout.decode()
    for name in filter(None, listed.split("\0")):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    return dest


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float) -> str:
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}"
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc.stdout


def test_every_command_runs_after_pip_install_dot(tmp_path):
    started = time.monotonic()
    src = _sources(tmp_path / "src")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    py, armctl = venv / "bin" / "python", venv / "bin" / "armctl"
    pip = subprocess.run(
        [str(py), "-m", "pip", "install", "-q", str(src)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert pip.returncode == 0, pip.stderr[-4000:]
    installed = time.monotonic()

    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "VIRTUAL_ENV", "JAX_ENABLE_X64")
    }
    env["ARMCTL_CACHE_DIR"] = str(tmp_path / "xla")
    env["MPLBACKEND"] = "Agg"

    # the installed package, not the checkout
    where = _run([str(py), "-c", "import armctl; print(armctl.__file__)"], work, env, 120)
    assert Path(where.strip()).is_relative_to(venv)

    assert "usage: armctl" in _run([str(armctl), "--help"], work, env, 120)
    listed = _run([str(armctl), "list"], work, env, 120)
    assert "pera3-circle-sim" in listed and "planar3-se2-line" in listed

    assert "pera3" in _run([str(armctl), "robots"], work, env, 300)
    model = [str(armctl), "model", "pera3", "--q", "0.1,0.2,0.3", "--qdot", "0,0.1,0"]
    assert "M = [[" in _run(model, work, env, 300)
    one_second = ["--set", "simulation.duration=1", "--out", str(work / "run"), "-q"]
    _run([str(armctl), "run", "pera3-circle-sim", *one_second], work, env, 600)
    assert (work / "run" / "metrics.json").is_file()
    assert "stable" in _run([str(armctl), "linearize", "pera3-circle-sim"], work, env, 600)

    out = _run(
        [str(armctl), "tune", "pera3-circle-sim", "--budget", "8", "--out", str(work / "tune")],
        work,
        env,
        600,
    )
    assert "tracking" in out
    assert (work / "tune" / "tuning.json").is_file()

    bench = _run([str(armctl), "bench", "--quick", "--only", "W1"], work, env, 600)
    rows = {line.split()[0]: line for line in bench.splitlines() if line.startswith("  ")}
    assert "armctl" in rows and "skipped" not in rows["armctl"] and "failed" not in rows["armctl"]
    assert "scipy_solve_ivp" in rows  # SciPy is a runtime dependency: its peer runs too
    print(
        f"fresh install: pip {installed - started:.0f} s, "
        f"commands {time.monotonic() - installed:.0f} s"
    )
