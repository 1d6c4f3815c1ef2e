"""Write the metrics baselines of every shipped scenario (``tests/regression/baselines/``).

Run from a checkout whose numerics are the reference, e.g. before a change that must keep
them::

    .venv/bin/python tests/regression/make_metrics_baselines.py [--full] [NAME ...]

Two records per scenario: ``short`` (the shortened run of the every-scenario test, in the
default suite) and, with ``--full``, ``full`` (the scenario as shipped, under ``--long``).
Volatile keys (wall-clock times) are left out; floats are written by ``repr``, which reads
back to the same double.
"""

import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import armctl  # noqa: E402
from armctl.scenario import scenario_names  # noqa: E402
from regression.metrics_baseline import host, record_of, short_overrides  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--full", action="store_true", help="also the scenarios as shipped")
    ap.add_argument("--only-full", action="store_true")
    args = ap.parse_args(argv)
    names = args.names or scenario_names()
    out = HERE / "baselines"
    out.mkdir(exist_ok=True)
    for name in names:
        path = out / f"{name}.json"
        rec = json.loads(path.read_text()) if path.is_file() else {}
        rec.pop("machine", None)
        rec["host"] = host()
        if not args.only_full:
            r = (
                armctl.run(name, overrides=short_overrides(name), throw=False)
                if _has_throw()
                else armctl.run(name, overrides=short_overrides(name))
            )
            rec["short"] = {"overrides": short_overrides(name), "metrics": record_of(r)}
        if args.full or args.only_full:
            r = armctl.run(name, throw=False) if _has_throw() else armctl.run(name)
            rec["full"] = {"overrides": [], "metrics": record_of(r)}
        path.write_text(json.dumps(rec, indent=1, sort_keys=True) + "\n")
        print(name, "written", flush=True)
    return 0


def _has_throw() -> bool:
    import inspect

    return "throw" in inspect.signature(armctl.run).parameters


if __name__ == "__main__":
    raise SystemExit(main())
