"""``docs/robots.md`` stays what its generator and the loaders' schema say."""

from pathlib import Path

from _corpus import CORPUS
from make_robots_doc import DOC, reference

from armctl.robots import _file_format, _loader


def test_reference_section_is_generated_from_the_schema():
    text = DOC.read_text()
    assert reference() in text, "docs/robots.md is stale: run tests/robots/make_robots_doc.py"


def test_loader_keys_are_the_schema():
    assert _loader.TOP_KEYS == _file_format.names(_file_format.TOP)
    assert _loader.JOINT_KEYS == _file_format.names(_file_format.JOINT)


def test_every_corpus_arm_is_listed():
    text = DOC.read_text()
    for file, _, what in CORPUS:
        assert f"`{file}`" in text and what in text, file


def test_doc_has_the_worked_example():
    text = Path(DOC).read_text()
    assert "## Bring your own arm" in text and "SaturatedPBC" in text and "TaskGyroscopic" in text
