"""Spatial-vector algebra for the occupant kernels (Featherstone, "Rigid Body Dynamics
Algorithms", 2008, chapter 2): quaternions, rotation vectors, motion and force transforms,
spatial inertias, joint motion subspaces.

Conventions (shared by every kernel module: kinematics, joint_forces, aba, rnea, crba):

- Spatial vectors are [angular; linear] in segment coordinates; every segment's frame sits at
  its CG along its principal axes, so its spatial inertia is diag(I_c, m 1) and the linear part
  of a velocity is the velocity of the CG.
- A joint's placement is E (3, 3), rotating parent -> child coordinates, and r, the child
  origin in parent coordinates.
- Attitudes are unit quaternions (w, x, y, z) rotating child vectors into the parent frame.
- Motion subspaces S are constant in the child frame: free joint S = 1_6; ball
  S = [1; [c]x], c the joint centre in the child frame; pin S = [a; c x a].
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_data import JOINT_BALL, JOINT_FREE
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from plumbing.kernel_cache import njit

# No fastmath in the occupant kernels: with reassociation and FMA contraction LLVM rounds a
# kernel's arithmetic differently depending on which caller it was optimised inside and in
# which order the kernels were compiled, so a run that compiled its kernels and one that
# loaded them from numba's cache would differ in the last bits (amplified by the adaptive step
# control to ~0.5 % in occupant figures). IEEE order gives the same bits on every path.


@njit(cache=True, **CALLEE_ONLY)
def quat_to_matrix(q0, q1, q2, q3, out):
    """Rotation matrix of the unit quaternion (w, x, y, z) into out (3, 3)."""
    out[0, 0] = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    out[0, 1] = 2.0 * (q1 * q2 - q0 * q3)
    out[0, 2] = 2.0 * (q1 * q3 + q0 * q2)
    out[1, 0] = 2.0 * (q1 * q2 + q0 * q3)
    out[1, 1] = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
    out[1, 2] = 2.0 * (q2 * q3 - q0 * q1)
    out[2, 0] = 2.0 * (q1 * q3 - q0 * q2)
    out[2, 1] = 2.0 * (q2 * q3 + q0 * q1)
    out[2, 2] = 1.0 - 2.0 * (q1 * q1 + q2 * q2)


@njit(cache=True, **PYTHON_ENTRY)
def quat_log(q0, q1, q2, q3):
    """Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion."""
    if q0 < 0.0:
        q0, q1, q2, q3 = -q0, -q1, -q2, -q3
    s = np.sqrt(q1 * q1 + q2 * q2 + q3 * q3)
    if s < 1e-12:
        return 2.0 * q1, 2.0 * q2, 2.0 * q3
    angle = 2.0 * np.arctan2(s, q0)
    f = angle / s
    return f * q1, f * q2, f * q3


@njit(cache=True, **CALLEE_ONLY)
def right_jacobian_inverse(p0, p1, p2, out):
    """J_r^-1(phi) into out (3, 3): phi_dot = J_r^-1 omega (omega in the child frame)."""
    th2 = p0 * p0 + p1 * p1 + p2 * p2
    if th2 < 1e-10:
        beta = 1.0 / 12.0 + th2 / 720.0
    else:
        th = np.sqrt(th2)
        beta = 1.0 / th2 - (1.0 + np.cos(th)) / (2.0 * th * np.sin(th))
    # I + 1/2 [phi]x + beta [phi]x^2, with [phi]x^2 = phi phi^T - |phi|^2 I
    out[0, 0] = 1.0 + beta * (p0 * p0 - th2)
    out[1, 1] = 1.0 + beta * (p1 * p1 - th2)
    out[2, 2] = 1.0 + beta * (p2 * p2 - th2)
    out[0, 1] = -0.5 * p2 + beta * p0 * p1
    out[1, 0] = 0.5 * p2 + beta * p0 * p1
    out[0, 2] = 0.5 * p1 + beta * p0 * p2
    out[2, 0] = -0.5 * p1 + beta * p0 * p2
    out[1, 2] = -0.5 * p0 + beta * p1 * p2
    out[2, 1] = 0.5 * p0 + beta * p1 * p2


@njit(cache=True, **CALLEE_ONLY)
def motion_to_child(E, r, m, out):
    """out = X m: motion vector m (parent coords at the parent origin) in child coords.

    E (3, 3) rotates parent -> child coordinates (E = R_rel^T), r the child origin in parent
    coordinates. out may not alias m.
    """
    w0, w1, w2 = m[0], m[1], m[2]
    u0 = m[3] - (r[1] * w2 - r[2] * w1)
    u1 = m[4] - (r[2] * w0 - r[0] * w2)
    u2 = m[5] - (r[0] * w1 - r[1] * w0)
    for a in range(3):
        out[a] = E[a, 0] * w0 + E[a, 1] * w1 + E[a, 2] * w2
        out[3 + a] = E[a, 0] * u0 + E[a, 1] * u1 + E[a, 2] * u2


@njit(cache=True, **CALLEE_ONLY)
def force_to_parent_add(E, r, f, out):
    """out += X^T f: force vector f (child coords at the child origin) in parent coords."""
    n0 = E[0, 0] * f[0] + E[1, 0] * f[1] + E[2, 0] * f[2]
    n1 = E[0, 1] * f[0] + E[1, 1] * f[1] + E[2, 1] * f[2]
    n2 = E[0, 2] * f[0] + E[1, 2] * f[1] + E[2, 2] * f[2]
    g0 = E[0, 0] * f[3] + E[1, 0] * f[4] + E[2, 0] * f[5]
    g1 = E[0, 1] * f[3] + E[1, 1] * f[4] + E[2, 1] * f[5]
    g2 = E[0, 2] * f[3] + E[1, 2] * f[4] + E[2, 2] * f[5]
    out[0] += n0 + r[1] * g2 - r[2] * g1
    out[1] += n1 + r[2] * g0 - r[0] * g2
    out[2] += n2 + r[0] * g1 - r[1] * g0
    out[3] += g0
    out[4] += g1
    out[5] += g2


@njit(cache=True, **CALLEE_ONLY)
def motion_cross(v, m, out):
    """out = v x m (spatial motion cross product)."""
    out[0] = v[1] * m[2] - v[2] * m[1]
    out[1] = v[2] * m[0] - v[0] * m[2]
    out[2] = v[0] * m[1] - v[1] * m[0]
    out[3] = v[1] * m[5] - v[2] * m[4] + v[4] * m[2] - v[5] * m[1]
    out[4] = v[2] * m[3] - v[0] * m[5] + v[5] * m[0] - v[3] * m[2]
    out[5] = v[0] * m[4] - v[1] * m[3] + v[3] * m[1] - v[4] * m[0]


@njit(cache=True, **CALLEE_ONLY)
def transform_matrix(E, r, X):
    """X (6, 6) motion transform parent -> child (see motion_to_child)."""
    X[:, :] = 0.0
    for a in range(3):
        for b in range(3):
            X[a, b] = E[a, b]
            X[3 + a, 3 + b] = E[a, b]
    # lower-left block: -E [r]x
    for a in range(3):
        X[3 + a, 0] = -(E[a, 1] * r[2] - E[a, 2] * r[1])
        X[3 + a, 1] = -(E[a, 2] * r[0] - E[a, 0] * r[2])
        X[3 + a, 2] = -(E[a, 0] * r[1] - E[a, 1] * r[0])


@njit(cache=True, **CALLEE_ONLY)
def inertia_to_parent_add(E, r, I, out):
    """out += X^T I X: a spatial inertia I (6, 6, child coordinates at the child origin) in
    parent coordinates, by 3x3 blocks (about 40 % of the flops of the 6x6 products).

    With I = [[A, B], [B^T, C]], rotate A, B, C into the parent's axes (E^T . E), then shift the
    origin by r: [[A + rx B^T - (B + rx C) rx, B + rx C], [B^T - C rx, C]], rx = [r]x.
    """
    A = np.empty((3, 3))
    Bm = np.empty((3, 3))
    C = np.empty((3, 3))
    T = np.empty((3, 3))
    for blk in range(3):
        ro = 0 if blk < 2 else 3
        co = 0 if blk == 0 else 3
        # T = I_blk E
        for a in range(3):
            for b in range(3):
                T[a, b] = I[ro + a, co] * E[0, b] + I[ro + a, co + 1] * E[1, b] + I[ro + a, co + 2] * E[2, b]
        dst = A if blk == 0 else (Bm if blk == 1 else C)
        for a in range(3):
            for b in range(3):
                dst[a, b] = E[0, a] * T[0, b] + E[1, a] * T[1, b] + E[2, a] * T[2, b]
    r0, r1, r2 = r[0], r[1], r[2]
    # P = B + rx C ; Q = rx B^T ; A' = A + Q - P rx ; lower-left = B^T - C rx
    P = np.empty((3, 3))
    for b in range(3):
        P[0, b] = Bm[0, b] + r1 * C[2, b] - r2 * C[1, b]
        P[1, b] = Bm[1, b] + r2 * C[0, b] - r0 * C[2, b]
        P[2, b] = Bm[2, b] + r0 * C[1, b] - r1 * C[0, b]
    for a in range(3):
        # (rx B^T)[a, b] with B^T[c, b] = B[b, c]
        q0 = 0.0
        for b in range(3):
            if a == 0:
                q0 = r1 * Bm[b, 2] - r2 * Bm[b, 1]
            elif a == 1:
                q0 = r2 * Bm[b, 0] - r0 * Bm[b, 2]
            else:
                q0 = r0 * Bm[b, 1] - r1 * Bm[b, 0]
            # (P rx)[a, b] = sum_c P[a, c] rx[c, b]
            if b == 0:
                prx = P[a, 1] * r2 - P[a, 2] * r1
            elif b == 1:
                prx = P[a, 2] * r0 - P[a, 0] * r2
            else:
                prx = P[a, 0] * r1 - P[a, 1] * r0
            top = A[a, b] + q0 - prx
            out[a, b] += top
            out[a, 3 + b] += P[a, b]
            out[3 + b, a] += P[a, b]
            out[3 + a, 3 + b] += C[a, b]


@njit(cache=True, **CALLEE_ONLY)
def motion_subspace(jtype, axis, c, S):
    """S (6, 6) with the joint's columns first; returns the joint's number of DOF."""
    S[:, :] = 0.0
    if jtype == JOINT_FREE:
        for a in range(6):
            S[a, a] = 1.0
        return 6
    if jtype == JOINT_BALL:
        for a in range(3):
            S[a, a] = 1.0
        # linear rows [c]x
        S[3, 1] = -c[2]
        S[3, 2] = c[1]
        S[4, 0] = c[2]
        S[4, 2] = -c[0]
        S[5, 0] = -c[1]
        S[5, 1] = c[0]
        return 3
    S[0, 0] = axis[0]
    S[1, 0] = axis[1]
    S[2, 0] = axis[2]
    S[3, 0] = c[1] * axis[2] - c[2] * axis[1]
    S[4, 0] = c[2] * axis[0] - c[0] * axis[2]
    S[5, 0] = c[0] * axis[1] - c[1] * axis[0]
    return 1

