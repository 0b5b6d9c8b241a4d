"""Lap and torso belts: webbing looped round a body sphere, anchored at two vehicle points,
a torso belt's upper span turned over the shoulder on its way.

Geometry (the seed: "the centerline of a belt defines a plane that contains the center of its
respective contact sphere"). For anchors A, B and sphere centre C, radius r, the belt lies in the
plane through A, B and C. In that plane the webbing runs from A tangent to the sphere's great
circle, wraps it on the side given by `wrap_side` (a vehicle-frame vector, default +x: the belt
lies in front of the body), and leaves tangentially toward B. Its length is
  L = sqrt(|CA|^2 - r^2) + r * psi + sqrt(|CB|^2 - r^2),
psi the wrap angle. When the whole circle lies behind the line AB (on the side away from
`wrap_side`) the webbing runs straight from A to B and does not touch the body (no force on it).

Shoulder routing (optional, torso belts): the webbing from the upper anchor A (D-ring) turns over
a shoulder point P on the body (a point fixed to a shoulder sphere's segment, e.g. mid-clavicle)
and from there wraps the chest sphere to the buckle B as above, with P in place of A:
  L = |A - P| + [tangent from P + r * psi + tangent to B].
The webbing always passes over P (a routing point on the rigid upper torso, like a guide: it does
not lift off). The wrap from P lies in the plane through P, B and the chest centre as the seed's
does, on the side the chest sphere's centre lies from the line P-B at the start (toward
`wrap_side`), fixed in the shoulder sphere's segment (`with_shoulder_sides`): from a shoulder
point close above the chest that line passes near the centre, and the side has to follow the
body for the wrap to stay on the same side. The shoulder's load T_up (toward A) + T_diag (toward
the chest tangent point) acts at P on the shoulder sphere's segment (rigid: the deflecting chest,
occupant/sternum.py, sees only the chest sphere's wrap load); the chest sphere gets the diagonal
span T_diag and the lower span T_B. Both loads are -T times the length's gradient.

Webbing: one piece of free (unstretched) length L_free between the anchors with uniform strain
eps = L / L_free - 1; the mean tension T is the webbing force-strain table with hysteresis
(occupant/hysteresis.py `webbing_force`, strain history per belt): an unloading line as the
contacts' or, as LS-DYNA's *MAT_SEATBELT does, an unloading curve shifted along the strain axis to
the largest strain reached. Slack (L_free = L0 + slack) or pretension
(L_free = L0 / (1 + eps0), F(eps0) = pretension) at the start.

Friction at the body (a simple sliding model, documented): the webbing slides over the sphere at
the slip speed s of the body surface under the middle of the wrap, along the belt. The two span
tensions are T_A = T * g, T_B = T / g with g = exp(mu * psi * tanh(s / s_slip) / 2): the capstan
ratio exp(mu * psi) when fully sliding, regularised through zero slip, and always opposing the
slip. The belt pulls the sphere with T_A toward A from the tangent point T1 and T_B toward B
from T2; with friction the tension difference also twists the segment. Over a shoulder point
the same law acts on its turn angle theta (the angle between the spans meeting at P) at the
slip speed of P along the belt: g_s = exp(mu * theta * tanh(s_P / s_slip) / 2), and the three
spans carry T_up = T g_s g, T_diag = T g / g_s, T_B = T / (g_s g) (T their ends' geometric
mean, as without a shoulder).

Retractor (optional): until it locks, the spool pays webbing out and winds it in so the belt
keeps its initial strain (zero or the pretension); it locks when the webbing pulled out since
t = 0 reaches `lock_payout_m` (webbing-sensitive lock plus film-spool) or at `lock_time_s`
(vehicle-sensitive), whichever first; after that L_free is fixed. Load limiter (optional): the
higher span tension never exceeds `load_limiter_n`; the excess pays out webbing (L_free grows).
Winding-spring force (a few N) is neglected.

State per belt (n_belt, 4), committed by the integrator on accepted steps only:
  [0] largest strain reached, [1] L_free (m), [2] locked (1.0) or spooling (0.0),
  [3] the geometric length at t = 0 (m, reference for the lock pay-out).
All coordinates are VEHICLE coordinates; velocities relative to the vehicle (occupant/contact.py).
The span-A tension reported is the span to anchor A (over a shoulder: the upper span, A to P).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from occupant.hysteresis import table_inverse, webbing_force
from occupant.kernel_options import CALLEE_ONLY, PYTHON_ENTRY
from plumbing.errors import InputError
from plumbing.kernel_cache import njit

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Webbing:
    """Webbing material: force (N) against strain, unloading rule, friction on the body."""

    name: str
    strain: np.ndarray
    force_n: np.ndarray
    unload_mode: int
    # slope in N per unit strain, permanent-set fraction, slope factor, or (UNLOAD_CURVE) the
    # yield force in N below which the webbing unloads down its loading table
    unload_param: float
    friction: float
    slip_speed_mps: float
    # the unloading curve of UNLOAD_CURVE (force N against strain from (0, 0)); unused otherwise
    unload_strain: np.ndarray = field(default_factory=lambda: np.zeros(2))
    unload_force_n: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass(frozen=True)
class Belt:
    name: str
    anchor_a_m: np.ndarray  # vehicle coordinates
    anchor_b_m: np.ndarray
    sphere: str  # body sphere it wraps
    webbing: Webbing
    wrap_side: np.ndarray  # unit vector: the side of the body the belt lies on
    slack_m: float = 0.0
    pretension_n: float = 0.0
    retractor: bool = False
    lock_payout_m: float = 0.0
    lock_time_s: float = math.inf
    load_limiter_n: float = math.inf
    # shoulder routing: the body sphere whose segment carries the shoulder point ("" for none:
    # the one-sphere wrap), and the point from that sphere's centre in its segment's frame, in
    # multiples of the sphere's radius (so it scales with the body)
    shoulder_sphere: str = ""
    shoulder_offset_radii: tuple[float, float, float] = (0.0, 0.0, 0.0)


class BeltModel(NamedTuple):
    """Static belt data as arrays for `belt_forces` (n_belt rows; zero rows for no restraint)."""

    anchor_a: np.ndarray  # (nb, 3)
    anchor_b: np.ndarray  # (nb, 3)
    sphere: np.ndarray  # (nb,) int64 sphere index
    wrap_side: np.ndarray  # (nb, 3)
    strain_x: np.ndarray  # (nb, MAXT)
    force_n: np.ndarray  # (nb, MAXT)
    table_n: np.ndarray  # (nb,) int64
    unload_mode: np.ndarray  # (nb,) int64
    unload_param: np.ndarray  # (nb,)
    unload_x: np.ndarray  # (nb, MAXU) unloading curve strain (UNLOAD_CURVE)
    unload_f: np.ndarray  # (nb, MAXU) its force, N
    unload_n: np.ndarray  # (nb,) int64 its point count
    friction: np.ndarray  # (nb,)
    slip_speed_mps: np.ndarray  # (nb,)
    retractor: np.ndarray  # (nb,) int64 0/1
    lock_payout_m: np.ndarray  # (nb,)
    lock_time_s: np.ndarray  # (nb,) (1e30 for never)
    load_limiter_n: np.ndarray  # (nb,) (1e30 for none)
    pre_strain: np.ndarray  # (nb,) initial strain from the pretension
    slack_m: np.ndarray  # (nb,)
    shoulder_sphere: np.ndarray  # (nb,) int64 sphere carrying the shoulder point, -1 for none
    shoulder_offset_m: np.ndarray  # (nb, 3) the point from that sphere's centre, segment frame
    # (nb, 3) the wrap side of the part from the shoulder to anchor B, in the shoulder sphere's
    # segment frame (`with_shoulder_sides`: where the chest lies from that part at the start)
    shoulder_side_seg: np.ndarray


class BeltEval(NamedTuple):
    force_n: np.ndarray  # (nb, 3) on the sphere
    moment_nm: np.ndarray  # (nb, 3) about the sphere centre
    tension_n: np.ndarray  # (nb, 3): mean, span A, span B
    length_m: np.ndarray  # (nb,) geometric length
    state_new: np.ndarray  # (nb, 4) proposed state
    sphere_force_n: np.ndarray  # (n_sphere, 3)
    sphere_moment_nm: np.ndarray  # (n_sphere, 3)


@dataclass(frozen=True)
class Restraint:
    """The belts worn: option 'none', 'lap', 'lap+torso_left' or 'lap+torso_right'."""

    option: str
    belts: tuple[Belt, ...] = ()

    def belt_model(self, sphere_names, sphere_radius=None) -> BeltModel:
        """The arrays for `belt_forces`; sphere_radius (the body's sphere radii, m, in the order
        of sphere_names) is needed when a belt turns over a shoulder."""
        names = list(sphere_names)
        nb = len(self.belts)
        shoulder = np.full(nb, -1, dtype=np.int64)
        offset = np.zeros((nb, 3))
        maxt = max([len(b.webbing.strain) for b in self.belts] + [2])
        sx = np.zeros((nb, maxt))
        sf = np.zeros((nb, maxt))
        maxu = max([len(b.webbing.unload_strain) for b in self.belts] + [2])
        ux = np.zeros((nb, maxu))
        uf = np.zeros((nb, maxu))
        sphere = np.zeros(nb, dtype=np.int64)
        pre = np.zeros(nb)
        for i, b in enumerate(self.belts):
            if b.sphere not in names:
                raise InputError(f"belts.{b.name}.sphere: sphere {b.sphere!r} is not on the body "
                                 f"(its spheres are {', '.join(names)})")
            sphere[i] = names.index(b.sphere)
            n = len(b.webbing.strain)
            sx[i, :n] = b.webbing.strain
            sf[i, :n] = b.webbing.force_n
            nu = len(b.webbing.unload_strain)
            ux[i, :nu] = b.webbing.unload_strain
            uf[i, :nu] = b.webbing.unload_force_n
            pre[i] = table_inverse(b.pretension_n, sx[i], sf[i], n)
            if b.shoulder_sphere:
                if b.shoulder_sphere not in names:
                    raise InputError(f"belts.{b.name}.shoulder.sphere: sphere {b.shoulder_sphere!r} "
                                     f"is not on the body (its spheres are {', '.join(names)})")
                if b.shoulder_sphere == b.sphere:
                    raise InputError(f"belts.{b.name}.shoulder.sphere: {b.shoulder_sphere!r} is the "
                                     f"sphere the belt wraps; the shoulder must be another")
                if sphere_radius is None:
                    raise ValueError("belt_model: sphere_radius is needed for a shoulder routing")
                shoulder[i] = names.index(b.shoulder_sphere)
                offset[i] = np.asarray(b.shoulder_offset_radii, float) * float(
                    sphere_radius[shoulder[i]])

        def col(attr, dtype=np.float64, big=None):
            vals = [getattr(b, attr) for b in self.belts]
            if big is not None:
                vals = [big if math.isinf(v) else v for v in vals]
            return np.array(vals, dtype=dtype).reshape(nb)

        def vec(attr):
            return np.array([getattr(b, attr) for b in self.belts], dtype=np.float64).reshape(nb, 3)

        return BeltModel(
            anchor_a=vec("anchor_a_m"), anchor_b=vec("anchor_b_m"), sphere=sphere,
            wrap_side=vec("wrap_side"), strain_x=sx, force_n=sf,
            table_n=np.array([len(b.webbing.strain) for b in self.belts], dtype=np.int64),
            unload_mode=np.array([b.webbing.unload_mode for b in self.belts], dtype=np.int64),
            unload_param=np.array([b.webbing.unload_param for b in self.belts], dtype=np.float64),
            unload_x=ux, unload_f=uf,
            unload_n=np.array([len(b.webbing.unload_strain) for b in self.belts], dtype=np.int64),
            friction=np.array([b.webbing.friction for b in self.belts], dtype=np.float64),
            slip_speed_mps=np.array([b.webbing.slip_speed_mps for b in self.belts],
                                    dtype=np.float64),
            retractor=col("retractor", np.int64), lock_payout_m=col("lock_payout_m"),
            lock_time_s=col("lock_time_s", big=1e30),
            load_limiter_n=col("load_limiter_n", big=1e30), pre_strain=pre, slack_m=col("slack_m"),
            shoulder_sphere=shoulder, shoulder_offset_m=offset,
            shoulder_side_seg=np.zeros((nb, 3)),
        )


NO_RESTRAINT = Restraint(option="none", belts=())


def with_shoulder_sides(model: BeltModel, chest_pos, shoulder_pos, seg_rot_shoulder) -> BeltModel:
    """The model with each shoulder belt's wrap side from the shoulder set, at the start, along
    the chest sphere centre's offset d from the line shoulder point - anchor B, toward the
    belt's wrap_side f: sign(d . f) d / |d| (the webbing from the shoulder wraps, as the seed's
    belt does, in the plane through that line and the centre, on that side: the side the chest
    pushes it to, or, with the centre behind the line, the cap of the chest in front of it).
    Along d the choice of side is as far as it can be from the offset's perpendicular, where
    the seed's rule switches sides (a jump in length); f when d is zero or across f.
    chest_pos, shoulder_pos (nb, 3): each belt's wrapped sphere centre and shoulder point,
    seg_rot_shoulder (nb, 3, 3): the shoulder sphere's segment rotation, at the start."""
    side = np.zeros((model.sphere.shape[0], 3))
    for j in range(side.shape[0]):
        if model.shoulder_sphere[j] < 0:
            continue
        e1 = model.anchor_b[j] - shoulder_pos[j]
        e1 = e1 / np.linalg.norm(e1)
        w = chest_pos[j] - shoulder_pos[j]
        off = w - (w @ e1) * e1
        f = model.wrap_side[j]
        s = f if np.linalg.norm(off) < 1e-6 or abs(off @ f) < 1e-9 else (
            np.sign(off @ f) * off / np.linalg.norm(off))
        side[j] = np.asarray(seg_rot_shoulder[j]).T @ s
    return model._replace(shoulder_side_seg=side)


