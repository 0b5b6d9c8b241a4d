"""Time integration of the occupant: fixed-step classical RK4 (the seed's) and adaptive
Dormand-Prince 5(4), each one compiled loop with no Python per step.

Both loops:
- evaluate `occupant.rhs.derivative` (kinematics + contacts + belts + joints + ABA);
- commit the contact/belt history proposed by an evaluation at each ACCEPTED state (a rejected
  trial step never changes history);
- renormalise every quaternion after each step;
- check for instability after each accepted step (`check_state`) and stop with a status code
  the Python side turns into a SimulationError naming the time and the joint, segment or
  contact involved;
- record (t, y, history) at the output times t0 + k * out_dt. RK4 lands on them exactly (the step
  must divide the output interval); the adaptive loop interpolates inside each accepted step with
  the cubic Hermite through (y, dy/dt) at both ends (third-order dense output; quaternions
  renormalised).

Adaptive step control (Hairer, Norsett & Wanner, Solving ODEs I, II.4, and their dopri5 code):
the embedded 4th-order error in the RMS norm with per-component tolerance atol_i + rtol |y_i|,
taken over the components with a finite atol_i (an infinite one marks a state the model holds
fixed, the rigid chest's sternum: it neither counts in the norm nor changes the steps);
the PI (Gustafsson) step factor err^-0.17 * err_old^0.04 / 0.9 clipped to [0.2, 10] (no growth
right after a rejection), h <= h_max, rejection and retry when err > 1, failure when h falls
below h_min (a stiffness or discontinuity the explicit method cannot pass).
"""

from __future__ import annotations

import numpy as np

from occupant.array_copy import copy_1d, copy_2d
from occupant.kernel_data import JOINT_PIN
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from occupant.kinematics import normalize_quaternions
from occupant.rhs import derivative
from occupant.spatial import quat_log
from plumbing.kernel_cache import njit

STATUS_OK = 0
STATUS_NAN = 1
STATUS_PENETRATION = 2
STATUS_JOINT = 3
STATUS_RUNAWAY = 4
STATUS_STEP_UNDERFLOW = 5
STATUS_MAX_STEPS = 6
STATUS_ENERGY = 7
# a derivative evaluation turned non-finite; the index names what carried the first non-finite
# (or, when every load was finite and the dynamics overflowed, the largest) value
STATUS_NAN_CONTACT = 8  # contact pair
STATUS_NAN_BELT = 9  # belt
STATUS_NAN_SEGMENT = 10  # external load on a segment (contacts, belts, applied forces summed)
STATUS_NAN_JOINT = 11  # generalised joint force (springs, damping, stops, applied torques)


@njit(cache=True, **CALLEE_ONLY)
def evaluation_loads(model, W):
    """The arrays `locate_nonfinite` reads, out of the `Model` and the `Work` W: (contact pair
    forces, belt forces, belt tensions, segment loads, joint forces, the body's v_index).

    The integrators take them out once and pass this tuple of six arrays: numba passes a named
    tuple to a compiled callee as every field of every array in it, about 870 arguments a call
    for a `Model` and a `Work`, code lowered and optimised at each of the dozen call sites."""
    return W.pair_force, W.belt_force, W.belt_tension, W.f_ext, W.tau, model.body.v_index


