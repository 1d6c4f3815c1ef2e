"""Shared test set-up: armctl enables float64 on import; keep XLA to one thread per worker;
armctl's caches (compilation, bounds, generated C) in a folder of the system's temporary
folder, not in ~/.cache, unless ARMCTL_CACHE_DIR says where.

The session is strict: JAX promotes no dtype implicitly ("strict") and broadcasts no rank
implicitly ("raise"), and warnings are errors (pyproject's ``filterwarnings``, with its
listed exceptions).  These settings reach this process only; the ``armctl`` commands the CLI
tests start run with JAX's defaults.  With ``ARMCTL_STRICT_TYPES=1`` (``make test-strict``)
every jaxtyping annotation in armctl is also checked at run time (and while tracing)."""

import os
import tempfile

os.environ.setdefault(
    "XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
)
os.environ.setdefault("MPLBACKEND", "Agg")
# One folder per user, kept between sessions so that the compilation cache stays warm
os.environ.setdefault(
    "ARMCTL_CACHE_DIR", os.path.join(tempfile.gettempdir(), f"armctl-tests-{os.getuid()}")
)

# The suite compiles each program once; keeping every one of them with jax.export as well
# would add about 8 % to a run with empty caches.  tests/test_programs.py switches the
# program cache on for its own tests.
os.environ.setdefault("ARMCTL_PROGRAM_CACHE", "0")

import jax  # noqa: E402
import pytest  # noqa: E402

if os.environ.get("ARMCTL_STRICT_TYPES") == "1":
    # before armctl is imported: the hook decorates the functions and classes of the modules
    # it imports from now on
    from jaxtyping import install_import_hook  # noqa: E402

    install_import_hook("armctl", "_strict_types.typechecker")

import armctl  # noqa: E402

jax.config.update("jax_numpy_dtype_promotion", "strict")
jax.config.update("jax_numpy_rank_promotion", "raise")

# the suite keeps XLA's compiled programs between its processes, as the command line does
armctl.configure()


def pytest_addoption(parser):
    parser.addoption(
        "--long",
        action="store_true",
        default=False,
        help="also run the tests marked 'long' (full reproduction runs, minutes each)",
    )


def pytest_collection_modifyitems(config, items):
    """'long' tests run with --long (or ARMCTL_LONG_TESTS=1): they keep the default suite
    under its 10-minute budget on 2 cores; their results are in docs/reproduction.md."""
    if config.getoption("--long") or os.environ.get("ARMCTL_LONG_TESTS") == "1":
        return
    skip = pytest.mark.skip(reason="long reproduction run: pass --long to include it")
    for item in items:
        if "long" in item.keywords:
            item.add_marker(skip)
