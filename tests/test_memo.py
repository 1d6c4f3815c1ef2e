"""armctl._memo: the result cache of the saturation bounds, in memory and on disk."""

import json
import os

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

import armctl
from armctl import _memo
from armctl.errors import CacheWarning
from armctl.robots import get_robot


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """An empty cache folder, and no entry in memory before or after."""
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(tmp_path / "cache"))
    _memo.clear_memory()
    yield tmp_path / "cache"
    _memo.clear_memory()


class Counter:
    """A compute function that counts its calls."""

    def __init__(self, value):
        self.value = np.asarray(value, dtype=float)
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return self.value


def _entries(folder):
    """The entries (not their checksums, :mod:`armctl._integrity`)."""
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix != ".sha256")


ROBOT = get_robot("pera3")
PARTS = (ROBOT, np.linspace(0.0, 1.0, 5), 3)
VALUE = [7.74336, 1.5696, 1.0 / 3.0]


def test_the_value_from_either_cache_is_the_computed_one(folder):
    compute = Counter(VALUE)
    first = _memo.cached("kind", PARTS, compute, 3)
    assert compute.calls == 1
    np.testing.assert_array_equal(first, VALUE)
    (path,) = _entries(folder)
    assert path.parent == folder / "kind" and path.suffix == ".json"
    # from memory
    np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
    # from disk, bit for bit (floats are written by repr)
    _memo.clear_memory()
    again = _memo.cached("kind", PARTS, compute, 3)
    assert compute.calls == 1
    assert again.tobytes() == np.asarray(VALUE).tobytes()
    # a copy: changing it changes no entry
    again[:] = 0.0
    np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)


@pytest.mark.parametrize(
    "text",
    [
        b"",
        b'{"value": [7.74336, 1.5',  # truncated
        b'{"value": [1.0, 2.0]}',  # wrong shape
        b'{"value": [[1.0, 2.0, 3.0]]}',
        b'{"value": [1.0, NaN, 3.0]}',
        b'{"value": "abc"}',
        b'{"other": [1.0, 2.0, 3.0]}',
        b"[1.0, 2.0, 3.0]",
        b"\xff\xfe\x00garbage",
    ],
)
def test_a_bad_entry_is_computed_again_and_rewritten(folder, text):
    _memo.cached("kind", PARTS, Counter(VALUE), 3)
    (path,) = _entries(folder)
    path.write_bytes(text)
    _memo.clear_memory()
    compute = Counter(VALUE)
    with pytest.warns(CacheWarning, match="computed again"):
        np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
    assert compute.calls == 1
    assert json.loads(path.read_text()) == {"value": VALUE}


def test_an_entry_that_is_a_folder_is_computed_again(folder):
    _memo.cached("kind", PARTS, Counter(VALUE), 3)
    (path,) = _entries(folder)
    path.unlink()
    path.mkdir()
    _memo.clear_memory()
    compute = Counter(VALUE)
    with pytest.warns(CacheWarning):
        np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
    assert compute.calls == 1


def test_the_key_follows_versions_numbers_and_classes(monkeypatch):
    key = _memo.digest("kind", *PARTS)[0]
    assert _memo.digest("kind", *PARTS)[0] == key  # deterministic
    assert _memo.digest("other", *PARTS)[0] != key
    with monkeypatch.context() as m:
        m.setattr(armctl, "__version__", "0.0.0+other")
        assert _memo.digest("kind", *PARTS)[0] != key
    with monkeypatch.context() as m:
        m.setattr(_memo, "_fingerprint", "edited source")
        assert _memo.digest("kind", *PARTS)[0] != key
    # one robot number, one joint limit, a dtype, the sample count
    heavier = eqx.tree_at(lambda r: r.mass, ROBOT, ROBOT.mass.at[1].add(1e-12))
    assert _memo.digest("kind", heavier, *PARTS[1:])[0] != key
    limits = eqx.tree_at(lambda r: r.joint_limits, ROBOT, ROBOT.joint_limits.at[0, 0].add(1e-9))
    assert _memo.digest("kind", limits, *PARTS[1:])[0] != key
    assert _memo.digest("kind", ROBOT, PARTS[1].astype(np.float32), 3)[0] != key
    assert _memo.digest("kind", ROBOT, PARTS[1], 4)[0] != key
    assert _memo.digest("kind", get_robot("pera3-thesis"), *PARTS[1:])[0] != key


def test_the_source_fingerprint_covers_armctl():
    assert len(_memo.source_fingerprint()) == 64


def test_an_empty_cache_dir_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("ARMCTL_CACHE_DIR", "")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    _memo.clear_memory()
    assert _memo.cache_folder("kind") is None
    compute = Counter(VALUE)
    np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
    np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
    assert compute.calls == 1  # memory still serves
    assert list(tmp_path.iterdir()) == []
    _memo.clear_memory()


def test_an_unwritable_folder_is_skipped(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(blocker / "cache"))  # cannot be created
    _memo.clear_memory()
    compute = Counter(VALUE)
    with pytest.warns(CacheWarning):
        np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
        _memo.clear_memory()
        np.testing.assert_array_equal(_memo.cached("kind", PARTS, compute, 3), VALUE)
    assert compute.calls == 2
    assert blocker.read_text() == "not a folder"
    _memo.clear_memory()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_is_skipped(tmp_path, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    monkeypatch.setenv("ARMCTL_CACHE_DIR", str(locked))
    _memo.clear_memory()
    try:
        np.testing.assert_array_equal(_memo.cached("kind", PARTS, Counter(VALUE), 3), VALUE)
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o700)
        _memo.clear_memory()


def test_a_class_from_outside_armctl_stays_in_memory(folder):
    """The source fingerprint does not cover a user's class: its results are never written,
    and two classes of one name (two versions of a user's reference) never share a key."""

    def make():
        class Reference(eqx.Module):
            offset: jnp.ndarray

        return Reference(jnp.zeros(3))

    a, b = make(), make()
    assert type(a).__qualname__ == type(b).__qualname__
    assert _memo.digest("kind", a)[0] != _memo.digest("kind", b)[0]
    compute = Counter(VALUE)
    _memo.cached("kind", (ROBOT, a), compute, 3)
    _memo.cached("kind", (ROBOT, a), compute, 3)
    assert compute.calls == 1
    assert _entries(folder) == []


def test_a_leaf_that_is_not_a_number_is_not_cached(folder):
    compute = Counter(VALUE)
    _memo.cached("kind", ([object()],), compute, 3)
    _memo.cached("kind", ([object()],), compute, 3)
    assert compute.calls == 2
    assert _entries(folder) == []
