"""The light tree's walk (core/scene/light_tree.py pick) for one light sample, compiled:
the same operations in the same order, so both back ends pick the same triangle."""
import math

import numpy as np

from ..scene.light_tree import CUT
from . import helper, kernel

_BELOW_ONE = float(np.nextafter(1.0, 0.0))    # a constant: libm's nextafter per step cost


@helper
def _importance(center, radius, power, node, p, ns, i):
    """core/scene/light_tree.py importance with the receiver term (a shading point), as a
    numerator, a denominator and the distance to the sphere less its radius (0 inside)."""
    dx, dy, dz = center[node, 0] - p[i, 0], center[node, 1] - p[i, 1], center[node, 2] - p[i, 2]
    d2 = dx * dx + dy * dy + dz * dz
    r = radius[node]
    gap = math.sqrt(d2) - r
    nd = ns[i, 0] * dx + ns[i, 1] * dy + ns[i, 2] * dz
    # selects, not branches: which way a node goes is as good as random
    outside = gap > 0
    num = power[node] * max(min(gap, nd + r), 0.0) if outside else power[node]
    den = gap * d2 if outside else r * r
    return num, den, gap if outside else 0.0


@helper
def _leaf_importance(center, radius, power, plane, node, p, ns, i):
    """_importance of a leaf, times the emitter's cosine (LightTree.plane)."""
    num, den, gap = _importance(center, radius, power, node, p, ns, i)
    if gap > 0:
        k = node - len(plane)
        e = abs(plane[k, 0] * p[i, 0] + plane[k, 1] * p[i, 1] + plane[k, 2] * p[i, 2]
                - plane[k, 3])
        num, den = num * e, den * (gap + radius[node])
    return num, den


@helper
def _step(wl, wr, power, left, u, prob):
    """Down to the left child or the right one: (child, u stretched, probability)."""
    if wl + wr <= 0:       # both behind the surface: by power (those samples are unlit)
        wl, wr = power[left], power[left + 1]
    pl = wl / (wl + wr)
    go_left = u < pl
    share = pl if go_left else 1.0 - pl
    u = (u - (0.0 if go_left else pl)) / share
    return left + (0 if go_left else 1), min(max(u, 0.0), _BELOW_ONE), prob * share


@kernel
def cut_size(leaf):
    return min(len(leaf), CUT)


@helper
def cut_weights(center, radius, power, plane, p, ns, i, sums):
    """core/scene/light_tree.py cut_weights at point i, into sums (K,)."""
    k = len(sums)
    leaves = len(plane)
    total = 0.0
    for j in range(k):
        if k == leaves:
            num, den = _leaf_importance(center, radius, power, plane, k + j, p, ns, i)
        else:
            num, den, _ = _importance(center, radius, power, k + j, p, ns, i)
        total += num / den if num > 0 else 0.0
        sums[j] = total
    if not total > 0:
        for j in range(k):
            total = power[k + j] if j == 0 else total + power[k + j]
            sums[j] = total


@helper
def _pick_in_cut(sums, u):
    """core/scene/light_tree.py _pick_in_cut for one point."""
    k = len(sums)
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
def tree_pick(center, radius, power, leaf, plane, sums, p, ns, i, u):
    """(triangle, u stretched back to [0, 1), probability of the triangle; 0 for none) at
    point i, whose cut's running sums are `sums` (cut_weights)."""
    leaves = len(leaf)
    j, u, prob = _pick_in_cut(sums, u)
    node = len(sums) + j
    while 2 * node < leaves:       # children that are inner nodes
        left = 2 * node
        nl, dl, _ = _importance(center, radius, power, left, p, ns, i)
        nr, dr, _ = _importance(center, radius, power, left + 1, p, ns, i)
        node, u, prob = _step(nl * dr, nr * dl, power, left, u, prob)
    if node < leaves:              # then the leaves, unless the cut was made of them
        left = 2 * node
        nl, dl = _leaf_importance(center, radius, power, plane, left, p, ns, i)
        nr, dr = _leaf_importance(center, radius, power, plane, left + 1, p, ns, i)
        node, u, prob = _step(nl * dr, nr * dl, power, left, u, prob)
    return leaf[node - leaves], u, prob
