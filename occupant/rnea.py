"""Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone 2008, chapter 5), O(n).

`rnea`: the generalised forces that produce given accelerations, and the force transmitted
across every joint. `joint_forces_from_motion`: the backward pass alone on an evaluation already
in the workspace (the joint loads occupant/outputs.py reports).
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from occupant.kinematics import segment_kinematics
from occupant.spatial import (
    force_to_parent_add,
    motion_cross,
    motion_subspace,
    motion_to_child,
)
from plumbing.kernel_cache import njit


@njit(cache=True, **PYTHON_ENTRY)
def rnea(body, q, v, qdd, base_v, base_a, f_ext, tau, f_joint, acc):
    """Inverse dynamics: generalised forces tau (nv,) that produce qdd, and joint forces.

    f_joint (ns, 6): spatial force transmitted across joint i from the parent to segment i, in
    segment i's coordinates about its CG [moment; force]. acc (ns, 6) as in `aba`.
    """
    parent, jtype, v_index = body.parent, body.joint_type, body.v_index
    mass, inertia = body.mass, body.inertia
    cpt, axis = body.joint_child_point, body.joint_axis
    ns = parent.shape[0]
    kin = segment_kinematics(body, q, v, base_v)
    E, r, vel, vJ = kin.E, kin.r, kin.vel, kin.vJ
    S = np.empty((6, 6))
    tmp = np.empty(6)
    cb = np.empty(6)
    for i in range(ns):
        nd = motion_subspace(jtype[i], axis[i], cpt[i], S)
        kv = v_index[i]
        src = base_a if parent[i] < 0 else acc[parent[i]]
        motion_to_child(E[i], r[i], src, tmp)
        motion_cross(vel[i], vJ[i], cb)
        for a in range(6):
            s_ = tmp[a] + cb[a]
            for d in range(nd):
                s_ += S[a, d] * qdd[kv + d]
            acc[i, a] = s_
        m = mass[i]
        w = vel[i]
        Iw0 = inertia[i, 0] * w[0]
        Iw1 = inertia[i, 1] * w[1]
        Iw2 = inertia[i, 2] * w[2]
        f_joint[i, 0] = inertia[i, 0] * acc[i, 0] + w[1] * Iw2 - w[2] * Iw1 - f_ext[i, 0]
        f_joint[i, 1] = inertia[i, 1] * acc[i, 1] + w[2] * Iw0 - w[0] * Iw2 - f_ext[i, 1]
        f_joint[i, 2] = inertia[i, 2] * acc[i, 2] + w[0] * Iw1 - w[1] * Iw0 - f_ext[i, 2]
        f_joint[i, 3] = m * (acc[i, 3] + w[1] * w[5] - w[2] * w[4]) - f_ext[i, 3]
        f_joint[i, 4] = m * (acc[i, 4] + w[2] * w[3] - w[0] * w[5]) - f_ext[i, 4]
        f_joint[i, 5] = m * (acc[i, 5] + w[0] * w[4] - w[1] * w[3]) - f_ext[i, 5]
    for i in range(ns - 1, -1, -1):
        nd = motion_subspace(jtype[i], axis[i], cpt[i], S)
        kv = v_index[i]
        for d in range(nd):
            s_ = 0.0
            for a in range(6):
                s_ += S[a, d] * f_joint[i, a]
            tau[kv + d] = s_
        if parent[i] >= 0:
            force_to_parent_add(E[i], r[i], f_joint[i], f_joint[parent[i]])



@njit(cache=True, **CALLEE_ONLY)
def joint_forces_from_motion(body, kin, acc, f_ext, f_joint):
    """RNEA's backward pass on a known motion: f_joint (ns, 6) is the spatial force the parent
    exerts on segment i across joint i (segment coordinates, about the CG), from the segments'
    accelerations acc (ns, 6, gravity-shifted), the velocities and placements of the
    `Kinematics` kin and the external forces f_ext (ns, 6)."""
    parent, mass, inertia = body.parent, body.mass, body.inertia
    vel, E, r = kin.vel, kin.E, kin.r
    ns = parent.shape[0]
    for i in range(ns):
        m = mass[i]
        w = vel[i]
        a = acc[i]
        Iw0 = inertia[i, 0] * w[0]
        Iw1 = inertia[i, 1] * w[1]
        Iw2 = inertia[i, 2] * w[2]
        f_joint[i, 0] = inertia[i, 0] * a[0] + w[1] * Iw2 - w[2] * Iw1 - f_ext[i, 0]
        f_joint[i, 1] = inertia[i, 1] * a[1] + w[2] * Iw0 - w[0] * Iw2 - f_ext[i, 1]
        f_joint[i, 2] = inertia[i, 2] * a[2] + w[0] * Iw1 - w[1] * Iw0 - f_ext[i, 2]
        f_joint[i, 3] = m * (a[3] + w[1] * w[5] - w[2] * w[4]) - f_ext[i, 3]
        f_joint[i, 4] = m * (a[4] + w[2] * w[3] - w[0] * w[5]) - f_ext[i, 4]
        f_joint[i, 5] = m * (a[5] + w[0] * w[4] - w[1] * w[3]) - f_ext[i, 5]
    for i in range(ns - 1, 0, -1):
        force_to_parent_add(E[i], r[i], f_joint[i], f_joint[parent[i]])