# ------------------------------------------------------------------ geometry


@njit(cache=True, **PYTHON_ENTRY)
def belt_geometry(a, b, c, r, side, work):
    """Belt path from anchor a round the sphere (centre c, radius r) to anchor b.

    Fills work (8, 3): rows T1, T2 (tangent points), u1, u2 (unit directions from T1 toward a and
    from T2 toward b), Pm (middle of the wrap), tdir (unit belt direction at Pm, a side to b
    side), and the plane axes e1 (A to B) and ey (toward the wrap side). Returns (wrapped,
    length, psi).
    """
    abx = b[0] - a[0]
    aby = b[1] - a[1]
    abz = b[2] - a[2]
    lab = math.sqrt(abx * abx + aby * aby + abz * abz)
    e1x, e1y, e1z = abx / lab, aby / lab, abz / lab
    wx, wy, wz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    cx = wx * e1x + wy * e1y + wz * e1z
    px_, py_, pz_ = wx - cx * e1x, wy - cx * e1y, wz - cx * e1z  # C's offset from line AB
    delta = math.sqrt(px_ * px_ + py_ * py_ + pz_ * pz_)
    fs = side[0] * e1x + side[1] * e1y + side[2] * e1z
    fx, fy, fz = side[0] - fs * e1x, side[1] - fs * e1y, side[2] - fs * e1z
    fpn = math.sqrt(fx * fx + fy * fy + fz * fz)
    if delta > 1e-9:
        eyx, eyy, eyz = px_ / delta, py_ / delta, pz_ / delta
        cy = delta
        if fpn > 1e-12 and eyx * fx + eyy * fy + eyz * fz < 0.0:
            eyx, eyy, eyz = -eyx, -eyy, -eyz
            cy = -delta
    elif fpn > 1e-12:
        eyx, eyy, eyz = fx / fpn, fy / fpn, fz / fpn
        cy = 0.0
    else:  # side along AB and C on AB: any perpendicular
        tx, ty, tz = (0.0, 0.0, 1.0) if abs(e1z) < 0.9 else (1.0, 0.0, 0.0)
        d = tx * e1x + ty * e1y + tz * e1z
        eyx, eyy, eyz = tx - d * e1x, ty - d * e1y, tz - d * e1z
        n = math.sqrt(eyx * eyx + eyy * eyy + eyz * eyz)
        eyx, eyy, eyz = eyx / n, eyy / n, eyz / n
        cy = 0.0
    work[6, 0], work[6, 1], work[6, 2] = e1x, e1y, e1z
    work[7, 0], work[7, 1], work[7, 2] = eyx, eyy, eyz
    if cy <= -r:
        work[:6, :] = 0.0
        return False, lab, 0.0
    # plane coordinates: A = (0, 0), B = (lab, 0), C = (cx, cy), y toward the wrap side
    ax = -cx
    ay = -cy
    bx = lab - cx
    by = -cy
    da = math.sqrt(ax * ax + ay * ay)
    db = math.sqrt(bx * bx + by * by)
    beta_a = math.acos(min(1.0, r / da)) if da > r else 0.0
    beta_b = math.acos(min(1.0, r / db)) if db > r else 0.0
    th1 = math.atan2(ay, ax) - beta_a
    th2 = math.atan2(by, bx) + beta_b
    psi = (th1 - th2) % TWO_PI
    ta = math.sqrt(max(0.0, da * da - r * r))
    tb = math.sqrt(max(0.0, db * db - r * r))
    length = ta + tb + r * psi
    thm = th1 - 0.5 * psi
    c1, s1 = math.cos(th1), math.sin(th1)
    c2, s2 = math.cos(th2), math.sin(th2)
    cm, sm = math.cos(thm), math.sin(thm)
    # rows 0-5 in a loop: a constant row number would make numba compile _plane_row once per row
    rows = ((c1, s1, r), (c2, s2, r), (-s1, c1, 0.0), (s2, -c2, 0.0), (cm, sm, r), (sm, -cm, 0.0))
    for row in range(6):
        px, py, rr = rows[row]
        _plane_row(work, row, px, py, c, rr)
    return True, length, psi


