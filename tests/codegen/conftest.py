"""Shared set-up of the generated-C tests: a compiled scenario per module, named tolerances."""

import pytest
from _codegen_helpers import make_example

from armctl import codegen


@pytest.fixture(scope="session")
def realtime_example(tmp_path_factory, needs_cc):
    """The example built (``make all``): ``OUT`` with ``realtime`` and ``gen/`` (the
    generated pera3-circle-exp, ``controller.h``, ``controller.c``)."""
    import shutil

    if shutil.which("make") is None:
        pytest.skip("no make on this machine")
    out = tmp_path_factory.mktemp("realtime_c")
    res = make_example(out, "all")
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="session")
def needs_cc():
    if codegen.compiler() is None:
        pytest.skip("no C compiler (cc) on this machine")


_LOADED: dict = {}


@pytest.fixture(scope="session")
def compiled(needs_cc):
    """``compiled(name)``: (Compiled, Scenario, Setup) of a shipped scenario, built once."""
    from armctl.codegen import same_code
    from armctl.scenario import build, load_scenario

    def get(name: str):
        if name not in _LOADED:
            scn = load_scenario(name)
            if scn.members and not same_code(scn):  # a sweep of gains: its first member's
                _LOADED[name] = (codegen.load(scn, member=0), scn.members[0], build(scn.members[0]))
            else:
                _LOADED[name] = (codegen.load(scn), scn, build(scn))
        return _LOADED[name]

    return get