@njit(cache=True, **CALLEE_ONLY)
def locate_nonfinite(ydot, loads):
    """(STATUS_OK, -1) when the derivative ydot is finite; else (status, index) naming the first
    non-finite contact pair, belt, segment load or joint force of the evaluation (`loads`, from
    `evaluation_loads`), or, when all of those are finite (an overflow inside the dynamics), the
    joint or segment carrying the largest generalised / external load."""
    pair_force, belt_force, belt_tension, f_ext, tau, v_index = loads
    finite = True
    for k in range(ydot.shape[0]):
        if not np.isfinite(ydot[k]):
            finite = False
            break
    if finite:
        return STATUS_OK, -1
    for j in range(pair_force.shape[0]):
        for a in range(3):
            if not np.isfinite(pair_force[j, a]):
                return STATUS_NAN_CONTACT, j
    for b in range(belt_force.shape[0]):
        for a in range(3):
            if not (np.isfinite(belt_force[b, a]) and np.isfinite(belt_tension[b, a])):
                return STATUS_NAN_BELT, b
    for s in range(f_ext.shape[0]):
        for a in range(6):
            if not np.isfinite(f_ext[s, a]):
                return STATUS_NAN_SEGMENT, s
    ns = v_index.shape[0]
    big_joint, i_joint = -1.0, 0
    for k in range(tau.shape[0]):
        i = ns - 1
        while v_index[i] > k:
            i -= 1
        if not np.isfinite(tau[k]):
            return STATUS_NAN_JOINT, i
        if abs(tau[k]) > big_joint:
            big_joint, i_joint = abs(tau[k]), i
    big_seg, i_seg = -1.0, 0
    for s in range(f_ext.shape[0]):
        for a in range(6):
            if abs(f_ext[s, a]) > big_seg:
                big_seg, i_seg = abs(f_ext[s, a]), s
    if big_seg > big_joint:
        return STATUS_NAN_SEGMENT, i_seg
    return STATUS_NAN_JOINT, i_joint


@njit(cache=True, **CALLEE_ONLY)
def state_arrays(model, limits, W):
    """What `check_state` reads, out of the `Model`, the `Limits` and the `Work` W once per
    integration (`evaluation_loads` says why): a tuple of arrays and numbers."""
    body, contact = model.body, model.contact
    return (body.sphere_radius, contact.pair_sphere, contact.thickness_m, contact.pair_surface,
            body.joint_type, body.q_index, body.rom_lower, body.rom_upper, body.mass, body.inertia,
            model.options.use_stops, W.pair_defl, W.v_rel, W.w_rel, W.kin.R_veh,
            limits.max_rom_excess_rad, limits.max_kinetic_energy_j,
            limits.max_relative_speed_mps ** 2, limits.max_relative_omega_radps ** 2)


@njit(cache=True, **CALLEE_ONLY)
def check_state(y, checked):
    """Instability checks on the evaluation at an accepted state y: (status, index). checked:
    `state_arrays` of the model, the limits and the workspace holding that evaluation.

    Limits: relative speed, relative angular speed, excess beyond the range of motion, kinetic
    energy relative to the vehicle. Index: the state component (NaN), contact pair (the sphere
    centre deeper than 90 % of the surface's backing thickness: about to fall out behind it),
    joint (angle beyond its range of motion by more than limits.max_rom_excess_rad, or a ball
    joint near a half turn), segment (runaway speed); STATUS_ENERGY when the kinetic energy
    relative to the vehicle exceeds limits.max_kinetic_energy_j (energy growth: simulate() sets
    it from the vehicle's largest velocity change, which bounds what the crash can give the
    occupant, with a wide margin).
    """
    (sphere_radius, pair_sphere, thickness, pair_surface, jtype, q_index, lo, hi, mass, inertia,
     use_stops, pair_defl, v_rel, w_rel, R_veh, max_rom_excess, max_energy, max_v2,
     max_w2) = checked
    for k in range(y.shape[0]):
        if not np.isfinite(y[k]):
            return STATUS_NAN, k
    for j in range(pair_defl.shape[0]):
        # a centre past 90 % of the surface's backing is about to fall out behind it
        depth = sphere_radius[pair_sphere[j]] + 0.9 * thickness[pair_surface[j]]
        if pair_defl[j] > depth:
            return STATUS_PENETRATION, j
    for i in range(1, jtype.shape[0]):
        k = q_index[i]
        if jtype[i] == JOINT_PIN:
            phi = (y[k], 0.0, 0.0)
            nd = 1
        else:
            phi = quat_log(y[k], y[k + 1], y[k + 2], y[k + 3])
            nd = 3
            if phi[0] ** 2 + phi[1] ** 2 + phi[2] ** 2 > (np.pi - 0.05) ** 2:
                return STATUS_JOINT, i
        if use_stops:
            for a in range(nd):
                if phi[a] > hi[i, a] + max_rom_excess or phi[a] < lo[i, a] - max_rom_excess:
                    return STATUS_JOINT, i
    energy = 0.0
    for s in range(v_rel.shape[0]):
        v2 = v_rel[s, 0] ** 2 + v_rel[s, 1] ** 2 + v_rel[s, 2] ** 2
        w2 = w_rel[s, 0] ** 2 + w_rel[s, 1] ** 2 + w_rel[s, 2] ** 2
        if v2 > max_v2 or w2 > max_w2:
            return STATUS_RUNAWAY, s
        energy += 0.5 * mass[s] * v2
        for a in range(3):
            wa = R_veh[s, 0, a] * w_rel[s, 0] + R_veh[s, 1, a] * w_rel[s, 1] + R_veh[s, 2, a] * w_rel[s, 2]
            energy += 0.5 * inertia[s, a] * wa * wa
    if energy > max_energy:
        return STATUS_ENERGY, -1
    return STATUS_OK, -1


