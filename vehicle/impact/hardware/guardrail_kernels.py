"""Compiled (numba) per-step laws of the guardrail: rail joints, post-soil hinges, rail-post connections.

Each kernel does, element by element, the arithmetic of the array expressions it replaces in
the same order of operations, and its sums follow numpy's pairwise summation
(vehicle/impact/numpy_order.py: `np_sum`), so a run gives the same figures bit for bit as the
plain numpy laws (tests/vehicle/test_guardrail_kernels.py compares them on random states).
Units: SI (m, rad, N, N m, J, s).

Link-state rows (`LS_*`): one row of 16 floats per link, packed from pybullet's getLinkState(s)
tuple: COM position (0:3), link-frame origin (3:6), link-frame quaternion x y z w (6:10), COM
velocity (10:13), angular velocity (13:16), all in the world frame.
"""

from __future__ import annotations

import numpy as np

from plumbing.kernel_cache import njit
from vehicle.impact.numpy_order import np_sum

LS_COM, LS_ORIGIN, LS_QUAT, LS_VEL, LS_OMEGA = 0, 3, 6, 10, 13
LS_WIDTH = 16


def pack_link_states(states) -> np.ndarray:
    """(k, 16) rows (see the module docstring) from getLinkState(s) results read with velocities."""
    return np.array([ls[0] + ls[4] + ls[5] + ls[6] + ls[7] for ls in states], dtype=float).reshape(-1, LS_WIDTH)


@njit(cache=True)
def active_connections(hanging, post_moving, force_size, rail_rows):
    """Indices of the connections to update: still hanging (`hanging` (n,) bool) and with a post
    that moves (`post_moving`), a force above 1 N (`force_size`) or a rail point whose link moves
    (largest |velocity| or |angular velocity| component of its row in `rail_rows` above 1e-7)."""
    out = np.empty(hanging.shape[0], np.int64)
    k = 0
    for j in range(hanging.shape[0]):
        if not hanging[j]:
            continue
        speed = 0.0
        for a in range(LS_VEL, LS_VEL + 6):
            speed = max(speed, abs(rail_rows[j, a]))
        if post_moving[j] or force_size[j] > 1.0 or speed > 1e-7:
            out[k] = j
            k += 1
    return out[:k]


@njit(cache=True)
def _elastic_plastic_into(x, x_p, k, low, high, force):
    """force = clip(k (x - x_p), low, high) with return mapping of x_p (in place)."""
    for i in range(x.shape[0]):
        trial = k * (x[i] - x_p[i])
        force[i] = min(max(trial, low), high)
        if trial > high:
            x_p[i] = x[i] - high / k
        elif trial < low:
            x_p[i] = x[i] - low / k


@njit(cache=True)
def plastic_moment_ratio(n, flange_fraction):
    """Fully plastic moment under axial force over that without (M_p(N) / M_p(0)) of a thin-walled
    section whose area is the fraction `flange_fraction` f at its two extreme fibres (half at each)
    and the rest spread evenly across its depth; n = |N| / N_p. The plastic neutral axis in the
    spread part (n <= 1 - f): [f + (1 - f)(1 - (n / (1 - f))^2) / 2] / [f + (1 - f) / 2]; beyond,
    only part of one extreme fibre still in compression: (1 - n) / [f + (1 - f) / 2]. f < 0: no
    interaction (1)."""
    if flange_fraction < 0.0:
        return 1.0
    f = flange_fraction
    n = min(abs(n), 1.0)
    base = f + (1.0 - f) * 0.5
    if n <= 1.0 - f:
        e = n / (1.0 - f)
        return (f + (1.0 - f) * (1.0 - e * e) * 0.5) / base
    return (1.0 - n) / base


