"""Results on disk (``armctl._io``): a write is atomic, so nothing half-written is left."""

import pytest

from armctl._io import atomic_write


def test_atomic_write_leaves_no_half_file(tmp_path):
    target = tmp_path / "trajectory.npz"

    def crash(f):
        f.write(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError):
        atomic_write(target, crash)
    assert list(tmp_path.iterdir()) == []
    atomic_write(target, lambda f: f.write(b"whole"))
    with pytest.raises(OSError):
        atomic_write(target, crash)
    assert target.read_bytes() == b"whole"  # the old result survives a crashed rewrite
