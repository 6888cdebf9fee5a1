"""The light tree's walk (core/scene/light_tree.py pick) for one light sample, compiled:
the same operations in the same order, so both back ends pick the same triangle.

The tree comes packed (packed_nodes): one row per node of its sphere's centre and radius,
its power and, for a leaf, its triangle's plane, so that a step down reads two adjacent
rows rather than four arrays (the walk is bound by memory latency)."""
import math

import numpy as np

from ..scene.light_tree import CUT_PER_SAMPLE, FAR2, MAX_CUT
from . import helper

_BELOW_ONE = float(np.nextafter(1.0, 0.0))    # a constant: libm's nextafter per step cost
CX, CY, CZ, R, POWER, NX, NY, NZ, OFFSET = range(9)


def packed_nodes(tree) -> np.ndarray:
    """LightTree's arrays as one (2L, 9) array, heap order."""
    planes = np.zeros((len(tree.power), 4))
    planes[tree.leaves:] = tree.plane
    return np.ascontiguousarray(np.column_stack([tree.center, tree.radius, tree.power,
                                                 planes]))


@helper
def _importance(nodes, node, p, ns, i):
    """core/scene/light_tree.py importance with the receiver term (a shading point), as a
    numerator, a denominator and the distance to the sphere less its radius (0 inside)."""
    dx, dy, dz = nodes[node, CX] - p[i, 0], nodes[node, CY] - p[i, 1], nodes[node, CZ] - p[i, 2]
    d2 = dx * dx + dy * dy + dz * dz
    r = nodes[node, R]
    gap = math.sqrt(d2) - r
    nd = ns[i, 0] * dx + ns[i, 1] * dy + ns[i, 2] * dz
    # selects, not branches: which way a node goes is as good as random
    outside = gap > 0
    power = nodes[node, POWER]
    num = power * max(min(gap, nd + r), 0.0) if outside else power
    den = gap * d2 if outside else r * r
    return num, den, gap if outside else 0.0


@helper
def _leaf_importance(nodes, node, p, ns, i):
    """_importance of a leaf, times the emitter's cosine (LightTree.plane)."""
    return _child_importance(nodes, node, p, ns, i, True)


@helper
def _child_importance(nodes, node, p, ns, i, is_leaf):
    """_importance's numerator and denominator, or a leaf's (_leaf_importance)."""
    num, den, gap = _importance(nodes, node, p, ns, i)
    if is_leaf and gap > 0:
        e = abs(nodes[node, NX] * p[i, 0] + nodes[node, NY] * p[i, 1]
                + nodes[node, NZ] * p[i, 2] - nodes[node, OFFSET])
        num, den = num * e, den * (gap + nodes[node, R])
    return num, den


@helper
def _step(wl, wr, nodes, left, u, prob):
    """Down to the left child or the right one: (child, u stretched, probability)."""
    if wl + wr <= 0:       # both behind the surface: by power (those samples are unlit)
        wl, wr = nodes[left, POWER], nodes[left + 1, POWER]
    pl = wl / (wl + wr)
    go_left = u < pl
    share = pl if go_left else 1.0 - pl
    u = (u - (0.0 if go_left else pl)) / share
    return left + (0 if go_left else 1), min(max(u, 0.0), _BELOW_ONE), prob * share


@helper
def worth_a_walk(nodes, p, i):
    """core/scene/light_tree.py worth_a_walk at point i."""
    dx, dy, dz = nodes[1, CX] - p[i, 0], nodes[1, CY] - p[i, 1], nodes[1, CZ] - p[i, 2]
    return nodes[1, R] * nodes[1, R] >= FAR2 * (dx * dx + dy * dy + dz * dz)


@helper
def cut_size(leaves, count):
    """core/scene/light_tree.py cut_size."""
    k = CUT_PER_SAMPLE
    while 2 * k <= CUT_PER_SAMPLE * count and 2 * k <= MAX_CUT:
        k *= 2
    return min(k, leaves)


@helper
def cut_weights(nodes, leaves, p, ns, i, sums, k):
    """core/scene/light_tree.py cut_weights at point i, into sums[:k]."""
    total = 0.0
    for j in range(k):
        if k == leaves:
            num, den = _leaf_importance(nodes, k + j, p, ns, i)
        else:
            num, den, _ = _importance(nodes, k + j, p, ns, i)
        total += num / den if num > 0 else 0.0
        sums[j] = total
    if not total > 0:
        for j in range(k):
            total = nodes[k + j, POWER] if j == 0 else total + nodes[k + j, POWER]
            sums[j] = total


@helper
def _pick_in_cut(sums, k, u):
    """core/scene/light_tree.py _pick_in_cut for one point (its cut: sums[:k])."""
    total = sums[k - 1]
    target = u * total
    lo, hi = 0, k
    while lo < hi:                 # the first entry above target
        mid = (lo + hi) // 2
        if sums[mid] <= target:
            lo = mid + 1
        else:
            hi = mid
    j = min(lo, k - 1)
    low = sums[j - 1] if j > 0 else 0.0
    width = sums[j] - low
    stretched = (target - low) / width if width > 0 else 0.0
    return j, min(max(stretched, 0.0), _BELOW_ONE), width / total


@helper
def tree_pick(nodes, leaf, sums, k, p, ns, i, u):
    """(triangle, u stretched back to [0, 1), probability of the triangle; 0 for none) at
    point i, whose cut's running sums are sums[:k] (cut_weights)."""
    leaves = len(leaf)
    j, u, prob = _pick_in_cut(sums, k, u)
    node = k + j
    # Down through inner nodes, then the leaves (unless the cut was made of them), by one
    # step: each inlined copy of a helper lengthened the direct-light kernel's compile
    # (Numba copies inlined IR block by block), and the walk had six.
    while node < leaves:
        left = 2 * node
        to_leaves = left >= leaves
        nl, dl = _child_importance(nodes, left, p, ns, i, to_leaves)
        nr, dr = _child_importance(nodes, left + 1, p, ns, i, to_leaves)
        node, u, prob = _step(nl * dr, nr * dl, nodes, left, u, prob)
    return leaf[node - leaves], u, prob