@njit(cache=True)
def rail_joint_laws(q, qd, J, s_p, th_p, phi_p, splice_u, splice_slack, k_ax, k_b, k_v, c_ax, c_b, c_v,
                    pretension, slip_force, compression_limit, tension_yield, m_plastic, m_plastic_v, forces,
                    interaction_f=-1.0):
    """Axial (splice slip in series with the elastic-plastic spring), plan bending and, with
    J = 3, vertical bending laws of the n rail joints. q, qd: (J n,) joint positions and rates;
    s_p, th_p, phi_p, splice_u: (n,) states updated in place; forces: (J n,) joint forces out.
    interaction_f >= 0: the plan bending limit falls with the joint's tension,
    m_plastic x plastic_moment_ratio(T / tension_yield, interaction_f) (compression: no loss).
    Returns (splice slip work, plastic work axial + plan, damping power axial + plan,
    plastic work vertical, damping power vertical) of the step, each summed as numpy sums."""
    n = s_p.shape[0]
    stretch = np.empty(n)
    rate = np.empty(n)
    bend = np.empty(n)
    bend_rate = np.empty(n)
    for i in range(n):
        stretch[i] = q[J * i]
        rate[i] = qd[J * i]
        bend[i] = q[J * i + 1]
        bend_rate[i] = qd[J * i + 1]
    slip_step = np.empty(n)
    x = np.empty(n)
    for i in range(n):
        u = splice_u[i]
        force = pretension + k_ax * ((stretch[i] - s_p[i]) - u)
        if abs(force) > slip_force and splice_slack[i] > 0.0:
            sign = 1.0 if force > 0.0 else (-1.0 if force < 0.0 else 0.0)
            target = (stretch[i] - s_p[i]) - (sign * slip_force - pretension) / k_ax
            u_new = min(max(target, -splice_slack[i]), splice_slack[i])
        else:
            u_new = u
        slip_step[i] = abs(u_new - u)
        splice_u[i] = u_new
        x[i] = stretch[i] - u_new
    slip_sum = np_sum(slip_step)
    old_sp = s_p.copy()
    old_thp = th_p.copy()
    tension = np.empty(n)
    _elastic_plastic_into(x, s_p, k_ax, -compression_limit - pretension, tension_yield - pretension, tension)
    moment = np.empty(n)
    if interaction_f < 0.0:
        _elastic_plastic_into(bend, th_p, k_b, -m_plastic, m_plastic, moment)
    else:
        for i in range(n):
            t = tension[i] + pretension
            cap = m_plastic * plastic_moment_ratio(t / tension_yield if t > 0.0 else 0.0, interaction_f)
            trial = k_b * (bend[i] - th_p[i])
            moment[i] = min(max(trial, -cap), cap)
            if trial > cap:
                th_p[i] = bend[i] - cap / k_b
            elif trial < -cap:
                th_p[i] = bend[i] + cap / k_b
    work_ax = np.empty(n)
    work_b = np.empty(n)
    damp_ax = np.empty(n)
    damp_b = np.empty(n)
    pow_ax = np.empty(n)
    pow_b = np.empty(n)
    for i in range(n):
        tension[i] = tension[i] + pretension
        work_ax[i] = abs(tension[i] * (s_p[i] - old_sp[i]))
        work_b[i] = abs(moment[i] * (th_p[i] - old_thp[i]))
        damp_ax[i] = c_ax * rate[i]
        damp_b[i] = c_b * bend_rate[i]
        pow_ax[i] = damp_ax[i] * rate[i]
        pow_b[i] = damp_b[i] * bend_rate[i]
        forces[J * i] = -(tension[i] + damp_ax[i])
        forces[J * i + 1] = -(moment[i] + damp_b[i])
    plastic = np_sum(work_ax) + np_sum(work_b)
    damping = np_sum(pow_ax) + np_sum(pow_b)
    plastic_v = 0.0
    damping_v = 0.0
    if J == 3:
        pitch = np.empty(n)
        pitch_rate = np.empty(n)
        for i in range(n):
            pitch[i] = q[3 * i + 2]
            pitch_rate[i] = qd[3 * i + 2]
        old_phip = phi_p.copy()
        m_v = np.empty(n)
        _elastic_plastic_into(pitch, phi_p, k_v, -m_plastic_v, m_plastic_v, m_v)
        work_v = np.empty(n)
        pow_v = np.empty(n)
        for i in range(n):
            work_v[i] = abs(m_v[i] * (phi_p[i] - old_phip[i]))
            damp_v = c_v * pitch_rate[i]
            pow_v[i] = damp_v * pitch_rate[i]
            forces[3 * i + 2] = -(m_v[i] + damp_v)
        plastic_v = np_sum(work_v)
        damping_v = np_sum(pow_v)
    return slip_sum, plastic, damping, plastic_v, damping_v


