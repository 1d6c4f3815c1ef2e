"""What ``import armctl`` costs and guarantees: no JAX or matplotlib, float64 afterwards."""

import os
import subprocess
import sys
from importlib import metadata

import pytest

import armctl
import armctl.sim  # noqa: F401  (a package that computes: float64 in this process)


def _python(code: str, **env: str) -> str:
    """Run ``code`` in a fresh interpreter; its stdout (stripped).  Fails on a non-zero exit."""
    environ = {**os.environ, **env}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=environ, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_import_armctl_imports_neither_jax_nor_matplotlib():
    out = _python(
        "import sys, armctl; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('jax', 'jaxlib', "
        "'matplotlib', 'equinox', 'diffrax', 'scipy')))"
    )
    assert out == "[]"


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["list"]])
def test_the_quick_commands_import_neither_jax_nor_matplotlib(argv):
    code = (
        "import sys\n"
        "from armctl.cli.main import main\n"
        "try:\n"
        f"    main({argv!r})\n"
        "except SystemExit:\n"
        "    pass\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('jax', 'matplotlib'))\n"
        "print('imported:', heavy)\n"
    )
    lines = _python(code).splitlines()
    assert len(lines) > 1, "the command printed nothing"
    assert lines[-1] == "imported: []"


@pytest.mark.parametrize(
    "code, env",
    [
        # armctl.robots imports JAX with its first computing name (a robot class, a kernel)
        ("import armctl.robots; armctl.robots.DHRobot", {}),
        ("import armctl.hardware", {}),
        ("import jax; import armctl.sim", {}),  # JAX imported before armctl
        ("from armctl.robots import gravity_torque", {"JAX_ENABLE_X64": "0"}),
        ("import armctl; import jax; import armctl.control", {"ARMCTL_CACHE_DIR": ""}),
    ],
)
def test_every_entry_point_computes_in_float64(code, env):
    out = _python(
        code + "; import jax.numpy as jnp; import armctl; armctl.check_float64(); "
        "print(jnp.zeros(()).dtype, jnp.asarray(1.0).dtype)",
        **env,
    )
    assert out == "float64 float64"


def test_the_compilation_cache_follows_ARMCTL_CACHE_DIR_once_configured(tmp_path):
    code = (
        "import armctl; armctl.configure(); import armctl.sim, jax; "
        "print(jax.config.jax_compilation_cache_dir)"
    )
    assert _python(code, ARMCTL_CACHE_DIR=str(tmp_path)) == str(tmp_path / "xla")
    assert _python(code, ARMCTL_CACHE_DIR="") == "None"
    # configured after JAX was imported, too
    late = "import jax, armctl.sim, armctl; armctl.configure(); print(jax.config.jax_compilation_cache_dir)"
    assert _python(late, ARMCTL_CACHE_DIR=str(tmp_path)) == str(tmp_path / "xla")


def test_importing_armctl_sets_no_global_state_but_float64(tmp_path):
    code = (
        "import os; before = dict(os.environ); import armctl, armctl.scenario, jax; "
        "print(before == dict(os.environ), jax.config.jax_compilation_cache_dir, "
        "jax.config.jax_enable_x64)"
    )
    # JAX's own import sets these two when they are unset: given, only armctl could change them
    jax_own = {"TF_CPP_MIN_LOG_LEVEL": "1", "TPU_SKIP_MDS_QUERY": "1"}
    assert _python(code, ARMCTL_CACHE_DIR=str(tmp_path), **jax_own) == "True None True"


def test_top_level_names():
    assert issubclass(armctl.ArmctlError, Exception)
    armctl.check_float64()
    assert armctl.__version__ == metadata.version("armctl")
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        armctl.no_such_name  # noqa: B018


def test_check_float64_refuses_32_bit_mode():
    out = _python(
        "import armctl.robots, jax; jax.config.update('jax_enable_x64', False)\n"
        "from armctl.errors import PrecisionError\n"
        "try:\n    armctl.check_float64()\nexcept PrecisionError as e:\n    print('refused:', e)"
    )
    assert out.startswith("refused: JAX is in 32-bit mode")
