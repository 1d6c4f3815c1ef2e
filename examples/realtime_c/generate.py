"""Generate a scenario's C files for the example: ``python generate.py SCENARIO OUTDIR``.

Writes ``OUTDIR/<prefix>.{c,h}`` (armctl.codegen.generate) and two small files that let
``main.c`` stay the same for every scenario: ``controller.h`` (the generated header plus
``CTL(name)`` for the prefixed names) and ``controller.c`` (includes the generated source).
"""

import sys
from pathlib import Path

from armctl import codegen


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print("usage: python generate.py SCENARIO OUTDIR", file=sys.stderr)
        return 2
    out = Path(argv[2])
    gen = codegen.generate(argv[1], out)
    P, U = gen.prefix, gen.prefix.upper()
    (out / "controller.h").write_text(
        f'#include "{gen.h.name}"\n'
        f"#define CTL(name) {P}_##name\n"
        + "".join(
            f"#define CTL_{k} {U}_{k}\n"
            for k in (
                "N",
                "M",
                "NQ",
                "NCMD",
                "NGAINS",
                "NRESETS",
                "RATE",
                "SUBSTEPS",
                "COMMAND_IS_COUNTS",
            )
        )
    )
    (out / "controller.c").write_text(f'#include "{gen.c.name}"\n')
    print(f"{gen.c}  {gen.h}  ({gen.statements} statements)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
