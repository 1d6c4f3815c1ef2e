"""The public API, package by package: a snapshot that makes every change deliberate.

Each public package's names (``dir`` without the ``_``-prefixed ones) must equal the
snapshot in ``public_api.json``.  After a deliberate change of the API, rewrite the
snapshot with ``ARMCTL_UPDATE_API=1 pytest tests/test_public_api.py`` and commit it with
the change.
"""

import importlib
import inspect
import json
import os
from pathlib import Path

import pytest

SNAPSHOT = Path(__file__).with_name("public_api.json")
PACKAGES = (
    "armctl",
    "armctl.analysis",
    "armctl.bench",
    "armctl.cgen",
    "armctl.cluster",
    "armctl.codegen",
    "armctl.contact",
    "armctl.control",
    "armctl.drawing",
    "armctl.errors",
    "armctl.hamiltonian",
    "armctl.hardware",
    "armctl.plotting",
    "armctl.progress",
    "armctl.references",
    "armctl.report",
    "armctl.robots",
    "armctl.scenario",
    "armctl.scenario.parts",
    "armctl.sim",
    "armctl.studio",
    "armctl.tuning",
)


def public_names(name: str) -> list[str]:
    """The package's public names; submodules are left out (which of them a process has
    imported so far varies, and each is covered by its own entry or by its package)."""
    module = importlib.import_module(name)
    names = getattr(module, "__all__", None) or dir(module)
    return sorted(
        n for n in names if not n.startswith("_") and not inspect.ismodule(getattr(module, n, None))
    )


def current() -> dict[str, list[str]]:
    return {name: public_names(name) for name in PACKAGES}


def test_the_public_api_matches_its_snapshot():
    now = current()
    if os.environ.get("ARMCTL_UPDATE_API"):
        SNAPSHOT.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    saved = json.loads(SNAPSHOT.read_text(encoding="utf-8"))
    for name in PACKAGES:
        added = sorted(set(now[name]) - set(saved.get(name, [])))
        removed = sorted(set(saved.get(name, [])) - set(now[name]))
        assert not added and not removed, (
            f"{name}: added {added}, removed {removed} (update the snapshot if deliberate)"
        )


@pytest.mark.parametrize("name", ["armctl.scenario", "armctl.sim"])
def test_the_snapshot_is_not_empty(name):
    saved = json.loads(SNAPSHOT.read_text(encoding="utf-8"))
    assert len(saved[name]) > 10 and "run" in saved["armctl.scenario"]


def test_the_library_entry_points_are_listed_and_their_subpackage_loads_on_use():
    """``armctl.run`` and ``armctl.load`` are in ``dir(armctl)`` (so the snapshot, a
    notebook's completion and ``help`` see them) though ``import armctl`` imports neither
    JAX nor the scenario layer."""
    import armctl

    assert {"run", "load", "configure"} <= set(dir(armctl))
    assert armctl.run is importlib.import_module("armctl.scenario").run
