"""The rail-post connection of the vertically bending rail (`rail_vertical = true`) checked alone: a
single post turned back about its pivot with the rail attached loads the rail, through the
connection spring in series with the rail's own stiffness at the post, as statics say; the rail
lets go when the post bolt's force reaches its pull-through load, and the spring's energy is
booked. The bolt's force splits into tension (the rail pulled off the post face) and shear; the
rail pressed onto the blockout bears on it, not on the bolt."""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from vehicle.impact._pybullet import pb
from vehicle.impact.hardware.catalog import load_hardware_spec
from vehicle.impact.hardware.guardrail import CONNECTION_STIFFNESS_N_PER_M, Guardrail, bolt_force_n
from vehicle.impact.world import make_world

DT_S = 1e-4


def test_bolt_force_takes_tension_and_shear_and_leaves_bearing_to_the_blockout():
    tilt = math.radians(30.0)  # the post leaning back about X: its face normal turns up
    quat = np.array([[math.sin(tilt / 2), 0.0, 0.0, math.cos(tilt / 2)]] * 3)
    normal = np.array([0.0, math.cos(tilt), math.sin(tilt)])
    down_face = np.array([0.0, math.sin(tilt), -math.cos(tilt)])  # in the face's plane
    elastic = np.array([3000.0 * normal + 4000.0 * down_face,  # pulled off and along the face
                        -3000.0 * normal + 4000.0 * down_face,  # pressed on and along the face
                        [0.0, 0.0, -2000.0]])
    bolt = bolt_force_n(elastic, quat)
    shear_3 = 2000.0 * math.cos(tilt)  # the part of a vertical pull in the face's plane
    assert bolt == pytest.approx([5000.0, 4000.0, shear_3], rel=1e-9)


def _angle_back(t_s: float, ramp_s: float, end_rad: float) -> float:
    return end_rad * min(t_s / ramp_s, 1.0)


def _iterated(f, x, times: int):
    """`f` applied `times` times to the array `x`, as a plain loop gives it, stopping once the
    iterates repeat bit for bit: at a fixed point, or in the two-cycle of the last bit that
    rounding can leave (then the count's parity says which of the two the remaining applications
    end on)."""
    before, bits = None, x.tobytes()
    for n in range(times):
        after = f(x)
        after_bits = after.tobytes()
        if after_bits == bits:
            return after
        if after_bits == before:
            return after if (times - n - 1) % 2 == 0 else x
        before, bits, x = bits, after_bits, after
    return x


def _pull_post_over(overrides: list[str], end_deg: float, ramp_s: float, hold_s: float,
                    until_release: bool = False):
    """2 spans of 1 segment (base hinge at 0, the one post at L, the anchor's pin at 2 L): the post
    turned back kinematically about its pivot from 0 to `end_deg` over `ramp_s`, then held. A
    test-only mass-proportional damper (40 1/s) settles the rail; statics do not depend on it.
    `until_release`: the run ends with the step in which the rail lets go of the post (the
    release's time, force and energy are booked then; the rows end with that step's)."""
    # the ends rigid to the rail's yield: the connection alone (the anchorage: test_guardrail_anchor.py)
    spec = load_hardware_spec("guardrail-mgs", ["spans=2", "segments_per_span=1", "rail_vertical=true",
                                                "anchor_capacity_n=445000", "anchor_stiffness_n_per_m=1e15",
                                                *overrides])
    world = make_world(DT_S)
    c = world.client
    rail = Guardrail(spec)
    rail.build(world)
    links = range(pb.getNumJoints(rail.rail, physicsClientId=c))
    masses = [pb.getDynamicsInfo(rail.rail, link, physicsClientId=c)[0] for link in links]
    end = math.radians(end_deg)
    rows = []
    try:
        for i in range(int(round((ramp_s + hold_s) / DT_S))):
            t = i * DT_S
            angle = _angle_back(t, ramp_s, end)
            rate = end / ramp_s if t < ramp_s else 0.0
            pb.resetJointState(rail.post_body, 0, angle, rate, physicsClientId=c)  # leaning back: +q about X
            world.readout.clear()
            rail.before_step(world, t)
            for link, ls in zip(links, pb.getLinkStates(rail.rail, links, computeLinkVelocity=1, physicsClientId=c),
                                strict=True):
                pb.applyExternalForce(rail.rail, link, (-40.0 * masses[link] * np.asarray(ls[6])).tolist(), ls[0],
                                      pb.WORLD_FRAME, physicsClientId=c)
            rows.append((t, angle, rail.connections[0], rail._conn_elastic_n[0]))
            world.step()
            if until_release and not rail.connections[0]:
                break
        pb.resetJointState(rail.post_body, 0, angle, 0.0, physicsClientId=c)
        world.readout.clear()
        p_rail, _, p_post, _ = rail._connection_points(c, [0]) if rail.connections[0] else (None, None, None, None)
        elastic = None if p_rail is None else CONNECTION_STIFFNESS_N_PER_M * (p_rail[0] - p_post[0] - rail._conn_slip[0])
    finally:
        world.close()
    return spec, rail, rows, elastic


