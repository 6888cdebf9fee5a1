"""Which medium each ray travels in: a small stack of dielectric materials per ray.

A ray that meets a transmissive surface leaves that material if the material is on its
stack, and enters it otherwise; so nesting (a glass sphere in water, water in a glass)
refracts every interface with η = n_beyond / n_here of the media actually on either side,
and the winding of the mesh (which a flipped or mixed-up mesh gets wrong) does not decide
anything. Air (IOR 1) lies below every stack. Camera rays start with the stack of the
media that hold the camera, found once per render by counting surface crossings.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..errors import SceneWarning
from ..scene.instances import instance_triangle_materials, prototypes

DEPTH = 4          # media nested deeper than this are not told apart (the outer ones drop;
                   # warn_if_nested_too_deep warns of a scene that may)
EMPTY = -1
AIR_IOR = 1.0
PASS_THROUGH = 0.0  # the IOR table's mark of a boundary without a surface (Material.surface
                    # False): it has the index of the medium around it


class Media:
    """Stacks of material ids, (N, DEPTH), the innermost medium last; EMPTY pads."""

    def __init__(self, stack: np.ndarray):
        self.stack = stack

    @classmethod
    def holding(cls, n: int, materials=()) -> "Media":
        stack = np.full((n, DEPTH), EMPTY, dtype=np.int32)
        for k, m in enumerate(list(materials)[-DEPTH:]):
            stack[:, k] = m
        return cls(stack)

    def __len__(self) -> int:
        return len(self.stack)

    def take(self, idx) -> "Media":
        return Media(self.stack[idx])

    @staticmethod
    def concat(parts: list) -> "Media":
        return Media(np.concatenate([p.stack for p in parts]))

    def depth(self) -> np.ndarray:
        return (self.stack != EMPTY).sum(axis=1)

    def top_ior(self, ior_of: np.ndarray) -> np.ndarray:
        """The index of the innermost medium that has one (boundaries without a surface
        are skipped), air below all."""
        n = np.full(len(self), AIR_IOR)
        found = np.zeros(len(self), bool)
        for k in range(DEPTH - 1, -1, -1):
            m = self.stack[:, k]
            value = np.where(m >= 0, ior_of[np.maximum(m, 0)], PASS_THROUGH)
            take = ~found & (value != PASS_THROUGH)
            n[take] = value[take]
            found |= take
        return n

    def holds(self, material: np.ndarray) -> np.ndarray:
        return (self.stack == material[:, None]).any(axis=1)

    def crossing(self, material: np.ndarray, ior_of: np.ndarray):
        """Crossing a surface of `material`: (n here, n beyond, the stacks beyond it)."""
        leaving = self.holds(material)
        beyond = Media(np.where(leaving[:, None], self._without(material),
                                self._with(material)))
        own = ior_of[material]
        n_here = np.where(leaving & (own != PASS_THROUGH), own, self.top_ior(ior_of))
        return n_here, beyond.top_ior(ior_of), beyond

    def _with(self, material: np.ndarray) -> np.ndarray:
        stack = self.stack.copy()
        depth = self.depth()
        full = depth >= DEPTH
        stack[full, :-1] = stack[full, 1:]            # the outermost medium drops off
        stack[np.arange(len(stack)), np.minimum(depth, DEPTH - 1)] = material
        return stack

    def _without(self, material: np.ndarray) -> np.ndarray:
        """Remove the innermost occurrence of `material`, closing the gap."""
        hit = self.stack == material[:, None]
        last = np.where(hit.any(axis=1), DEPTH - 1 - np.argmax(hit[:, ::-1], axis=1), DEPTH)
        stack = self.stack.copy()
        for k in range(DEPTH - 1):
            shift = k >= last
            stack[shift, k] = self.stack[shift, k + 1]
        stack[last <= DEPTH - 1, DEPTH - 1] = EMPTY
        return stack


def shadow_filter(transmit: np.ndarray, ior: np.ndarray, mode: str):
    """What clear materials let through shadow rays, for geometry.transmittance.

    Clear IOR-1 materials always tint shadows (nothing bends there): a colour table. Other
    clear ones block them ("opaque", Whitted 1980), or ("filtered", as POV-Ray does) pass
    their transmission colour times 1 − F at each crossing, unbent (no caustics): a
    ShadowFilter, which follows each ray's media so that an index-matched interface
    reflects nothing.
    """
    clear = transmit.max(axis=1) > 0
    if mode == "opaque":
        unbent = (ior == 1.0) | (ior == PASS_THROUGH)
        return np.where((clear & unbent)[:, None], transmit, 0.0)
    return lambda n: ShadowFilter(n, np.where(clear[:, None], transmit, 0.0), ior, clear)


class ShadowFilter:
    """The media of a batch of shadow rays (starting in air) and what each crossing lets
    through."""

    def __init__(self, n: int, colour: np.ndarray, ior: np.ndarray, clear: np.ndarray):
        self.media = Media.holding(n)
        self.colour, self.ior, self.clear = colour, ior, clear

    def through(self, rays: np.ndarray, material: np.ndarray, cos: np.ndarray) -> np.ndarray:
        from ..optics import fresnel_dielectric
        share = self.colour[material].copy()
        glass = np.flatnonzero(self.clear[material])
        if len(glass):
            at = rays[glass]
            n_here, n_beyond, beyond = self.media.take(at).crossing(material[glass], self.ior)
            self.media.stack[at] = beyond.stack
            eta = n_beyond / n_here
            # Seen from the denser side: a straight ray finds no total internal reflection.
            F = fresnel_dielectric(np.abs(cos[glass]), np.maximum(eta, 1.0 / eta))
            share[glass] *= (1.0 - F)[:, None]
        return share


def media_holding(point: np.ndarray, geometry, transmissive: np.ndarray,
                  max_crossings: int = 256) -> list:
    """Transmissive materials whose closed surfaces hold `point`, outermost first.

    Walks one ray from the point to infinity and counts the crossings of each material:
    an odd count means the point is inside. The direction is skewed off the axes so the
    ray does not run along the edges of axis-aligned meshes.
    """
    from .spawn import leaving_side
    d = np.array([[0.5773, 0.5774, 0.5775]])
    d /= np.linalg.norm(d)
    o = np.asarray(point, dtype=np.float64).reshape(1, 3)
    crossings: list = []
    for _ in range(max_crossings):
        hits = geometry.intersect(o, d, np.array([np.inf]))
        if not hits.found[0]:
            break
        surf = geometry.surface(hits, o, d)
        crossings.append(int(surf.material[0]))
        o = geometry.spawn(surf.p, leaving_side(surf.ng, d), surf.object_id)
    inside = [m for m in dict.fromkeys(crossings)
              if transmissive[m] and crossings.count(m) % 2 == 1]
    # The farthest crossing belongs to the outermost medium.
    last_seen = {m: i for i, m in enumerate(crossings)}
    return sorted(inside, key=lambda m: -last_seen[m])


# -- how deep the scene's media nest: the limit above, documented and warned of -------------
# More transmissive shapes than this are not compared pair by pair (the check is O(n²)):
# the largest are kept, as nested shells are the large ones.
MAX_NESTING_SHAPES = 2048


def transmissive_shapes(scene) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The closed transmissive shapes: spheres, and each mesh's triangles of one
    transmissive material. (lo, hi) bounding boxes (n, 3), the radius of a sphere (else
    0) and the material of each."""
    clear = [bool(np.max(m.transmit) > 0) for m in scene.materials]
    lo, hi, radius, material = [], [], [], []
    for s in scene.spheres:
        if clear[s.material]:
            c = np.asarray(s.center, dtype=np.float64)
            lo.append(c - s.radius)
            hi.append(c + s.radius)
            radius.append(float(s.radius))
            material.append(s.material)
    hidden = prototypes(scene)
    for i, mesh in enumerate(scene.meshes):
        if i in hidden:
            continue
        for m in np.unique(mesh.materials):
            if clear[m]:
                points = mesh.vertices[mesh.triangles[mesh.materials == m]].reshape(-1, 3)
                lo.append(points.min(axis=0))
                hi.append(points.max(axis=0))
                radius.append(0.0)
                material.append(int(m))
    _clear_instance_boxes(scene, clear, lo, hi, radius, material)
    if not lo:
        empty = np.zeros((0, 3))
        return empty, empty, np.zeros(0), np.zeros(0, dtype=np.int64)
    return np.array(lo), np.array(hi), np.array(radius), np.array(material, dtype=np.int64)