@njit(cache=True, **CALLEE_ONLY)
def _plane_row(work, row, px, py, c, r):
    """work[row] = a point on the circle (r > 0: c + r (px e1 + py ey)) or a direction (r = 0)."""
    for k in range(3):
        d = px * work[6, k] + py * work[7, k]
        work[row, k] = c[k] + r * d if r > 0.0 else d


@njit(cache=True, **PYTHON_ENTRY)
def belt_route(a, b, c, r, side, has_shoulder, p, side_p, work):
    """Belt path from anchor a, over the shoulder point p (has_shoulder) and round the sphere
    (c, r) to anchor b (module doc); side_p: the wrap side of the part from p to b.

    Fills work (11, 3): rows 0-7 as `belt_geometry` for the part round the sphere (from p over a
    shoulder, else from a); over a shoulder also rows 8 (unit from p toward a), 9 (unit from p
    toward where the webbing goes next: the tangent point T1, or b when it misses the sphere)
    and 10 (unit belt direction at p, a side to b side). Returns
    (wrapped, on_shoulder, length, psi, theta), theta the webbing's turn at p (rad).
    """
    for k in range(3):
        work[8, k] = 0.0
        work[9, k] = 0.0
        work[10, k] = 0.0
    if not has_shoulder:
        wrapped, length, psi = belt_geometry(a, b, c, r, side, work)
        return wrapped, False, length, psi, 0.0
    wrapped, length, psi = belt_geometry(p, b, c, r, side_p, work)
    px, py, pz = a[0] - p[0], a[1] - p[1], a[2] - p[2]
    la = math.sqrt(px * px + py * py + pz * pz)
    work[8, 0], work[8, 1], work[8, 2] = px / la, py / la, pz / la
    for k in range(3):
        work[9, k] = -work[2, k] if wrapped else work[6, k]
    cos_t = -(work[8, 0] * work[9, 0] + work[8, 1] * work[9, 1] + work[8, 2] * work[9, 2])
    theta = math.acos(max(-1.0, min(1.0, cos_t)))
    tx = work[9, 0] - work[8, 0]
    ty = work[9, 1] - work[8, 1]
    tz = work[9, 2] - work[8, 2]
    tn = math.sqrt(tx * tx + ty * ty + tz * tz)
    if tn > 1e-12:
        work[10, 0], work[10, 1], work[10, 2] = tx / tn, ty / tn, tz / tn
    else:
        for k in range(3):
            work[10, k] = work[9, k]
    return wrapped, True, la + length, psi, theta


