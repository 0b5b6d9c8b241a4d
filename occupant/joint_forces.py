"""Generalised joint forces: spine springs, muscle-tone damping, range-of-motion stops.

Springs act on the rotation vector from the joint's rest orientation (BodyArrays.joint_rest,
q_r): phi_s = log(q_r^-1 (x) q_rel) (a pin: theta - theta_r), with potential
1/2 sum k_j phi_s,j^2 and generalised force -J_r(phi_s)^-T K phi_s (J_r the right Jacobian of
SO(3); since q_r is constant, d/dt (q_r^-1 q_rel) = 1/2 (q_r^-1 q_rel) (x) (0, omega) with the
same child-frame omega, so phi_s_dot = J_r^-1(phi_s) omega), so they are exactly conservative;
damping is -c omega_rel; stops act on phi = log(q_rel) (the range of motion is measured from the
standing posture), push back with k_stop * excess and damp with c_stop only while beyond a limit,
the sum clipped so it never pulls toward the limit.
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_data import JOINT_FREE, JOINT_PIN
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from occupant.spatial import quat_log, right_jacobian_inverse
from plumbing.kernel_cache import njit


@njit(cache=True, **CALLEE_ONLY)
def stop_torque(excess, rate, k, c):
    """Range-of-motion stop: -k excess - c rate beyond the limit, never pulling toward it
    (the damper may only resist, so the stop cannot stick the joint to its limit)."""
    t = -k * excess - c * rate
    if excess > 0.0:
        return min(t, 0.0)
    return max(t, 0.0)


@njit(cache=True, **PYTHON_ENTRY)
def joint_forces(body, q, v, scale_springs, scale_damping, use_stops, tau):
    """Generalised joint forces (springs, damping, stops) into tau (nv,), root entries zero.

    Also returns the potential energy of the springs (J) for energy checks. scale_springs and
    scale_damping multiply the file's coefficients (1.0 normally; 0.0 switches them off).
    Springs pull toward the rest orientation (body.joint_rest, see the module doc), stops act
    on the rotation from the standing posture.
    """
    parent, jtype, q_index, v_index = body.parent, body.joint_type, body.q_index, body.v_index
    stiff, damp, rest = body.stiffness, body.damping, body.joint_rest
    lo, hi, stop_k, stop_c = body.rom_lower, body.rom_upper, body.stop_stiffness, body.stop_damping
    Jinv = np.empty((3, 3))
    Jstop = np.empty((3, 3))
    f = np.zeros(3)
    fs = np.zeros(3)
    energy = 0.0
    for i in range(parent.shape[0]):
        kv = v_index[i]
        if jtype[i] == JOINT_FREE:
            for a in range(6):
                tau[kv + a] = 0.0
            continue
        if jtype[i] == JOINT_PIN:
            th = q[q_index[i]]
            thd = v[kv]
            ths = th - rest[i, 0]
            t = -scale_springs * stiff[i, 0] * ths - scale_damping * damp[i] * thd
            energy += 0.5 * scale_springs * stiff[i, 0] * ths * ths
            if use_stops:
                if th > hi[i, 0]:
                    t += stop_torque(th - hi[i, 0], thd, stop_k[i], stop_c[i])
                elif th < lo[i, 0]:
                    t += stop_torque(th - lo[i, 0], thd, stop_k[i], stop_c[i])
            tau[kv] = t
            continue
        k = q_index[i]
        q0, q1, q2, q3 = q[k], q[k + 1], q[k + 2], q[k + 3]
        w0, w1, w2 = v[kv], v[kv + 1], v[kv + 2]
        for a in range(3):
            tau[kv + a] = -scale_damping * damp[i] * v[kv + a]
        # spring: rotation from the rest orientation, q_s = conj(q_r) (x) q (skipped when the
        # joint has no stiffness: the shoulders and hips carry none)
        ks0, ks1, ks2 = scale_springs * stiff[i, 0], scale_springs * stiff[i, 1], scale_springs * stiff[i, 2]
        if ks0 != 0.0 or ks1 != 0.0 or ks2 != 0.0:
            r0, r1, r2, r3 = rest[i, 0], rest[i, 1], rest[i, 2], rest[i, 3]
            s0 = r0 * q0 + r1 * q1 + r2 * q2 + r3 * q3
            s1 = r0 * q1 - q0 * r1 - (r2 * q3 - r3 * q2)
            s2 = r0 * q2 - q0 * r2 - (r3 * q1 - r1 * q3)
            s3 = r0 * q3 - q0 * r3 - (r1 * q2 - r2 * q1)
            p0, p1, p2 = quat_log(s0, s1, s2, s3)
            right_jacobian_inverse(p0, p1, p2, Jinv)
            fs[0], fs[1], fs[2] = -ks0 * p0, -ks1 * p1, -ks2 * p2
            energy += 0.5 * (ks0 * p0 * p0 + ks1 * p1 * p1 + ks2 * p2 * p2)
            for a in range(3):
                tau[kv + a] += Jinv[0, a] * fs[0] + Jinv[1, a] * fs[1] + Jinv[2, a] * fs[2]
        if use_stops:
            n0, n1, n2 = quat_log(q0, q1, q2, q3)
            phi = (n0, n1, n2)
            engaged = False
            for a in range(3):
                f[a] = 0.0
                if phi[a] > hi[i, a] or phi[a] < lo[i, a]:
                    engaged = True
            if engaged:
                right_jacobian_inverse(n0, n1, n2, Jstop)
                for a in range(3):
                    excess = 0.0
                    if phi[a] > hi[i, a]:
                        excess = phi[a] - hi[i, a]
                    elif phi[a] < lo[i, a]:
                        excess = phi[a] - lo[i, a]
                    if excess != 0.0:
                        phi_dot = Jstop[a, 0] * w0 + Jstop[a, 1] * w1 + Jstop[a, 2] * w2
                        f[a] = stop_torque(excess, phi_dot, stop_k[i], stop_c[i])
                for a in range(3):
                    tau[kv + a] += Jstop[0, a] * f[0] + Jstop[1, a] * f[1] + Jstop[2, a] * f[2]
    return energy

