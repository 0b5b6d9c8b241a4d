"""The seed's outputs (and joint loads, energy, momentum) at the recorded states, compiled.

For each recorded (t, y, history) the full right-hand side is evaluated again, so forces and
accelerations are exactly those the integrator saw at that state. Quantities (per row):

- ends (ns, 2, 3): segment end points in vehicle coordinates (seed output 1);
- cg_acc (ns, 3): total (inertial, kinematic) acceleration of each CG in its segment frame
  (seed output 2: 0 at rest, g downward in free fall);
- spec_force (ns, 3): specific force at each CG in its segment frame, cg_acc - g: what an
  accelerometer (a dummy's head, chest or pelvis triaxial) at the CG reads, +1 g upward at
  rest, 0 in free fall; the criteria use this one, as a physical test does;
- ang_acc, ang_vel (ns, 3): inertial angular acceleration / velocity in segment frames (3, 4);
- R_veh (ns, 3, 3): segment -> vehicle rotations (for Euler angles);
- per sphere: the contact force summed over its pairs (vehicle coordinates), the pair carrying
  the most force (-1 none), and that pair's application point relative to the sphere centre in
  the segment frame; belt tension / force (5, 6, 7; tables in occupant/result.py);
- joint_load (ns, 6): force and moment the parent exerts on segment i through joint i, at the
  joint centre, in segment i's frame [fx fy fz mx my mz] (includes spring, damper and stop
  torques: what a load cell there reads);
- femur (n_cut, 4): mid-shaft femur section force per occupant/femur.py cut, thigh frame
  [fx fy fz] and the axial force (tension +), what a dummy's femur load cell reads;
- sph_pos (nsph, 3): contact sphere centres in vehicle coordinates;
- energy (9): kinetic (inertial), spring potential, gravity potential in the vehicle frame
  (-m g . p, meaningful when the vehicle does not accelerate), linear momentum (3) and angular
  momentum about the vehicle origin (3) in vehicle coordinates (inertial only for a vehicle at
  rest or in uniform motion without rotation).
"""

from __future__ import annotations

import numpy as np

from occupant.array_copy import copy_1d, copy_2d
from occupant.kernel_data import BASE_COLUMNS, History
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from occupant.rhs import derivative
from occupant.rnea import joint_forces_from_motion
from plumbing.kernel_cache import njit


@njit(cache=True, **CALLEE_ONLY)
def femur_section_forces(W, f_joint, options, cuts, out):
    """out (n_cut, 4): per femur cut (`FemurCutArrays`, occupant/femur.py) the force the
    proximal part exerts on the distal part, thigh frame [fx fy fz], and its axial component
    along the femur axis (tension +): the knee reaction plus m_d (a_D - g) of the distal thigh
    slice minus the loads on the thigh beyond the cut."""
    cut_thigh, cut_knee, cut_axis, cut_point = cuts.thigh, cuts.knee, cuts.axis, cuts.point
    cut_mass, cut_cg, cut_sphere_distal = cuts.slice_mass, cuts.slice_cg, cuts.sphere_distal
    kin = W.kin
    for c in range(cut_thigh.shape[0]):
        s = cut_thigh[c]
        E = kin.E[cut_knee[c]]
        fk = f_joint[cut_knee[c]]
        F = np.empty(3)
        for a in range(3):  # knee reaction (lower-leg frame) into the thigh frame
            F[a] = E[0, a] * fk[3] + E[1, a] * fk[4] + E[2, a] * fk[5]
        w = kin.vel[s, 0:3]
        u = kin.vel[s, 3:6]
        al = W.acc[s, 0:3]
        d = cut_cg[c]
        wd = np.array([w[1] * d[2] - w[2] * d[1], w[2] * d[0] - w[0] * d[2], w[0] * d[1] - w[1] * d[0]])
        # (a - g) at D: CG specific force + alpha x d + w x (w x d)
        aD0 = W.acc[s, 3] + w[1] * u[2] - w[2] * u[1] + al[1] * d[2] - al[2] * d[1] + w[1] * wd[2] - w[2] * wd[1]
        aD1 = W.acc[s, 4] + w[2] * u[0] - w[0] * u[2] + al[2] * d[0] - al[0] * d[2] + w[2] * wd[0] - w[0] * wd[2]
        aD2 = W.acc[s, 5] + w[0] * u[1] - w[1] * u[0] + al[0] * d[1] - al[1] * d[0] + w[0] * wd[1] - w[1] * wd[0]
        F[0] += cut_mass[c] * aD0
        F[1] += cut_mass[c] * aD1
        F[2] += cut_mass[c] * aD2
        R = kin.R_veh[s]
        for k in range(cut_sphere_distal.shape[1]):  # contact + belt loads beyond the cut
            if cut_sphere_distal[c, k] == 0.0:
                continue
            f = W.sph_force[k]
            for a in range(3):
                F[a] -= R[0, a] * f[0] + R[1, a] * f[1] + R[2, a] * f[2]
        P, ax = cut_point[c], cut_axis[c]
        for j in range(options.applied_segment.shape[0]):  # user forces beyond the cut
            pt = options.applied_point[j]
            if options.applied_segment[j] != s or ((pt[0] - P[0]) * ax[0] + (pt[1] - P[1]) * ax[1]
                                                   + (pt[2] - P[2]) * ax[2]) >= 0.0:
                continue
            b = BASE_COLUMNS + 3 * j
            for a in range(3):
                F[a] -= R[0, a] * W.base[b] + R[1, a] * W.base[b + 1] + R[2, a] * W.base[b + 2]
        for a in range(3):
            out[c, a] = F[a]
        out[c, 3] = F[0] * ax[0] + F[1] * ax[1] + F[2] * ax[2]


