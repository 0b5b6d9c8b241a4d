"""Element copies between arrays of the same shape, for the occupant kernels.

`dst[:] = src` with an array on the right makes numba check the shapes and, on a mismatch,
build its error message (string formatting code: about 4,000 lines of LLVM IR) inside every
kernel that does it and in every caller its code is linked into; these loops copy the same
values without it. The callers pass arrays of equal shapes by construction (the model's
preallocated tables), so nothing is checked here.
"""

from __future__ import annotations

from occupant.kernel_options import CALLEE_ONLY
from plumbing.kernel_cache import njit


@njit(cache=True, **CALLEE_ONLY)
def copy_1d(src, dst):
    """dst[i] = src[i] for every i of dst (same shape)."""
    for i in range(dst.shape[0]):
        dst[i] = src[i]


@njit(cache=True, **CALLEE_ONLY)
def copy_2d(src, dst):
    """dst[i, j] = src[i, j] for every (i, j) of dst (same shape)."""
    for i in range(dst.shape[0]):
        for j in range(dst.shape[1]):
            dst[i, j] = src[i, j]