@njit(cache=True)
def post_soil_laws(rot, rate, th_p, k_rot, m_yield, c_rot, torque):
    """Elastic-plastic soil moments with damping of the n posts' two hinges. rot, rate: (n, 2)
    rotations (rad) and rates; th_p: (n, 2) plastic rotations updated in place; m_yield: (2,)
    yield moments; torque: (n, 2) out. Returns (plastic work, damping power) of the step."""
    n = rot.shape[0]
    work = np.empty(2 * n)
    power = np.empty(2 * n)
    for i in range(n):
        for a in range(2):
            old = th_p[i, a]
            high = m_yield[a]
            low = -m_yield[a]
            trial = k_rot * (rot[i, a] - old)
            moment = min(max(trial, low), high)
            if trial > high:
                th_p[i, a] = rot[i, a] - high / k_rot
            elif trial < low:
                th_p[i, a] = rot[i, a] - low / k_rot
            work[2 * i + a] = abs(moment * (th_p[i, a] - old))
            damp = c_rot * rate[i, a]
            power[2 * i + a] = damp * rate[i, a]
            torque[i, a] = moment + damp
    return np_sum(work), np_sum(power)


@njit(cache=True)
def post_joint_arrays(flat, rot, rate):
    """rot, rate (n, 2) of the posts from `flat` (4 n,): per post the back hinge's angle and rate,
    then the downstream hinge's (pybullet's joints 0 and 1). Leaning back (towards -Y) is a
    negative angle about X, so rot[:, 0] = -q0 and rate[:, 0] = -qd0."""
    for i in range(rot.shape[0]):
        rot[i, 0] = -flat[4 * i]
        rate[i, 0] = -flat[4 * i + 1]
        rot[i, 1] = flat[4 * i + 2]
        rate[i, 1] = flat[4 * i + 3]


@njit(cache=True)
def post_tilt(rot, rate, max_rotation, tilt, moving):
    """Tilt hypot(rot_x, rot_y) (n,) into `tilt`; `max_rotation` (n,) raised to it in place (as
    np.maximum, NaN wins); `moving` (n,) True where a hinge rate exceeds 1e-7 rad/s. Returns the
    largest tilt (as ndarray.max: NaN wins; 0 for no post)."""
    n = rot.shape[0]
    largest = 0.0
    for i in range(n):
        t = np.hypot(rot[i, 0], rot[i, 1])
        tilt[i] = t
        m = max_rotation[i]
        if t > m or t != t:
            max_rotation[i] = t
        if i == 0:
            largest = t
        elif largest == largest and (t > largest or t != t):
            largest = t
        moving[i] = abs(rate[i, 0]) > 1e-7 or abs(rate[i, 1]) > 1e-7
    return largest


@njit(cache=True)
def _point_state(ls, local, point, velocity):
    """World position and velocity of a point fixed in a link (local: in the link frame)."""
    x, y, z, w = ls[LS_QUAT], ls[LS_QUAT + 1], ls[LS_QUAT + 2], ls[LS_QUAT + 3]
    r00 = 1 - 2 * (y * y + z * z)
    r01 = 2 * (x * y - w * z)
    r02 = 2 * (x * z + w * y)
    r10 = 2 * (x * y + w * z)
    r11 = 1 - 2 * (x * x + z * z)
    r12 = 2 * (y * z - w * x)
    r20 = 2 * (x * z - w * y)
    r21 = 2 * (y * z + w * x)
    r22 = 1 - 2 * (x * x + y * y)
    l0, l1, l2 = local[0], local[1], local[2]
    # numpy's einsum over three terms pairs the first with the third
    point[0] = ls[LS_ORIGIN] + ((r00 * l0 + r02 * l2) + r01 * l1)
    point[1] = ls[LS_ORIGIN + 1] + ((r10 * l0 + r12 * l2) + r11 * l1)
    point[2] = ls[LS_ORIGIN + 2] + ((r20 * l0 + r22 * l2) + r21 * l1)
    d0 = point[0] - ls[LS_COM]
    d1 = point[1] - ls[LS_COM + 1]
    d2 = point[2] - ls[LS_COM + 2]
    w0, w1, w2 = ls[LS_OMEGA], ls[LS_OMEGA + 1], ls[LS_OMEGA + 2]
    velocity[0] = ls[LS_VEL] + (w1 * d2 - w2 * d1)
    velocity[1] = ls[LS_VEL + 1] + (w2 * d0 - w0 * d2)
    velocity[2] = ls[LS_VEL + 2] + (w0 * d1 - w1 * d0)


