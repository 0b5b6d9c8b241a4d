"""Terrain (earth berm, side slope, ditch) as a static pybullet triangle mesh of z(x, y).

(a) the built mesh reproduces the analytic z(x, y) under ray casts within the derived
    grid-interpolation bound; (b) a vehicle climbing a berm / crossing a side slope rises or
    falls as the geometry says, its pitch and roll follow the plane's attitude while quasi-static,
    and the energy ledger closes; (c) a ditch traversal gives a vertical pulse where and as large
    as the geometry implies; (d) bad geometry raises InputError naming file and field.
"""

from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from criteria.filters import cfc_filter
from plumbing.constants import G0
from plumbing.errors import InputError, SimulationError
from vehicle.datafile import apply_overrides, read_toml
from vehicle.impact.hardware.terrain import (
    FIELD_LIFT_M,
    MESH_MAX_CELL_M,
    Terrain,
    TerrainSpec,
    encroachment_start,
)
from vehicle.impact.setup import build_setup
from vehicle.impact.simulate import ImpactSetup, simulate_impact
from vehicle.impact.terrain_geometry import (
    attitude_on_plane,
    mesh_interpolation_bound,
    terrain_mesh,
)
from vehicle.impact.vehicle_body import WHEELS, VehicleBody
from vehicle.impact.vehicle_layout import vehicle_layout
from vehicle.impact.world import make_world
from vehicle.vehicle_spec import load_vehicle

HARDWARE = Path(__file__).resolve().parents[2] / "vehicle" / "data" / "hardware"
FILES = ("berm", "side-slope", "ditch")


def terrain_spec(stem: str, overrides=()) -> TerrainSpec:
    path = HARDWARE / f"{stem}.toml"
    return TerrainSpec.from_dict(apply_overrides(read_toml(path), overrides, f"{path} (override)"), str(path))


def cast_rays(terrain: Terrain, x: np.ndarray, y: np.ndarray, client: int) -> np.ndarray:
    z = np.empty(x.size)
    for start in range(0, x.size, 1000):  # pybullet batches at most a few thousand rays
        sl = slice(start, start + 1000)
        top = np.stack([x[sl], y[sl], np.full(x[sl].size, 50.0)], axis=1)
        bottom = top.copy()
        bottom[:, 2] = -50.0
        hits = pb.rayTestBatch(top.tolist(), bottom.tolist(), physicsClientId=client)
        assert all(h[0] == terrain.id for h in hits), "a ray missed the terrain mesh"
        z[sl] = [h[3][2] for h in hits]
    return z


# ---- (a) the terrain mesh lands where z(x, y) says ---------------------------------------------

