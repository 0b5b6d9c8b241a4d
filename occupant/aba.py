"""Forward dynamics by the articulated-body algorithm (Featherstone 2008, chapter 7), O(n).

The vehicle is link 0 with prescribed motion; gravity enters as a fictitious base acceleration
(`base_a` linear part minus g), so every segment's spatial acceleration here excludes gravity
(add g for the classical acceleration: occupant/outputs.py). The velocity-product term is
c_i = v_i x (S_i qd_i) (conventions: occupant/spatial.py).

Kernels: `aba_core` (passes 2 and 3 on the kinematics of `forward_kinematics`, workspace arrays
given: what the right-hand side calls) and `aba` (allocating convenience form, one call).
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_data import AbaScratch
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from occupant.kinematics import segment_kinematics
from occupant.spatial import (
    force_to_parent_add,
    inertia_to_parent_add,
    motion_cross,
    motion_subspace,
    motion_to_child,
)
from plumbing.kernel_cache import njit


@njit(cache=True, **PYTHON_ENTRY)
def aba(body, q, v, tau, base_v, base_a, f_ext, qdd, acc):
    """Forward dynamics by the articulated-body algorithm: qdd (nv,) and acc (ns, 6).

    tau (nv,) generalised joint forces (root entries: generalised forces on the free joint,
    normally zero); base_v / base_a the vehicle's spatial velocity and (gravity-shifted)
    acceleration in vehicle coordinates; f_ext (ns, 6) external spatial force on each segment
    in segment coordinates about its CG [moment; force]. acc gets each segment's spatial
    acceleration (segment coordinates, gravity-shifted: add g for the true acceleration).
    Allocating convenience form of `aba_core` (which the integrators call with a workspace).
    """
    ns = body.parent.shape[0]
    kin = segment_kinematics(body, q, v, base_v)
    scratch = AbaScratch(np.empty((ns, 6, 6)), np.empty((ns, 6)), np.empty((ns, 6)),
                         np.empty((ns, 6, 3)), np.empty((ns, 3, 3)), np.empty((ns, 3)))
    aba_core(body, kin, tau, base_a, f_ext, qdd, acc, scratch)


@njit(cache=True, **CALLEE_ONLY)
def inverse_3x3(A, out):
    """out = A^-1 for a symmetric positive-definite 3x3 (explicit cofactors)."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    inv = 1.0 / det
    out[0, 0] = c00 * inv
    out[1, 0] = c01 * inv
    out[2, 0] = c02 * inv
    out[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) * inv
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) * inv
    out[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) * inv
    out[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) * inv
    out[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) * inv
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) * inv


@njit(cache=True, **CALLEE_ONLY)
def solve_spd6(A, b, x):
    """x = A^-1 b for a symmetric positive-definite 6x6 (Cholesky, no LAPACK call)."""
    L = np.zeros((6, 6))
    for i in range(6):
        for j in range(i + 1):
            s_ = A[i, j]
            for k in range(j):
                s_ -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = np.sqrt(s_)
            else:
                L[i, j] = s_ / L[j, j]
    y = np.empty(6)
    for i in range(6):
        s_ = b[i]
        for k in range(i):
            s_ -= L[i, k] * y[k]
        y[i] = s_ / L[i, i]
    for i in range(5, -1, -1):
        s_ = y[i]
        for k in range(i + 1, 6):
            s_ -= L[k, i] * x[k]
        x[i] = s_ / L[i, i]


