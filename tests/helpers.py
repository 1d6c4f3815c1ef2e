"""What the tests share: named tolerances, each with its reason, and the command-line runner.

A tolerance here is for one kind of comparison; a test that needs another value names its
own, in its file, with a one-line reason.  A shared name holds the tightest value every test
that uses it passes: none was loosened to merge two names.
"""

import contextlib
import io

__all__ = [
    "ACCUMULATED_ROUNDOFF",
    "ALGEBRAIC",
    "ASCENT_BOUND_TOL_NM",
    "COUNTS_TOL",
    "FD",
    "INTEGRATION",
    "ROUNDOFF",
    "assert_one_line_error",
    "printed",
    "rounded",
    "run_main",
    "significant",
]

# -- tolerances of a kind of computation, tightest first --------------------------------------

#: A handful of float64 operations on numbers of order one: a few units in the last place
#: (2.2e-16 each), absolute or relative.
ROUNDOFF = 1e-15
#: Round-off accumulated over a few hundred operations (a kinematic chain, a mass matrix of
#: a few links, a field evaluated through rotations).
ACCUMULATED_ROUNDOFF = 1e-13
#: One quantity along two routes that agree in exact arithmetic (a closed form against
#: autodiff, a matrix identity, an eigen- or linear solve, a batch against single runs).
ALGEBRAIC = 1e-12
#: A central difference on a smooth function of order one, its step balancing truncation
#: (h^2 |f'''| / 6) against round-off (eps |f| / h): both about 1e-10 or below.
FD = 1e-9
#: Two integrations of one ODE at tight tolerances, or a quantity one conserves (energy, a
#: storage function's increase) over a second or so of a run.
INTEGRATION = 1e-8

# -- tolerances of one kind of quantity ------------------------------------------------------

#: N m: a torque bound found by the projected ascent (the Newton ascent converges to
#: round-off, the gradient ascent it replaced to about 1e-12 N m) against the exact
#: maximum, a sum of link coefficients.
ASCENT_BOUND_TOL_NM = 1e-9
#: Motor counts, real numbers of order 1e4 from the chain's polynomials, from the same
#: arithmetic compiled in two programs (observed: 1e-11 counts); far below one count.
COUNTS_TOL = 1e-6


# -- a number written with a few digits -----------------------------------------------------


def printed(decimals: int) -> float:
    """The tolerance on a number printed with ``decimals`` decimals (a thesis's table, a value
    written down from a run): one unit of its last digit, twice what its rounding leaves."""
    return float(f"1e-{decimals}")


def rounded(decimals: int) -> float:
    """The tolerance on a number rounded to ``decimals`` decimals: half a unit of its last
    digit, what the rounding leaves."""
    return float(f"5e-{decimals + 1}")


def significant(digits: int) -> float:
    """The relative tolerance on a number printed with ``digits`` significant digits: one
    unit of its last digit relative to its first, twice what its rounding leaves."""
    return float(f"1e-{digits - 1}")


# -- the command line ------------------------------------------------------------------------


def run_main(args: list[str]) -> tuple[int, str, str]:
    """``armctl ARGS`` in this process: (exit code, stdout, stderr)."""
    from armctl.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def assert_one_line_error(code: int, err: str, *needles: str) -> None:
    """A non-zero exit with one ``armctl: error:`` line holding every needle, no traceback."""
    assert code != 0
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("armctl: error: ")
    for n in needles:
        assert n in lines[0], lines[0]
