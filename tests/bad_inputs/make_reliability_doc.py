"""Write ``docs/reliability.md`` from the bad-input catalogue.

    .venv/bin/python tests/bad_inputs/make_reliability_doc.py

Runs every case of ``_bad_input_cases.CASES`` (all fail before any simulation, in a few
seconds) and records what was tried and the message it gets.  ``test_catalogue.py``
checks that the committed file is what this script writes.
"""

import contextlib
import io
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bad_input_cases import CASES, Case  # noqa: E402

from armctl.cli.main import main  # noqa: E402

DOC = Path(__file__).resolve().parents[2] / "docs" / "reliability.md"
#: The installed package's folder (a checkout's src/armctl, or site-packages/armctl).
PACKAGE = Path(__import__("armctl").__file__).resolve().parent


def _message(case: Case) -> tuple[str, str]:
    """(what it gets, how): the CLI's stderr line, else the library's exception."""
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        if case.argv is not None:
            err = io.StringIO()
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
                code = main(case.argv(tmp))
            text, how = err.getvalue().strip(), f"exit {code}"
        else:
            assert case.library is not None
            try:
                case.library(tmp)
            except Exception as exc:  # noqa: BLE001 - recorded, the test checks the kind
                text, how = f"{type(exc).__name__}: {exc}", "library"
            else:  # pragma: no cover
                text, how = "(no error)", "library"
        return text.replace(str(tmp), "<tmp>").replace(str(PACKAGE), "<armctl>"), how


def _cell(text: str) -> str:
    return "`" + text.replace("|", "\\|").replace("`", "'") + "`"


ROOT = Path(__file__).resolve().parents[2]

