"""What a node tree may read of the object it shades: Object Info, object and generated
texture coordinates, object attributes. Folded into per-instance material values."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

_U32 = 0xFFFFFFFF


def cycles_hash_string(text: str) -> int:
    """Cycles' util/hash.h hash_string: i = i·37 + byte, in 32 bits."""
    h = 0
    for byte in text.encode("utf-8"):
        h = (h * 37 + byte) & _U32
    return h


def _rot(x: int, k: int) -> int:
    return ((x << k) | (x >> (32 - k))) & _U32


def cycles_hash_uint2(kx: int, ky: int) -> int:
    """Cycles' hash_uint2: Bob Jenkins' lookup3 `final` mix of two words."""
    a = b = c = (0xDEADBEEF + (2 << 2) + 13) & _U32
    b, a = (b + ky) & _U32, (a + kx) & _U32
    c ^= b; c = (c - _rot(b, 14)) & _U32
    a ^= c; a = (a - _rot(c, 11)) & _U32
    b ^= a; b = (b - _rot(a, 25)) & _U32
    c ^= b; c = (c - _rot(b, 16)) & _U32
    a ^= c; a = (a - _rot(c, 4)) & _U32
    b ^= a; b = (b - _rot(a, 14)) & _U32
    c ^= b; c = (c - _rot(b, 24)) & _U32
    return c


def object_random(random_id: int) -> float:
    """Object Info → Random as Cycles computes it (scene/object.cpp), in float32."""
    return float(np.float32(random_id & _U32) * np.float32(1.0 / np.float32(_U32)))


def random_id_of(name: str, instance_random_id: int | None) -> int:
    """Cycles takes an instance's id from the depsgraph and hashes a real object's name."""
    if instance_random_id is not None:
        return instance_random_id & _U32
    return cycles_hash_uint2(cycles_hash_string(name), 0)


@dataclass
class ObjectContext:
    """The object (instance) being shaded. `used` turns True when a tree reads it, which
    makes its material one per instance."""
    name: str
    matrix: np.ndarray                  # 4×4 object → world
    random: float
    color: tuple = (1.0, 1.0, 1.0, 1.0)
    pass_index: int = 0
    texspace: tuple | None = None       # (location, size) of a mesh's texture space
    attributes: dict = field(default_factory=dict)   # OBJECT / INSTANCER attribute look-ups
    used: bool = False

    @property
    def location(self) -> np.ndarray:
        return self.matrix[:3, 3]

    def world_to_object(self) -> np.ndarray:
        return np.linalg.inv(self.matrix) if abs(np.linalg.det(self.matrix)) > 0 else np.eye(4)

    def world_to_generated(self) -> np.ndarray:
        """Generated coordinates: the texture space box mapped onto [0, 1]³."""
        loc, size = self.texspace if self.texspace is not None else (np.zeros(3), np.ones(3))
        size = np.where(np.abs(size) > 0, size, 1.0)
        box = np.eye(4)
        box[:3, :3] = np.diag(0.5 / size)
        box[:3, 3] = 0.5 - 0.5 * np.asarray(loc) / size
        return box @ self.world_to_object()


def context_of(obj, matrix, instance_random_id=None, parent=None) -> ObjectContext:
    """The ObjectContext of an evaluated object (instance) from its Blender data."""
    m = np.array([list(row) for row in matrix], dtype=np.float64)
    texspace = None
    data = getattr(obj, "data", None)
    if data is not None and hasattr(data, "texspace_location"):
        texspace = (np.array(data.texspace_location[:]), np.array(data.texspace_size[:]))
    return ObjectContext(name=obj.name, matrix=m,
                         random=object_random(random_id_of(obj.name, instance_random_id)),
                         color=tuple(obj.color[:4]), pass_index=int(obj.pass_index),
                         texspace=texspace, attributes={"object": obj, "instancer": parent})
