"""docs/performance.md shows the records that benchmarks/record_tables.py renders."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _table():
    spec = importlib.util.spec_from_file_location(
        "record_tables", ROOT / "benchmarks" / "record_tables.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_shows_the_records():
    table = _table()
    text = table.DOC.read_text(encoding="utf-8")
    for (begin, end), render in table.BLOCKS:
        assert text.count(begin) == 1 and text.count(end) == 1
        shown = begin + text.split(begin, 1)[1].split(end, 1)[0] + end
        assert shown == render(), (
            "docs/performance.md is stale: run .venv/bin/python benchmarks/record_tables.py"
        )


def test_a_changed_record_makes_the_page_stale(tmp_path):
    table = _table()
    title, names = table.SETS[-1]
    rec = (table.RECORDS / f"{names[0]}.json").read_text()
    (tmp_path / f"{names[0]}.json").write_text(rec.replace('"median_s": 0.', '"median_s": 9.', 1))
    table.RECORDS = tmp_path
    assert table.render([(title, names[:1])]) != _table().render([(title, names[:1])])