@njit(cache=True, **PYTHON_ENTRY)
def evaluate_outputs(rec, model, cuts, W, out):
    """The `Outputs` out at every row of the `Record` rec, evaluating the right-hand side of the
    `Model` again at each (W the workspace; cuts the `FemurCutArrays`)."""
    ends, cg_acc, ang_acc, ang_vel, R_out = out.ends, out.cg_acc, out.ang_acc, out.ang_vel, out.R_veh
    sph_contact, sph_best_pair, sph_point = out.sph_contact, out.sph_best_pair, out.sph_point
    belt_tension, belt_force, joint_load = out.belt_tension, out.belt_force, out.joint_load
    energy, qdd_out, sph_pos, spec_force = out.energy, out.qdd, out.sph_pos, out.spec_force
    femur = out.femur
    rec_t, rec_y, rec_dmax, rec_belt = rec.t, rec.y, rec.pair_dmax, rec.belt_state
    body, contact, options = model.body, model.contact, model.options
    ends_local = body.ends
    kin = W.kin
    ns = body.parent.shape[0]
    n_rows = rec_t.shape[0]
    ydot = np.empty(rec_y.shape[1])
    f_joint = np.empty((ns, 6))
    cpt, mass, inertia = body.joint_child_point, body.mass, body.inertia
    nsph = body.sphere_radius.shape[0]
    best = np.zeros(nsph)
    for k in range(n_rows):
        y = rec_y[k]
        derivative(rec_t[k], y, ydot, model, History(rec_dmax[k], rec_belt[k]), W)
        g = W.base[12:15]
        joint_forces_from_motion(body, kin, W.acc, W.f_ext, f_joint)
        femur_section_forces(W, f_joint, options, cuts, femur[k])
        ke = 0.0
        pe_g = 0.0
        P = np.zeros(3)
        L = np.zeros(3)
        for s in range(ns):
            R = kin.R_veh[s]
            copy_2d(R, R_out[k, s])
            for e in range(2):
                for a in range(3):
                    ends[k, s, e, a] = kin.p_veh[s, a] + R[a, 0] * ends_local[s, e, 0] \
                        + R[a, 1] * ends_local[s, e, 1] + R[a, 2] * ends_local[s, e, 2]
            w = kin.vel[s, 0:3]
            u = kin.vel[s, 3:6]
            # gravity in segment coordinates
            gs0 = R[0, 0] * g[0] + R[1, 0] * g[1] + R[2, 0] * g[2]
            gs1 = R[0, 1] * g[0] + R[1, 1] * g[1] + R[2, 1] * g[2]
            gs2 = R[0, 2] * g[0] + R[1, 2] * g[1] + R[2, 2] * g[2]
            # W.acc is the gravity-shifted acceleration (a - g): its CG part is the specific
            # force an accelerometer at the CG reads; adding g back gives the total acceleration
            spec_force[k, s, 0] = W.acc[s, 3] + w[1] * u[2] - w[2] * u[1]
            spec_force[k, s, 1] = W.acc[s, 4] + w[2] * u[0] - w[0] * u[2]
            spec_force[k, s, 2] = W.acc[s, 5] + w[0] * u[1] - w[1] * u[0]
            cg_acc[k, s, 0] = spec_force[k, s, 0] + gs0
            cg_acc[k, s, 1] = spec_force[k, s, 1] + gs1
            cg_acc[k, s, 2] = spec_force[k, s, 2] + gs2
            for a in range(3):
                ang_acc[k, s, a] = W.acc[s, a]
                ang_vel[k, s, a] = w[a]
            # joint load at the joint centre c (child frame): moment n - c x f
            c = cpt[s]
            f = f_joint[s]
            joint_load[k, s, 0] = f[3]
            joint_load[k, s, 1] = f[4]
            joint_load[k, s, 2] = f[5]
            joint_load[k, s, 3] = f[0] - (c[1] * f[5] - c[2] * f[4])
            joint_load[k, s, 4] = f[1] - (c[2] * f[3] - c[0] * f[5])
            joint_load[k, s, 5] = f[2] - (c[0] * f[4] - c[1] * f[3])
            m = mass[s]
            ke += 0.5 * (inertia[s, 0] * w[0] ** 2 + inertia[s, 1] * w[1] ** 2
                         + inertia[s, 2] * w[2] ** 2 + m * (u[0] ** 2 + u[1] ** 2 + u[2] ** 2))
            pe_g -= m * (g[0] * kin.p_veh[s, 0] + g[1] * kin.p_veh[s, 1] + g[2] * kin.p_veh[s, 2])
            vv = np.empty(3)
            hh = np.empty(3)
            for a in range(3):
                vv[a] = m * (R[a, 0] * u[0] + R[a, 1] * u[1] + R[a, 2] * u[2])
                hh[a] = (R[a, 0] * inertia[s, 0] * w[0] + R[a, 1] * inertia[s, 1] * w[1]
                         + R[a, 2] * inertia[s, 2] * w[2])
                P[a] += vv[a]
            p = kin.p_veh[s]
            L[0] += hh[0] + p[1] * vv[2] - p[2] * vv[1]
            L[1] += hh[1] + p[2] * vv[0] - p[0] * vv[2]
            L[2] += hh[2] + p[0] * vv[1] - p[1] * vv[0]
        energy[k, 0] = ke
        energy[k, 1] = W.spring_energy[0]
        energy[k, 2] = pe_g
        for a in range(3):
            energy[k, 3 + a] = P[a]
            energy[k, 6 + a] = L[a]
        sph_contact[k] = 0.0
        sph_best_pair[k] = -1
        sph_point[k] = 0.0
        best[:] = 0.0
        for j in range(contact.pair_sphere.shape[0]):
            f = W.pair_force[j]
            m2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2]
            if m2 == 0.0:
                continue
            i = contact.pair_sphere[j]
            for a in range(3):
                sph_contact[k, i, a] += f[a]
            if m2 > best[i]:
                best[i] = m2
                sph_best_pair[k, i] = j
        for i in range(nsph):
            j = sph_best_pair[k, i]
            if j < 0:
                continue
            s = body.sphere_segment[i]
            d0 = W.pair_point[j, 0] - W.sph_pos[i, 0]
            d1 = W.pair_point[j, 1] - W.sph_pos[i, 1]
            d2 = W.pair_point[j, 2] - W.sph_pos[i, 2]
            for a in range(3):
                sph_point[k, i, a] = kin.R_veh[s, 0, a] * d0 + kin.R_veh[s, 1, a] * d1 + kin.R_veh[s, 2, a] * d2
        copy_2d(W.belt_tension, belt_tension[k])
        copy_2d(W.belt_force, belt_force[k])
        copy_1d(W.qdd, qdd_out[k])
        copy_2d(W.sph_pos, sph_pos[k])
        copy_1d(W.sternum, out.sternum[k])
