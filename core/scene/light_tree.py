"""A light tree over a mesh light's triangles: each light sample picks a triangle by its
estimated contribution at the shading point (power, distance, and which side of the
surface it lies on) instead of by power alone.

The simplest form of Conty Estevez & Kulla 2018 (what Cycles' light tree grew from): a
binary tree over the triangles, each node holding the summed power (area × radiance, the
weights of the power CDF) and a bounding sphere. A sample walks down from the root,
choosing a child with probability proportional to its importance

    power / max(d², r²) × (an upper bound of the receiver's cosine towards the sphere)

and re-stretches its uniform number at each step, so that one stratified number both
picks the triangle and (what is left of it) places the point on it. The cosine bound is
zero only where the whole sphere lies behind the surface, where every triangle inside
would be unlit anyway, so every triangle that can light the point keeps a non-zero
probability and the estimate stays unbiased; the probability of the path is the pdf.

Layout: a complete binary tree in heap order (node 1 the root, children 2k and 2k+1),
its 2^D leaves holding the triangles in Morton order of their centroids, padded with
leaves of power 0, which are never chosen. Built with NumPy, no recursion.
core/kernels/light_tree.py walks the same tree compiled.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_MORTON_BITS = 10       # per axis: 2^30 cells, more than enough to order any emitter


@dataclass
class LightTree:
    center: np.ndarray      # (2L, 3) bounding-sphere centres, heap order (slot 0 unused)
    radius: np.ndarray      # (2L,) radii
    power: np.ndarray       # (2L,) summed triangle weights
    leaf: np.ndarray        # (L,) triangle of each leaf, -1 for padding
    plane: np.ndarray       # (L, 4) each leaf's triangle's unit normal and n·(a corner)

    @property
    def leaves(self) -> int:
        return len(self.leaf)


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """Each of the low 10 bits of x moved to every third bit (for a 3-D Morton code)."""
    x = x.astype(np.uint64) & np.uint64(0x3FF)
    for shift, mask in ((16, 0x30000FF), (8, 0x300F00F), (4, 0x30C30C3), (2, 0x9249249)):
        x = (x | (x << np.uint64(shift))) & np.uint64(mask)
    return x


def morton_order(points: np.ndarray) -> np.ndarray:
    """Indices that sort points along a Z-order curve of their bounding box."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    extent = np.where(hi > lo, hi - lo, 1.0)
    cells = np.clip((points - lo) / extent * (1 << _MORTON_BITS), 0,
                    (1 << _MORTON_BITS) - 1).astype(np.uint64)
    code = (_spread_bits(cells[:, 0]) << np.uint64(2)) | (_spread_bits(cells[:, 1])
                                                          << np.uint64(1)) | _spread_bits(cells[:, 2])
    return np.argsort(code, kind="stable")


def build_light_tree(corners: np.ndarray, weight: np.ndarray,
                     normal: np.ndarray) -> LightTree:
    """The tree over triangles `corners` (T,3,3) of power `weight` (T,) and unit normals
    `normal` (T,3)."""
    count = len(weight)
    leaves = 1 << max(0, int(np.ceil(np.log2(max(count, 1)))))
    order = morton_order(corners.mean(axis=1))
    lo = np.full((2 * leaves, 3), np.inf)
    hi = np.full((2 * leaves, 3), -np.inf)
    power = np.zeros(2 * leaves)
    lo[leaves:leaves + count] = corners.min(axis=1)[order]
    hi[leaves:leaves + count] = corners.max(axis=1)[order]
    power[leaves:leaves + count] = weight[order]
    start = leaves
    while start > 1:          # each level from its children, the leaves' parents first
        half = start // 2
        kids = slice(start, 2 * start)
        lo[half:start] = np.minimum(lo[kids][0::2], lo[kids][1::2])
        hi[half:start] = np.maximum(hi[kids][0::2], hi[kids][1::2])
        power[half:start] = power[kids][0::2] + power[kids][1::2]
        start = half
    empty = ~np.isfinite(lo).all(axis=1)       # padding (and the unused slot 0)
    lo[empty] = hi[empty] = 0.0
    center = 0.5 * (lo + hi)
    radius = 0.5 * np.sqrt(np.einsum("ij,ij->i", hi - lo, hi - lo))
    leaf = np.full(leaves, -1, np.int64)
    leaf[:count] = order
    plane = np.zeros((leaves, 4))
    plane[:count, :3] = normal[order]
    plane[:count, 3] = np.einsum("ij,ij->i", normal[order], corners[order, 0])
    return LightTree(center, radius, power, leaf, plane)


