"""Write ``docs/robots.md``: the robot-file reference from the loaders' schema, the corpus table.

    .venv/bin/python tests/robots/make_robots_doc.py      # about a minute (the corpus runs)

``tests/robots/test_robots_doc.py`` checks that the reference in the file is what the schema
gives and that every corpus arm is listed.
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent)]

from armctl.robots import _file_format  # noqa: E402

DOC = HERE.parents[1] / "docs" / "robots.md"
FRAGMENT = HERE.parents[1] / "docs" / "_fragments" / "robots_byoa.md"
BEGIN, END = (
    "<!-- reference: generated from armctl/robots/_file_format.py -->",
    "<!-- end of reference -->",
)


def reference() -> str:
    """The generated reference section (what the sync test compares)."""
    parts = [
        BEGIN,
        "### Robot TOML file: top-level keys",
        _file_format.markdown_table(_file_format.TOP),
        "### Robot TOML file: `[[joint]]` keys",
        _file_format.markdown_table(_file_format.JOINT),
        'Any number may be a safe arithmetic expression in quotes (`"pi/2"`, `"1.48e-3 * 62.6111**2"`).',
        "### URDF: what is read",
        _file_format.markdown_table(_file_format.URDF),
        "### URDF import options (`load_urdf(path, ...)`, `robot_from_urdf(text, source, ...)`)",
        _file_format.markdown_table(_file_format.IMPORT_OPTIONS),
        END,
    ]
    return "\n\n".join(parts)


def corpus_table() -> str:
    import pinocchio as pin
    from _corpus import CORPUS, QUANTITIES, compare, package_root

    root = package_root()
    rows = [
        "| arm | file | tip | n | " + " | ".join(QUANTITIES) + " |",
        "|---|---|---|---|" + "---|" * len(QUANTITIES),
    ]
    for file, tip, what in CORPUS:
        robot, worst = compare(pin, root / file, tip, n=100)
        errs = " | ".join(f"{worst[k]:.1e}" for k in QUANTITIES)
        rows.append(f"| {what} | `{file}` | `{robot.tip_link}` | {robot.n} | {errs} |")
    return "\n".join(rows)


def main() -> None:
    text = FRAGMENT.read_text()
    text = text.replace("{{REFERENCE}}", reference()).replace("{{CORPUS}}", corpus_table())
    DOC.write_text(text)
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
