"""Collision primitives of a URDF link, held by the chain body they move with (for figures).

A :class:`CollisionShape` is plain, hashable data (names, floats, tuples of floats), so a
robot keeps its shapes in a static field: they take part in equality and hashing of the robot
and in ``jit``'s cache key, never in its arrays.  Meshes are not held (armctl reads no mesh
files); only ``<box>``, ``<cylinder>`` and ``<sphere>``.
"""

from dataclasses import dataclass

import numpy as np

SHAPE_KINDS = ("box", "cylinder", "sphere")
#: what ``size`` holds per kind, m
SIZE_FIELDS = {"box": ("x", "y", "z"), "cylinder": ("radius", "length"), "sphere": ("radius",)}


@dataclass(frozen=True)
class CollisionShape:
    """One collision primitive, posed in the frame of chain body ``body``.

    ``body``: 0 for the base (the root link and everything fixed to it), i for the body moved
    by joint i.  ``link``: the URDF link it was declared in (a link fused into the body keeps
    its pose relative to the body).  ``kind``: ``"box"`` (``size`` = edge lengths x, y, z),
    ``"cylinder"`` (radius, length along its local z) or ``"sphere"`` (radius), m.
    ``origin``: the shape's frame in the body frame, a 4x4 rigid transform as nested tuples
    (row-major; translation in m), the box and cylinder centred on its origin.
    """

    body: int
    link: str
    kind: str
    size: tuple[float, ...]
    origin: tuple[tuple[float, ...], ...]

    def __post_init__(self):
        if self.kind not in SHAPE_KINDS:
            raise ValueError(f"collision shape kind must be one of {SHAPE_KINDS}, not {self.kind}")
        if len(self.size) != len(SIZE_FIELDS[self.kind]):
            raise ValueError(f"a {self.kind} has sizes {SIZE_FIELDS[self.kind]}, got {self.size}")

    @property
    def pose(self) -> np.ndarray:
        """``origin`` as a (4, 4) array."""
        return np.array(self.origin, dtype=float)

    def moved(self, body: int, T: np.ndarray) -> "CollisionShape":
        """The same shape held by ``body``, ``T`` = that body's frame <- the current frame."""
        return CollisionShape(body, self.link, self.kind, self.size, as_tuples(T @ self.pose))


def as_tuples(T: np.ndarray) -> tuple[tuple[float, ...], ...]:
    """A 4x4 array as nested tuples of Python floats (hashable, exact)."""
    return tuple(tuple(float(v) for v in row) for row in np.asarray(T, dtype=float))
