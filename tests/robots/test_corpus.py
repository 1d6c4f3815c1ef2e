"""Every arm of the example-robot-data wheel imports as written and agrees with Pinocchio.

M, g, C qd, the tip Jacobian and the tip pose at 100 random states each, to
:data:`CORPUS_RTOL` relative (see :func:`_corpus.compare`); branched trees with a chosen tip,
their other joints locked at 0 by both.
"""

import pytest
from _corpus import CORPUS, compare, package_root

#: relative agreement with Pinocchio required of every quantity of every corpus arm
CORPUS_RTOL = 1e-10
N_STATES = 100


@pytest.mark.parametrize(("file", "tip", "what"), CORPUS, ids=[c[0].split("/")[-1] for c in CORPUS])
def test_corpus_arm_matches_pinocchio(file, tip, what):
    pin = pytest.importorskip("pinocchio")
    root = package_root()
    if root is None:
        pytest.skip("example-robot-data is not installed (pip install -e '.[dev]')")
    robot, worst = compare(pin, root / file, tip, n=N_STATES)
    assert robot.n >= 2
    bad = {k: v for k, v in worst.items() if not v < CORPUS_RTOL}
    assert not bad, f"{what}: {bad}"
