"""The whole right-hand side in one compiled call: kinematics, contacts, belts, joints, dynamics.

State y = [q (nq), v (nv), d, u] (q, v: occupant/body.py; d, u: the sternum's deflection and its
rate, occupant/sternum.py). One `derivative` call:

1. the vehicle's motion at t from the base table (uniform grid, linear interpolation; see
   `base_table`): spatial velocity, gravity-shifted spatial acceleration, gravity in the vehicle
   frame (occupant/base_motion.py);
2. segment placements and velocities (`kinematics.forward_kinematics`), then each contact sphere's
   centre, velocity and angular velocity relative to the vehicle, in vehicle coordinates;
3. the environment: `occupant.contact.contact_forces` (all sphere-surface pairs) and
   `occupant.belts.belt_forces` (all belts), both compiled kernels written by the environment
   side, each sphere's resultant and moment folded into a spatial force on its segment;
   the chest sphere rides on the sternum (displaced by -d e_x of its segment for its frontal
   contact pairs, -phi d e_x for the belts), its loads split between the sternum and the upper torso, and the
   thorax law between the two (occupant/sternum.py);
4. joint springs, damping and stops (`joint_forces.joint_forces`);
5. the articulated-body algorithm (`aba.aba_core`) for qdd, and dq/dt from v
   (`kinematics.position_derivative`); then the sternum's du/dt from the upper torso's
   acceleration at the sternum and the loads on it.

ENVIRONMENT KERNEL CONTRACT (vehicle coordinates, velocities relative to the vehicle):
  contact_forces_shifted(contact_model, sph_pos, sph_vel, sph_omega, sph_radius, pair_dmax,
                 pair_shift, pair_shift_vel, pair_force, pair_point, pair_defl, pair_dmax_new,
                 sph_force, sph_moment)
      -> sets sph_force / sph_moment (n_sphere, 3): resultant at, moment about each sphere centre
  belt_forces(belt_model, t, sph_pos, sph_vel, sph_omega, sph_radius, belt_state,
              shoulder_pos, shoulder_vel, shoulder_side, belt_force, belt_moment, belt_tension,
              belt_length, belt_state_new, sph_force, sph_moment)
      -> ADDS to sph_force / sph_moment (a torso belt's shoulder load on its shoulder sphere,
         the shoulder points from `occupant.belts.shoulder_points`)
History (pair_dmax (n_pair,), belt_state (n_belt, 4)) is read-only inside `derivative`; the
kernels propose new values (`*_new`) and the integrator commits them after accepted steps from
an evaluation at the accepted state (so a rejected trial step never changes history).

Static data comes in a `Model`, history in a `History`, and every intermediate lands in a `Work`
of preallocated arrays, so no call allocates per segment (occupant/kernel_data.py).
"""

from __future__ import annotations

import numpy as np

from occupant.aba import aba_core
from occupant.base_motion import interpolate_base
from occupant.belts import belt_forces, shoulder_points
from occupant.contact import contact_forces_shifted
from occupant.joint_forces import joint_forces
from occupant.kernel_data import BASE_COLUMNS
from occupant.kernel_options import CALLEE_ONLY
from occupant.kinematics import forward_kinematics, position_derivative, relative_motion
from occupant.sternum import (
    ACCEL,
    BELT_LOAD,
    CONTACT_LOAD,
    DEFL,
    LAW,
    LOAD,
    N_STATE,
    RATE,
    law_force,
    point_specific_force_x,
    sternum_acceleration,
)
from plumbing.kernel_cache import njit