@njit(cache=True, **CALLEE_ONLY)
def _record(k_out, t, y, history, rec):
    rec.t[k_out] = t
    copy_1d(y, rec.y[k_out])
    copy_1d(history.pair_dmax, rec.pair_dmax[k_out])
    copy_2d(history.belt_state, rec.belt_state[k_out])


# nogil (both integrators): they touch no Python object; releasing the GIL lets a thread report
# progress while they run (occupant.simulate `progress`) and a batch worker's event loop breathe
@njit(cache=True, nogil=True, **PYTHON_ENTRY)
def integrate_rk4(y0, t0, dt, n_steps, out_every, model, history, limits, W, rec):
    """Classical RK4 with fixed step dt on the `Model` model; records every `out_every` steps
    into the `Record` rec.

    history (a `History`) is updated in place. Returns (status, index, t_fail, n_recorded,
    n_evaluations).
    """
    pair_dmax, belt_state = history.pair_dmax, history.belt_state
    loads, checked = evaluation_loads(model, W), state_arrays(model, limits, W)
    out_t = rec.t
    n = y0.shape[0]
    y = y0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    yt = np.empty(n)
    k_out = 0
    n_eval = 0
    for step in range(n_steps + 1):
        t = t0 + step * dt
        derivative(t, y, k1, model, history, W)
        n_eval += 1
        copy_1d(W.pair_dmax_new, pair_dmax)
        copy_2d(W.belt_state_new, belt_state)
        status, index = check_state(y, checked)
        if status == STATUS_OK:  # a finite state whose derivative is not
            status, index = locate_nonfinite(k1, loads)
        if status != STATUS_OK:
            return status, index, t, k_out, n_eval
        if step % out_every == 0 and k_out < out_t.shape[0]:
            _record(k_out, t, y, history, rec)
            k_out += 1
        if step == n_steps:
            break
        # the three stages in a loop: one call site of derivative and locate_nonfinite (each call
        # passes every array field of the Model and the Work: code at every site)
        for stage in range(3):
            if stage == 0:
                for i in range(n):
                    yt[i] = y[i] + 0.5 * dt * k1[i]
                ts, ks = t + 0.5 * dt, k2
            elif stage == 1:
                for i in range(n):
                    yt[i] = y[i] + 0.5 * dt * k2[i]
                ts, ks = t + 0.5 * dt, k3
            else:
                for i in range(n):
                    yt[i] = y[i] + dt * k3[i]
                ts, ks = t + dt, k4
            derivative(ts, yt, ks, model, history, W)
            status, index = locate_nonfinite(ks, loads)
            if status != STATUS_OK:
                return status, index, ts, k_out, n_eval + 1 + stage
        n_eval += 3
        for i in range(n):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        normalize_quaternions(model.body, y)
    return STATUS_OK, -1, t0 + n_steps * dt, k_out, n_eval


