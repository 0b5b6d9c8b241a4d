"""Forward kinematics of the articulated body in a moving vehicle, and the position rates.

The vehicle is link 0 with prescribed motion: its spatial velocity `base_v` = (omega, v) in
vehicle coordinates. Joint i connects segment i to parent[i] (conventions: occupant/spatial.py);
the free joint's velocity is (omega, v_cg relative to the vehicle) in the root frame, a ball
joint's the relative angular velocity in the child frame, a pin's the angle rate. Quaternions
evolve by dq/dt = 1/2 q (x) (0, omega_child): no singular posture.

Kernels (numba, cache=True) on `BodyArrays` (occupant/kernel_data.py):

- `joint_placement`: E and r of one joint at q;
- `forward_kinematics`: segment rotations, positions, spatial velocities (into given arrays;
  `segment_kinematics` allocates and returns them);
- `relative_motion`: segment velocities relative to the vehicle, vehicle coordinates;
- `position_derivative`: dq/dt from v; `normalize_quaternions`: renormalise q in place.
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_data import JOINT_BALL, JOINT_FREE, JOINT_PIN, Kinematics
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from occupant.spatial import motion_subspace, motion_to_child, quat_to_matrix
from plumbing.kernel_cache import njit


@njit(cache=True, **CALLEE_ONLY)
def joint_placement(body, i, q, E, r, R):
    """E (parent -> child rotation) and r (child CG in parent coordinates) of joint i at q.

    R (3, 3) is scratch (gets the child -> parent rotation)."""
    jtype, q_index, axis = body.joint_type, body.q_index, body.joint_axis
    ppt, cpt = body.joint_parent_point, body.joint_child_point
    k = q_index[i]
    if jtype[i] == JOINT_FREE:
        quat_to_matrix(q[k + 3], q[k + 4], q[k + 5], q[k + 6], R)
        for a in range(3):
            r[a] = q[k + a]
    else:
        if jtype[i] == JOINT_BALL:
            quat_to_matrix(q[k], q[k + 1], q[k + 2], q[k + 3], R)
        else:
            th = q[k]
            s = np.sin(0.5 * th)
            quat_to_matrix(np.cos(0.5 * th), s * axis[i, 0], s * axis[i, 1], s * axis[i, 2], R)
        for a in range(3):
            r[a] = ppt[i, a] - (R[a, 0] * cpt[i, 0] + R[a, 1] * cpt[i, 1] + R[a, 2] * cpt[i, 2])
    for a in range(3):
        for b in range(3):
            E[a, b] = R[b, a]


@njit(cache=True, **CALLEE_ONLY)
def forward_kinematics(body, q, v, base_v, kin):
    """Placements and velocities of all segments at (q, v) into `kin` (a `Kinematics`).

    Outputs: E (ns, 3, 3) parent -> child rotations, r (ns, 3) child CG in parent coordinates,
    R_veh (ns, 3, 3) segment -> vehicle rotation, p_veh (ns, 3) CG in vehicle coordinates,
    vel (ns, 6) spatial velocity (inertial, segment coordinates), vJ (ns, 6) joint velocity S qd.
    """
    E, r, R_veh, p_veh, vel, vJ = kin.E, kin.r, kin.R_veh, kin.p_veh, kin.vel, kin.vJ
    parent, jtype, v_index = body.parent, body.joint_type, body.v_index
    cpt, axis = body.joint_child_point, body.joint_axis
    ns = parent.shape[0]
    S = np.empty((6, 6))
    tmp = np.empty(6)
    R = np.empty((3, 3))
    for i in range(ns):
        joint_placement(body, i, q, E[i], r[i], R)
        nd = motion_subspace(jtype[i], axis[i], cpt[i], S)
        kv = v_index[i]
        for a in range(6):
            acc = 0.0
            for d in range(nd):
                acc += S[a, d] * v[kv + d]
            vJ[i, a] = acc
        p = parent[i]
        if p < 0:
            motion_to_child(E[i], r[i], base_v, tmp)
            for a in range(3):
                p_veh[i, a] = r[i, a]
                for b in range(3):
                    R_veh[i, a, b] = E[i, b, a]
        else:
            motion_to_child(E[i], r[i], vel[p], tmp)
            for a in range(3):
                p_veh[i, a] = p_veh[p, a]
                for b in range(3):
                    p_veh[i, a] += R_veh[p, a, b] * r[i, b]
                    acc = 0.0
                    for c in range(3):
                        acc += R_veh[p, a, c] * E[i, b, c]
                    R_veh[i, a, b] = acc
        for a in range(6):
            vel[i, a] = tmp[a] + vJ[i, a]


@njit(cache=True, **PYTHON_ENTRY)
def segment_kinematics(body, q, v, base_v):
    """Allocating form of `forward_kinematics`: returns a new `Kinematics` (for one-off
    calls; the integrators pass their workspace's instead)."""
    ns = body.parent.shape[0]
    kin = Kinematics(np.empty((ns, 3, 3)), np.empty((ns, 3)), np.empty((ns, 3, 3)),
                     np.empty((ns, 3)), np.empty((ns, 6)), np.empty((ns, 6)))
    forward_kinematics(body, q, v, base_v, kin)
    return kin


@njit(cache=True, **CALLEE_ONLY)
def relative_motion(base_v, kin, v_rel, w_rel):
    """CG velocity v_rel (ns, 3) and angular velocity w_rel (ns, 3) of each segment relative to
    the vehicle, vehicle coordinates, from the `Kinematics` kin."""
    R_veh, p_veh, vel = kin.R_veh, kin.p_veh, kin.vel
    ns = R_veh.shape[0]
    for i in range(ns):
        for a in range(3):
            w = 0.0
            u = 0.0
            for b in range(3):
                w += R_veh[i, a, b] * vel[i, b]
                u += R_veh[i, a, b] * vel[i, 3 + b]
            w_rel[i, a] = w - base_v[a]
            v_rel[i, a] = u - base_v[3 + a]
        # minus the vehicle's own velocity at the CG: omega_v x p
        v_rel[i, 0] -= base_v[1] * p_veh[i, 2] - base_v[2] * p_veh[i, 1]
        v_rel[i, 1] -= base_v[2] * p_veh[i, 0] - base_v[0] * p_veh[i, 2]
        v_rel[i, 2] -= base_v[0] * p_veh[i, 1] - base_v[1] * p_veh[i, 0]


@njit(cache=True, **CALLEE_ONLY)
def position_derivative(body, q, v, qdot):
    """dq/dt from v: root position rate R v_lin, quaternion rates 1/2 q (x) (0, w), pin rates."""
    parent, jtype, q_index, v_index = body.parent, body.joint_type, body.q_index, body.v_index
    R = np.empty((3, 3))
    for i in range(parent.shape[0]):
        k = q_index[i]
        kv = v_index[i]
        if jtype[i] == JOINT_PIN:
            qdot[k] = v[kv]
            continue
        kq = k
        kw = kv
        if jtype[i] == JOINT_FREE:
            quat_to_matrix(q[k + 3], q[k + 4], q[k + 5], q[k + 6], R)
            for a in range(3):
                qdot[k + a] = R[a, 0] * v[kv + 3] + R[a, 1] * v[kv + 4] + R[a, 2] * v[kv + 5]
            kq = k + 3
        w0, w1, w2 = v[kw], v[kw + 1], v[kw + 2]
        a0, a1, a2, a3 = q[kq], q[kq + 1], q[kq + 2], q[kq + 3]
        qdot[kq] = 0.5 * (-a1 * w0 - a2 * w1 - a3 * w2)
        qdot[kq + 1] = 0.5 * (a0 * w0 + a2 * w2 - a3 * w1)
        qdot[kq + 2] = 0.5 * (a0 * w1 + a3 * w0 - a1 * w2)
        qdot[kq + 3] = 0.5 * (a0 * w2 + a1 * w1 - a2 * w0)


@njit(cache=True, **PYTHON_ENTRY)
def normalize_quaternions(body, q):
    """Renormalise every quaternion in q in place (integrators call this after each step)."""
    jtype, q_index = body.joint_type, body.q_index
    for i in range(jtype.shape[0]):
        if jtype[i] == JOINT_PIN:
            continue
        k = q_index[i] + (3 if jtype[i] == JOINT_FREE else 0)
        n = np.sqrt(q[k] ** 2 + q[k + 1] ** 2 + q[k + 2] ** 2 + q[k + 3] ** 2)
        for a in range(4):
            q[k + a] /= n

