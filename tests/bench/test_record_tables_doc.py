"""docs/performance.md shows the W8 records that benchmarks/studio_table.py renders."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _table():
    spec = importlib.util.spec_from_file_location(
        "studio_table", ROOT / "benchmarks" / "studio_table.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_shows_the_records():
    table = _table()
    text = table.DOC.read_text(encoding="utf-8")
    assert text.count(table.BEGIN) == 1 and text.count(table.END) == 1
    shown = table.BEGIN + text.split(table.BEGIN, 1)[1].split(table.END, 1)[0] + table.END
    assert shown == table.render(), (
        "docs/performance.md is stale: run .venv/bin/python benchmarks/studio_table.py"
    )


def test_a_changed_record_makes_the_page_stale(tmp_path):
    table = _table()
    title, names = table.SETS[-1]
    rec = (table.RECORDS / f"{names[0]}.json").read_text()
    (tmp_path / f"{names[0]}.json").write_text(rec.replace('"median_s": 0.', '"median_s": 9.', 1))
    table.RECORDS = tmp_path
    assert table.render([(title, names[:1])]) != _table().render([(title, names[:1])])