# Dormand-Prince 5(4) tableau
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                                -5103.0 / 18656.0)
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
# error coefficients b - b_hat
_E1, _E3, _E4, _E5, _E6, _E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                                22.0 / 525.0, -1.0 / 40.0)


@njit(cache=True, nogil=True, **PYTHON_ENTRY)
def integrate_dopri(y0, t0, t_end, out_dt, control, model, history, limits, W, rec, stats):
    """Adaptive Dormand-Prince 5(4) on the `Model` model from t0 to t_end with dense output
    every out_dt into the `Record` rec.

    control: the `DopriControl` (atol (n,) per-component absolute tolerance, inf for a state
    held fixed: left out of the error norm); history (a
    `History`) is updated in place. stats (4,) gets [accepted, rejected, evaluations, smallest
    accepted step]. Returns (status, index, t_fail, n_recorded).
    """
    h0, h_min, h_max = control.h0_s, control.h_min_s, control.h_max_s
    rtol, atol, max_steps = control.rtol, control.atol, control.max_steps
    pair_dmax, belt_state = history.pair_dmax, history.belt_state
    loads, checked = evaluation_loads(model, W), state_arrays(model, limits, W)
    out_t = rec.t
    n = y0.shape[0]
    n_norm = 0  # the components in the RMS error norm
    for i in range(n):
        if np.isfinite(atol[i]):
            n_norm += 1
    y = y0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    k5 = np.empty(n)
    k6 = np.empty(n)
    k7 = np.empty(n)
    yt = np.empty(n)
    yn = np.empty(n)
    t = t0
    h = min(h0, h_max)
    n_accept = 0
    n_reject = 0
    n_eval = 0
    h_small = 1e300
    err_old = 1e-4
    last_rejected = False
    derivative(t, y, k1, model, history, W)
    n_eval += 1
    copy_1d(W.pair_dmax_new, pair_dmax)
    copy_2d(W.belt_state_new, belt_state)
    status, index = check_state(y, checked)
    if status == STATUS_OK:
        status, index = locate_nonfinite(k1, loads)
    if status != STATUS_OK:
        return status, index, t, 0
    n_out = out_t.shape[0]
    k_out = np.int64(0)  # not the literal 0, for which numba would compile _record once more
    _record(k_out, t, y, history, rec)
    k_out += 1
    steps = 0
    while t < t_end - 1e-12 * max(1.0, abs(t_end)):
        if steps >= max_steps:
            stats[0], stats[1], stats[2], stats[3] = n_accept, n_reject, n_eval, h_small
            return STATUS_MAX_STEPS, -1, t, k_out
        steps += 1
        nan_status, nan_index, nan_t = STATUS_OK, -1, t
        if t + h > t_end:
            h = t_end - t
        # stages 2-7 in a loop: one call site of derivative and locate_nonfinite (as in RK4)
        for stage in range(2, 8):
            if stage == 2:
                for i in range(n):
                    yt[i] = y[i] + h * _A21 * k1[i]
                ts, y_s, ks = t + _C2 * h, yt, k2
            elif stage == 3:
                for i in range(n):
                    yt[i] = y[i] + h * (_A31 * k1[i] + _A32 * k2[i])
                ts, y_s, ks = t + _C3 * h, yt, k3
            elif stage == 4:
                for i in range(n):
                    yt[i] = y[i] + h * (_A41 * k1[i] + _A42 * k2[i] + _A43 * k3[i])
                ts, y_s, ks = t + _C4 * h, yt, k4
            elif stage == 5:
                for i in range(n):
                    yt[i] = y[i] + h * (_A51 * k1[i] + _A52 * k2[i] + _A53 * k3[i] + _A54 * k4[i])
                ts, y_s, ks = t + _C5 * h, yt, k5
            elif stage == 6:
                for i in range(n):
                    yt[i] = y[i] + h * (_A61 * k1[i] + _A62 * k2[i] + _A63 * k3[i] + _A64 * k4[i]
                                        + _A65 * k5[i])
                ts, y_s, ks = t + h, yt, k6
            else:
                for i in range(n):
                    yn[i] = y[i] + h * (_B1 * k1[i] + _B3 * k3[i] + _B4 * k4[i] + _B5 * k5[i]
                                        + _B6 * k6[i])
                ts, y_s, ks = t + h, yn, k7
            derivative(ts, y_s, ks, model, history, W)
            if nan_status == STATUS_OK:
                nan_status, nan_index = locate_nonfinite(ks, loads)
                nan_t = ts
        n_eval += 6
        err = 0.0
        finite = True
        worst, worst_i = -1.0, -1  # the component with the largest scaled error
        for i in range(n):
            e = h * (_E1 * k1[i] + _E3 * k3[i] + _E4 * k4[i] + _E5 * k5[i] + _E6 * k6[i]
                     + _E7 * k7[i])
            sc = atol[i] + rtol * max(abs(y[i]), abs(yn[i]))
            if not np.isfinite(e):
                finite = False
            elif abs(e / sc) > worst:
                worst, worst_i = abs(e / sc), i
            err += (e / sc) ** 2
        err = np.sqrt(err / n_norm) if finite else 1e10
        fac11 = err ** 0.17
        if err > 1.0:
            n_reject += 1
            last_rejected = True
            h /= min(5.0, fac11 / 0.9)
            if h < h_min:
                stats[0], stats[1], stats[2], stats[3] = n_accept, n_reject, n_eval, h_small
                if nan_status != STATUS_OK:  # the step kept failing on a non-finite derivative
                    return nan_status, nan_index, nan_t, k_out
                return STATUS_STEP_UNDERFLOW, worst_i, t, k_out
            continue
        # accepted: dense output at the output times in (t, t + h], then commit and check
        t_new = t + h
        normalize_quaternions(model.body, yn)
        while k_out < n_out and t0 + k_out * out_dt <= t_new + 1e-12 * out_dt:
            tau = (t0 + k_out * out_dt - t) / h
            h00 = (1.0 + 2.0 * tau) * (1.0 - tau) ** 2
            h10 = tau * (1.0 - tau) ** 2
            h01 = tau * tau * (3.0 - 2.0 * tau)
            h11 = tau * tau * (tau - 1.0)
            for i in range(n):
                yt[i] = h00 * y[i] + h10 * h * k1[i] + h01 * yn[i] + h11 * h * k7[i]
            normalize_quaternions(model.body, yt)
            _record(k_out, t0 + k_out * out_dt, yt, history, rec)
            k_out += 1
        copy_1d(W.pair_dmax_new, pair_dmax)
        copy_2d(W.belt_state_new, belt_state)
        status, index = check_state(yn, checked)
        if status != STATUS_OK:
            stats[0], stats[1], stats[2], stats[3] = n_accept, n_reject, n_eval, h_small
            return status, index, t_new, k_out
        n_accept += 1
        h_small = min(h_small, h)
        t = t_new
        for i in range(n):
            y[i] = yn[i]
            k1[i] = k7[i]
        fac = max(0.1, min(5.0, fac11 / err_old ** 0.04 / 0.9))
        err_old = max(err, 1e-4)
        h_next = h / fac
        if last_rejected:
            h_next = min(h_next, h)
            last_rejected = False
        h = min(h_max, h_next)
    stats[0], stats[1], stats[2], stats[3] = n_accept, n_reject, n_eval, h_small
    return STATUS_OK, -1, t, k_out