#: (title, introduction, test files) of the sections listed from the suite itself
SECTIONS = (
    (
        "Faults in the loop",
        "Each fault is injected through the hardware interface (a wrapping backend or a "
        "controller), detected by the safety layer or the loop, logged with its time, and "
        "answered as documented in `armctl.hardware._safety`: *hold* (the original PD law of "
        "Table 3.8 plus gravity at the angles of that instant) for sensor dropouts (3 in a "
        "row), a frozen encoder, a non-finite controller output and the watchdog; *safe stop* "
        "(the same hold at the reading clipped into range) for an end stop, an encoder jump "
        "and a count overflow; saturation and single deadline misses are logged only.  "
        "Nothing non-finite is ever written to the boards.",
        (
            "tests/hardware/test_faults.py",
            "tests/hardware/test_loop.py",
            "tests/hardware/test_interface.py",
        ),
    ),
    (
        "Random fault schedules",
        "A property test of the whole hardware path (hypothesis, derandomized): each example "
        "is a schedule of up to 5 faults at random periods of a 140-period run at 200 Hz "
        "(0.7 s, the first period included): sensor dropouts (1-5 periods), NaN or infinite "
        "counts, huge counts (10^4 to 10^308, either sign), encoder jumps, frozen encoders, a "
        "controller that returns NaN from some period on, and late periods (1-12, each 1.5 "
        "periods late, on a virtual clock) that expire the watchdog.  The saturated PBC "
        "(5.9) tracks the circle on the simulated PERA.  Whatever the schedule, every count "
        "written is finite and inside its board's limit (3.11)/(3.12), every applied torque "
        "is inside the chain's limits and (3.14)/(5.39) as printed, and a start-up reading "
        "that fails the sensor checks (NaN, infinite, beyond the counter) writes nothing "
        "(SafetyStop).  Budget: 30 schedules, 15-40 s on a shared 2-core machine; `ARMCTL_FUZZ_SCALE=N` "
        "runs N times as many.  Before the start-up reading was checked, a NaN count there "
        "was the hold target and NaN was written in every period.",
        ("tests/hardware/test_fault_schedules.py",),
    ),
    (
        "Nothing lost",
        "Sweep members are saved as each finishes (`OUT/members/NNN/`, atomic writes); an "
        "interruption or a failing member keeps the others, the command says what was lost, "
        "and `armctl run --resume` finishes the rest.  Ctrl-C in the hardware loop stops the "
        "arm and keeps every finished period.",
        ("tests/cli/test_nothing_lost.py", "tests/cli/test_run.py"),
    ),
    (
        "Sweeps that diverge",
        "A sweep never hides a member that diverged: on every path (one vmapped batch, "
        "`--batch 1`, member by member, on a cluster: the same units of work) the member's "
        'record says `status: "diverged"`, when and why, and every other number or flag of '
        "it is null, so no ranking of the members can pick it; the sweep's status is "
        "`incomplete`, `Result.check()` raises `SweepIncomplete` and the command exits 2 with "
        "one line naming the member.  The property test drives the integrator by a stand-in "
        "(each member's fate in its gains: NaN, infinite, or beyond the limits from any "
        "sample); the catalogue case `sweep-member-diverges` is the same on the real one.",
        ("tests/properties/test_sweep_divergence.py",),
    ),
    (
        "Kept artefacts",
        "Every artefact armctl keeps on disk (traced programs, bound values, compiled C "
        "libraries) has a SHA-256 checksum beside it (`X.sha256`), written after the artefact "
        "and checked before it is used; one that is missing, cut short, emptied or changed "
        "(same size) is rebuilt, and a `CacheWarning` says so once.  The threat is "
        "corruption: a full disk, a killed process, a copy that stopped, bit rot, an "
        "accidental edit (a truncated library loaded as it is killed the process with "
        "SIGBUS; a kept program with one constant changed gave other numbers without a word).  "
        "A local attacker who can rewrite both an artefact and its checksum is out of scope: "
        "the checksum is no signature, and the cache folder is as trusted as armctl's own "
        "source.  JAX's compilation cache (`$ARMCTL_CACHE_DIR/xla`) stays JAX's: armctl does "
        "not check it, and survives its corruption (JAX compiles again).",
        ("tests/test_integrity.py",),
    ),
    (
        "Generated C entry points",
        "Every entry point of a generated controller checks its inputs and returns a status "
        "code that its header lists (non-finite values; a period, step or 1/rate outside "
        "(0, 1] s; counts below 1; angles beyond the joint limits plus 1 rad, or +-100 rad "
        "where the arm declares none; gains declared positive; for a PERA experiment the "
        "safety layer's end-stop and encoder-jump checks); on any status but `ARMCTL_OK` "
        "nothing is written and `examples/realtime_c` latches the hold law.  The fuzz target "
        "(`fuzz_entry_points.c`, a seeded xorshift generator, ASan + UBSan) calls each with "
        "random finite and non-finite inputs: no OK status with a non-finite or out-of-range "
        "output, no refused call that writes; 300,000 rounds per target with `--long`.",
        ("tests/codegen/test_entry_point_checks.py", "tests/codegen/test_fuzz_entry_points.py"),
    ),
    (
        "Public arguments",
        "Every argument of `armctl.run`, `armctl.load`, `Result.save` and "
        "`armctl.tuning.tune` of the wrong type or value is one `InputError` line before "
        "anything runs (a string `overrides` is not read character by character; a partial "
        "`limits` dict keeps the other defaults).",
        ("tests/scenario/test_public_arguments.py",),
    ),
    (
        "Arms from the wild",
        "Prismatic DH rows, one meaning of a gear ratio's sign in both loaders, the choices "
        "a loader makes said aloud, and the kinematics-only way from `armctl model`.",
        ("tests/robots/test_arms_from_the_wild.py",),
    ),
    (
        "Invariants",
        "Property tests (hypothesis, derandomized) on random robots and states, and the "
        "identities on every built-in robot.",
        ("tests/properties/test_invariants.py", "tests/robots/test_dynamics_identities.py"),
    ),
    (
        "Cross-checks against independent engines",
        "Pinocchio (a model built from the description with NumPy) and MuJoCo (armctl's URDF "
        "export, or Barrett's files in `../shared/robots/wam/`, loaded by MuJoCo's parser).",
        (
            "tests/robots/test_pinocchio_crosscheck.py",
            "tests/robots/test_wam_crosscheck.py",
            "tests/robots/test_mujoco_crosscheck.py",
        ),
    ),
    (
        "No code from data",
        "Numbers in data files may be safe arithmetic expressions (`armctl._safe_eval`); "
        "everything else is refused, and results are written only under `--out`.",
        ("tests/scenario/test_data_only.py",),
    ),
    (
        "Files from elsewhere",
        "A scenario names only files under its own folder (links followed; a scenario given "
        "as a dict: under the current folder) unless the caller passes "
        "`load_scenario(..., allow_outside=True)`; the refusal is the same line whether the "
        "other file exists or not, and nothing of it is read.  TOML nested deeper than the "
        "parser's recursion, tables or lists nested deeper than 32 levels, control "
        "characters (escape codes, carriage returns) in a description or a sweep label, and "
        "a phase that starts at or after the end of the run are one-line errors; names "
        "echoed in errors are escaped.",
        ("tests/scenario/test_untrusted_files.py",),
    ),
    (
        "Fuzzing",
        "Hypothesis fuzzing of the loaders (`tests/properties/test_fuzz_loaders.py`, in the "
        "default suite): shipped scenarios as dicts with 1-4 random edits (values of every "
        "TOML type and None, dates, deep lists and tables, key and type names the schema "
        "knows, hostile strings) through `scenario_from_dict`; shipped scenario files with "
        "1-4 edits of lines, characters, numbers or bytes (now and then not UTF-8) through "
        "`load_scenario`; random `--set` overrides; the shipped robot files with 1-3 edited "
        "lines through `load_robot_file`; random text and random grammar trees (every "
        "function with 0-3 arguments) through the expression evaluator.  Contract: each "
        "example returns or raises one `ArmctlError` line, no other exception, no Python "
        "warning on stderr, none runs longer than 20 s (a timer interrupts it) or than the "
        "5 s hypothesis deadline.  The budget is fixed and derandomized (the counts below, "
        "about 10 s on one core); a longer run: `ARMCTL_FUZZ_SCALE=100 "
        "ARMCTL_FUZZ_RANDOM=1 .venv/bin/python -m pytest -p no:xdist "
        "tests/properties/test_fuzz_loaders.py` (100 times the examples, fresh ones each "
        "run).  What it found, fixed: a function called with a wrong number of arguments "
        "was a TypeError (`asin()`); `--set` text with a carriage return or escape codes was "
        "echoed raw into the error line; an integer of more than 4300 digits (a TOML file, "
        "a `--set` value or a dict) was a ValueError from Python's int-to-text limit; `1if` "
        "made Python print a SyntaxWarning, a second stderr line.  Found and open (the robot "
        "loader): an inertia of 1e308 overflows to inf and `numpy.linalg.eigvalsh` raises "
        "LinAlgError (a longer run, scale 15).  Found by hand beside the fuzzers, fixed: "
        "`abs(...)` failed on floats (the math module has no `abs`), a 100,000-term sum was "
        "a RecursionError, a 100,000-deep unary minus a MemoryError, a dict key that is not "
        "a string an AttributeError, a 5000-character file name an OSError.",
        ("tests/properties/test_fuzz_loaders.py",),
    ),
)