def belt_path(anchor_a, anchor_b, centre, radius, wrap_side=(1.0, 0.0, 0.0), shoulder=None,
              shoulder_side=None):
    """Python view of `belt_route`: dict with wrapped, on_shoulder, length_m, psi_rad,
    theta_rad, t1, t2, u1, u2 (u1 from T1 toward the shoulder point when on it, else toward A),
    to_anchor, to_next (from the shoulder point; zero when off it). shoulder: the shoulder
    point (vehicle coordinates, m) or None; shoulder_side: the wrap side from it (default
    wrap_side)."""
    work = np.zeros((11, 3))
    p = np.zeros(3) if shoulder is None else np.asarray(shoulder, float)
    side_p = np.asarray(wrap_side if shoulder_side is None else shoulder_side, float)
    wrapped, on, length, psi, theta = belt_route(
        np.asarray(anchor_a, float), np.asarray(anchor_b, float), np.asarray(centre, float),
        float(radius), np.asarray(wrap_side, float), shoulder is not None, p, side_p, work)
    return {"wrapped": wrapped, "on_shoulder": on, "length_m": length, "psi_rad": psi,
            "theta_rad": theta, "t1": work[0].copy(), "t2": work[1].copy(),
            "u1": work[2].copy(), "u2": work[3].copy(), "to_anchor": work[8].copy(),
            "to_next": work[9].copy()}