def _post_point_offset(spec, angle_rad: float) -> np.ndarray:
    """Where the connection's post point moves (Y, Z) when the post turns back by `angle` about its
    pivot: the point sits `a` in front of the pivot's vertical and `h` above it."""
    a = spec.blockout_depth_m + 0.5 * spec.post_depth_m
    h = spec.rail_centre_height_m + spec.pivot_depth_m
    return np.array([a * math.cos(angle_rad) - h * math.sin(angle_rad) - a,
                     a * math.sin(angle_rad) + h * math.cos(angle_rad) - h])


def _rail_load(spec, offset: np.ndarray) -> np.ndarray:
    """(plan, vertical) force (N) on the rail at its one post when the connection's post point has
    moved by `offset` (Y, Z): two rigid segments of length L, hinge springs EI / L at the base and at
    the post, a pin at the far end. Pushed by d at the post they turn d / L and 2 d / L,
    U = (EI / L)(1 + 4) d^2 / (2 L^2): 5 EI / L^3 a direction; the two axial springs (EA / L each)
    stretch by |d|^2 / L together, T = EA |d|^2 / (2 L^2), whose pull on the kinked chain adds
    2 T d / L. The connection spring is in series: d = offset - F / k."""
    L = spec.segment_length_m
    linear = 5.0 * np.array([spec.rail_ei_nm2, spec.rail_vertical_ei_nm2]) / L**3

    def force(d):
        return linear * d + spec.rail_ea_n * float(d @ d) * d / L**3

    d = _iterated(lambda d: offset - force(d) / CONNECTION_STIFFNESS_N_PER_M, np.array(offset, float), 49)
    return force(d)  # the 50th iteration's force


@pytest.mark.slow
def test_a_post_turned_back_loads_the_rail_as_the_springs_in_series_say():
    # 1.5 deg: the blockout face, 0.38 m in front of the pivot, rises 9 mm and goes back 33 mm;
    # the forces stay elastic (below the capacity, the pull-through and the hinges' yield).
    _, _, _, rest = _pull_post_over([], 0.0, 0.05, 0.15)  # the rail's weight on the connection
    spec, rail, rows, elastic = _pull_post_over([], 1.5, 0.15, 0.15)
    assert rail.connections[0] and not rail.th_p.any() and not rail.phi_p.any()
    load = elastic - rest  # the force the post's turn adds, on the post; the rail feels its opposite
    offset = _post_point_offset(spec, math.radians(1.5))
    expected = _rail_load(spec, offset)  # the post point moved by offset: the rail follows it
    assert load[1:] == pytest.approx(-expected, rel=0.03)
    print(f"post turned 1.5 deg: force on the rail back {load[1]:.0f} N (statics {-expected[0]:.0f}), "
          f"up {-load[2]:.0f} N (statics {expected[1]:.0f})")


@pytest.mark.slow
def test_the_rail_lets_go_when_the_bolt_reaches_its_pull_through_load():
    # The post turned back steadily to 2 deg over 0.2 s: the bolt's force grows with the turn
    # (statics above) and the rail lets go once it reaches the 12 kN pull-through set here.
    pull_through = 12000.0
    spec, rail, rows, _ = _pull_post_over([f"connection_pull_through_n={pull_through:g}",
                                           "connection_pull_through_travel_m=0"], 2.0, 0.2, 0.0,
                                          until_release=True)
    hold = [r for r in rows if r[2]]
    assert len(hold) < len(rows), "the connection never let go"
    t_release = rail.post_released_s[0]
    angle_release = _angle_back(t_release, 0.2, math.radians(2.0))
    # the angle at which the statics' force reaches the pull-through load (the weight's 0.2 kN aside)
    angles = np.radians(np.linspace(0.0, 2.0, 801))
    size = np.array([np.linalg.norm(_rail_load(spec, _post_point_offset(spec, a))) for a in angles])
    expected = angles[int(np.argmax(size >= pull_through))]
    assert angle_release == pytest.approx(expected, rel=0.05)
    assert hold[-1][3] < pull_through <= max(r[3] for r in rows)  # let go at the load, not before
    released_j = 0.5 * pull_through**2 / CONNECTION_STIFFNESS_N_PER_M
    assert rail.connection_release_j == pytest.approx(released_j, rel=0.05)
    print(f"released at {math.degrees(angle_release):.3f} deg (statics {math.degrees(expected):.3f} deg), "
          f"spring energy booked {rail.connection_release_j:.2f} J")