def _clear_instance_boxes(scene, clear, lo, hi, radius, material) -> None:
    """Each instance's clear parts as world boxes (their mesh-space boxes' corners moved),
    appended to the lists; instances without clear materials cost one look-up."""
    if not scene.instances:
        return
    corners = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], np.float64)
    for j, matrices, table, *_ in scene.instances.groups():
        mesh = scene.meshes[j]
        mats = instance_triangle_materials(mesh, table)
        for m in np.unique(mats):
            if not clear[m]:
                continue
            points = mesh.vertices[mesh.triangles[mats == m]].reshape(-1, 3)
            a, b = points.min(axis=0), points.max(axis=0)
            box = np.einsum("kij,cj->kci", matrices[:, :3, :3], a + corners * (b - a)) \
                + matrices[:, None, :3, 3]
            lo += list(box.min(axis=1))
            hi += list(box.max(axis=1))
            radius += [0.0] * len(matrices)
            material += [int(m)] * len(matrices)


def _holders(lo, hi, radius) -> np.ndarray:
    """(n, n) booleans: [i, j] when shape j holds shape i. Boxes by their bounds; a sphere
    in a sphere by distance too (a small sphere in a big one's box corner is outside it)."""
    boxed = np.ones((len(lo), len(lo)), dtype=bool)
    for k in range(3):                 # axis by axis: (n, n) at a time, not (n, n, 3)
        boxed &= (lo[None, :, k] <= lo[:, None, k]) & (hi[:, None, k] <= hi[None, :, k])
    i, j = np.nonzero(boxed & (radius[:, None] > 0) & (radius[None] > 0))
    centre = (lo + hi) / 2
    gap = np.linalg.norm(centre[i] - centre[j], axis=1) + radius[i]
    outside = gap > radius[j] * (1 + 1e-9)
    boxed[i[outside], j[outside]] = False
    return boxed


