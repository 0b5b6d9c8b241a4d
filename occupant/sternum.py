"""The deflecting chest: a sternal mass riding on the upper torso, held to it by the thorax law.

State (the last two entries of y = [q, v, d, u]): the sternal deflection d (m, + rearward along
the upper torso's -x, i.e. chest compression) and its rate u = dd/dt (m/s). The chest sphere
(the one the torso belt wraps and the wheel rim or panel strikes) rides on the sternum: its
centre is the segment point c - d e_x for the contacts and c - phi d e_x for the belts
(e_x the segment's x axis, phi the belt's participation, below), so the belt and the contacts
see the deflected chest. Loads, along n = e_x in vehicle coordinates:

- contact on the chest sphere f_c, belt f_b (vehicle coordinates); compressive components
  p_c = -f_c . n, p_b = -f_b . n;
- the sternum carries Q = p_c + phi p_b (the virtual work of the loads on d: the contact point
  moves by -d n, the belt's path by -phi d n);
- the thorax law F(d, u) = k1 d + k3 d^3 + r(|d|) (c u + cq u |u|), r(x) = min(1, x / ramp),
  pushes the sternum forward (out of the chest) and the segment back: the segment gets
  f_c + f_b + (Q - F) n, the rest of the loads (their components across n, the part (1 - phi) p_b
  of the belt the rib cage and shoulder carry, and the law's reaction);
- the sternum's motion relative to the segment (a point mass sliding along e_x of a moving
  frame; the Coriolis term 2 omega x u e_x has no component along e_x):

      m_s du/dt = m_s (a_P - g) . n + Q - F(d, u)

  with (a_P - g) the specific force of the segment at the sphere centre P, from the segment's
  spatial acceleration after the articulated-body pass (the law force is a function of the
  state only, so the segment's forces are known before its acceleration is).

The law is the thorax law of occupant/thorax.py (fitted to the Lebarbe & Petit 2012 hub targets),
acting both ways: it holds the sternum at rest at d = 0, resists compression and, through its
rate term, the chest's recoil (tissue viscosity), and it is odd in d (a recoil past the rest
position is pulled back by the same law). Elastic energy k1 d^2 / 2 + k3 d^4 / 4; dissipation
rate r(|d|) (c u^2 + cq |u|^3) >= 0.

The sternal mass is carried twice: the segment's own mass (the body file's upper torso includes
it) and the sliding mass m_s, an excess of m_s / 78.2 kg of the body (0.6 % for 0.45 kg).
"""

from __future__ import annotations

from occupant.kernel_data import STERNUM_COLUMNS
from occupant.kernel_options import CALLEE_ONLY
from plumbing.kernel_cache import njit

N_STATE = 2  # d, u
# Work.sternum entries: the load Q on the sternum, the law force, d, u, du/dt, and the two
# compressive loads along -n that Q is made of: p_c (the frontal contacts) and p_b (the belts,
# of which the sternum carries phi p_b)
LOAD, LAW, DEFL, RATE, ACCEL, CONTACT_LOAD, BELT_LOAD = range(STERNUM_COLUMNS)


@njit(cache=True, **CALLEE_ONLY)
def law_force(st, d, u):
    """The thorax law on the sternum, N (+ pushes it out of the chest), at deflection d (m) and
    rate u (m/s): odd in d, its rate term ramped in over st.ramp_m of |d|."""
    r = min(1.0, abs(d) / st.ramp_m)
    return (st.k1_n_per_m * d + st.k3_n_per_m3 * d * d * d
            + r * (st.c_ns_per_m * u + st.cq_ns2_per_m2 * u * abs(u)))


@njit(cache=True, **CALLEE_ONLY)
def sternum_acceleration(st, load_n, law_n, specific_force_along_n):
    """du/dt (m/s^2) of the sternum: the segment's specific force along its x axis at the
    sternum plus (compressive load - law force) / m_s."""
    return specific_force_along_n + (load_n - law_n) / st.mass_kg


@njit(cache=True, **CALLEE_ONLY)
def point_specific_force_x(acc, vel, r0, r1, r2):
    """x component (segment frame) of the specific force (a - g) at the point r of a segment,
    from its gravity-shifted spatial acceleration acc (6,) and spatial velocity vel (6,), both in
    segment coordinates about the CG: a_CG - g + alpha x r + omega x (omega x r)."""
    w0, w1, w2 = vel[0], vel[1], vel[2]
    u1, u2 = vel[4], vel[5]
    a_cg = acc[3] + w1 * u2 - w2 * u1
    wr1 = w2 * r0 - w0 * r2
    wr2 = w0 * r1 - w1 * r0
    return a_cg + (acc[1] * r2 - acc[2] * r1) + (w1 * wr2 - w2 * wr1)


__all__ = ["N_STATE", "law_force", "sternum_acceleration",
           "point_specific_force_x"]
