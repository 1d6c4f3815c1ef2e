"""The baselines' one rule (:mod:`.metrics_baseline`) can fail: a changed number, a missing
key and an unknown new key are differences; a metric named in ``ADDED`` is not."""

from regression.metrics_baseline import ADDED, _differences


def _diff(want, got, rtol=0.0):
    out: list[str] = []
    _differences(want, got, "s", rtol, 0.0, out)
    return out


def test_an_unchanged_record_has_no_difference():
    rec = {"a": 1.5, "b": [1.0, 2.0], "c": {"d": "x"}}
    assert _diff(rec, rec) == []


def test_a_changed_number_is_a_difference_even_in_the_last_bit():
    assert _diff({"a": 0.1}, {"a": 0.1 + 2**-56}) == [f"s.a: 0.1 -> {0.1 + 2**-56!r}"]


def test_a_missing_key_and_an_unknown_new_key_are_differences():
    assert _diff({"a": 1.0, "b": 2.0}, {"a": 1.0, "z": 3.0}) == ["s.b: missing", "s.z: new"]


def test_an_added_metric_is_not_a_difference_but_its_neighbours_still_are():
    key = next(iter(ADDED))
    assert _diff({"r": [{"a": 1.0}]}, {"r": [{"a": 1.0, key: 5.0}]}) == []
    assert _diff({"r": [{"a": 1.0}]}, {"r": [{"a": 2.0, key: 5.0}]}) == ["s.r[0].a: 1.0 -> 2.0"]


class _Result:
    def __init__(self, metrics):
        self.metrics = metrics


def _against(monkeypatch, same_host: bool, metrics: dict) -> list[str]:
    from regression import metrics_baseline as mb

    base = {"host": {"machine": "x", "isa": ["avx2"]},
            "metrics": {"max_abs_error": 0.25, "max_abs_work_check": 1.3e-14}}  # fmt: skip
    monkeypatch.setattr(mb, "baseline", lambda name, which: base)
    isa = ["avx2"] if same_host else ["avx2", "avx512f"]
    monkeypatch.setattr(mb, "host", lambda: {"machine": "x", "isa": isa})
    return mb.differences("made-up", "short", _Result(metrics))


def test_a_residual_is_bounded_on_another_host_and_exact_on_its_own(monkeypatch):
    moved = {"max_abs_error": 0.25, "max_abs_work_check": 2.1e-14}
    assert _against(monkeypatch, same_host=False, metrics=moved) == []
    assert _against(monkeypatch, same_host=True, metrics=moved) == [
        "made-up.max_abs_work_check: 1.3e-14 -> 2.1e-14"
    ]
    grown = {"max_abs_error": 0.25, "max_abs_work_check": 1e-9}  # past round-off: anywhere
    assert _against(monkeypatch, same_host=False, metrics=grown)


def test_a_result_moved_as_far_is_a_difference_on_either_host(monkeypatch):
    moved = {"max_abs_error": 0.25 + 1e-12, "max_abs_work_check": 1.3e-14}
    assert _against(monkeypatch, same_host=False, metrics=moved)
    assert _against(monkeypatch, same_host=True, metrics=moved)