@njit(cache=True, **PYTHON_ENTRY)
def shoulder_points(model, sphere_pos, sphere_vel, sphere_omega, seg_rot, sphere_segment,
                    point_pos, point_vel, point_side):
    """Each belt's shoulder point, its velocity and the wrap side of its part from the shoulder
    (vehicle coordinates) into point_pos / point_vel / point_side (nb, 3), from the shoulder
    sphere's centre, velocity and angular velocity and its segment's rotation seg_rot
    (n_seg, 3, 3, segment to vehicle); zero rows for no shoulder."""
    for j in range(model.shoulder_sphere.shape[0]):
        ks = model.shoulder_sphere[j]
        if ks < 0:
            for k in range(3):
                point_pos[j, k] = 0.0
                point_vel[j, k] = 0.0
                point_side[j, k] = 0.0
            continue
        s = sphere_segment[ks]
        o = model.shoulder_offset_m[j]
        R = seg_rot[s]
        d0 = R[0, 0] * o[0] + R[0, 1] * o[1] + R[0, 2] * o[2]
        d1 = R[1, 0] * o[0] + R[1, 1] * o[1] + R[1, 2] * o[2]
        d2 = R[2, 0] * o[0] + R[2, 1] * o[1] + R[2, 2] * o[2]
        w = sphere_omega[ks]
        point_pos[j, 0] = sphere_pos[ks, 0] + d0
        point_pos[j, 1] = sphere_pos[ks, 1] + d1
        point_pos[j, 2] = sphere_pos[ks, 2] + d2
        point_vel[j, 0] = sphere_vel[ks, 0] + w[1] * d2 - w[2] * d1
        point_vel[j, 1] = sphere_vel[ks, 1] + w[2] * d0 - w[0] * d2
        point_vel[j, 2] = sphere_vel[ks, 2] + w[0] * d1 - w[1] * d0
        sd = model.shoulder_side_seg[j]
        for k in range(3):
            point_side[j, k] = R[k, 0] * sd[0] + R[k, 1] * sd[1] + R[k, 2] * sd[2]


