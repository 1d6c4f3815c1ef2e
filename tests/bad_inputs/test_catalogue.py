"""The bad-input catalogue: every case gives one readable line, a non-zero exit, no traceback."""

import contextlib
import io

import pytest
from _bad_input_cases import CASES, Case

from armctl.cli.main import main

BY_ID = {c.id: c for c in CASES}


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_catalogue_is_big_enough_and_ids_unique():
    assert len(BY_ID) == len(CASES) >= 200


@pytest.mark.parametrize("case", [c for c in CASES if c.argv], ids=lambda c: c.id)
def test_cli_one_line(case: Case, tmp_path):
    assert case.argv is not None
    code, _, err = run_cli(case.argv(tmp_path))
    assert code != 0
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("armctl: error: "), lines[0]
    assert case.message in lines[0], lines[0]


@pytest.mark.parametrize("case", [c for c in CASES if c.library], ids=lambda c: c.id)
def test_library_error_kind(case: Case, tmp_path):
    assert case.library is not None and case.exc is not None
    with pytest.raises(case.exc) as info:
        case.library(tmp_path)
    assert type(info.value) is case.exc  # the exact kind, not just a subclass
    assert "\n" not in str(info.value)
    assert case.message in str(info.value)


def test_reliability_doc_is_up_to_date():
    from make_reliability_doc import DOC, render

    assert DOC.read_text() == render(), (
        "docs/reliability.md is stale: run .venv/bin/python tests/bad_inputs/make_reliability_doc.py"
    )