@njit(cache=True, **CALLEE_ONLY)
def aba_core(body, kin, tau, base_a, f_ext, qdd, acc, scratch):
    """ABA passes 2 and 3 on the `Kinematics` kin from `forward_kinematics`, intermediates in
    the `AbaScratch` scratch; arguments and outputs as in `aba`."""
    E, r, vel, vJ = kin.E, kin.r, kin.vel, kin.vJ
    IA, pA, cb, U, Dinv, uu = scratch.IA, scratch.pA, scratch.cb, scratch.U, scratch.Dinv, scratch.uu
    parent, jtype, v_index = body.parent, body.joint_type, body.v_index
    mass, inertia = body.mass, body.inertia
    cpt, axis = body.joint_child_point, body.joint_axis
    ns = parent.shape[0]
    for i in range(ns):
        motion_cross(vel[i], vJ[i], cb[i])
        m = mass[i]
        w = vel[i]
        Iw0 = inertia[i, 0] * w[0]
        Iw1 = inertia[i, 1] * w[1]
        Iw2 = inertia[i, 2] * w[2]
        for a in range(6):
            for b in range(6):
                IA[i, a, b] = 0.0
        for a in range(3):
            IA[i, a, a] = inertia[i, a]
            IA[i, 3 + a, 3 + a] = m
        pA[i, 0] = w[1] * Iw2 - w[2] * Iw1 - f_ext[i, 0]
        pA[i, 1] = w[2] * Iw0 - w[0] * Iw2 - f_ext[i, 1]
        pA[i, 2] = w[0] * Iw1 - w[1] * Iw0 - f_ext[i, 2]
        pA[i, 3] = m * (w[1] * w[5] - w[2] * w[4]) - f_ext[i, 3]
        pA[i, 4] = m * (w[2] * w[3] - w[0] * w[5]) - f_ext[i, 4]
        pA[i, 5] = m * (w[0] * w[4] - w[1] * w[3]) - f_ext[i, 5]
    S = np.empty((6, 6))
    Ia = np.empty((6, 6))
    UD = np.empty((6, 3))
    Du = np.empty(3)
    pa = np.empty(6)
    D = np.zeros((3, 3))
    for i in range(ns - 1, 0, -1):
        nd = motion_subspace(jtype[i], axis[i], cpt[i], S)
        kv = v_index[i]
        for a in range(6):
            for d in range(nd):
                acc_ = 0.0
                for b in range(6):
                    acc_ += IA[i, a, b] * S[b, d]
                U[i, a, d] = acc_
        for d in range(nd):
            for e in range(nd):
                acc_ = 0.0
                for a in range(6):
                    acc_ += S[a, d] * U[i, a, e]
                D[d, e] = acc_
            acc_ = 0.0
            for a in range(6):
                acc_ += S[a, d] * pA[i, a]
            uu[i, d] = tau[kv + d] - acc_
        if nd == 1:
            Dinv[i, 0, 0] = 1.0 / D[0, 0]
        else:
            inverse_3x3(D, Dinv[i])
        # Ia = IA - U Dinv U^T ; pa = pA + Ia c + U Dinv u  (UD = U Dinv first)
        for a in range(6):
            for d in range(nd):
                s_ = 0.0
                for e in range(nd):
                    s_ += U[i, a, e] * Dinv[i, e, d]
                UD[a, d] = s_
        for a in range(6):
            for b in range(a, 6):
                s_ = 0.0
                for d in range(nd):
                    s_ += UD[a, d] * U[i, b, d]
                Ia[a, b] = IA[i, a, b] - s_
                Ia[b, a] = Ia[a, b]
        for d in range(nd):
            s_ = 0.0
            for e in range(nd):
                s_ += Dinv[i, d, e] * uu[i, e]
            Du[d] = s_
        for a in range(6):
            s_ = pA[i, a]
            for b in range(6):
                s_ += Ia[a, b] * cb[i, b]
            for d in range(nd):
                s_ += U[i, a, d] * Du[d]
            pa[a] = s_
        p = parent[i]
        inertia_to_parent_add(E[i], r[i], Ia, IA[p])
        force_to_parent_add(E[i], r[i], pa, pA[p])
    # root: free joint on the prescribed vehicle, IA a_root + pA = tau_root (module doc)
    tmp = np.empty(6)
    kv0 = v_index[0]
    for a in range(6):
        tmp[a] = tau[kv0 + a] - pA[0, a]
    a_root = np.empty(6)
    solve_spd6(IA[0], tmp, a_root)
    motion_to_child(E[0], r[0], base_a, tmp)
    for a in range(6):
        acc[0, a] = a_root[a]
        qdd[kv0 + a] = a_root[a] - tmp[a] - cb[0, a]
    for i in range(1, ns):
        nd = motion_subspace(jtype[i], axis[i], cpt[i], S)
        kv = v_index[i]
        motion_to_child(E[i], r[i], acc[parent[i]], tmp)
        for a in range(6):
            tmp[a] += cb[i, a]
        for d in range(nd):
            s_ = uu[i, d]
            for a in range(6):
                s_ -= U[i, a, d] * tmp[a]
            pa[d] = s_
        for d in range(nd):
            s_ = 0.0
            for e in range(nd):
                s_ += Dinv[i, d, e] * pa[e]
            qdd[kv + d] = s_
        for a in range(6):
            s_ = tmp[a]
            for d in range(nd):
                s_ += S[a, d] * qdd[kv + d]
            acc[i, a] = s_