def importance(tree: LightTree, node: np.ndarray, p: np.ndarray,
               n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Estimated contribution of each node's triangles at points p of normal n, as a
    numerator and a denominator, so that a step down the tree divides once. Same
    operations as the compiled walk (core/kernels/light_tree.py).

    With d the distance to the sphere's centre and r its radius, a point x of the sphere
    has n·(x − p) ≤ n·(c − p) + r and |x − p| ≥ d − r, so the receiver's cosine is at
    most min(1, (n·(c − p) + r) / (d − r)); it is 0 only where the whole sphere is behind
    the surface. The importance is power × that bound / d², or power / r² where p lies
    within the sphere, which bounds nothing. A leaf (one triangle) is weighed by the
    emitter's cosine too, |n_t·(c − p)| / d: every point of a flat triangle is at the same
    distance |n_t·p − n_t·a| from p's side of its plane, so this is 0 only where p lies in
    the plane, which the triangle does not light."""
    c, r, power = tree.center[node], tree.radius[node], tree.power[node]
    dx, dy, dz = c[..., 0] - p[..., 0], c[..., 1] - p[..., 1], c[..., 2] - p[..., 2]
    d2 = dx * dx + dy * dy + dz * dz
    gap = np.sqrt(d2) - r
    outside = gap > 0
    nd = n[..., 0] * dx + n[..., 1] * dy + n[..., 2] * dz
    num = np.where(outside, power * np.maximum(np.minimum(gap, nd + r), 0.0), power)
    den = np.where(outside, gap * d2, r * r)
    if np.all(node >= tree.leaves):           # a whole level of leaves at once
        q = tree.plane[node - tree.leaves]
        e = np.abs(q[..., 0] * p[..., 0] + q[..., 1] * p[..., 1] + q[..., 2] * p[..., 2]
                   - q[..., 3])
        num = np.where(outside, num * e, num)
        den = np.where(outside, den * (gap + r), den)
    return num, den


# Each shading point weighs the nodes of one level of the tree at once, its cut, and picks
# among them through their CDF; below the cut, the walk goes down child by child. A
# point's light samples share its cut (core/kernels/light.py computes it once per point),
# so the cut grows with them: 16 nodes a sample, up to 256, which weigh each triangle
# exactly on emitters of up to that many.
CUT_PER_SAMPLE, MAX_CUT = 16, 256


def cut_size(leaves: int, count: int) -> int:
    """Nodes in the cut of a point with `count` light samples: a power of two (a level)."""
    k = CUT_PER_SAMPLE
    while 2 * k <= CUT_PER_SAMPLE * count and 2 * k <= MAX_CUT:
        k *= 2
    return min(k, leaves)


# Where the whole emitter's sphere is small as seen from the point (radius under a quarter
# of the distance), the triangles' distances differ by less than (5/3)² in 1/d²: the walk
# would pick nearly as power does, at twice its cost, so such points pick by power.
FAR2 = 1.0 / 16.0


def worth_a_walk(tree: LightTree, p: np.ndarray) -> np.ndarray:
    """Whether each point is near enough to the emitter for the tree to pick its triangles
    (core/kernels/light_tree.py worth_a_walk)."""
    c, r = tree.center[1], tree.radius[1]
    dx, dy, dz = c[0] - p[:, 0], c[1] - p[:, 1], c[2] - p[:, 2]
    return r * r >= FAR2 * (dx * dx + dy * dy + dz * dz)


def cut_weights(tree: LightTree, p: np.ndarray, n: np.ndarray, k: int) -> np.ndarray:
    """The running sums (N, k) of the importances of the cut's k nodes at each point, by
    power where all of them are behind the surface."""
    nodes = np.arange(k, 2 * k)
    num, den = importance(tree, nodes[None, :], p[:, None, :], n[:, None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(num > 0, num / den, 0.0)
    sums = np.cumsum(w, axis=1)
    behind = ~(sums[:, -1] > 0)
    if np.any(behind):
        sums[behind] = np.cumsum(tree.power[nodes])
    return sums


def _pick_in_cut(sums: np.ndarray, u: np.ndarray):
    """The cut node (0..K−1) that u falls on, u stretched within it, and its probability
    (core/kernels/light_tree.py pick_in_cut)."""
    total = sums[:, -1]
    target = u * total
    k = np.minimum((sums <= target[:, None]).sum(axis=1), sums.shape[1] - 1)
    rows = np.arange(len(u))
    low = np.where(k > 0, sums[rows, np.maximum(k - 1, 0)], 0.0)
    width = sums[rows, k] - low
    with np.errstate(divide="ignore", invalid="ignore"):
        stretched = np.where(width > 0, (target - low) / width, 0.0)
    return k, np.minimum(np.maximum(stretched, 0.0), _BELOW_ONE), width / total


_BELOW_ONE = float(np.nextafter(1.0, 0.0))
_ROWS = 2048        # points per pass: the cut's arrays stay a few MB


def pick(tree: LightTree, p: np.ndarray, n: np.ndarray, u: np.ndarray, count: int = 1):
    """For each point (with `count` light samples, which size its cut), a triangle (index
    into the mesh light), u stretched back to [0, 1) within the choice, and the
    probability of having chosen that triangle (0 for none)."""
    out = (np.empty(len(u), np.int64), np.empty(len(u)), np.empty(len(u)))
    k = cut_size(tree.leaves, count)
    for start in range(0, len(u), _ROWS):
        part = slice(start, start + _ROWS)
        for whole, piece in zip(out, _pick_rows(tree, p[part], n[part], u[part], k)):
            whole[part] = piece
    return out


def _pick_rows(tree, p, n, u, k):
    j, u, prob = _pick_in_cut(cut_weights(tree, p, n, k), np.asarray(u, np.float64))
    node = k + j
    while len(node) and node[0] < tree.leaves:       # every walk reaches the leaves together
        left, right = 2 * node, 2 * node + 1
        nl, dl = importance(tree, left, p, n)
        nr, dr = importance(tree, right, p, n)
        wl, wr = nl * dr, nr * dl
        # Both behind the surface: by power (those samples are unlit whatever they pick).
        behind = wl + wr <= 0
        wl = np.where(behind, tree.power[left], wl)
        wr = np.where(behind, tree.power[right], wr)
        pl = wl / (wl + wr)
        go_left = u < pl
        share = np.where(go_left, pl, 1.0 - pl)
        u = (u - np.where(go_left, 0.0, pl)) / share
        u = np.minimum(np.maximum(u, 0.0), _BELOW_ONE)
        prob = prob * share
        node = np.where(go_left, left, right)
    return tree.leaf[node - tree.leaves], u, prob
