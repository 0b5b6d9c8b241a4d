"""The joint-space inertia matrix by the composite-rigid-body algorithm (Featherstone 2008,
chapter 6): for checks against pybullet and Lagrange's equations (tests), not the integrators.
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_options import PYTHON_ENTRY
from occupant.kinematics import joint_placement
from occupant.spatial import force_to_parent_add, motion_subspace, transform_matrix
from plumbing.kernel_cache import njit


@njit(cache=True, **PYTHON_ENTRY)
def mass_matrix(body, q, M):
    """Joint-space inertia matrix M (nv, nv) by the composite-rigid-body algorithm."""
    parent, jtype, v_index = body.parent, body.joint_type, body.v_index
    mass, inertia = body.mass, body.inertia
    cpt, axis = body.joint_child_point, body.joint_axis
    ns = parent.shape[0]
    E = np.empty((ns, 3, 3))
    r = np.empty((ns, 3))
    R = np.empty((3, 3))
    for i in range(ns):
        joint_placement(body, i, q, E[i], r[i], R)
    IC = np.zeros((ns, 6, 6))
    for i in range(ns):
        for a in range(3):
            IC[i, a, a] = inertia[i, a]
            IC[i, 3 + a, 3 + a] = mass[i]
    X = np.empty((6, 6))
    tmp66 = np.empty((6, 6))
    for i in range(ns - 1, 0, -1):
        p = parent[i]
        transform_matrix(E[i], r[i], X)
        for a in range(6):
            for b in range(6):
                s_ = 0.0
                for c in range(6):
                    s_ += IC[i, a, c] * X[c, b]
                tmp66[a, b] = s_
        for a in range(6):
            for b in range(6):
                s_ = 0.0
                for c in range(6):
                    s_ += X[c, a] * tmp66[c, b]
                IC[p, a, b] += s_
    M[:, :] = 0.0
    S = np.empty((6, 6))
    Sj = np.empty((6, 6))
    F = np.empty((6, 6))
    Fn = np.empty((6, 6))
    for i in range(ns):
        nd = motion_subspace(jtype[i], axis[i], cpt[i], S)
        kv = v_index[i]
        for a in range(6):
            for d in range(nd):
                s_ = 0.0
                for b in range(6):
                    s_ += IC[i, a, b] * S[b, d]
                F[a, d] = s_
        for d in range(nd):
            for e in range(nd):
                s_ = 0.0
                for a in range(6):
                    s_ += S[a, d] * F[a, e]
                M[kv + d, kv + e] = s_
        j = i
        while parent[j] >= 0:
            # F = X_j^T F (to the parent's coordinates)
            for d in range(nd):
                col = np.zeros(6)
                force_to_parent_add(E[j], r[j], F[:, d].copy(), col)
                for a in range(6):
                    Fn[a, d] = col[a]
            for d in range(nd):
                for a in range(6):
                    F[a, d] = Fn[a, d]
            j = parent[j]
            ndj = motion_subspace(jtype[j], axis[j], cpt[j], Sj)
            kvj = v_index[j]
            for e in range(ndj):
                for d in range(nd):
                    s_ = 0.0
                    for a in range(6):
                        s_ += Sj[a, e] * F[a, d]
                    M[kvj + e, kv + d] = s_
                    M[kv + d, kvj + e] = s_