def test_the_plan_only_rail_still_lets_go_on_the_tilt():
    spec = load_hardware_spec("guardrail-mgs", ["spans=2", "segments_per_span=1"])
    assert spec.connection_pull_through_n == 39000.0 and spec.release_rotation_deg == 20.0
    assert spec.connection_pull_through_travel_m == 0.01
    world = make_world(DT_S)
    try:
        rail = Guardrail(spec)
        rail.build(world)
        c = world.client
        for angle in (19.0, 21.0):
            pb.resetJointState(rail.post_body, 0, math.radians(angle), 0.0, physicsClientId=c)
            world.readout.clear()
            rail.before_step(world, 0.0)
            assert rail.connections[0] == (angle < 20.0)
    finally:
        world.close()


def _quasi_static_travel(spec, angles_rad: np.ndarray, pull_through_n: float) -> np.ndarray:
    """The bolt head's travel (m) at each of the post's turns `angles_rad` (increasing), quasi-static:
    the rail of _rail_load in series with the connection spring, which pulls through at
    `pull_through_n` (an elastic-perfectly plastic spring: the head's travel along the force, the
    force's size held at the load). The rail's stiffness differs across and up, so at a constant
    load the force turns and the rail moves with it: the travel is not the post point's movement."""
    L = spec.segment_length_m
    linear = 5.0 * np.array([spec.rail_ei_nm2, spec.rail_vertical_ei_nm2]) / L**3

    def rail_force(d):
        return linear * d + spec.rail_ea_n * float(d @ d) * d / L**3

    k = CONNECTION_STIFFNESS_N_PER_M
    slip, d, travel, out = np.zeros(2), np.zeros(2), 0.0, []
    for angle in angles_rad:
        u = _post_point_offset(spec, angle)
        # elastic trial: the rail follows the post point less the slip (100 iterations)
        d = _iterated(lambda d, u=u, slip=slip: u - slip - rail_force(d) / k, d, 100)
        if np.linalg.norm(rail_force(d)) > pull_through_n:
            def residual(x, u=u, slip=slip):
                force = rail_force(x[:2])
                n = force / np.linalg.norm(force)
                return [*((force - k * (u - slip - x[2] * n - x[:2])) / pull_through_n),
                        np.linalg.norm(force) / pull_through_n - 1.0]
            x = fsolve(residual, [*d, 0.0], xtol=1e-12)
            d = x[:2]
            slip = slip + x[2] * rail_force(d) / pull_through_n
            travel += x[2]
        out.append(travel)
    return np.array(out)


@pytest.mark.slow
def test_the_bolt_head_travels_at_the_pull_through_load_before_the_rail_lets_go():
    # 12 kN and 4 mm of travel: from the turn at which the bolt reaches the load it holds at it
    # (return mapping) and lets go once its head has travelled 4 mm, at the turn the quasi-static
    # springs in series give (_quasi_static_travel); the travel's work is booked as connection slip.
    pull_through, travel = 12000.0, 0.004
    spec, rail, rows, _ = _pull_post_over([f"connection_pull_through_n={pull_through:g}",
                                           f"connection_pull_through_travel_m={travel:g}"], 2.0, 0.2, 0.0,
                                          until_release=True)
    assert not rail.connections[0], "the connection never let go"
    angle_release = _angle_back(rail.post_released_s[0], 0.2, math.radians(2.0))
    angles = np.radians(np.linspace(0.0, 2.0, 2001))
    expected = _quasi_static_travel(spec, angles, pull_through)
    assert expected[-1] > travel  # the statics let go within the turn too
    at_release = float(np.interp(angle_release, angles, expected))
    # within 10 %: the statics leave out the rail's weight on the connection and the rail's motion
    assert at_release == pytest.approx(travel, rel=0.1)
    yielding = [r[3] for r in rows if r[2] and r[3] > 0.99 * pull_through]
    assert len(yielding) > 100 and max(yielding) <= pull_through * (1 + 1e-9)  # held at the load
    assert rail.connection_slip_j == pytest.approx(pull_through * travel, rel=0.02)
    print(f"let go at {math.degrees(angle_release):.3f} deg, where the statics' head has travelled "
          f"{at_release * 1e3:.2f} mm (travel {travel * 1e3:.1f}); slip work {rail.connection_slip_j:.1f} J "
          f"(P x travel {pull_through * travel:.1f})")
