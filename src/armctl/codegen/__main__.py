"""``python -m armctl.codegen SCENARIO --out DIR [--prefix NAME]``: write the generated C."""

import argparse
import sys

from ..errors import ArmctlError


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m armctl.codegen",
        description="Write a scenario's controller period and plant as C99 (one .c, one .h).",
    )
    p.add_argument("scenario", help="a shipped scenario's name or a scenario file")
    p.add_argument("--out", required=True, help="directory for <prefix>.c and <prefix>.h")
    p.add_argument("--prefix", default=None, help="C name prefix (default armctl_<scenario>)")
    args = p.parse_args(argv)
    from . import generate

    try:
        gen = generate(args.scenario, args.out, prefix=args.prefix)
    except ArmctlError as err:
        print(f"armctl: error: {err}", file=sys.stderr)
        return err.exit_code
    print(f"{gen.c}\n{gen.h}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
