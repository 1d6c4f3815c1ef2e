"""Shared set-up of the generated-C tests: a compiled scenario per module, named tolerances."""

import pytest

from armctl import codegen


@pytest.fixture(scope="session")
def needs_cc():
    if codegen.compiler() is None:
        pytest.skip("no C compiler (cc) on this machine")


_LOADED: dict = {}


@pytest.fixture(scope="session")
def compiled(needs_cc):
    """``compiled(name)``: (Compiled, Scenario, Setup) of a shipped scenario, built once."""
    from armctl.scenario import build, load_scenario

    def get(name: str):
        if name not in _LOADED:
            scn = load_scenario(name)
            _LOADED[name] = (codegen.load(scn), scn, build(scn))
        return _LOADED[name]

    return get