@njit(cache=True, **CALLEE_ONLY)
def derivative(t, y, ydot, model, history, W):
    """dy/dt at (t, y) into ydot for the `Model` model and the `History` history; every
    intermediate left in the `Work` W."""
    body, contact, belts, options = model.body, model.contact, model.belts, model.options
    pair_dmax, belt_state = history.pair_dmax, history.belt_state
    kin = W.kin
    ns = body.parent.shape[0]
    nv = W.qdd.shape[0]
    nq = y.shape[0] - nv - N_STATE
    q = y[:nq]
    v = y[nq:nq + nv]
    st = model.sternum
    s_st, k_st = st.segment, st.sphere
    d_st = y[nq + nv] if s_st >= 0 else 0.0
    u_st = y[nq + nv + 1] if s_st >= 0 else 0.0
    interpolate_base(model.base, t, W.base)
    base_v = W.base[0:6]
    base_a = W.base[6:12]
    forward_kinematics(body, q, v, base_v, kin)
    relative_motion(base_v, kin, W.v_rel, W.w_rel)
    # Arrays are taken out of the named tuples once: indexing a tuple field inside a loop costs
    # a reference-count round trip per access in numba.
    R_veh, p_veh, v_rel, w_rel = kin.R_veh, kin.p_veh, W.v_rel, W.w_rel
    sph_pos, sph_vel, sph_omega = W.sph_pos, W.sph_vel, W.sph_omega
    sph_force, sph_moment, f_ext = W.sph_force, W.sph_moment, W.f_ext
    sph_seg, sph_c, sph_r = body.sphere_segment, body.sphere_center, body.sphere_radius
    nsph = sph_r.shape[0]
    for k in range(nsph):
        s = sph_seg[k]
        c0, c1, c2 = sph_c[k, 0], sph_c[k, 1], sph_c[k, 2]
        Rc0 = R_veh[s, 0, 0] * c0 + R_veh[s, 0, 1] * c1 + R_veh[s, 0, 2] * c2
        Rc1 = R_veh[s, 1, 0] * c0 + R_veh[s, 1, 1] * c1 + R_veh[s, 1, 2] * c2
        Rc2 = R_veh[s, 2, 0] * c0 + R_veh[s, 2, 1] * c1 + R_veh[s, 2, 2] * c2
        w0, w1, w2 = w_rel[s, 0], w_rel[s, 1], w_rel[s, 2]
        sph_pos[k, 0] = p_veh[s, 0] + Rc0
        sph_pos[k, 1] = p_veh[s, 1] + Rc1
        sph_pos[k, 2] = p_veh[s, 2] + Rc2
        sph_vel[k, 0] = v_rel[s, 0] + w1 * Rc2 - w2 * Rc1
        sph_vel[k, 1] = v_rel[s, 1] + w2 * Rc0 - w0 * Rc2
        sph_vel[k, 2] = v_rel[s, 2] + w0 * Rc1 - w1 * Rc0
        sph_omega[k, 0] = w0
        sph_omega[k, 1] = w1
        sph_omega[k, 2] = w2
    pair_force, pair_shift, pair_shift_vel = W.pair_force, W.pair_shift, W.pair_shift_vel
    front = st.front_pairs
    n0 = n1 = n2 = 0.0
    if s_st >= 0:
        # the frontal pairs of the chest sphere see it on the deflected sternum, -d n; the belts
        # -phi d n; n the segment's x axis (vehicle coordinates)
        n0, n1, n2 = R_veh[s_st, 0, 0], R_veh[s_st, 1, 0], R_veh[s_st, 2, 0]
        for jj in range(front.shape[0]):
            j = front[jj]
            pair_shift[j, 0] = -d_st * n0
            pair_shift[j, 1] = -d_st * n1
            pair_shift[j, 2] = -d_st * n2
            pair_shift_vel[j, 0] = -u_st * n0
            pair_shift_vel[j, 1] = -u_st * n1
            pair_shift_vel[j, 2] = -u_st * n2
    contact_forces_shifted(contact, sph_pos, sph_vel, sph_omega, sph_r, pair_dmax, pair_shift,
                           pair_shift_vel, pair_force, W.pair_point, W.pair_defl,
                           W.pair_dmax_new, sph_force, sph_moment)
    st_out = W.sternum
    p_c = 0.0
    fb0 = fb1 = fb2 = 0.0
    if s_st >= 0:
        for jj in range(front.shape[0]):
            j = front[jj]
            p_c -= pair_force[j, 0] * n0 + pair_force[j, 1] * n1 + pair_force[j, 2] * n2
        fb0, fb1, fb2 = sph_force[k_st, 0], sph_force[k_st, 1], sph_force[k_st, 2]
        mb0, mb1, mb2 = sph_moment[k_st, 0], sph_moment[k_st, 1], sph_moment[k_st, 2]
        sph_pos[k_st, 0] -= st.belt_share * d_st * n0
        sph_pos[k_st, 1] -= st.belt_share * d_st * n1
        sph_pos[k_st, 2] -= st.belt_share * d_st * n2
        sph_vel[k_st, 0] -= st.belt_share * u_st * n0
        sph_vel[k_st, 1] -= st.belt_share * u_st * n1
        sph_vel[k_st, 2] -= st.belt_share * u_st * n2
    # the torso belts' shoulder points ride on their (rigid) shoulder spheres' segments
    nb = belts.sphere.shape[0]
    sh_pos = np.empty((nb, 3))
    sh_vel = np.empty((nb, 3))
    sh_side = np.empty((nb, 3))
    shoulder_points(belts, sph_pos, sph_vel, sph_omega, R_veh, sph_seg, sh_pos, sh_vel, sh_side)
    belt_forces(belts, t, sph_pos, sph_vel, sph_omega, sph_r, belt_state, sh_pos, sh_vel, sh_side,
                W.belt_force, W.belt_moment, W.belt_tension, W.belt_length, W.belt_state_new,
                sph_force, sph_moment)
    if s_st >= 0:
        sh = st.belt_share * d_st
        sph_pos[k_st, 0] += sh * n0
        sph_pos[k_st, 1] += sh * n1
        sph_pos[k_st, 2] += sh * n2
        sph_vel[k_st, 0] += st.belt_share * u_st * n0
        sph_vel[k_st, 1] += st.belt_share * u_st * n1
        sph_vel[k_st, 2] += st.belt_share * u_st * n2
        # the belts' part of the sphere's load, and its moment moved to the unshifted centre
        fb0, fb1, fb2 = sph_force[k_st, 0] - fb0, sph_force[k_st, 1] - fb1, sph_force[k_st, 2] - fb2
        sph_moment[k_st, 0] = mb0 + (sph_moment[k_st, 0] - mb0) + (-sh * n1) * fb2 - (-sh * n2) * fb1
        sph_moment[k_st, 1] = mb1 + (sph_moment[k_st, 1] - mb1) + (-sh * n2) * fb0 - (-sh * n0) * fb2
        sph_moment[k_st, 2] = mb2 + (sph_moment[k_st, 2] - mb2) + (-sh * n0) * fb1 - (-sh * n1) * fb0
        p_b = -(fb0 * n0 + fb1 * n1 + fb2 * n2)
        load = p_c + st.belt_share * p_b
        law = law_force(st, d_st, u_st)
        # the sternum carries `load` and the law; the segment the rest and the law's reaction
        sph_force[k_st, 0] += (load - law) * n0
        sph_force[k_st, 1] += (load - law) * n1
        sph_force[k_st, 2] += (load - law) * n2
        st_out[LOAD], st_out[LAW], st_out[DEFL], st_out[RATE] = load, law, d_st, u_st
        st_out[CONTACT_LOAD], st_out[BELT_LOAD] = p_c, p_b
    # fold sphere loads into spatial forces on the segments (segment coordinates, about the CG)
    F = np.zeros((ns, 3))
    M = np.zeros((ns, 3))
    for k in range(nsph):
        f0, f1, f2 = sph_force[k, 0], sph_force[k, 1], sph_force[k, 2]
        m0, m1, m2 = sph_moment[k, 0], sph_moment[k, 1], sph_moment[k, 2]
        if f0 == 0.0 and f1 == 0.0 and f2 == 0.0 and m0 == 0.0 and m1 == 0.0 and m2 == 0.0:
            continue
        s = sph_seg[k]
        d0 = sph_pos[k, 0] - p_veh[s, 0]
        d1 = sph_pos[k, 1] - p_veh[s, 1]
        d2 = sph_pos[k, 2] - p_veh[s, 2]
        F[s, 0] += f0
        F[s, 1] += f1
        F[s, 2] += f2
        M[s, 0] += m0 + d1 * f2 - d2 * f1
        M[s, 1] += m1 + d2 * f0 - d0 * f2
        M[s, 2] += m2 + d0 * f1 - d1 * f0
    base = W.base
    app_seg, app_pt = options.applied_segment, options.applied_point
    for j in range(app_seg.shape[0]):
        s = app_seg[j]
        f0, f1, f2 = base[BASE_COLUMNS + 3 * j], base[BASE_COLUMNS + 3 * j + 1], base[BASE_COLUMNS + 3 * j + 2]
        d0 = R_veh[s, 0, 0] * app_pt[j, 0] + R_veh[s, 0, 1] * app_pt[j, 1] + R_veh[s, 0, 2] * app_pt[j, 2]
        d1 = R_veh[s, 1, 0] * app_pt[j, 0] + R_veh[s, 1, 1] * app_pt[j, 1] + R_veh[s, 1, 2] * app_pt[j, 2]
        d2 = R_veh[s, 2, 0] * app_pt[j, 0] + R_veh[s, 2, 1] * app_pt[j, 1] + R_veh[s, 2, 2] * app_pt[j, 2]
        F[s, 0] += f0
        F[s, 1] += f1
        F[s, 2] += f2
        M[s, 0] += d1 * f2 - d2 * f1
        M[s, 1] += d2 * f0 - d0 * f2
        M[s, 2] += d0 * f1 - d1 * f0
    for s in range(ns):
        for a in range(3):
            f_ext[s, a] = R_veh[s, 0, a] * M[s, 0] + R_veh[s, 1, a] * M[s, 1] + R_veh[s, 2, a] * M[s, 2]
            f_ext[s, 3 + a] = R_veh[s, 0, a] * F[s, 0] + R_veh[s, 1, a] * F[s, 1] + R_veh[s, 2, a] * F[s, 2]
    W.spring_energy[0] = joint_forces(body, q, v, options.scale_springs, options.scale_damping,
                                      options.use_stops, W.tau)
    if options.n_torque > 0:
        k0 = BASE_COLUMNS + 3 * app_seg.shape[0]
        for k in range(nv):
            W.tau[k] += base[k0 + k]
    aba_core(body, kin, W.tau, base_a, W.f_ext, W.qdd, W.acc, W.aba)
    position_derivative(body, q, v, ydot[:nq])
    for k in range(nv):
        ydot[nq + k] = W.qdd[k]
    if s_st >= 0:
        a_spec = point_specific_force_x(W.acc[s_st], kin.vel[s_st], sph_c[k_st, 0] - d_st,
                                        sph_c[k_st, 1], sph_c[k_st, 2])
        st_out[ACCEL] = sternum_acceleration(st, st_out[LOAD], st_out[LAW], a_spec)
        ydot[nq + nv] = u_st
        ydot[nq + nv + 1] = st_out[ACCEL]
    else:
        ydot[nq + nv] = 0.0
        ydot[nq + nv + 1] = 0.0
        st_out[:] = 0.0
