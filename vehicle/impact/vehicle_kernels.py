"""Compiled (numba) per-step arithmetic of the test vehicle (vehicle_body.py): suspension
forces, rolling-resistance torques and the work each mechanism did over the last step.

The kernel does, element by element, the arithmetic of the numpy expressions it stands for in
the same order of operations (sums as `np.sum`, clips as `np.clip`: vehicle/impact/numpy_order.py),
so the figures are the same bit for bit (tests/vehicle/test_vehicle_kernels.py compares the two
on random states). Units: SI (m, rad, N, N m, J, s).
"""

from __future__ import annotations

import numpy as np

from plumbing.kernel_cache import njit
from vehicle.impact.numpy_order import clip_max, clip_min, maximum, np_sum


@njit(cache=True)
def vehicle_controls(flat, order, rr_torque_prev, normal, dt, preload, stiffness, damping, bump_stiffness,
                     bump_travel, rebound_travel, rolling_resistance, wheel_radius, spin_smoothing,
                     q_out, torques_out, rr_out):
    """flat: (3 m,) per pybullet joint (q, qd, applied motor force); order: (m,) the joints in
    the order carriers (4), wheels (4), bumper, sides (2). rr_torque_prev: (4,) rolling torques
    of the last step; normal: (4,) wheel contact normal forces now; preload: (4,) spring
    preloads. Out: q_out (m,) joint positions in `order`, torques_out (8,) carrier forces then
    wheel torques to apply, rr_out (4,) the rolling torques. Returns the work (J) over the last
    step of the dampers, rolling resistance, front crush motor and side crush motors."""
    m = order.shape[0]
    q = q_out
    qd = np.empty(m)
    applied = np.empty(m)
    for i in range(m):
        j = order[i]
        q[i] = flat[3 * j]
        qd[i] = flat[3 * j + 1]
        applied[i] = flat[3 * j + 2]
    terms = np.empty(4)
    for i in range(4):
        terms[i] = damping * (qd[i] * qd[i])
    damper_j = np_sum(terms) * dt
    for i in range(4):
        terms[i] = abs(rr_torque_prev[i] * qd[4 + i])
    rolling_j = np_sum(terms) * dt
    crush_j = abs(applied[8] * qd[8]) * dt
    sides = np.empty(2)
    for i in range(2):
        sides[i] = abs(applied[9 + i] * qd[9 + i])
    side_j = np_sum(sides) * dt
    for i in range(4):
        comp = q[i]
        force = (preload[i] + stiffness * comp) + damping * qd[i]
        force = force + bump_stiffness * maximum(comp - bump_travel, 0.0)  # np.clip(x, 0.0, None)
        force = force - bump_stiffness * maximum(-comp - rebound_travel, 0.0)
        torques_out[i] = -force
        spin = clip_min(clip_max(qd[4 + i] / spin_smoothing, -1.0), 1.0)
        rr = ((-rolling_resistance) * normal[i]) * wheel_radius * spin
        rr_out[i] = rr
        torques_out[4 + i] = rr
    return damper_j, rolling_j, crush_j, side_j