def nesting_depth(scene) -> int:
    """How many transmissive media can hold one point at once, by the shapes' bounding
    boxes (an upper bound: boxes nest where shapes may not): the longest chain of shapes
    each inside the next, where each differs in material from the one holding it (a
    surface of the material a ray is in leaves it rather than entering it again)."""
    lo, hi, radius, material = transmissive_shapes(scene)
    if not len(lo):
        return 0
    order = np.argsort(-np.prod(hi - lo, axis=1), kind="stable")[:MAX_NESTING_SHAPES]
    lo, hi, radius, material = lo[order], hi[order], radius[order], material[order]
    # Holders come first in this order; identical boxes hold only those after them.
    holds = (_holders(lo, hi, radius) & (material[:, None] != material[None])
             & np.tri(len(order), k=-1, dtype=bool))
    depth = np.ones(len(order), dtype=np.int64)
    for i in np.flatnonzero(holds.any(axis=1)):
        depth[i] = depth[holds[i]].max() + 1
    return int(depth.max())


def warn_if_nested_too_deep(scene) -> int:
    """A SceneWarning when transmissive shapes may nest deeper than DEPTH, the media a ray
    keeps: past that, the outermost is forgotten, and where the ray leaves it that surface
    is taken for an entry, which draws rings (from about 30 deep the upper half of the
    image goes black). Returns the depth found. Cheap: bounding boxes, before tracing."""
    depth = nesting_depth(scene)
    if depth > DEPTH:
        warnings.warn(f"transmissive objects nest up to {depth} deep (by their bounding "
                      f"boxes); a ray keeps track of at most {DEPTH} media inside one "
                      f"another (core/wavefront/media.py DEPTH), so deeper ones may render "
                      f"with rings at their surfaces: nest at most {DEPTH} deep",
                      SceneWarning, stacklevel=2)
    return depth
