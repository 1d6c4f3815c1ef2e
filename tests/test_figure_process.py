"""Figures saved partly by a helper process: the same files, and none lost if it fails."""

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from armctl import _figure_process as fp


def _figures(k: int = 4) -> dict:
    rng = np.random.default_rng(0)
    out = {}
    for i in range(k):
        fig = Figure(figsize=(3, 2), dpi=60, layout="constrained")
        FigureCanvasAgg(fig)
        for ax in fig.subplots(i + 1, 1, squeeze=False)[:, 0]:
            ax.plot(rng.standard_normal(50))
        out[f"f{i}.png"] = fig
    return out


@pytest.fixture
def saved_here(monkeypatch):
    """The paths this process saves itself (the helper's saves are not seen here)."""
    seen: list[str] = []
    own = fp.save_figure

    def record(fig, path):
        seen.append(path.name)
        own(fig, path)

    monkeypatch.setattr(fp, "save_figure", record)
    return seen


def _serial(figures, folder):
    """The figures saved one after the other here (a figure saved twice can differ: its
    constrained layout starts from the first one's)."""
    folder.mkdir()
    for name, fig in figures.items():
        fig.savefig(folder / name)
    return {name: (folder / name).read_bytes() for name in figures}


def test_the_helper_saves_its_share_and_the_files_are_the_same(tmp_path, saved_here):
    want = _serial(_figures(), tmp_path / "serial")
    figures = _figures()
    mine, theirs = fp._split(figures)
    assert mine and theirs and set(mine) | set(theirs) == set(figures)
    (tmp_path / "p").mkdir()
    assert fp.save_figures(figures, tmp_path / "p") == list(figures)
    assert sorted(saved_here) == sorted(mine)  # the rest came from the helper
    assert {n: (tmp_path / "p" / n).read_bytes() for n in figures} == want
    assert not list((tmp_path / "p").glob(".*partial"))


def test_a_helper_that_fails_leaves_its_share_here(tmp_path, saved_here, monkeypatch):
    # a helper that reads a little of its batch and exits without an answer
    quitter = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.buffer.read(8)"],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE)  # fmt: skip
    monkeypatch.setattr(fp, "_helper", quitter)
    monkeypatch.setattr(fp, "start", lambda: None)
    figures = _figures()
    (tmp_path / "p").mkdir()
    fp.save_figures(figures, tmp_path / "p")
    assert sorted(saved_here) == sorted(figures)
    assert all((tmp_path / "p" / n).is_file() for n in figures)
    fp._close(quitter)


def test_a_helper_that_died_is_started_again(tmp_path, saved_here):
    fp.start()
    assert fp._helper is not None
    fp._helper.kill()
    fp._helper.wait()
    figures = _figures()
    (tmp_path / "p").mkdir()
    fp.save_figures(figures, tmp_path / "p")
    assert sorted(saved_here) == sorted(fp._split(figures)[0])
    assert fp._helper.poll() is None


def test_a_figure_that_does_not_pickle_is_saved_here(tmp_path, saved_here):
    figures = _figures()
    mine, theirs = fp._split(figures)
    figures[theirs[0]].unpicklable = lambda: None  # a lambda cannot be pickled
    (tmp_path / "p").mkdir()
    fp.save_figures(figures, tmp_path / "p")
    assert sorted(saved_here) == sorted(figures)
    assert all((tmp_path / "p" / n).is_file() for n in figures)


def test_the_switch_saves_everything_here(tmp_path, saved_here, monkeypatch):
    monkeypatch.setenv(fp.ENV, "0")
    figures = _figures()
    (tmp_path / "p").mkdir()
    fp.save_figures(figures, tmp_path / "p")
    assert sorted(saved_here) == sorted(figures)
    assert not fp.wanted()
