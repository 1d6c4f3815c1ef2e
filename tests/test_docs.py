"""The documentation holds together: links resolve, the module table matches the tree, the
reproduction page's contents list every section, and no page or source names an issue."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
PKG = ROOT / "src" / "armctl"

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
#: a backticked path into the repository: `docs/x.md`, `src/armctl/...`, `tests/...`
CODE_PATH = re.compile(r"`((?:docs|src|tests|benchmarks)/[^`\s]+)`")


def slug(heading: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces -> '-'."""
    text = heading.replace("`", "").replace("*", "").strip().lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def headings(text: str) -> list[tuple[int, str]]:
    """(level, text) of every Markdown heading outside fenced code blocks."""
    out, fence = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and (m := re.match(r"(#{1,6}) (.*)", line)):
            out.append((len(m.group(1)), m.group(2).strip()))
    return out


def anchors(path: Path) -> set[str]:
    """The anchors of a Markdown file's headings (repeated ones get -1, -2, ... as on GitHub)."""
    seen: dict[str, int] = {}
    out = set()
    for _, h in headings(path.read_text()):
        a = slug(h)
        n = seen.get(a, 0)
        seen[a] = n + 1
        out.add(f"{a}-{n}" if n else a)
    return out


def _outside_code(text: str) -> str:
    """The text with fenced code blocks blanked (their contents are not links)."""
    return re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(doc):
    bad = []
    for target in LINK.findall(_outside_code(doc.read_text())):
        if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        dest = (doc.parent / file).resolve() if file else doc
        if not dest.exists():
            bad.append(f"{target}: no file {dest.relative_to(ROOT)}")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            bad.append(f"{target}: no heading #{anchor} in {dest.relative_to(ROOT)}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_repository_path_named_exists(doc):
    """A backticked `docs/...`, `src/...`, `tests/...` or `benchmarks/...` path names a file
    or folder that exists (globs and `file.py::test` selectors allowed)."""
    bad = []
    for name in CODE_PATH.findall(doc.read_text()):
        name = name.split("::")[0].rstrip(".,:;)")
        if any(c in name for c in "*{<…"):
            pattern = re.sub(r"\*+", "*", re.sub(r"\{[^}]*\}|<[^>]*>|…", "*", name))
            if not list(ROOT.glob(pattern)):
                bad.append(name)
        elif not (ROOT / name).exists():
            bad.append(name)
    assert not bad, f"{doc.relative_to(ROOT)} names paths that do not exist: {bad}"


def test_the_link_checker_catches_a_broken_link(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n\nsee [there](missing.md) and [here](#title) and [x](#nope)\n")
    found = [t for t in LINK.findall(page.read_text())]
    assert found == ["missing.md", "#title", "#nope"]
    assert anchors(page) == {"title"}
    assert slug("000 §5.2: the circle (Figures 5.3–5.5)") == "000-52-the-circle-figures-5355"


def _modules_in_tree() -> set[str]:
    """``armctl.X`` for every package and every top-level module under src/armctl."""
    out = {f"armctl.{p.parent.name}" for p in PKG.glob("*/__init__.py")}
    out |= {f"armctl.{p.stem}" for p in PKG.glob("*.py") if p.stem != "__init__"}
    return out


def _modules_in_design_table() -> set[str]:
    text = (ROOT / "docs" / "design.md").read_text()
    layout = text.split("## Layout", 1)[1].split("\n## ", 1)[0]
    return set(re.findall(r"^\| `(armctl[\w.]*)` \|", layout, flags=re.M))


def test_the_design_module_table_matches_the_tree():
    tree, table = _modules_in_tree(), _modules_in_design_table()
    assert tree - table == set(), f"packages/modules missing from docs/design.md: {tree - table}"
    assert table - tree == set(), f"docs/design.md names modules that do not exist: {table - tree}"


def test_the_reproduction_page_lists_every_section():
    page = ROOT / "docs" / "reproduction.md"
    text = page.read_text()
    contents = text.split("**Contents**", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"\]\(#([^)]+)\)", contents))
    sections = {slug(h) for level, h in headings(text) if level in (2, 3)}
    assert sections - listed == set(), f"sections missing from the contents: {sections - listed}"


def test_the_generated_drawing_sections_have_their_markers():
    text = (ROOT / "docs" / "reproduction.md").read_text()
    assert text.count("<!-- drawing:begin: generated by tests/drawing/make_drawing_doc.py") == 1
    assert text.count("<!-- drawing:end -->") == 1


ISSUE = re.compile(r"\bissues? #?\d+|\bissue-\d+|\bthe issue\b", re.I)
#: files of the run-layer rewrite that still name issues; each is expected to fail until
#: that work cleans it (strict: a cleaned file fails here until it leaves this list)
NOT_YET_CLEAN: set[str] = set()
SOURCES = sorted(
    p
    for top in ("src", "docs", "tests", "benchmarks")
    for p in (ROOT / top).rglob("*")
    if p.suffix in (".py", ".md", ".toml") and p.is_file()
) + [ROOT / "README.md"]


@pytest.mark.parametrize(
    "path",
    [
        pytest.param(
            p,
            marks=pytest.mark.xfail(strict=True, reason="names an issue")
            if str(p.relative_to(ROOT)) in NOT_YET_CLEAN
            else (),
        )
        for p in SOURCES
        if p.name != "test_docs.py"
    ],
    ids=lambda p: str(p.relative_to(ROOT)),
)
def test_no_issue_numbers(path):
    hits = [
        f"{i}: {line.strip()}"
        for i, line in enumerate(path.read_text().splitlines(), 1)
        if ISSUE.search(line)
    ]
    assert not hits, "\n".join(hits)