@pytest.mark.parametrize("stem, overrides", [
    ("berm", []), ("side-slope", []), ("ditch", []), ("ditch", ["segment.ditch.bottom_width_m=0.0"]),
    # Breakpoints off the multiples of dy: they are rows of their own in every patch, so the
    # extruded part stays exact; the end patches' interpolation error must stay inside the bound.
    ("berm", ["segment.berm.offset_m=1.537"]), ("ditch", ["segment.ditch.offset_m=1.064"]),
    # Rounded breakpoints (parabolic vertical curves): bound |jump| / L t (1 - t) dy^2 / 2.
    ("side-slope", ["rounding_m=1.2"]), ("ditch", ["rounding_m=0.6", "segment.ditch.offset_m=1.064"]),
])
def test_ray_casts_reproduce_z_within_the_interpolation_bound(stem, overrides):
    terrain = Terrain(terrain_spec(stem, overrides))
    world = make_world(1e-3)
    try:
        terrain.build(world)
        g, mesh = terrain.geometry, terrain.mesh
        dy = terrain.spec.grid_dy_m
        x0, x1, y0, y1 = terrain.footprint_m
        rng = np.random.default_rng(5)
        x = rng.uniform(x0 + 1e-3, x1 - 1e-3, 3000)
        y = rng.uniform(y0 + 1e-3, y1 - 1e-3, 3000)
        # Add points right at the profile's kinks, where the error is largest, and on the end slopes.
        ku, _ = g.kinks
        xk = rng.uniform(x0 + 10, x1 - 10, 40 * ku.size)
        yk = np.repeat(-ku, 40) + rng.uniform(-dy, dy, 40 * ku.size)
        reach = g.z_max_abs_m * g.end_slope_h_per_v
        xe = np.concatenate([rng.uniform(x0, x0 + reach, 500), rng.uniform(x1 - reach, x1, 500)])
        ye = rng.uniform(-ku.max() - 0.5, -ku.min() + 0.5, 1000)
        x, y = np.concatenate([x, xk, xe]), np.concatenate([y, yk, ye])
        # Rays would hit a berm's ground plane (z = 0) where they cross it first: moved away.
        pb.resetBasePositionAndOrientation(world.ground_id, (0, 0, -100), (0, 0, 0, 1), physicsClientId=world.client)
        err = cast_rays(terrain, x, y, world.client) - terrain.surface_offset_m - g.z(x, y)
        bound = mesh_interpolation_bound(g, mesh, x, y)
        # Bullet's double-precision ray-triangle test: ~1e-14 m; allow 1e-6 m. Near an edge it also
        # takes hits up to 1e-4 |e1 x e2| / |edge| outside a triangle (btTriangleRaycastCallback's
        # edge_tolerance: 1e-4 x the row step, 0.8 mm on the side slope's 8 m one), on the neighbour's plane.
        reach_out = 1.5e-4 * np.max(np.diff(mesh.patches[1].y_m))
        near_kink = np.min(np.abs(-y[:, None] - ku[None, :]), axis=1) < reach_out
        slack = 1e-6 + np.where(near_kink, reach_out * np.max(np.abs(g.kinks[1])), 0.0)
        assert np.all(np.abs(err) <= bound + slack), f"max excess {np.max(np.abs(err) - bound - slack):.3g} m"
        extruded = np.minimum(x - g.x_start_m, g.x_end_m - x) > reach + 1.0
        if terrain.geometry.rounding_m == 0.0:
            assert np.max(np.abs(err[extruded & ~near_kink])) < 1e-6  # every breakpoint is a row: exact
        else:
            # Smooth curves: the error is second order and the bound is reached within a factor 2.
            assert np.max(np.abs(err[extruded])) > 0.5 * np.max(bound[extruded])
        ends = ~extruded & (np.abs(err) > 1e-6)
        assert ends.sum() > 10  # the end slopes' cut lines do fall inside cells there
    finally:
        world.close()


@pytest.mark.parametrize("stem", FILES)
def test_mesh_is_coarse_between_the_end_slopes_and_fine_over_them(stem):
    """Between the end patches: rows only at the span's ends and the breakpoints, and cells cut
    evenly to at most MESH_MAX_CELL_M (internal edges are what slowed a coasting car: see the
    coasting tests). End patches: every dx across the end slopes' reach plus a cell, rows at the
    multiples of dy and at every row of the middle patch."""
    spec = terrain_spec(stem)
    g = spec.geometry
    u_lo, u_hi = spec.u_range_m
    mesh = terrain_mesh(g, u_lo, u_hi, spec.grid_dx_m, spec.grid_dy_m, MESH_MAX_CELL_M)
    start, middle, end = mesh.patches
    rows = -middle.y_m[::-1]
    coarse = np.unique(np.concatenate([[u_lo, u_hi], g.offsets_m]))
    assert set(np.round(coarse, 9)) <= set(np.round(rows, 9))
    pieces = np.ceil(np.diff(coarse) / MESH_MAX_CELL_M - 1e-9)
    assert rows.size == pieces.sum() + 1  # no more rows than the cap needs
    assert np.max(np.diff(rows)) <= MESH_MAX_CELL_M + 1e-9
    assert np.max(np.diff(middle.x_m)) <= MESH_MAX_CELL_M + 1e-9
    assert middle.x_m.size == np.ceil((middle.x_m[-1] - middle.x_m[0]) / MESH_MAX_CELL_M - 1e-9) + 1
    reach = g.z_max_abs_m * g.end_slope_h_per_v
    for patch in (start, end):
        assert np.allclose(np.diff(patch.x_m), spec.grid_dx_m)
        assert patch.x_m[-1] - patch.x_m[0] >= reach + spec.grid_dx_m - 1e-9
        assert set(np.round(-middle.y_m, 9)) <= set(np.round(-patch.y_m, 9))
        assert np.max(np.diff(patch.y_m)) <= spec.grid_dy_m + 1e-9
    assert start.x_m[-1] == middle.x_m[0] and middle.x_m[-1] == end.x_m[0]
    assert start.x_m[0] == g.x_start_m and end.x_m[-1] == pytest.approx(g.x_end_m, abs=1e-9)
    vertices, triangles = mesh.vertices_triangles()
    e1 = vertices[triangles[:, 1]] - vertices[triangles[:, 0]]
    e2 = vertices[triangles[:, 2]] - vertices[triangles[:, 0]]
    assert np.all(np.cross(e1, e2)[:, 2] > 0.0)  # wound counter-clockwise from above: normals up
    assert len(np.unique(vertices[:, :2], axis=0)) == len(vertices)  # shared lines merged


