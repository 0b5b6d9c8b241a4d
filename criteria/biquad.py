"""The forward-backward run of one 2-pole section (b, a) over a record: what
scipy.signal.filtfilt(b, a, x, axis=0, padtype=None) computes, compiled here so the criteria
need no scipy.signal (its import costs about half a CPU second of every run).

`phaseless_biquad(b, a, x)` starts each pass in steady state (scipy.signal.lfilter_zi: the
state whose response to a constant input is that constant, times the pass's first input) and
runs the transposed direct form II recursion of scipy.signal.lfilter, with its operations in
the same order:

    y[i] = z1 + b0 x[i]
    z1   = (z2 + x[i] b1) - y[i] a1
    z2   = x[i] b2 - y[i] a2

No fastmath (no fused multiply-adds), so the figures are the same bit for bit as scipy's
(tests/criteria/test_biquad.py compares the two on random records).
"""

from __future__ import annotations

import numpy as np

from plumbing.kernel_cache import njit


def steady_state(b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """(2,) initial state of a 2-pole section for a unit step (scipy.signal.lfilter_zi):
    zi = A zi + B with A the transposed companion matrix of a, B = b[1:] - a[1:] b0; a[0] = 1."""
    companion_t = np.array([[-a[1], 1.0], [-a[2], 0.0]])  # scipy.linalg.companion(a).T
    return np.linalg.solve(np.eye(2) - companion_t, b[1:] - a[1:] * b[0])


@njit(cache=True)
def _pass(b, a, x, z_start, reverse):
    """One pass of the section over each column of x (n, k); z_start (2,) scaled by the
    column's first input of the pass. reverse: run from the last sample to the first."""
    n, k = x.shape
    y = np.empty_like(x)
    for j in range(k):
        first = x[n - 1, j] if reverse else x[0, j]
        z1 = z_start[0] * first
        z2 = z_start[1] * first
        for step in range(n):
            i = n - 1 - step if reverse else step
            xi = x[i, j]
            yi = z1 + b[0] * xi
            z1 = z2 + xi * b[1] - yi * a[1]
            z2 = xi * b[2] - yi * a[2]
            y[i, j] = yi
    return y


def phaseless_biquad(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The section (b, a: 3 coefficients each, a[0] = 1) run forward, then backward, along
    axis 0 of x ((n,) or (n, k)); each pass starts in steady state on its first input."""
    b = np.ascontiguousarray(b, dtype=float)
    a = np.ascontiguousarray(a, dtype=float)
    if b.shape != (3,) or a.shape != (3,) or a[0] != 1.0:
        raise ValueError(f"a 2-pole section needs 3 coefficients b, a with a[0] = 1, got b={b}, a={a}")
    x = np.asarray(x, dtype=float)
    columns = np.ascontiguousarray(x.reshape(x.shape[0], -1))
    zi = steady_state(b, a)
    forward = _pass(b, a, columns, zi, False)
    return _pass(b, a, forward, zi, True).reshape(x.shape)
