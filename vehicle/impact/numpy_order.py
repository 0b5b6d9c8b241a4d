"""numpy's order of floating-point operations, for compiled (numba) kernels that must give the
same figures bit for bit as the numpy expressions they stand for.

`np_sum` adds a 1-D float array as `np.sum` does (pairwise summation); `clip_max` / `clip_min`
are the two steps of `np.clip(x, low, high)` with both bounds (NaN and ties keep x:
np.clip(-0.0, 0.0, 1.0) is -0.0); `maximum` is `np.maximum` of two floats, which
`np.clip(x, low, None)` calls instead (NaN wins, a tie gives the second: np.maximum(-0.0, 0.0)
is 0.0). tests/vehicle/test_vehicle_kernels.py checks these on NaN, ties and signed zeros. No
fastmath anywhere: LLVM would otherwise fuse multiply-adds and reorder sums.
"""

from __future__ import annotations

import numpy as np

from plumbing.kernel_cache import njit


@njit(cache=True)
def _pairwise_block(a, start, n):
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[start + i]
        return res
    r0, r1, r2, r3 = a[start], a[start + 1], a[start + 2], a[start + 3]
    r4, r5, r6, r7 = a[start + 4], a[start + 5], a[start + 6], a[start + 7]
    i = 8
    end = n - (n % 8)
    while i < end:
        r0 += a[start + i]
        r1 += a[start + i + 1]
        r2 += a[start + i + 2]
        r3 += a[start + i + 3]
        r4 += a[start + i + 4]
        r5 += a[start + i + 5]
        r6 += a[start + i + 6]
        r7 += a[start + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[start + i]
        i += 1
    return res


@njit(cache=True)
def np_sum(a):
    """Sum of a 1-D float array in numpy's order: blocks of up to 128 unrolled by 8, longer runs
    split in halves (rounded down to a multiple of 8) and added as a tree (post-order, explicit
    stacks: a recursive kernel does not load back from numba's cache)."""
    n = a.shape[0]
    if n <= 128:
        return _pairwise_block(a, np.int64(0), n)  # a literal 0 would compile it once more
    task_start = np.empty(192, np.int64)
    task_n = np.empty(192, np.int64)
    task_combine = np.zeros(192, np.bool_)
    values = np.empty(96)
    top = 0
    task_start[0], task_n[0], task_combine[0] = 0, n, False
    n_values = 0
    while top >= 0:
        s, m, combine = task_start[top], task_n[top], task_combine[top]
        top -= 1
        if combine:
            right = values[n_values - 1]
            left = values[n_values - 2]
            n_values -= 2
            values[n_values] = left + right
            n_values += 1
        elif m <= 128:
            values[n_values] = _pairwise_block(a, s, m)
            n_values += 1
        else:
            n2 = m // 2
            n2 -= n2 % 8
            top += 1
            task_start[top], task_n[top], task_combine[top] = s, m, True
            top += 1
            task_start[top], task_n[top], task_combine[top] = s + n2, m - n2, False
            top += 1
            task_start[top], task_n[top], task_combine[top] = s, n2, False
    return values[0]


@njit(cache=True)
def clip_max(x, low):
    """np.clip's lower bound step: low where x < low, else x (NaN and ties keep x)."""
    return low if x < low else x


@njit(cache=True)
def clip_min(x, high):
    """np.clip's upper bound step: high where x > high, else x (NaN and ties keep x)."""
    return high if x > high else x


@njit(cache=True)
def maximum(a, b):
    """np.maximum of two floats: a NaN of either wins, a tie gives b."""
    if a != a:
        return a
    return a if a > b else b