@njit(cache=True)
def connection_forces(rail_ls, rail_local, post_ls, post_local, slip, stiffness, capacity, damping_coeff):
    """Rail-post connection springs of k active connections: an elastic-plastic (vector return
    mapping at `capacity`) spring of `stiffness` with damping between a point of the rail
    (rail_local, (3,), in the rail link's frame) and of the post (post_local, (k, 3)).
    rail_ls, post_ls: (k, 16) link-state rows; slip: (k, 3) plastic slip, updated in place.
    Returns (force on the post (k, 3), post points (k, 3), rail points (k, 3), |force| (k,),
    slip work of the step or -1 when no connection slipped, damping power sum)."""
    k = rail_ls.shape[0]
    p_rail = np.empty((k, 3))
    v_rail = np.empty((k, 3))
    p_post = np.empty((k, 3))
    v_post = np.empty((k, 3))
    for j in range(k):
        _point_state(rail_ls[j], rail_local, p_rail[j], v_rail[j])
        _point_state(post_ls[j], post_local[j], p_post[j], v_post[j])
    elastic = np.empty((k, 3))
    gap = np.empty((k, 3))
    over = np.zeros(k, np.bool_)
    any_over = False
    scale = np.ones(k)
    for j in range(k):
        for a in range(3):
            gap[j, a] = p_rail[j, a] - p_post[j, a]
            elastic[j, a] = stiffness * (gap[j, a] - slip[j, a])
        size = np.sqrt((elastic[j, 0] * elastic[j, 0] + elastic[j, 1] * elastic[j, 1]) + elastic[j, 2] * elastic[j, 2])
        if size > capacity:
            over[j] = True
            any_over = True
            scale[j] = capacity / max(size, 1e-12)
    slip_work = -1.0
    if any_over:
        moved = np.empty(k)
        for j in range(k):
            if over[j]:
                d = np.empty(3)
                for a in range(3):
                    new = gap[j, a] - elastic[j, a] * scale[j] / stiffness
                    d[a] = new - slip[j, a]
                    slip[j, a] = new
                moved[j] = np.sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2])
            else:
                moved[j] = 0.0
            for a in range(3):
                elastic[j, a] = elastic[j, a] * scale[j]
        slip_work = capacity * np_sum(moved)
    force = np.empty((k, 3))
    power = np.empty(3 * k)
    size_f = np.empty(k)
    for j in range(k):
        for a in range(3):
            damp = damping_coeff * (v_rail[j, a] - v_post[j, a])
            power[3 * j + a] = damp * (v_rail[j, a] - v_post[j, a])
            force[j, a] = elastic[j, a] + damp
        size_f[j] = np.sqrt((force[j, 0] * force[j, 0] + force[j, 1] * force[j, 1]) + force[j, 2] * force[j, 2])
    return force, p_post, p_rail, size_f, slip_work, np_sum(power)



@njit(cache=True)
def connection_update(active, rail_rows, rail_local, post_ls, post_local_all, slip_all, force_size_all,
                      elastic_size_all, stiffness, capacity, damping_coeff):
    """`connection_forces` of the k `active` connections (int64 indices into the n connections),
    gathering their states and storing the results here: rail_rows (n, 16) the rail link rows of
    every connection, rail_local (3,), post_ls (k, 16) the rows of the active posts' links,
    post_local_all (n, 3). Updated in place at `active`: slip_all (n, 3), force_size_all (n,)
    (|force on the post|) and elastic_size_all (n,) (|stiffness (rail point - post point - slip)|
    with the slip after the step). Returns (force on the post (k, 3), post points (k, 3), rail
    points (k, 3), elastic forces (k, 3) with the slip after the step, slip work of the step or
    -1 when no connection slipped, damping power sum)."""
    k = active.shape[0]
    rail_ls = np.empty((k, rail_rows.shape[1]))
    post_local = np.empty((k, 3))
    slip = np.empty((k, 3))
    for i in range(k):
        j = active[i]
        for a in range(rail_rows.shape[1]):
            rail_ls[i, a] = rail_rows[j, a]
        for a in range(3):
            post_local[i, a] = post_local_all[j, a]
            slip[i, a] = slip_all[j, a]
    force, p_post, p_rail, size, slip_work, power = connection_forces(
        rail_ls, rail_local, post_ls, post_local, slip, stiffness, capacity, damping_coeff)
    elastic = np.empty((k, 3))
    for i in range(k):
        j = active[i]
        for a in range(3):
            # stiffness * (p_rail - p_post - slip), left to right as numpy evaluates it
            elastic[i, a] = stiffness * ((p_rail[i, a] - p_post[i, a]) - slip[i, a])
            if slip_work >= 0.0:
                slip_all[j, a] = slip[i, a]
        force_size_all[j] = size[i]
        elastic_size_all[j] = np.sqrt((elastic[i, 0] * elastic[i, 0] + elastic[i, 1] * elastic[i, 1])
                                      + elastic[i, 2] * elastic[i, 2])
    return force, p_post, p_rail, elastic, slip_work, power
