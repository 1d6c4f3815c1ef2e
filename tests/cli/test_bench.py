"""``armctl bench``: argument errors, the JSON output and the table (on a fake suite; the
harness itself is tests/bench/test_harness.py)."""

import json

import pytest

from armctl.cli.main import main
from bench._fake_suite import fake_suite, is_stats


@pytest.mark.parametrize(
    "argv, text",
    [
        (["bench", "--only", "W99"], "unknown workload W99"),
        (["bench", "--only", ","], "unknown workload"),
        (["bench", "--quick", "extra"], "unrecognized arguments"),
        (["bench", "--jsn"], "unrecognized arguments"),
    ],
)
def test_bad_arguments_give_one_line(argv, text, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code != 0
    assert err.startswith("armctl: error:") and text in err and err.count("\n") == 1


def test_cli_json_is_one_object(monkeypatch, capsys):
    import armctl.bench._report as report

    monkeypatch.setattr(report, "find_suite", lambda: fake_suite())
    assert main(["bench", "--quick", "--json", "--only", "W1,W7"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"W1", "W7", "meta"}
    assert is_stats(out["W1"]["armctl"]) and is_stats(out["W7"]["peer"]["n10"])


def test_cli_table_and_a_disagreeing_peer(monkeypatch, capsys):
    import armctl.bench._report as report

    monkeypatch.setattr(report, "find_suite", lambda: fake_suite(peer_offset=1.0))
    assert main(["bench", "--quick", "--only", "W2"]) == 0
    text = capsys.readouterr().out
    assert "W2" in text and "disagrees" in text