# ------------------------------------------------------------------ forces


@njit(cache=True, **PYTHON_ENTRY)
def belt_forces(model, t, sphere_pos, sphere_vel, sphere_omega, sphere_radius, state,
                shoulder_pos, shoulder_vel, shoulder_side, belt_force, belt_moment, belt_tension,
                belt_length, state_new, sphere_force, sphere_moment):
    """Every belt's force on the body in one call (vehicle coordinates; see module doc).

    Inputs: t (s), sphere arrays as for occupant.contact.contact_forces, state (nb, 4) committed
    (read only), shoulder_pos / shoulder_vel / shoulder_side (nb, 3) each belt's shoulder point,
    its velocity and the wrap side from it (`shoulder_points`; ignored for belts without one). Outputs written: belt_force, belt_moment
    (nb, 3) on the wrapped sphere / about its centre, belt_tension (nb, 3) mean, span-A, span-B
    tension (N), belt_length (nb,), state_new (nb, 4) proposed; sphere_force / sphere_moment
    (n_sphere, 3) are ADDED to (the wrapped sphere's load, and the shoulder's load on the
    shoulder sphere, its moment about that sphere's centre).
    """
    work = np.empty((11, 3))
    for j in range(model.sphere.shape[0]):
        i = model.sphere[j]
        c = sphere_pos[i]
        r = sphere_radius[i]
        ks = model.shoulder_sphere[j]
        wrapped, on, length, psi, theta = belt_route(model.anchor_a[j], model.anchor_b[j], c, r,
                                                     model.wrap_side[j], ks >= 0,
                                                     shoulder_pos[j], shoulder_side[j], work)
        belt_length[j] = length
        for k in range(4):
            state_new[j, k] = state[j, k]
        eps0 = model.pre_strain[j]
        l_free = state[j, 1]
        if model.retractor[j] == 1 and state[j, 2] < 0.5:
            l_lock = state[j, 3] + model.lock_payout_m[j]
            if length >= l_lock or t >= model.lock_time_s[j]:
                l_free = min(length, l_lock) / (1.0 + eps0)
                state_new[j, 2] = 1.0
            else:
                l_free = length / (1.0 + eps0)
            state_new[j, 1] = l_free
        eps = length / l_free - 1.0
        tension = webbing_force(eps, state[j, 0], model.strain_x[j], model.force_n[j],
                                model.table_n[j], model.unload_mode[j], model.unload_param[j],
                                model.unload_x[j], model.unload_f[j], model.unload_n[j])
        if eps > state[j, 0]:
            state_new[j, 0] = eps
        g = 1.0
        g_s = 1.0
        if model.friction[j] > 0.0:
            if wrapped:
                w = sphere_omega[i]
                rx = work[4, 0] - c[0]
                ry = work[4, 1] - c[1]
                rz = work[4, 2] - c[2]
                vmx = sphere_vel[i, 0] + w[1] * rz - w[2] * ry
                vmy = sphere_vel[i, 1] + w[2] * rx - w[0] * rz
                vmz = sphere_vel[i, 2] + w[0] * ry - w[1] * rx
                slip = vmx * work[5, 0] + vmy * work[5, 1] + vmz * work[5, 2]
                g = math.exp(0.5 * model.friction[j] * psi
                             * math.tanh(slip / model.slip_speed_mps[j]))
            if on:
                vp = shoulder_vel[j]
                slip_s = vp[0] * work[10, 0] + vp[1] * work[10, 1] + vp[2] * work[10, 2]
                g_s = math.exp(0.5 * model.friction[j] * theta
                               * math.tanh(slip_s / model.slip_speed_mps[j]))
        t_a = tension * g * g_s  # the span to anchor A
        t_m = tension * g / g_s  # over the shoulder: the diagonal span, shoulder to chest
        t_b = tension / (g * g_s)
        peak = max(t_a, t_m, t_b)
        if peak > model.load_limiter_n[j]:
            scale = model.load_limiter_n[j] / peak
            tension *= scale
            t_a *= scale
            t_m *= scale
            t_b *= scale
            eps_star = table_inverse(tension, model.strain_x[j], model.force_n[j],
                                     model.table_n[j])
            state_new[j, 1] = length / (1.0 + eps_star)
            state_new[j, 0] = eps_star
        belt_tension[j, 0] = tension
        belt_tension[j, 1] = t_a
        belt_tension[j, 2] = t_b
        for k in range(3):
            belt_force[j, k] = 0.0
            belt_moment[j, k] = 0.0
        t_first = t_m if on else t_a  # the span leaving the sphere's first tangent point
        if on:
            # the shoulder's load at P on the shoulder sphere's segment: span to A and the span
            # onward (to T1, or to B when the webbing misses the chest sphere)
            t_next = t_m if wrapped else t_b
            ps = shoulder_pos[j]
            dx, dy, dz = ps[0] - sphere_pos[ks, 0], ps[1] - sphere_pos[ks, 1], ps[2] - sphere_pos[ks, 2]
            f0 = t_a * work[8, 0] + t_next * work[9, 0]
            f1 = t_a * work[8, 1] + t_next * work[9, 1]
            f2 = t_a * work[8, 2] + t_next * work[9, 2]
            sphere_force[ks, 0] += f0
            sphere_force[ks, 1] += f1
            sphere_force[ks, 2] += f2
            sphere_moment[ks, 0] += dy * f2 - dz * f1
            sphere_moment[ks, 1] += dz * f0 - dx * f2
            sphere_moment[ks, 2] += dx * f1 - dy * f0
        if not wrapped:
            continue
        for k in range(3):
            belt_force[j, k] = t_first * work[2, k] + t_b * work[3, k]
        # moment about the centre: the first span pulls at T1, span B at T2
        r1x, r1y, r1z = work[0, 0] - c[0], work[0, 1] - c[1], work[0, 2] - c[2]
        r2x, r2y, r2z = work[1, 0] - c[0], work[1, 1] - c[1], work[1, 2] - c[2]
        fax, fay, faz = t_first * work[2, 0], t_first * work[2, 1], t_first * work[2, 2]
        fbx, fby, fbz = t_b * work[3, 0], t_b * work[3, 1], t_b * work[3, 2]
        belt_moment[j, 0] = r1y * faz - r1z * fay + r2y * fbz - r2z * fby
        belt_moment[j, 1] = r1z * fax - r1x * faz + r2z * fbx - r2x * fbz
        belt_moment[j, 2] = r1x * fay - r1y * fax + r2x * fby - r2y * fbx
        for k in range(3):
            sphere_force[i, k] += belt_force[j, k]
            sphere_moment[i, k] += belt_moment[j, k]


