"""Contact spheres against the interior's finite polygons: one compiled call for all pairs.

Geometry (the seed's rule, made robust at edges). Each interior surface is a convex planar
polygon with an inward unit normal n (pointing into the compartment, toward the occupant) and a
backing thickness t: the surface is the front face of a solid prism (the polygon extruded by t
behind it). For a sphere of centre c and radius r:

- h = n.(c - o) is the height of the centre above the plane (o a vertex), p2 the foot of the
  perpendicular in the plane.
- Foot inside the polygon, h >= 0: distance s = h, direction n (exactly the seed's rule:
  deformation = radius - distance along the inward normal).
- Foot outside the polygon (the edge band): s = distance from c to the nearest point of the
  prism (its rounded edge), direction from that point to c. The band is therefore as wide as the
  sphere reaches; force and direction change continuously as the foot crosses an edge, so
  a sphere sliding off the front of the seat or over the top of the seat back is not kicked.
- Centre behind the front face but inside the prism (deflection > r): s = -(depth to the nearest
  front or side face), direction that face's normal. Centre behind the back face (h < -t): no
  contact, so a surface never pulls a sphere through from behind.

Deflection d = r - s (contact when d > 0). The application point is the nearest point of the
surface, p = c - s * dir (the centre of the contact patch on a flat face).

Force: normal N = max(0, F_hyst(d, d_max) + c_d * min(1, d / d_ramp) * d_dot): the loading table
with hysteresis (occupant/hysteresis.py), plus damping on the deflection rate ramped in over the
first d_ramp of deflection (so the force does not jump at first touch) and never pulling.
Friction: F_t = -mu * N * tanh(|v_t| / v_slip) * v_t / |v_t|, regularised Coulomb on the slip
velocity v_t of the sphere's material point at p relative to the surface; |F_t| <= mu * N always.

Frames: everything here is in VEHICLE coordinates: sphere centres relative to the vehicle frame,
velocities and angular velocities RELATIVE to the vehicle (as the vehicle sees them), since the
interior is fixed in the vehicle. Outputs are forces on the spheres in vehicle coordinates.

History: `pair_dmax` (largest deflection per sphere-surface pair) is read, never written; the
kernel proposes `pair_dmax_new = max(pair_dmax, d)` and the integrator commits it on accepted steps.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from occupant.hysteresis import hysteresis_force
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from plumbing.kernel_cache import njit


class ContactModel(NamedTuple):
    """Static contact data as arrays (built by `occupant.interior.Interior.contact_model`).

    Surfaces k (n_surf): origin (n_surf, 3) a point of the plane; normal, axis_u, axis_v
    (n_surf, 3) inward unit normal and in-plane axes (u x v = n); poly_uv (n_surf, MAXV, 2) the
    convex polygon in (u, v) from origin, counter-clockwise seen from the occupant side;
    poly_n (n_surf,) vertex counts; edge_out (n_surf, MAXV, 2) outward unit normal of edge
    i -> i+1 in (u, v); thickness_m (n_surf,); load_x_m, load_f_n (n_surf, MAXT) loading tables,
    load_n (n_surf,) point counts; unload_mode (n_surf,) and unload_param (n_surf,) as in
    occupant/hysteresis.py; damping_nspm (N*s/m), damping_ramp_m, friction (mu),
    slip_speed_mps (friction regularisation speed).
    Pairs j (n_pair): pair_sphere (index into the body's sphere arrays), pair_surface.
    """

    origin: np.ndarray
    normal: np.ndarray
    axis_u: np.ndarray
    axis_v: np.ndarray
    poly_uv: np.ndarray
    poly_n: np.ndarray
    edge_out: np.ndarray
    thickness_m: np.ndarray
    load_x_m: np.ndarray
    load_f_n: np.ndarray
    load_n: np.ndarray
    unload_mode: np.ndarray
    unload_param: np.ndarray
    damping_nspm: np.ndarray
    damping_ramp_m: np.ndarray
    friction: np.ndarray
    slip_speed_mps: np.ndarray
    pair_sphere: np.ndarray
    pair_surface: np.ndarray


class ContactEval(NamedTuple):
    """What `evaluate_contacts` returns (vehicle coordinates)."""

    pair_force_n: np.ndarray  # (n_pair, 3) force on the sphere
    pair_point_m: np.ndarray  # (n_pair, 3) application point
    pair_deflection_m: np.ndarray  # (n_pair,) deflection (<= 0: no contact)
    pair_dmax_new_m: np.ndarray  # (n_pair,) proposed history state
    sphere_force_n: np.ndarray  # (n_sphere, 3) sum over the sphere's pairs, acting at its centre
    sphere_moment_nm: np.ndarray  # (n_sphere, 3) moment about the sphere centre


@njit(cache=True, **CALLEE_ONLY)
def surface_distance(model, k, cx, cy, cz):
    """Signed distance s from a point to surface k's prism and the unit direction to push along.

    Returns (active, s, dx, dy, dz): active False when the point is behind the back face.
    """
    ox = cx - model.origin[k, 0]
    oy = cy - model.origin[k, 1]
    oz = cz - model.origin[k, 2]
    n = model.normal[k]
    u = model.axis_u[k]
    v = model.axis_v[k]
    h = ox * n[0] + oy * n[1] + oz * n[2]
    if h < -model.thickness_m[k]:
        return False, 0.0, 0.0, 0.0, 0.0
    pu = ox * u[0] + oy * u[1] + oz * u[2]
    pv = ox * v[0] + oy * v[1] + oz * v[2]
    nv = model.poly_n[k]
    inside = True
    min_pen = 1e300
    min_edge = 0
    best_d2 = 1e300
    qu = 0.0
    qv = 0.0
    for i in range(nv):
        j = i + 1 if i + 1 < nv else 0
        au = model.poly_uv[k, i, 0]
        av = model.poly_uv[k, i, 1]
        eu = model.poly_uv[k, j, 0] - au
        ev = model.poly_uv[k, j, 1] - av
        s_edge = (pu - au) * model.edge_out[k, i, 0] + (pv - av) * model.edge_out[k, i, 1]
        if s_edge > 0.0:
            inside = False
        if -s_edge < min_pen:
            min_pen = -s_edge
            min_edge = i
        tpar = ((pu - au) * eu + (pv - av) * ev) / (eu * eu + ev * ev)
        tpar = min(1.0, max(0.0, tpar))
        cu = au + tpar * eu
        cv = av + tpar * ev
        d2 = (pu - cu) ** 2 + (pv - cv) ** 2
        if d2 < best_d2:
            best_d2 = d2
            qu = cu
            qv = cv
    if inside:
        if h >= 0.0:
            return True, h, n[0], n[1], n[2]
        if -h <= min_pen:
            return True, h, n[0], n[1], n[2]
        mu_ = model.edge_out[k, min_edge, 0]
        mv_ = model.edge_out[k, min_edge, 1]
        return (True, -min_pen, mu_ * u[0] + mv_ * v[0], mu_ * u[1] + mv_ * v[1],
                mu_ * u[2] + mv_ * v[2])
    # edge band: nearest point of the prism is on its rounded edge or side wall
    du = pu - qu
    dv = pv - qv
    dh = h if h > 0.0 else 0.0
    dist = np.sqrt(du * du + dv * dv + dh * dh)
    if dist < 1e-12:  # on the boundary itself (rounding put it just outside): the face
        return True, 0.0, n[0], n[1], n[2]
    dx = (du * u[0] + dv * v[0] + dh * n[0]) / dist
    dy = (du * u[1] + dv * v[1] + dh * n[1]) / dist
    dz = (du * u[2] + dv * v[2] + dh * n[2]) / dist
    return True, dist, dx, dy, dz


@njit(cache=True, **PYTHON_ENTRY)
def contact_forces(model, sphere_pos, sphere_vel, sphere_omega, sphere_radius, pair_dmax,
                   pair_force, pair_point, pair_defl, pair_dmax_new, sphere_force, sphere_moment):
    """All sphere-surface pair forces in one call (`contact_forces_shifted` with no shifts)."""
    n_pair = model.pair_sphere.shape[0]
    zero = np.zeros((n_pair, 3))
    contact_forces_shifted(model, sphere_pos, sphere_vel, sphere_omega, sphere_radius, pair_dmax,
                           zero, zero, pair_force, pair_point, pair_defl, pair_dmax_new,
                           sphere_force, sphere_moment)


@njit(cache=True, **CALLEE_ONLY)
def contact_forces_shifted(model, sphere_pos, sphere_vel, sphere_omega, sphere_radius, pair_dmax,
                           pair_shift, pair_shift_vel, pair_force, pair_point, pair_defl,
                           pair_dmax_new, sphere_force, sphere_moment):
    """All sphere-surface pair forces in one call; writes the output arrays in place.

    pair_shift, pair_shift_vel (n_pair, 3): per pair, a displacement of the sphere's centre and
    its velocity as that pair sees them (zero for a rigid sphere; the deflected chest's frontal
    pairs, occupant/sternum.py); the moment is still taken about the unshifted centre.

    Inputs (vehicle coordinates, relative to the vehicle): sphere_pos, sphere_vel, sphere_omega
    (n_sphere, 3) centre position, centre velocity and angular velocity of the sphere's segment;
    sphere_radius (n_sphere,); pair_dmax (n_pair,) committed history (read only).
    Outputs: pair_force (n_pair, 3) on the sphere, pair_point (n_pair, 3) application point (the
    sphere centre when not in contact), pair_defl (n_pair,) deflection r - s (> 0 in contact;
    <= 0 a gap, r - h for a sphere wholly above the plane; -1 behind the backing), pair_dmax_new,
    sphere_force / sphere_moment (n_sphere, 3): resultant at and moment about each sphere centre,
    SET here (zeroed first); `occupant.belts.belt_forces` then ADDS the belt loads to them.
    """
    sphere_force[:, :] = 0.0
    sphere_moment[:, :] = 0.0
    for j in range(model.pair_sphere.shape[0]):
        i = model.pair_sphere[j]
        k = model.pair_surface[j]
        cx = sphere_pos[i, 0] + pair_shift[j, 0]
        cy = sphere_pos[i, 1] + pair_shift[j, 1]
        cz = sphere_pos[i, 2] + pair_shift[j, 2]
        pair_force[j, 0] = 0.0
        pair_force[j, 1] = 0.0
        pair_force[j, 2] = 0.0
        pair_point[j, 0] = cx
        pair_point[j, 1] = cy
        pair_point[j, 2] = cz
        pair_dmax_new[j] = pair_dmax[j]
        # exact early out: a sphere wholly above the plane cannot touch the polygon (its
        # distance to the prism is at least its height h), nor one behind the backing
        h = ((cx - model.origin[k, 0]) * model.normal[k, 0]
             + (cy - model.origin[k, 1]) * model.normal[k, 1]
             + (cz - model.origin[k, 2]) * model.normal[k, 2])
        if h >= sphere_radius[i] or h < -model.thickness_m[k]:
            pair_defl[j] = sphere_radius[i] - h if h >= sphere_radius[i] else -1.0
            continue
        active, s, dx, dy, dz = surface_distance(model, k, cx, cy, cz)
        d = sphere_radius[i] - s if active else -1.0
        pair_defl[j] = d
        if d <= 0.0:
            continue
        if d > pair_dmax[j]:
            pair_dmax_new[j] = d
        # application point and its velocity relative to the surface
        px = cx - s * dx
        py = cy - s * dy
        pz = cz - s * dz
        rx = px - cx
        ry = py - cy
        rz = pz - cz
        w = sphere_omega[i]
        cvx = sphere_vel[i, 0] + pair_shift_vel[j, 0]
        cvy = sphere_vel[i, 1] + pair_shift_vel[j, 1]
        cvz = sphere_vel[i, 2] + pair_shift_vel[j, 2]
        vx = cvx + w[1] * rz - w[2] * ry
        vy = cvy + w[2] * rx - w[0] * rz
        vz = cvz + w[0] * ry - w[1] * rx
        d_dot = -(cvx * dx + cvy * dy + cvz * dz)
        f_el = hysteresis_force(d, pair_dmax[j], model.load_x_m[k], model.load_f_n[k],
                                model.load_n[k], model.unload_mode[k], model.unload_param[k])
        ramp = min(1.0, d / model.damping_ramp_m[k])
        f_n = f_el + model.damping_nspm[k] * ramp * d_dot
        if f_n < 0.0:
            f_n = 0.0
        # regularised Coulomb friction on the slip velocity at the application point
        vn = vx * dx + vy * dy + vz * dz
        tx = vx - vn * dx
        ty = vy - vn * dy
        tz = vz - vn * dz
        vt = np.sqrt(tx * tx + ty * ty + tz * tz)
        fx = f_n * dx
        fy = f_n * dy
        fz = f_n * dz
        if vt > 1e-12 and model.friction[k] > 0.0:
            f_t = model.friction[k] * f_n * np.tanh(vt / model.slip_speed_mps[k]) / vt
            fx -= f_t * tx
            fy -= f_t * ty
            fz -= f_t * tz
        pair_force[j, 0] = fx
        pair_force[j, 1] = fy
        pair_force[j, 2] = fz
        pair_point[j, 0] = px
        pair_point[j, 1] = py
        pair_point[j, 2] = pz
        sphere_force[i, 0] += fx
        sphere_force[i, 1] += fy
        sphere_force[i, 2] += fz
        rx += pair_shift[j, 0]  # the moment about the unshifted centre
        ry += pair_shift[j, 1]
        rz += pair_shift[j, 2]
        sphere_moment[i, 0] += ry * fz - rz * fy
        sphere_moment[i, 1] += rz * fx - rx * fz
        sphere_moment[i, 2] += rx * fy - ry * fx


def evaluate_contacts(model: ContactModel, sphere_pos, sphere_vel, sphere_omega, sphere_radius,
                      pair_dmax) -> ContactEval:
    """Allocating convenience wrapper around `contact_forces` (for tests, outputs, statics)."""
    n_pair = model.pair_sphere.shape[0]
    n_sph = np.asarray(sphere_pos).shape[0]
    out = ContactEval(np.zeros((n_pair, 3)), np.zeros((n_pair, 3)), np.zeros(n_pair),
                      np.zeros(n_pair), np.zeros((n_sph, 3)), np.zeros((n_sph, 3)))
    contact_forces(model, np.ascontiguousarray(sphere_pos, dtype=np.float64),
                   np.ascontiguousarray(sphere_vel, dtype=np.float64),
                   np.ascontiguousarray(sphere_omega, dtype=np.float64),
                   np.ascontiguousarray(sphere_radius, dtype=np.float64),
                   np.ascontiguousarray(pair_dmax, dtype=np.float64), *out)
    return out