# ---- (b) a vehicle on a berm and on a side slope ---------------------------------------------

def wheel_offsets_u(spec, result) -> np.ndarray:
    """(n, 4) offset u = -Y of the four wheel centres from the road edge along the run."""
    centres = vehicle_layout(spec).wheel_centers_m
    R = result.rotation
    return -(result.position_m[:, None, 1] + np.einsum("nj,wj->nw", R[:, 1, :], centres))


def dissipated_j(energy: dict) -> float:
    return sum(energy[k] for k in ("suspension_damping", "rolling_resistance", "contact_friction",
                                   "contact_impulse", "crush"))


@pytest.mark.slow
def test_vehicle_climbs_a_berm_by_its_height_with_pitch_of_the_face():
    """1100C square onto a long 1V:6H, 2 m berm at 10 m/s: it climbs onto the crest."""
    spec = load_vehicle("1100C")
    h, face = 2.0, 6.0
    terrain = Terrain(terrain_spec("berm", [f"segment.berm.height_m={h}", f"segment.berm.front_slope_h_per_v={face}",
                                            "segment.berm.crest_width_m=8.0", "segment.berm.back_slope_h_per_v=6.0"]))
    dt = 2.5e-4  # ledger residual -2.9 % here, -3.3 % at 5e-4 (terrain mesh; on the height field 5e-4 wandered to +-5 %)
    r = simulate_impact(ImpactSetup(spec, 10.0, heading_rad=-np.pi / 2, position_m=(20.0, 1.0), hardware=[terrain],
                                    duration_s=2.4, dt_s=dt))
    g = terrain.geometry
    toe, top = g.offsets_m[0], g.offsets_m[1]
    u = wheel_offsets_u(spec, r)
    radius = spec.wheels.radius_m
    on_face = np.all((u > toe + radius) & (u < top - radius), axis=1)
    # The toe sets the body pitching (measured: 2.5 deg at first, period ~0.9 s, within 0.1 deg
    # after 0.8 s); judge the quasi-static attitude once that has died down.
    on_face &= np.arange(on_face.size) > np.argmax(on_face) + int(0.8 / dt)
    assert on_face.sum() * dt > 0.2  # long enough on the face to judge
    rpy = np.radians(r.euler_rpy_deg())
    # Quasi-static: coasting up, the deceleration balances the slope's pull, so there is no
    # fore-aft load transfer except from rolling resistance (< 0.05 deg here): pitch = the face's.
    _, pitch_plane = attitude_on_plane(0.0, -1.0 / face, rpy[on_face, 2])
    np.testing.assert_allclose(np.degrees(rpy[on_face, 1]), np.degrees(pitch_plane), atol=0.3)
    assert np.degrees(pitch_plane[0]) == pytest.approx(-np.degrees(np.arctan(1 / face)), abs=1e-3)
    # On the face the CG is h_cg / cos(alpha) above the terrain below it (vertical distance to a plane).
    zt = g.z(r.position_m[on_face, 0], r.position_m[on_face, 1]) + terrain.surface_offset_m
    np.testing.assert_allclose(r.position_m[on_face, 2] - zt, spec.cg_height_m / np.cos(np.arctan(1 / face)), atol=0.015)
    # All four wheels on the crest at the end: the CG has risen by the berm's height.
    assert np.all(u[-1] > top + radius)
    assert r.position_m[-1, 2] - r.position_m[0, 2] == pytest.approx(h + terrain.surface_offset_m, abs=0.02)
    # Square approach: no roll beyond 0.5 deg (0.12 deg measured at bd4d53d, 0.0 at 067d883; the
    # field's triangle diagonals all run one way, so its contacts are not mirror-symmetric).
    assert np.max(np.abs(np.degrees(rpy[:, 0]))) < 0.5
    # Energy: kinetic lost = potential gained (m g dz of the CG) + dissipation, within 5 %.
    e = r.energy_j
    ke_lost = e["vehicle_kinetic_initial"] - e["vehicle_kinetic_final"]
    pe_gained = spec.mass_kg * G0 * (r.position_m[-1, 2] - r.position_m[0, 2])
    assert ke_lost > 0.25 * e["vehicle_kinetic_initial"]  # a real climb
    assert abs(ke_lost - pe_gained - dissipated_j(e)) < 0.05 * ke_lost
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]


