"""Fuzzing every entry point of the generated C under ASan + UBSan (``fuzz_entry_points.c``).

A plain C driver with a seeded generator (xorshift64*: the same inputs every run) calls
each entry point of a generated controller with random finite and non-finite inputs (in
range, at the limits, huge, tiny, negative, NaN, infinite; counts and steps valid and
not), four noise levels per round.  Contract: every status is one the header lists; an
``ARMCTL_OK`` result is finite, its commands inside their limits and its angles inside the
accepted range; a refused call writes nothing; the sanitizers report nothing.  Targets:
the PERA experiment (counts through the actuation chain, the safety layer's checks) and a
torque-mode simulation.  Budget: 3000 rounds per target by default (under a second each
once built), 300,000 with ``--long``.
"""

import shutil
import subprocess
from pathlib import Path

import pytest
from _codegen_helpers import sanitizer_works

DRIVER = Path(__file__).with_name("fuzz_entry_points.c")
SANFLAGS = ("-std=c99", "-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all", "-Wall", "-Wextra", "-Werror")  # fmt: skip
MACROS = ("N", "M", "NQ", "NCMD", "NGAINS", "NRESETS", "RATE", "SUBSTEPS", "COMMAND_IS_COUNTS")
ROUNDS, LONG_ROUNDS = 3000, 300_000


def _controller(gen, folder: Path) -> Path:
    """``controller.h``/``.c`` for the driver around a generated file (as the example's
    generate.py writes them)."""
    P, U = gen.prefix, gen.prefix.upper()
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "controller.h").write_text(
        f'#include "{gen.h}"\n#define CTL(name) {P}_##name\n'
        + "".join(f"#define CTL_{k} {U}_{k}\n" for k in MACROS)
    )
    (folder / "controller.c").write_text(f'#include "{gen.c}"\n')
    return folder


@pytest.fixture(scope="module")
def targets(realtime_example, compiled, tmp_path_factory):
    """The fuzz driver built against each target, under the sanitizers."""
    tmp = tmp_path_factory.mktemp("fuzz")
    if shutil.which("cc") is None or not sanitizer_works(tmp):
        pytest.skip("no C compiler with an ASan/UBSan runtime")
    gens = {"experiment": realtime_example / "gen"}
    lib, _, _ = compiled("pera3-circle-sim")
    gens["simulation"] = _controller(lib.gen, tmp / "sim")
    out = {}
    for name, folder in gens.items():
        exe = tmp / f"fuzz-{name}"
        cmd = ["cc", *SANFLAGS, f"-I{folder}", str(DRIVER), str(folder / "controller.c"),
               "-o", str(exe), "-lm"]  # fmt: skip
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr
        out[name] = exe
    return out


def _fuzz(exe: Path, rounds: int, seed: int) -> str:
    res = subprocess.run([str(exe), str(rounds), str(seed)], capture_output=True, text=True,
                         timeout=1200)  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr[-4000:]
    assert "runtime error" not in res.stderr and "AddressSanitizer" not in res.stderr
    return res.stdout


@pytest.mark.parametrize("target", ["experiment", "simulation"])
def test_fuzz_the_entry_points(targets, target):
    table = _fuzz(targets[target], ROUNDS, 1)
    rows = {line.split()[0]: [int(x) for x in line.split()[1:]] for line in table.splitlines()}
    assert len(rows) == 11  # every entry point was called
    for name, counts in rows.items():
        assert sum(counts) == ROUNDS
        assert counts[0] > 0, f"{name}: never ARMCTL_OK: the fuzzer does not reach its work"
        assert sum(counts[1:]) > 0, f"{name}: never refused: the fuzzer is too tame"
    if target == "experiment":
        assert rows["period"][7] > 0  # ARMCTL_ENCODER_JUMP: the safety layer's check


@pytest.mark.long
@pytest.mark.parametrize("target", ["experiment", "simulation"])
def test_fuzz_the_entry_points_long(targets, target):
    _fuzz(targets[target], LONG_ROUNDS, 2)