def resource_limits() -> tuple[str, ...]:
    """The resource limits, the numbers from :data:`armctl.scenario.LIMITS`."""
    from armctl.scenario import LIMITS

    est = (
        "estimated from the resolved scenario before anything is compiled; one "
        "ResourceLimit line with what was asked, the estimate and the limit; "
        "`--limit KEY=VALUE` raises it"
    )
    return (
        "## Resource limits",
        "",
        "| input | limit | what it gets |",
        "|---|---|---|",
        "| a safe expression | 1000 characters, nesting depth 100 | one InputError line |",
        "| a scenario's tables and lists | nesting depth 32; TOML the parser cannot nest | "
        "one ScenarioError line |",
        "| a `--set` value | TOML the parser cannot nest | one ScenarioError line |",
        f"| a run's integrator steps (`duration`/`dt`, or `duration` x `rate` x `substeps`) | "
        f"{LIMITS['steps']:.3g} (`steps`) | {est} |",
        f"| a run's saved samples | {LIMITS['samples']:.3g} (`samples`) | {est} |",
        f"| an experiment's loop periods (`duration` x `rate`) | {LIMITS['periods']:.3g} "
        f"(`periods`) | {est} |",
        f"| the memory of a run's arrays (all members of a batch) | {LIMITS['memory_gib']:g} GiB "
        f"(`memory_gib`) | {est} |",
        f"| a robot's joints | {LIMITS['joints']:g} (`joints`) | {est} |",
        f"| `armctl tune --batch`, `--budget` | {LIMITS['batch']:g}, {LIMITS['budget']:.3g} "
        f"(`batch`, `budget`) | {est} |",
        f"| a `[sweep]`'s values | {LIMITS['members']:.3g} (`members`) | counted before any "
        "member is made (each distinct robot is then built once); one ResourceLimit line; "
        "`--limit members=...` raises it |",
        "| a long run | progress | a fixed-step run of at least 100,000 steps reports the time "
        "it reached from inside its compiled loop (a terminal shows it); the stage line says "
        "its steps |",
        "| a non-finite `duration`, `dt` or `rate` | refused | one ResourceLimit line |",
        "| a URDF's joint cycle, an undeclared or missing link | refused while the tree is "
        "read | one DescriptionError line (nothing loops) |",
        "| a results folder another run writes into | its lock (`.armctl.lock`, the writer's "
        "process id; another thread of the same process is refused too) | one InputError "
        "line; a lock whose process is gone (killed) is taken over; every way out of a run "
        "releases it |",
        "| a folder holding another run's results | `Result.save(folder)` | one InputError "
        "line unless `force=True` (the folder the result ran or was saved into is its own) |",
        "",
    )