@pytest.mark.slow
def test_vehicle_running_across_a_side_slope_rolls_and_pitches_with_the_plane():
    """2270P leaving the road at 30 deg onto a 1V:4H fill slope (3 m deep) at 8 m/s."""
    spec = load_vehicle("2270P")
    slope = 4.0
    terrain = Terrain(terrain_spec("side-slope", ["segment.slope.depth_m=3.0"]))
    dt = 5e-4
    r = simulate_impact(ImpactSetup(spec, 8.0, heading_rad=np.radians(-30.0), position_m=(10.0, 1.0),
                                    hardware=[terrain], duration_s=2.9, dt_s=dt))
    g = terrain.geometry
    hinge, toe = g.offsets_m[0], g.offsets_m[1]
    u = wheel_offsets_u(spec, r)
    radius = spec.wheels.radius_m
    on_slope = np.all((u > hinge + radius) & (u < toe - radius), axis=1)
    # Let the suspension settle for 0.4 s (1.4 Hz, damping ratio ~0.3) after the last wheel is on.
    first = np.argmax(on_slope)
    settled = on_slope & (np.arange(on_slope.size) > first + int(0.4 / dt))
    assert settled.sum() * dt > 0.5
    rpy = np.radians(r.euler_rpy_deg())
    roll_plane, pitch_plane = attitude_on_plane(0.0, 1.0 / slope, rpy[settled, 2])
    # Pitch: free coasting, no fore-aft load transfer beyond rolling resistance's.
    np.testing.assert_allclose(np.degrees(rpy[settled, 1]), np.degrees(pitch_plane), atol=0.25)
    # Roll: the plane's roll plus the body's roll on its springs under the lateral weight
    # component, which lies between 0 (the wheels' flat contact patches carry the moment) and
    # the springs-only value m g h sin(phi) / (k t^2 - m g h).
    m, h, k, t = spec.mass_kg, spec.cg_height_m, spec.suspension.stiffness_n_per_m, spec.track_m
    springs_only = m * G0 * h * np.sin(roll_plane) / (k * t * t - m * G0 * h)
    roll = rpy[settled, 0]
    assert np.all(roll > roll_plane - np.radians(0.25))
    assert np.all(roll < roll_plane + springs_only + np.radians(0.25))
    assert np.degrees(np.mean(roll_plane)) == pytest.approx(12.2, abs=0.3)  # tan = 0.25 sin(60 deg) / ...
    # The CG is h / cos(alpha) above the terrain below it, alpha = atan(1/4) the plane's tilt.
    zt = g.z(r.position_m[settled, 0], r.position_m[settled, 1])
    np.testing.assert_allclose(r.position_m[settled, 2] - zt, h / np.cos(np.arctan(1 / slope)), atol=0.02)
    # Going down: potential lost = kinetic gained + dissipation, within 5 % of what was lost.
    e = r.energy_j
    pe_lost = m * G0 * (r.position_m[0, 2] - r.position_m[-1, 2])
    ke_gained = e["vehicle_kinetic_final"] - e["vehicle_kinetic_initial"]
    assert pe_lost > 20_000.0
    assert abs(pe_lost - ke_gained - dissipated_j(e)) < 0.05 * pe_lost
    response = terrain.response()
    assert response["plane_lowered"] is True
    assert response["profile_u_z_m"] == [[1.0, 0.0], [13.0, -3.0]]  # hinge, toe (1V:4H x 3 m)
    assert response["min_terrain_z_under_cg_m"] < -2.0


