"""Compaction of a ray batch to the rays that hit something, in one pass."""
import numpy as np

from . import allocating


@allocating
def compact(idx, o, d, tmax, beta, sample, key, depth, branch, kind, stack):
    n = len(idx)
    out = (np.empty((n, 3)), np.empty((n, 3)), np.empty(n), np.empty((n, 3)),
           np.empty(n, sample.dtype), np.empty(n, key.dtype), np.empty(n, depth.dtype),
           np.empty(n, branch.dtype), np.empty(n, kind.dtype),
           np.empty((n, stack.shape[1]), stack.dtype))
    o2, d2, tmax2, beta2, sample2, key2, depth2, branch2, kind2, stack2 = out
    for j in range(n):
        i = idx[j]
        for k in range(3):
            o2[j, k] = o[i, k]
            d2[j, k] = d[i, k]
            beta2[j, k] = beta[i, k]
        tmax2[j] = tmax[i]
        sample2[j] = sample[i]
        key2[j] = key[i]
        depth2[j] = depth[i]
        branch2[j] = branch[i]
        kind2[j] = kind[i]
        for k in range(stack.shape[1]):
            stack2[j, k] = stack[i, k]
    return out
