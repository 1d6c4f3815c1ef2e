"""docs/animations.md shows the sizes and times that benchmarks/animation_report.py recorded."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _report():
    spec = importlib.util.spec_from_file_location(
        "animation_report", ROOT / "benchmarks" / "animation_report.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_shows_the_record():
    report = _report()
    record = json.loads(report.RECORD.read_text(encoding="utf-8"))
    assert [r["scenario"] for r in record["rows"]] == [c[1] for c in report.CASES]
    text = report.DOC.read_text(encoding="utf-8")
    assert text.count(report.BEGIN) == 1 and text.count(report.END) == 1
    shown = report.BEGIN + text.split(report.BEGIN, 1)[1].split(report.END, 1)[0] + report.END
    assert shown == report.render(record), (
        "docs/animations.md is stale: run .venv/bin/python benchmarks/animation_report.py --no-run"
    )