def coasting_on_the_road_strip(dt_s: float = 5e-4, x0_m: float = 0.0):
    spec = load_vehicle("1100C", ["wheels.rolling_resistance=0.015"])
    terrain = Terrain(terrain_spec("side-slope"))
    r = simulate_impact(ImpactSetup(spec, 100 / 3.6, position_m=(x0_m, 3.0), hardware=[terrain], duration_s=0.5,
                                    dt_s=dt_s))
    assert terrain.response()["plane_lowered"] is True  # the field carries the car
    w = spec.wheels
    expected = w.rolling_resistance * spec.mass_kg * G0 / (spec.mass_kg + 4 * w.spin_inertia_kgm2 / w.radius_m**2)
    t, vx = r.time_s, r.velocity_mps[:, 0]
    decel = -np.polyfit(t[len(t) // 5:], vx[len(t) // 5:], 1)[0]
    return spec, terrain, r, decel, expected


@pytest.mark.slow
@pytest.mark.parametrize("dt_s, x0_m", [(5e-4, 0.0), (2.5e-4, 0.0), (5e-4, 25.0)])
def test_coasting_on_the_flat_part_of_the_terrain_loses_only_rolling_resistance(dt_s, x0_m):
    """What the ground plane gives: Crr g M / (M + sum I / r^2) within 3 % (measured 0.1423-0.1424
    against 0.1422 m/s^2, the plane 0.1424; on the uniform 0.5 m x 0.1 m height field used
    before, 0.26 / 0.20 m/s^2 at dt 5e-4 / 2.5e-4). Inside the fitted window the wheels cross
    the mesh's internal edges (cells 8 m long); the car stays level and straight."""
    spec, terrain, r, decel, expected = coasting_on_the_road_strip(dt_s, x0_m)
    assert decel == pytest.approx(expected, rel=0.03)
    assert np.max(np.abs(r.velocity_mps[:, 1])) < 0.01  # 0.06 m/s on the height field
    assert np.max(np.abs(r.position_m[:, 2] - spec.cg_height_m)) < 0.003
    edges_x = terrain.mesh.patches[1].x_m
    fitted = r.position_m[len(r.time_s) // 5:, 0]
    assert np.sum((edges_x > fitted[0] + 2.0) & (edges_x < fitted[-1] - 2.0)) >= 1  # both axles cross one


def test_wheels_solve_terrain_contacts_only_on_touch_and_the_ledger_ignores_the_rest():
    """The wheels' contacts are solved only at distance <= 0 (no speculative contacts: they took
    the speed of a wheel rolling over every internal edge); pybullet keeps reporting an unsolved
    point's last forces, which `World.solved` drops (booked, they doubled the contact friction of
    the side-slope encroachment at dt 5e-4: ledger residual -44 %, +0.4 % without them)."""
    spec = load_vehicle("1100C")
    terrain = Terrain(terrain_spec("side-slope"))
    world = make_world(5e-4)
    try:
        body = VehicleBody(world, spec, (10.0, 3.0), 0.0, 10.0)
        world.vehicle_id = body.id
        terrain.build(world)
        assert {world.processing_threshold_m[(body.id, link)] for link in WHEELS} == {0.0}
        fake = [(0, body.id, terrain.id, WHEELS[0], -1, (0, 0, 0), (0, 0, 0), (0, 0, 1), d, 1000.0, 0.0, (1, 0, 0),
                 0.0, (0, 1, 0)) for d in (-1e-4, 0.0, 2e-3)]
        assert [cp[8] for cp in world.solved(fake)] == [-1e-4, 0.0]
        body_part = [(0, body.id, terrain.id, -1, -1, (0, 0, 0), (0, 0, 0), (0, 0, 1), 2e-3, 1000.0, 0.0, (1, 0, 0),
                      0.0, (0, 1, 0))]
        assert world.solved(body_part) == body_part  # the body keeps speculative contacts
    finally:
        world.close()


def test_vehicle_leaving_the_field_over_a_lowered_plane_stops_with_simulation_error():
    spec = load_vehicle("1100C")
    terrain = Terrain(terrain_spec("ditch", ["road_width_m=1.0"]))
    with pytest.raises(SimulationError, match="left the terrain height field"):
        simulate_impact(ImpactSetup(spec, 5.0, heading_rad=np.pi / 2, position_m=(10.0, 0.0), hardware=[terrain],
                                    duration_s=0.6, dt_s=5e-4))


# ---- (c) a ditch gives a vertical pulse --------------------------------------------------------

def ditch_run(kmh: float, duration_s: float, overrides=()):
    spec = load_vehicle("1100C")
    terrain = Terrain(terrain_spec("ditch", overrides))
    dt = 5e-4
    r = simulate_impact(ImpactSetup(spec, kmh / 3.6, heading_rad=-np.pi / 2, position_m=(20.0, 2.0),
                                    hardware=[terrain], duration_s=duration_s, dt_s=dt))
    # Vehicle accelerations are judged after SAE J211 CFC 60 as in crash tests: the terrain mesh
    # adds up to 0.007 g of contact-solver noise to the raw signal on flat ground (the plane 0.001 g,
    # the height field used before 0.03-0.06 g); CFC 60 leaves 0.002 g of it.
    f_z = cfc_filter(r.specific_force_body_mps2()[:, 2] / G0, 1.0 / dt, 60)
    return spec, terrain, r, f_z


@pytest.mark.slow
def test_ditch_traversal_gives_a_vertical_pulse_where_the_geometry_puts_it():
    """1100C square across the trapezoidal ditch (1V:4H, 1.2 m bottom, 1V:3H, 0.6 m) at 20 and 40 km/h."""
    strike_dv = {}
    for kmh, duration in ((20.0, 1.3), (40.0, 0.75)):
        spec, terrain, r, f_z = ditch_run(kmh, duration)
        g = terrain.geometry
        u = wheel_offsets_u(spec, r)
        front, rear = u[:, 0], u[:, 2]
        # Before the ditch: 1 g steady.
        flat = front < g.offsets_m[0] - 0.3
        assert flat.sum() > 100 and np.all(np.abs(f_z[flat] - 1.0) < 0.02)
        # Going over the foreslope's top the vertical load drops below 1 g (the ground falls away).
        over_top = (front > g.offsets_m[0]) & (front < g.offsets_m[1])
        assert f_z[over_top].min() < 0.9
        # The pulse: the front end, pitched nose-down in the ditch, strikes the ditch's bottom
        # or backslope (measured at 7e29697: the nose 4.3 m out, over the bottom, at 20 km/h;
        # 5.3 m out, on the backslope, at 40 km/h), with the front wheels in the ditch and the
        # rear wheels not yet past the foreslope.
        k = int(np.argmax(f_z))
        window = int(0.02 / (r.time_s[1] - r.time_s[0]))
        strike_dv[kmh] = np.max(np.convolve(f_z - 1.0, np.ones(window), mode="valid")) * (r.time_s[1] - r.time_s[0]) * G0
        assert f_z[k] > 1.5
        strike = terrain.response()["first_body_strike_s"]
        # The peak comes with or after the first body strike: at 40 km/h the first (the bumper,
        # 0.50 s), at 20 km/h the bumper first touches at 0.81 s and the peak is at 1.15 s, with
        # the bumper and the underbody in contact (measured with the terrain mesh; on the height
        # field the first strike was the peak at both speeds).
        assert strike is not None and (strike - r.impact_time_s) < r.time_s[k] + 0.01
        nose = front[k] + (vehicle_layout(spec).front_face_x_m - vehicle_layout(spec).wheel_centers_m[0, 0])
        assert g.offsets_m[1] < nose < g.offsets_m[3]
        assert g.offsets_m[1] - spec.wheels.radius_m < front[k] < g.offsets_m[3]
        assert rear[k] < g.offsets_m[1]
        # The ledger closes through the pulse within 5 % of what was lost (measured on the terrain
        # mesh: -2.5 % at 20 km/h, -0.7 % at 40 km/h; -0.5 / -0.9 % on the height field at 24c8309).
        e = r.energy_j
        assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]
    # The same ditch hurts more at twice the speed. Judged on the strike's vertical velocity
    # change (the most f_z adds to 1 g over 20 ms): the CFC 60 peak itself is a contact spike
    # that scatters 10-17.5 g at 20 km/h (17.4-21.9 g at 40) when the soil friction moves by 1 %
    # or by 1e-16 (measured on the height field with surface_friction 0.49-0.51 and 0.64: ratio of
    # peaks 1.0-1.7), while this change stayed at 1.01-1.04 m/s at 20 km/h and 1.26-1.76 m/s at
    # 40 km/h (terrain mesh: 1.04 and 1.78 m/s).
    assert strike_dv[40.0] > 1.2 * strike_dv[20.0]


@pytest.mark.slow
def test_a_berm_stands_lifted_off_the_ground_plane_with_a_skirt_below_it():
    """A field on the ground plane must not coincide with it: lifted 2 mm, and a 1:20 skirt round
    its footprint reaching below the plane. Regression case: 2270P at 50 km/h, 25 deg onto
    berm.toml, whose nose lands on the field's runout; with the field's flat parts lying on the
    plane the ledger was -15 % at dt 5e-4 (-28 % at 2.5e-4), lifted +0.01 %."""
    terrain = Terrain(terrain_spec("berm"))
    world = make_world(5e-4)
    try:
        terrain.build(world)
        assert terrain.surface_offset_m == FIELD_LIFT_M and not terrain.plane_lowered
        x0, x1, y0, y1 = terrain.footprint_m
        xs = np.linspace(x0 + 1.0, x1 - 1.0, 50)
        for y, outward in ((y0, -1.0), (y1, 1.0)):
            for d, below in ((0.5, True), (-0.3, False)):
                top = [[x, y + outward * d, 5.0] for x in xs]
                hits = pb.rayTestBatch(top, [[x, yy, -5.0] for x, yy, _ in top], physicsClientId=world.client)
                z = np.array([h[3][2] for h in hits])
                if below:  # outside the footprint the plane (z = 0) is hit, above the skirt
                    assert all(h[0] == world.ground_id for h in hits) and np.allclose(z, 0.0)
                else:
                    assert all(h[0] == terrain.id for h in hits)
                    assert np.allclose(z, terrain.geometry.z(xs, y + outward * d) + FIELD_LIFT_M, atol=1e-9)
    finally:
        world.close()
    setup, _, _ = build_setup("MASH-3-11", "berm", ["test.speed_kmh=50", "test.angle_deg=25", "sim.duration_s=2.2"])
    e = simulate_impact(setup).energy_j
    assert e["vehicle_mechanical_lost"] > 40_000.0
    assert abs(e["residual"]) < 0.02 * e["vehicle_mechanical_lost"]


# ---- rollover-capable case -------------------------------------------------------------------

@pytest.mark.slow
def test_pickup_at_an_angle_onto_the_steep_berm_rolls_and_converges_in_dt():
    """2270P at 100 km/h, 15 deg onto the shipped 1 m, 1V:2H berm: the right wheels climb first
    and the truck rolls (not tuned to any target; docs/impact-models.md "Terrain" compares with the 1971 TTI
    berm tests). Maximum roll measured 47.9 / 48.0 / 48.1 deg at dt 5e-4 / 2.5e-4 / 1.25e-4 on the
    terrain mesh (50.2 / 47.9 / 46.8 on the height field at 2c894eb; 31.4 / 31.4 / 31.3 deg at
    tyre-soil 0.64, 7e29697), ledger -1.1 / -0.5 / -0.3 %. Halving dt changes it by < 5 %. The
    ledger is checked once the truck is back down off the berm (2.2 s)."""
    spec = load_vehicle("2270P")
    pos, head = encroachment_start(spec, 15.0, x_m=10.0)
    rolls = {}
    for dt in (5e-4, 2.5e-4):
        terrain = Terrain(terrain_spec("berm"))
        r = simulate_impact(ImpactSetup(spec, 100 / 3.6, heading_rad=head, position_m=pos, hardware=[terrain],
                                        duration_s=2.2, dt_s=dt))
        rolls[dt] = np.max(np.abs(r.euler_rpy_deg()[:, 0]))
        e = r.energy_j
        assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]
    assert rolls[5e-4] > 20.0
    assert rolls[2.5e-4] == pytest.approx(rolls[5e-4], rel=0.05)


# ---- (d) bad geometry ------------------------------------------------------------------------

@pytest.mark.parametrize("stem, override, field", [
    ("berm", "segment.berm.height_m=-1.0", "segment.berm.height_m"),
    ("berm", "segment.berm.height_m=0.0", "segment.berm.height_m"),
    ("berm", "segment.berm.front_slope_h_per_v=\"1V:0H\"", "segment.berm.front_slope_h_per_v"),
    ("berm", "segment.berm.front_slope_h_per_v=\"-2\"", "segment.berm.front_slope_h_per_v"),
    ("berm", "segment.berm.back_slope_h_per_v=\"steep\"", "segment.berm.back_slope_h_per_v"),
    ("berm", "segment.berm.crest_width_m=-0.5", "segment.berm.crest_width_m"),
    ("berm", "segment.berm.front_slope_h_per_v=\"1V:0.1H\"", "segment.berm.front_slope_h_per_v"),
    ("side-slope", "segment.slope.slope_h_per_v=0", "segment.slope.slope_h_per_v"),
    ("side-slope", "segment.slope.depth_m=-2.0", "segment.slope.depth_m"),
    ("ditch", "segment.ditch.bottom_width_m=-1.0", "segment.ditch.bottom_width_m"),
    ("ditch", "segment.ditch.depth_m=-0.6", "segment.ditch.depth_m"),
    ("ditch", "length_m=2.0", "length_m"),
    ("ditch", "grid_dy_m=0.0", "grid_dy_m"),
    ("ditch", "segment.ditch.kind=\"moat\"", "segment.ditch.kind"),
    ("ditch", "segment.ditch.offset_m=-1.0", "segment.ditch.offset_m"),
    ("ditch", "rounding_m=1.5", "rounding_m"),  # longer than the 1.2 m bottom: curves overlap
    ("ditch", "rounding_m=0.1", "rounding_m"),  # not resolved by 0.1 m rows
    ("berm", "rounding_m=4.0", "rounding_m"),  # longer than the berm faces
    ("berm", "rounding_m=-1.0", "rounding_m"),
])
def test_bad_geometry_raises_input_error_naming_file_and_field(stem, override, field):
    with pytest.raises(InputError) as info:
        terrain_spec(stem, [override])
    message = str(info.value)
    assert f"{stem}.toml" in message and field in message
    assert "\n" not in message


def test_overlapping_segments_raise_input_error():
    path = HARDWARE / "side-slope.toml"
    data = read_toml(path)
    # A ditch starting 5 m out overlaps the 1V:4H x 2 m slope, which runs from 1 to 9 m.
    data["segment"]["ditch"] = {"kind": "ditch", "offset_m": 5.0, "foreslope_h_per_v": 4.0, "bottom_width_m": 1.0,
                                "backslope_h_per_v": 3.0, "depth_m": 0.5}
    with pytest.raises(InputError, match=r"side-slope\.toml: field segment\.ditch\.offset_m = 5 overlaps segment\.slope"):
        TerrainSpec.from_dict(data, str(path))
    # Laid after the slope's toe it is fine, and starts at the toe's level.
    data["segment"]["ditch"]["offset_m"] = 12.0
    g = TerrainSpec.from_dict(data, str(path)).geometry
    assert g.profile(12.0) == pytest.approx(-2.0)
    assert g.profile(12.0 + 2.0 + 0.5) == pytest.approx(-2.5)
    assert g.profile(30.0) == pytest.approx(-2.0)


def test_missing_segments_raise_input_error():
    path = HARDWARE / "berm.toml"
    data = read_toml(path)
    del data["segment"]
    with pytest.raises(InputError, match=r"berm\.toml: field segment"):
        TerrainSpec.from_dict(data, str(path))


def test_rounding_keeps_value_and_slope_continuous_and_the_far_profile_unchanged():
    sharp = terrain_spec("side-slope").geometry
    round_ = terrain_spec("side-slope", ["rounding_m=1.2"]).geometry
    u = np.linspace(-2.0, 20.0, 220_001)
    p, s = round_.profile(u), round_.profile_slope(u)
    du = u[1] - u[0]
    assert np.max(np.abs(np.diff(p) - 0.5 * (s[1:] + s[:-1]) * du)) < 1e-12  # slope is dp/du
    assert np.max(np.abs(np.diff(s))) < 0.25 / 1.2 * du * 1.01  # curvature |jump| / L, no kinks
    far = np.all(np.abs(u[:, None] - sharp.offsets_m[None, :]) > 0.6, axis=1)
    np.testing.assert_allclose(p[far], sharp.profile(u[far]), atol=1e-12)
    # At the hinge the curve sits |jump| L / 8 below the sharp corner (a parabola's midpoint).
    assert round_.profile(1.0) == pytest.approx(-0.25 * 1.2 / 8, rel=1e-12)


@pytest.mark.parametrize("stem", FILES)
def test_shipped_files_give_continuous_profiles_that_start_at_road_level(stem):
    spec = terrain_spec(stem)
    g = spec.geometry
    assert g.profile(-1.0) == 0.0
    u = np.linspace(-1, 30, 20001)
    assert np.max(np.abs(np.diff(g.profile(u)))) < 0.01  # continuous (steepest 1V:2H x 1.5 mm)
    x = np.linspace(g.x_start_m - 1, g.x_end_m + 1, 4001)
    assert np.all(g.z(x[[0, -1]], -5.0) == 0.0)  # back to road level beyond the ends


def test_catalog_loads_terrain_files_by_name_with_overrides():
    from vehicle.impact.hardware.catalog import load_hardware_spec

    spec = load_hardware_spec("earth-berm", ["segment.berm.height_m=1.5", "segment.berm.front_slope_h_per_v=3"])
    assert isinstance(spec, TerrainSpec)
    assert spec.geometry.profile(1.5 + 3 * 1.5) == pytest.approx(1.5)
    with pytest.raises(InputError, match=r"berm\.toml.*segment\.berm\.height_m"):
        load_hardware_spec("berm", ["segment.berm.height_m=-0.5"])