def _shoulder_rows(model: BeltModel, shoulder_pos, shoulder_vel=None, shoulder_side=None):
    nb = model.sphere.shape[0]
    if shoulder_pos is None:
        if np.any(model.shoulder_sphere >= 0):
            raise ValueError("a belt turns over a shoulder: its shoulder point is needed")
        shoulder_pos = np.zeros((nb, 3))

    def rows(x, default):
        return np.ascontiguousarray(default if x is None else np.asarray(x, float).reshape(nb, 3))

    return (rows(shoulder_pos, None), rows(shoulder_vel, np.zeros((nb, 3))),
            rows(shoulder_side, model.wrap_side))


def initial_belt_state(model: BeltModel, sphere_pos, sphere_radius,
                       shoulder_pos=None, shoulder_side=None) -> np.ndarray:
    """State (nb, 4) for the occupant's initial posture: slack or pretension applied.
    shoulder_pos, shoulder_side (nb, 3): the belts' shoulder points and wrap sides from them
    (`shoulder_points`), needed when a belt has a shoulder (the side defaults to wrap_side)."""
    nb = model.sphere.shape[0]
    pos, _, side = _shoulder_rows(model, shoulder_pos, None, shoulder_side)
    state = np.zeros((nb, 4))
    work = np.zeros((11, 3))
    for j in range(nb):
        i = model.sphere[j]
        _, _, length, _, _ = belt_route(model.anchor_a[j], model.anchor_b[j],
                                        np.asarray(sphere_pos[i], float), float(sphere_radius[i]),
                                        model.wrap_side[j], model.shoulder_sphere[j] >= 0, pos[j],
                                        side[j], work)
        eps0 = model.pre_strain[j]
        state[j] = [eps0, length / (1.0 + eps0) + model.slack_m[j],
                    0.0 if model.retractor[j] else 1.0, length]
    return state


def evaluate_belts(model: BeltModel, t, sphere_pos, sphere_vel, sphere_omega, sphere_radius,
                   state, shoulder_pos=None, shoulder_vel=None, shoulder_side=None) -> BeltEval:
    """Allocating wrapper around `belt_forces` (tests, outputs); the shoulder side defaults to
    the belt's wrap_side."""
    nb = model.sphere.shape[0]
    n_sph = np.asarray(sphere_pos).shape[0]
    pos, vel, side = _shoulder_rows(model, shoulder_pos, shoulder_vel, shoulder_side)
    out = BeltEval(np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros(nb),
                   np.zeros((nb, 4)), np.zeros((n_sph, 3)), np.zeros((n_sph, 3)))
    c = np.ascontiguousarray
    belt_forces(model, float(t), c(sphere_pos, dtype=np.float64), c(sphere_vel, dtype=np.float64),
                c(sphere_omega, dtype=np.float64), c(sphere_radius, dtype=np.float64),
                c(state, dtype=np.float64), pos, vel, side, *out)
    return out