def _value(node, module: dict) -> float:
    """A number written in a test module: a literal, a module constant or their product;
    a value read from the environment counts as its default scale, 1."""
    import ast

    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return node.value
    if isinstance(node, ast.Name) and node.id in module:
        return _value(module[node.id], module)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult):
        return _value(node.left, module) * _value(node.right, module)
    return 1


def _cases(fn, module: dict) -> int:
    """How many cases a test function runs: the product of its parametrize lists."""
    import ast

    count = 1
    for dec in fn.decorator_list:
        if isinstance(dec, ast.Call) and getattr(dec.func, "id", "") == "fuzz_settings":
            count *= int(_value(dec.args[0], module))  # a fuzzing budget
            continue
        settings = module.get(dec.id) if isinstance(dec, ast.Name) else dec
        if isinstance(settings, ast.Call) and getattr(settings.func, "id", "") == "settings":
            for kw in settings.keywords:  # hypothesis: its number of examples
                if kw.arg == "max_examples":
                    count *= int(_value(kw.value, module))
        if not (isinstance(dec, ast.Call) and getattr(dec.func, "attr", "") == "parametrize"):
            continue
        arg = dec.args[1] if len(dec.args) > 1 else None
        if isinstance(arg, ast.Name):
            arg = module.get(arg.id)
        if isinstance(arg, (ast.List, ast.Tuple, ast.Set)):
            count *= len(arg.elts)
        elif isinstance(arg, ast.Dict):
            count *= len(arg.keys)
        elif isinstance(arg, ast.ListComp) and isinstance(arg.generators[0].iter, ast.Name):
            src = module.get(arg.generators[0].iter.id)
            count *= len(getattr(src, "elts", None) or getattr(src, "keys", None) or [1])
    return count


def _tests(path: Path) -> list[tuple[str, int, str]]:
    """(name, cases, first docstring line) of each test function in a test file."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    module = {
        t.id: node.value
        for node in tree.body
        if isinstance(node, ast.Assign)
        for t in node.targets
        if isinstance(t, ast.Name)
    }
    out = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
            doc = (ast.get_docstring(node) or "").strip().split("\n\n")[0].replace("\n", " ")
            what = doc or node.name[5:].replace("_", " ")
            out.append((node.name, _cases(node, module), what))
    return out


def _suite_sections() -> list[str]:
    lines: list[str] = []
    for title, intro, files in SECTIONS:
        rows = [(f, *t) for f in files for t in _tests(ROOT / f)]
        total = sum(r[2] for r in rows)
        lines += [f"## {title}", "", f"{total} cases in {len(rows)} tests.  {intro}", ""]
        lines += ["| test | cases | what it checks |", "|---|---|---|"]
        lines += [f"| `{Path(f).name}::{name}` | {n} | {what} |" for f, name, n, what in rows]
        lines.append("")
    return lines


def render() -> str:
    areas: dict[str, int] = {}
    for c in CASES:
        areas[c.area] = areas.get(c.area, 0) + 1
    lines = [
        "# Reliability",
        "",
        "Generated by `tests/bad_inputs/make_reliability_doc.py` from the test suite; "
        "do not edit by hand.",
        "",
        "## Bad input",
        "",
        f"{len(CASES)} cases in `tests/bad_inputs/_bad_input_cases.py`, checked by "
        "`tests/bad_inputs/test_catalogue.py`: each command line exits non-zero with exactly "
        "one `armctl: error: ...` line on stderr and no traceback; where a library call "
        "reaches the same mistake, it raises the exception class named here "
        "(from `armctl.errors`).  `<tmp>` is the test's temporary folder, `<armctl>` the "
        "installed package's folder.",
        "",
        "| area | cases |",
        "|---|---|",
        *(f"| {a} | {n} |" for a, n in areas.items()),
        "",
        "| id | what was tried | kind | what it gets |",
        "|---|---|---|---|",
    ]
    for c in CASES:
        text, how = _message(c)
        kind = how if c.exc is None else f"{how}; {c.exc.__name__}"
        lines.append(f"| {c.id} | {_cell(c.tried)} | {kind} | {_cell(text)} |")
    lines += ["", *_suite_sections(), *resource_limits()]
    return "\n".join(lines)


if __name__ == "__main__":
    DOC.write_text(render())
    print(f"wrote {DOC} ({len(CASES)} cases)")
