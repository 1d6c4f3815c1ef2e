"""What the commands share: argument groups, terminal progress, parsing, printing.

Nothing here imports JAX or matplotlib: ``armctl --help`` builds every parser from this
module and the command modules' ``add_parsers``.
"""

import argparse
import json
import sys
import time
from functools import partial
from typing import Any

from .._figure_process import start as start_figure_process
from .._io import to_jsonable
from ..errors import InputError, RunInterrupted, SafetyStop, SimulationDiverged
from ..progress import TerminalProgress

#: When the command started (this module is imported first): the wall time the user waits.
STARTED = time.perf_counter()


def terminal_progress(quiet: bool = False) -> TerminalProgress:
    """The command's progress on stderr, timed from when the command started."""
    return TerminalProgress(quiet, started=STARTED)


def add_set_argument(p: argparse.ArgumentParser, what: str = "one scenario entry") -> None:
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help=f"override {what}, the value as TOML (e.g. --set simulation.duration=5); repeatable",
    )
    p.add_argument("--allow-outside", action="store_true",
                   help="let the scenario name files outside its own folder ([robot] file, "
                   "a law's .py)")  # fmt: skip
    p.add_argument("--no-code", action="store_true",
                   help="refuse a [controller] or [reference] type that imports Python code "
                   "(for scenarios someone else wrote; also ARMCTL_NO_CODE=1)")  # fmt: skip


def load_from_args(args: argparse.Namespace, name: str | None = None):
    """The scenario a command names, with its ``--set`` overrides; the user code it imports
    is named on stderr."""
    from ..scenario import load
    from ..scenario.parts import parse_limits

    scn = load(args.scenario if name is None else name, args.overrides,
               allow_outside=getattr(args, "allow_outside", False),
               allow_code=False if getattr(args, "no_code", False) else None,
               limits=parse_limits(getattr(args, "limit", None) or []))  # fmt: skip
    for origin in scn.code:
        if not getattr(args, "quiet", False):
            print(f"armctl: {scn.name} imports code from {origin}", file=sys.stderr)
    return scn


def add_limit_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--limit", action="append", default=[], metavar="KEY=VALUE",
                   help="raise a resource limit: steps, samples, periods, memory_gib, joints, "
                   "batch, budget, members (e.g. --limit memory_gib=16); repeatable")  # fmt: skip


def add_cluster_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--cluster", nargs="?", const="local", metavar="ADDR",
                   help=f"run {what} on a Ray cluster: ray://HOST:PORT, HOST:PORT, or "
                   "nothing (or 'local') for one started on this machine; the results are "
                   "identical to a run without --cluster")  # fmt: skip


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``armctl run`` and ``armctl sweep``."""
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/NAME)")
    add_set_argument(p)
    p.add_argument("--force", action="store_true", help="overwrite results already in DIR")
    p.add_argument("--resume", action="store_true",
                   help="a sweep: reuse the runs an earlier, interrupted run of it finished in DIR")  # fmt: skip
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    add_cluster_argument(p, "a sweep's members")
    p.add_argument("--batch", type=int, metavar="B",
                   help="a sweep batched with vmap: B members per batch (default: all)")  # fmt: skip
    add_limit_argument(p)


def run_and_report(args: argparse.Namespace, scn) -> int:
    """``armctl run``/``sweep``: run, print the summary, write the figures, exit status."""
    from pathlib import Path

    from .._io import results_lock
    from ..scenario import run
    from ..scenario.parts import parse_limits

    limits = parse_limits(args.limit)
    progress = terminal_progress(args.quiet)
    out = Path(args.out) if args.out else Path("out") / scn.name
    if not args.no_plots:
        start_figure_process()  # it imports matplotlib while the scenario runs
    with results_lock(out):  # held until the figures are written too
        result = run(
            scn,
            out=out,
            progress=progress,
            cluster=args.cluster,
            resume=args.resume,
            batch=args.batch,
            force=args.force,
            limits=limits,
            throw=False,  # the summary and the figures of a run that did not complete too
        )
        print(result.summary(), flush=True)  # the numbers first: the figures take longer
        written = ["metrics.json", result.data_file]
        if not args.no_plots:
            save = partial(result.save, out, data=False, parallel=True)
            written += progress.stage("figures", save)
    print(f"wrote {out}/: {', '.join(written)}")
    progress.done()
    try:
        result.check()
    except RunInterrupted as err:
        print(f"armctl: interrupted: {err or 'the finished part is in ' + str(out)}",
              file=sys.stderr)  # fmt: skip
        return 130
    except SimulationDiverged as err:
        raise SimulationDiverged(f"{err}; partial results written to {out}") from None
    except SafetyStop as err:
        raise SafetyStop(f"{err}; results in {out}") from None
    return 0


def parse_vector(text: str, name: str, length: int | None = None):
    """``"0.1,0.2,pi/4"`` -> array; one clear error for a bad entry or length."""
    import numpy as np

    from .._safe_eval import counted, number, shown

    parts = [s for s in text.replace(" ", "").split(",")]
    if any(not s for s in parts):
        raise InputError(f"--{name}: empty entry in '{shown(text)}'")
    values = [number(s, f"--{name} entry '{shown(s)}'") for s in parts]
    if length is not None and len(values) != length:
        raise InputError(
            f"--{name}: expected {counted(length, 'value')} (one per joint), got {len(values)}"
        )
    return np.array(values, dtype=float)


def dumps(obj: Any) -> str:
    """JSON text of ``obj`` (arrays as lists, NaN as null)."""
    return json.dumps(to_jsonable(obj), indent=2)


def format_array(name: str, value: Any) -> str:
    """``name = value`` with the array printed in 6 significant digits."""
    import numpy as np

    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return f"{name} = {a:.6g}"
    text = np.array2string(a, precision=6, suppress_small=True, max_line_width=100)
    pad = " " * (len(name) + 3)
    return f"{name} = " + text.replace("\n", "\n" + pad)


def first_line(doc: str | None) -> str | None:
    """A module docstring's first line without its reST markup (for ``--help``)."""
    if not doc:
        return None
    line = doc.strip().splitlines()[0]
    return line.replace("``", "'").replace(":func:", "").replace("`", "")
