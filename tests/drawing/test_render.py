"""The drawing's picture: a canvas with its metrics in the title."""

import numpy as np

from armctl.contact import Ink
from armctl.drawing import drawing_figure


def _ink(inked: bool) -> Ink:
    t = np.linspace(0.0, 1.0, 50)
    uv = np.stack([0.1 * np.cos(2 * np.pi * t), 0.1 * np.sin(2 * np.pi * t)], axis=-1)
    force = np.full_like(t, 1.0 if inked else 0.0)
    return Ink(t=t, uv=uv, force=force, inked=force > 0.2)


def test_a_run_that_drew_nothing_reads_n_a_from_a_saved_record():
    """A record read back from metrics.json holds the NaN Chamfer distance of an empty
    drawing as null; the picture says n/a rather than failing."""
    curve = _ink(True).uv
    metrics = {"coverage": 0.0, "coverage_loose": 0.0, "chamfer_m": None,
               "force_mean_n": 0.0, "force_std_n": 0.0, "force_max_n": 0.0}  # fmt: skip
    fig = drawing_figure(_ink(False), curve, metrics, title="plain, +4 mm")
    title = fig.axes[0].get_title()
    assert "Chamfer n/a" in title and "drawn 0 %" in title


def test_the_title_gives_the_numbers_of_a_drawing():
    metrics = {"coverage": 0.98, "coverage_loose": 1.0, "chamfer_m": 4.2e-4,
               "force_mean_n": 1.02, "force_std_n": 0.08, "force_max_n": 1.6}  # fmt: skip
    title = drawing_figure(_ink(True), _ink(True).uv, metrics).axes[0].get_title()
    assert "drawn 98 % (100 % in 1 cm), Chamfer 0.4 mm" in title
    assert "F 1.02 ± 0.08 N (max 1.6)" in title
