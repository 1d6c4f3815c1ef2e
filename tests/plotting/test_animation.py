"""Animations: frame times, the GIF and MP4 files, and each view (planar, 3-D, drawing).

The runs here are made up (a joint ramp, a circle of ink): what is tested is the
animation of a run, not a run; every file is small (96-128 px, a dozen frames).
"""

import numpy as np
import pytest
from PIL import Image

from armctl.contact import Ink
from armctl.errors import InputError
from armctl.plotting import (
    animate_arm,
    animate_drawing,
    at_times,
    check_animation,
    frame_times,
    is_planar,
)
from armctl.plotting._arm_drawing import arm_geometry
from armctl.references import rectilinear_field
from armctl.robots import get_robot


def ramp(n: int, t1: float = 1.0, k: int = 21):
    """Joint angles going linearly from 0 to 0.2 + 0.3 j rad over ``t1`` s."""
    t = np.linspace(0.0, t1, k)
    return t, np.outer(t / t1, 0.2 + 0.3 * np.arange(n))


def frames(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for i in range(im.n_frames):
            im.seek(i)
            out.append(np.asarray(im.convert("RGB"), dtype=int))
    return out


def test_frame_times_and_interpolation():
    assert len(frame_times(0.0, 20.0)) == 301  # a 20 s run at the defaults
    times = frame_times(0.0, 2.0, speed=2.0, fps=10)
    assert np.allclose(times, np.arange(11) * 0.2)
    odd = frame_times(0.0, 1.05, speed=1.0, fps=4)
    assert np.allclose(odd, [0, 0.25, 0.5, 0.75, 1.0, 1.05])  # the run's end is shown
    t = np.array([0.0, 1.0, 3.0])
    y = np.stack([t, 2 * t + 1], axis=-1)
    assert np.allclose(at_times(t, y, [0.5, 2.0]), [[0.5, 2.0], [2.0, 5.0]])
    with pytest.raises(InputError, match="raise --speed"):
        frame_times(0.0, 1e4, speed=0.01, fps=15)


@pytest.mark.parametrize(
    ("name", "kw", "needle"),
    [
        ("a.avi", {}, "unknown animation format (.avi)"),
        ("a", {}, "unknown animation format (no extension)"),
        ("a.gif", {"speed": -1.0}, "--speed must be a positive number"),
        ("a.gif", {"speed": float("nan")}, "--speed must be a positive number"),
        ("a.gif", {"fps": 0}, "--fps must be a whole number from 1 to 60"),
        ("a.gif", {"size": 10}, "--size must be a whole number of pixels from 64"),
    ],
)
def test_bad_knobs_are_one_error(tmp_path, name, kw, needle):
    knobs = {"speed": 1.0, "fps": 15, "size": 480, **kw}
    with pytest.raises(InputError) as info:
        check_animation(tmp_path / name, **knobs)
    assert needle in str(info.value)
    with pytest.raises(InputError, match="is a folder"):
        check_animation(tmp_path, 1.0, 15, 480)


def test_planar_gif_frames_size_and_motion(tmp_path):
    robot = get_robot("planar2")
    t, q = ramp(2)
    field = rectilinear_field(np.array([0.5, 0.0]), np.array([0.2, 0.3]), 100.0)
    path = animate_arm(robot, t, q, tmp_path / "p.gif", field=field, target=[0.2, 0.3],
                       desired=np.array([[0.5, 0.0], [0.2, 0.3]]), fps=10, size=128)  # fmt: skip
    shots = frames(path)
    assert len(shots) == len(frame_times(0.0, 1.0, 1.0, 10)) == 11
    assert shots[0].shape == (128, 128, 3)
    changed = np.any(shots[0] != shots[-1], axis=-1)
    assert 0.002 < changed.mean() < 0.5  # the arm and the stamp moved, the field did not
    with Image.open(path) as im:
        assert im.info["duration"] == 100  # ms per frame at 10 fps


def test_planar_detection():
    assert is_planar([arm_geometry(get_robot("planar3"), np.array([0.3, -0.2, 0.5]))])
    assert not is_planar([arm_geometry(get_robot("pera3"), np.array([0.3, -0.2, 0.5]))])


def test_mp4_is_an_iso_bmff_file(tmp_path):
    t, q = ramp(2)
    path = animate_arm(get_robot("planar2"), t, q, tmp_path / "p.mp4", fps=8, size=96)
    head = path.read_bytes()[:12]
    assert head[4:8] == b"ftyp" and path.stat().st_size > 1000


def test_3d_arm_with_desired_path(tmp_path):
    robot = get_robot("pera3")
    t, q = ramp(3)
    path = animate_arm(robot, t, q, tmp_path / "a.gif", desired_q=q[::-1], speed=0.5,
                       fps=4, size=128)  # fmt: skip
    shots = frames(path)
    assert len(shots) == 9
    assert np.any(shots[0] != shots[-1])


def test_drawing_lays_ink(tmp_path):
    t = np.linspace(0.0, 2.0, 401)
    ang = np.pi * t
    uv = 0.1 * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    force = np.where(t > 0.5, 1.0, 0.0)  # the pen is down from 0.5 s
    ink = Ink(t=t, uv=uv, force=force, inked=force > 0.2)
    curve = 0.1 * np.stack([np.cos(ang), np.sin(ang)], axis=-1)[:-1]
    path = animate_drawing(ink, curve, tmp_path / "d.gif", canvas_from=0.5, colour="tab:green",
                           speed=0.5, fps=3, size=128)  # fmt: skip
    shots = frames(path)
    assert len(shots) == 13
    with Image.open(path) as im:  # 3 fps: 330 or 340 ms a frame, 13 frames in 13/3 s
        durations = []
        for i in range(im.n_frames):
            im.seek(i)
            durations.append(im.info["duration"])
    assert set(durations) <= {330, 340} and abs(sum(durations) - 13000 / 3) <= 5

    def green(img):  # tab:green ink (44, 160, 44), not the canvas or the dashed curve
        return int(np.sum((img[..., 1] > img[..., 0] + 15) & (img[..., 1] > img[..., 2] + 15)))

    assert green(shots[0]) == 0 < green(shots[6]) < green(shots[-1])


def test_a_urdf_arm_moves_its_collision_shapes(tmp_path):
    from test_arm_drawing import ARM_URDF

    from armctl.robots import robot_from_urdf

    robot = robot_from_urdf(ARM_URDF)
    t = np.linspace(0.0, 1.0, 11)
    q = np.outer(t, [1.2, 0.15])  # the shoulder turns, the slide extends
    assert not is_planar([arm_geometry(robot, q[-1])])  # shapes are drawn in 3-D
    path = animate_arm(robot, t, q, tmp_path / "u.gif", speed=0.5, fps=2, size=128)
    shots = frames(path)
    assert len(shots) == 5 and np.any(shots[0] != shots[-1])
