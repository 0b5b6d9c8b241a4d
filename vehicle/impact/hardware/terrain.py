"""Roadside terrain hardware: an earth berm, side slope or ditch as a static pybullet triangle mesh.

The geometry is data (vehicle/data/hardware/berm.toml, side-slope.toml, ditch.toml: `type =
"terrain"` with one or more `[segment.NAME]` tables, laid outward by their offset_m; a
field is overridden as `segment.NAME.height_m=1.2`) turned into the analytic z(x, y) of
vehicle/impact/terrain_geometry.py; the same function gives the mesh's vertices
(`terrain_mesh`: fine over the end slopes, cells up to MESH_MAX_CELL_M between them), so tests
can ray-cast the built mesh against it.

How the wheels meet it (measured: tests/vehicle/test_impact_terrain.py, docs/impact-models.md
"Terrain: earth berm, side slope, ditch"). Bullet's speculative contacts catch a rolling wheel on
every internal edge just ahead of it: on a uniform 0.5 m x 0.1 m height field a coasting 1100C at
100 km/h decelerates 0.26 m/s^2 instead of its rolling resistance's 0.142
(GEOM_CONCAVE_INTERNAL_EDGE turns those contacts' normals to the face normal but leaves the push
ahead of the axle). So (1) the mesh has few internal edges (coarse cells where z depends on y alone) but none longer than 8 m
(63 m triangles give Bullet's GJK occasional false contacts 0.24 m ahead of a wheel: 400 kN
spikes); (2) the wheels' contacts are solved only on touch (contactProcessingThreshold 0 on the
wheel links, via World.set_processing_threshold; the body keeps speculative contacts, so nose
strikes and rollover landings are solved ahead of touch), and the simulation loop drops the
unsolved points whose stale forces pybullet keeps reporting (World.solved); (3) the mesh has
GEOM_CONCAVE_INTERNAL_EDGE (without it the MASH 3-11 ditch run does not converge: maximum roll
21 / 42 / 110 deg at dt 5e-4 / 2.5e-4 / 1.25e-4, against 14.0 deg at all three with it). pybullet
wraps a mesh in a compound and pads its triangles by its 1 mm default collision margin; the
mesh's margin is set to 0 (MESH_MARGIN_M), so contacts meet z itself (with the pad the wheels
start 1 mm inside the surface, +0.06 g at t = 0, and a square crossing of the V-ditch books
7.5 % more loss than the car loses at dt 5e-4, 2.2 % with margin 0).

A field that stands on the ground plane (a berm: the plane carries the road) is lifted
FIELD_LIFT_M = 2 mm off it and skirted all round by a 1:20 ramp that goes below the plane: where
the field's flat parts lie on the plane, a nose pressed into both gets nothing from the field's
contact and is driven out by the plane's position correction, putting energy in (2270P at
50 km/h 25 deg onto berm.toml: ledger -15 % at dt 5e-4 on the plane, +0.1 % lifted). The wheels
meet the lift
as a 2 mm ramp 40 mm long where they leave the road.

The world's flat ground plane is at Z = 0. A berm stands on it; a side slope or ditch goes
below it, so then the plane is lowered out of the way (PLANE_DROP_M below the lowest point),
the mesh itself carries the road strip (`road_width_m`) and the run-out, and the
vehicle leaving the field's footprint stops the run with a SimulationError (it would fall off
the edge), or, with `end_run_on_exit`, ends it normally at that step (`run_complete`; the CLI's
encroachments use this, the field being a finite model of an endless roadside). The terrain is rigid: no soil deformation, no furrowing; what it takes from the
vehicle is the contact friction and impulse energy the simulation loop books for every
vehicle contact.

Friction: pybullet multiplies the two bodies' coefficients, and the ground plane and the
vehicle's body parts are neutral (1.0), so a tyre's `tyre_friction` is its tyre-road value.
`surface_friction` is the tyre-SOIL pair coefficient: the field's own coefficient is set to
surface_friction / tyre_friction (read from the built vehicle's wheel links), so every tyre
contact on it has exactly surface_friction. A vehicle body part (1.0) sliding on the field
then gets surface_friction / tyre_friction (0.5 / 0.8 = 0.63 with the shipped values): no
per-pair coefficients in pybullet. The field's road strip (side slope, ditch) has the soil's
value too; coasting there is unaffected, braking or steering there would be.

Terrain is not struck like a device: whatever the test preset's `impact` type, a terrain run is an
encroachment at the preset's speed and angle (its impact point and offset do not apply): the
vehicle leaves the road (Y = 0) towards the roadside at `angle_deg`, its right front corner 0.3 m
inside the road edge, TERRAIN_START_X_M along the field past the point where its end slopes reach
full height; it runs TERRAIN_DURATION_S unless sim.duration_s says otherwise, and the run ends
early (not in error) if the vehicle leaves a field that has no ground plane under it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from plumbing.errors import InputError, SimulationError
from vehicle.datafile import FieldReader
from vehicle.impact.hardware.base import Hardware, HardwareType
from vehicle.impact.terrain_geometry import (
    PLANE_DROP_M,
    HeightGrid,
    TerrainGeometry,
    TerrainMesh,
    berm_points,
    chain_segments,
    ditch_points,
    height_grid,
    side_slope_points,
    skirt,
    terrain_mesh,
)
from vehicle.impact.terrain_summary import adjust_summary, terrain_figures
from vehicle.impact.vehicle_body import vehicle_links
from vehicle.impact.vehicle_layout import vehicle_layout
from vehicle.impact.world import World
from vehicle.vehicle_spec import VehicleSpec

MAX_NODES = 4_000_000
MESH_MARGIN_M = 0.0  # the mesh's collision margin (pybullet's default pads it by 1 mm: see above)
MESH_MAX_CELL_M = 8.0  # longest cell side between the end patches (see above)
WHEEL_PROCESSING_THRESHOLD_M = 0.0  # wheels' contacts solved only on touch (see above)
# A field standing on the ground plane (berm) is lifted this far off it and skirted (see above).
FIELD_LIFT_M = 2e-3
SKIRT_WIDTH_M, SKIRT_DEPTH_M = 1.0, 0.05  # terrain_geometry.skirt: a 1:20 ramp down to the plane
MAX_MESH_VERTICES, MAX_MESH_INDICES = 131_072, 524_288  # pybullet's B3_MAX_NUM_VERTICES / _INDICES (Linux)
MIN_CELLS_PER_SLOPE = 2  # a slope's run must span at least this many grid rows
_SLOPE_TEXT = re.compile(r"^\s*1\s*V\s*:\s*([0-9]*\.?[0-9]+)\s*H\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class TerrainSegment:
    key: str  # its table name in the file ([segment.NAME])
    kind: str  # berm | side_slope | ditch
    fields: dict[str, float]  # the segment's numbers, SI, slopes as H per V
    points: tuple[tuple[float, float], ...]  # (u, dz) breakpoints relative to the start level


@dataclass(frozen=True)
class TerrainSpec:
    name: str
    segments: tuple[TerrainSegment, ...]
    x_start_m: float
    length_m: float
    end_slope_h_per_v: float
    road_width_m: float  # how far the field reaches over the road (Y > 0), flat at Z = 0
    runout_m: float  # flat ground beyond the last segment included in the field
    grid_dx_m: float
    grid_dy_m: float
    surface_friction: float  # pybullet multiplies it by the tyre's, as for the ground plane
    source: str
    rounding_m: float = 0.0  # vertical-curve length at every breakpoint (0: sharp)

    @property
    def geometry(self) -> TerrainGeometry:
        u, z = chain_segments([list(s.points) for s in self.segments])
        return TerrainGeometry(offsets_m=u, heights_m=z, x_start_m=self.x_start_m,
                               x_end_m=self.x_start_m + self.length_m, end_slope_h_per_v=self.end_slope_h_per_v,
                               rounding_m=self.rounding_m)

    @property
    def u_range_m(self) -> tuple[float, float]:
        """Offsets from the road edge the height field spans (negative = over the road)."""
        return -self.road_width_m, float(self.segments[-1].points[-1][0]) + self.runout_m

    @classmethod
    def from_dict(cls, data: dict, source: str) -> TerrainSpec:
        r = FieldReader(data, source)
        dy = r.positive("grid_dy_m", high=1.0)
        raw = data.get("segment")
        if not isinstance(raw, dict) or not raw or not all(isinstance(t, dict) for t in raw.values()):
            raise InputError(f"{source}: field segment must hold one or more [segment.NAME] tables")
        named = [(key, _segment(FieldReader(table, source, f"segment.{key}."), dy)) for key, table in raw.items()]
        named.sort(key=lambda item: item[1].points[0][0])  # laid outward from the road edge
        for (prev, before), (key, seg) in zip(named, named[1:], strict=False):
            end, start = before.points[-1][0], seg.points[0][0]
            if start < end - 1e-9:
                raise InputError(f"{source}: field segment.{key}.offset_m = {start:g} overlaps segment.{prev}, "
                                 f"which ends {end:g} m from the road edge")
        segments = [seg for _, seg in named]
        spec = cls(
            name=r.text("name", "terrain"), segments=tuple(segments), x_start_m=r.number("x_start_m"),
            length_m=r.positive("length_m", high=2000.0), end_slope_h_per_v=_slope(r, "end_slope_h_per_v"),
            road_width_m=r.number("road_width_m", low=0.0, high=50.0), runout_m=r.number("runout_m", low=0.0, high=100.0),
            grid_dx_m=r.positive("grid_dx_m", high=2.0), grid_dy_m=dy,
            surface_friction=r.number("surface_friction", low=0.0, high=2.0), source=source,
            rounding_m=r.number("rounding_m", low=0.0, high=20.0, default=0.0))
        _check_rounding(spec, r)
        deepest = spec.geometry.z_max_abs_m
        if spec.length_m < 2.0 * deepest * spec.end_slope_h_per_v:
            raise r.fail("length_m", f"= {spec.length_m:g} is shorter than the two end slopes need "
                         f"(2 x {deepest:g} m x {spec.end_slope_h_per_v:g} H/V)")
        u_lo, u_hi = spec.u_range_m
        nodes = (spec.length_m / spec.grid_dx_m + 2) * ((u_hi - u_lo) / dy + 2)
        if nodes > MAX_NODES:
            raise r.fail("grid_dx_m", f"and grid_dy_m give {nodes:.3g} height-field nodes (limit {MAX_NODES:g})")
        return spec


def _check_rounding(spec: TerrainSpec, r: FieldReader) -> None:
    """Vertical curves must be resolved by the grid, must not overlap, and must stay inside the
    field (they reach L/2 either side of each breakpoint)."""
    L = spec.rounding_m
    if L == 0.0:
        return
    if L < MIN_CELLS_PER_SLOPE * spec.grid_dy_m:
        raise r.fail("rounding_m", f"= {L:g} is shorter than {MIN_CELLS_PER_SLOPE} grid rows (grid_dy_m = "
                     f"{spec.grid_dy_m:g}): the grid cannot resolve it")
    u = spec.geometry.offsets_m
    shortest = float(np.min(np.diff(u))) if u.size > 1 else np.inf
    if L > shortest + 1e-9:
        raise r.fail("rounding_m", f"= {L:g} is longer than the shortest run between breakpoints ({shortest:g} m): "
                     "the vertical curves would overlap")
    if u[0] - 0.5 * L < -spec.road_width_m - 1e-9:
        raise r.fail("rounding_m", f"= {L:g} reaches {0.5 * L:g} m before the first breakpoint ({u[0]:g} m out), "
                     f"past the field's road strip (road_width_m = {spec.road_width_m:g})")
    if spec.runout_m < 0.5 * L - 1e-9:
        raise r.fail("rounding_m", f"= {L:g} reaches {0.5 * L:g} m beyond the last breakpoint, past runout_m = "
                     f"{spec.runout_m:g}")


def _slope(r: FieldReader, key: str) -> float:
    """A slope as H per V: a number (4.0) or the text "1V:4H"; must be > 0 (no vertical faces)."""
    value = r.data.get(key)
    if isinstance(value, str):
        m = _SLOPE_TEXT.match(value)
        try:
            value = float(m.group(1)) if m else float(value)  # "--set ...=3" on a "1V:4H" field gives "3"
        except ValueError:
            raise r.fail(key, f"= {value!r} is not a slope like \"1V:4H\" or a number of H per V") from None
        if not np.isfinite(value):
            raise r.fail(key, f"= {r.data.get(key)!r} is not a finite slope")
        if value <= 0.0:
            raise r.fail(key, f"= {r.data.get(key)!r} must have H > 0 (a height field has no vertical faces)")
        return value
    return r.positive(key, high=100.0)


def _run(r: FieldReader, key: str, run_m: float, dy: float) -> None:
    if run_m < MIN_CELLS_PER_SLOPE * dy - 1e-12:
        raise r.fail(key, f"gives a slope only {run_m:g} m wide, less than {MIN_CELLS_PER_SLOPE} grid rows "
                     f"(grid_dy_m = {dy:g}): too steep for the height field")


def _segment(r: FieldReader, dy: float) -> TerrainSegment:
    key = r.prefix.removeprefix("segment.").rstrip(".")
    kind = r.text("kind")
    offset = r.number("offset_m", low=0.0, high=500.0)  # from the road edge, outward
    if kind == "berm":
        h = r.positive("height_m", high=20.0)
        f, b = _slope(r, "front_slope_h_per_v"), _slope(r, "back_slope_h_per_v")
        crest = r.number("crest_width_m", low=0.0, high=100.0)
        _run(r, "front_slope_h_per_v", f * h, dy)
        _run(r, "back_slope_h_per_v", b * h, dy)
        fields = {"offset_m": offset, "height_m": h, "front_slope_h_per_v": f, "crest_width_m": crest,
                  "back_slope_h_per_v": b}
        points = berm_points(offset, h, f, crest, b)
    elif kind == "side_slope":
        d = r.positive("depth_m", high=50.0)
        s = _slope(r, "slope_h_per_v")
        _run(r, "slope_h_per_v", s * d, dy)
        fields = {"offset_m": offset, "slope_h_per_v": s, "depth_m": d}
        points = side_slope_points(offset, s, d)
    elif kind == "ditch":
        d = r.positive("depth_m", high=20.0)
        f, b = _slope(r, "foreslope_h_per_v"), _slope(r, "backslope_h_per_v")
        bottom = r.number("bottom_width_m", low=0.0, high=100.0)
        _run(r, "foreslope_h_per_v", f * d, dy)
        _run(r, "backslope_h_per_v", b * d, dy)
        fields = {"offset_m": offset, "foreslope_h_per_v": f, "bottom_width_m": bottom, "backslope_h_per_v": b,
                  "depth_m": d}
        points = ditch_points(offset, f, bottom, b, d)
    else:
        raise r.fail("kind", f"= {kind!r} is not one of berm, ditch, side_slope")
    return TerrainSegment(key=key, kind=kind, fields=fields, points=tuple(points))


class Terrain(Hardware):
    """The terrain mesh of a `TerrainSpec` in a `World` (a static body, no state of its own
    beyond what the vehicle did on it)."""

    def __init__(self, spec: TerrainSpec, end_run_on_exit: bool = False) -> None:
        self.spec = spec
        self.end_run_on_exit = end_run_on_exit
        self.run_complete = False  # set when the run should end here (vehicle left the field)
        self.left_field_s: float | None = None
        self.lateral_friction = spec.surface_friction  # the field body's own coefficient (build)
        self.name = "terrain"
        self.geometry = spec.geometry
        self.grid: HeightGrid | None = None  # uniform grid of z, for recordings
        self.mesh: TerrainMesh | None = None  # what pybullet collides with
        self.mesh_triangles: int | None = None
        self.surface_offset_m = 0.0  # the built surface's height above z(x, y) (FIELD_LIFT_M on the plane)
        self.id = -1
        self.plane_lowered = False
        self.vehicle_id = -1
        self._wheels = vehicle_links(False).wheels
        self._client = -1
        self.footprint_m: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # x0, x1, y0, y1
        self.max_terrain_z_under_cg_m = -np.inf
        self.min_terrain_z_under_cg_m = np.inf
        self.first_body_strike_s: float | None = None  # a non-wheel part of the vehicle touched the terrain
        self.max_body_strike_n = 0.0

    def build(self, world: World) -> None:
        c, s = world.client, self.spec
        self._client = c
        self.vehicle_id = world.vehicle_id
        if world.vehicle_links is not None:
            self._wheels = world.vehicle_links.wheels
        u_lo, u_hi = s.u_range_m
        self.grid = height_grid(self.geometry, u_lo, u_hi, s.grid_dx_m, s.grid_dy_m)  # drawn in recordings
        mesh = terrain_mesh(self.geometry, u_lo, u_hi, s.grid_dx_m, s.grid_dy_m, MESH_MAX_CELL_M)
        self.mesh = mesh
        vertices, triangles = mesh.vertices_triangles()
        z_lo = float(vertices[:, 2].min())
        if z_lo >= -1e-9:
            # Stands on the ground plane: lifted FIELD_LIFT_M off it, with a skirt falling below
            # it all round, so that no part of the field coincides with the plane (see above).
            sv, st = skirt(self.geometry, mesh, SKIRT_WIDTH_M, SKIRT_DEPTH_M)
            n0 = len(vertices)
            vertices, inverse = np.unique(np.concatenate([vertices, sv]), axis=0, return_inverse=True)
            triangles = inverse.reshape(-1)[np.concatenate([triangles, st + n0])]
            vertices[:, 2] += FIELD_LIFT_M
            self.surface_offset_m = FIELD_LIFT_M
        self.mesh_triangles = len(triangles)
        if len(vertices) > MAX_MESH_VERTICES or triangles.size > MAX_MESH_INDICES:
            raise InputError(f"{s.source}: field grid_dx_m = {s.grid_dx_m:g} with grid_dy_m = {s.grid_dy_m:g} gives "
                             f"{len(vertices)} mesh vertices and {triangles.size} indices (pybullet's limits "
                             f"{MAX_MESH_VERTICES} and {MAX_MESH_INDICES}): coarsen the grid")
        # A static concave triangle mesh with Bullet's internal-edge correction (contact normals
        # on an edge between coplanar triangles are turned to the face normal).
        shape = pb.createCollisionShape(pb.GEOM_MESH, vertices=vertices.tolist(), indices=triangles.ravel().tolist(),
                                        flags=pb.GEOM_FORCE_CONCAVE_TRIMESH | pb.GEOM_CONCAVE_INTERNAL_EDGE,
                                        physicsClientId=c)
        self.id = pb.createMultiBody(0.0, shape, physicsClientId=c)
        self.lateral_friction = field_lateral_friction(s.surface_friction, c, world.vehicle_id, self._wheels[0])
        pb.changeDynamics(self.id, -1, lateralFriction=self.lateral_friction, rollingFriction=0.0,
                          spinningFriction=0.0, restitution=0.0, collisionMargin=MESH_MARGIN_M, physicsClientId=c)
        if world.vehicle_id >= 0:
            for link in self._wheels:
                world.set_processing_threshold(world.vehicle_id, link, WHEEL_PROCESSING_THRESHOLD_M)
        self.footprint_m = (float(mesh.patches[0].x_m[0]), float(mesh.patches[-1].x_m[-1]),
                            float(mesh.patches[0].y_m[0]), float(mesh.patches[0].y_m[-1]))
        if z_lo < -1e-9:
            pb.resetBasePositionAndOrientation(world.ground_id, (0.0, 0.0, z_lo - PLANE_DROP_M), (0, 0, 0, 1),
                                               physicsClientId=c)
            self.plane_lowered = True

    def before_step(self, world: World, time_s: float) -> None:
        if self.vehicle_id < 0:
            return
        pos, _ = pb.getBasePositionAndOrientation(self.vehicle_id, physicsClientId=world.client)
        zt = float(self.geometry.z(pos[0], pos[1]))
        self.max_terrain_z_under_cg_m = max(self.max_terrain_z_under_cg_m, zt)
        self.min_terrain_z_under_cg_m = min(self.min_terrain_z_under_cg_m, zt)
        strike = sum(cp[9] for cp in pb.getContactPoints(bodyA=self.vehicle_id, bodyB=self.id,
                                                         physicsClientId=world.client) if cp[3] not in self._wheels)
        if strike > 0.0:
            if self.first_body_strike_s is None:
                self.first_body_strike_s = time_s
            self.max_body_strike_n = max(self.max_body_strike_n, strike)
        if self.plane_lowered:
            lo, hi = pb.getAABB(self.vehicle_id, -1, physicsClientId=world.client)
            x0, x1, y0, y1 = self.footprint_m
            if lo[0] < x0 or hi[0] > x1 or lo[1] < y0 or hi[1] > y1:
                if self.end_run_on_exit:
                    self.run_complete, self.left_field_s = True, time_s
                    return
                raise SimulationError(
                    f"{self.spec.source}: the vehicle left the terrain height field at t = {time_s:.3f} s "
                    f"(body at X {lo[0]:.2f}..{hi[0]:.2f}, Y {lo[1]:.2f}..{hi[1]:.2f} m; field X {x0:.2f}..{x1:.2f}, "
                    f"Y {y0:.2f}..{y1:.2f} m): lengthen length_m, road_width_m or runout_m")

    def body_ids(self) -> list[int]:
        return [self.id]

    def scene_height_field(self) -> HeightGrid | None:
        """The uniform grid of z(x, y) at (grid_dx_m, grid_dy_m), for the recording (drawn from this,
        not queried back from pybullet). It is the collision mesh's surface on the extruded part
        where breakpoints lie on multiples of grid_dy_m; elsewhere within `interpolation_bound`."""
        return self.grid

    def stored_energy_j(self) -> float:
        return 0.0  # static and rigid

    def absorbed_energy_j(self) -> dict[str, float]:
        return {}  # friction and impact losses at the tyres are booked by the simulation loop

    def response(self) -> dict[str, object]:
        return {
            "type": "terrain", "name": self.spec.name, "segments": {s.key: s.kind for s in self.spec.segments},
            "profile_u_z_m": np.column_stack([self.geometry.offsets_m, self.geometry.heights_m]).tolist(),
            "footprint_m": list(self.footprint_m), "grid_nodes": None if self.grid is None else list(self.grid.z_m.shape),
            "mesh_triangles": self.mesh_triangles,  # incl. the skirt of a field on the ground plane
            "plane_lowered": self.plane_lowered,
            "max_terrain_z_under_cg_m": _finite_or_none(self.max_terrain_z_under_cg_m),
            "min_terrain_z_under_cg_m": _finite_or_none(self.min_terrain_z_under_cg_m),
            "first_body_strike_s": self.first_body_strike_s,  # simulation time, s
            "max_body_strike_force_n": self.max_body_strike_n,
            "tyre_soil_friction": self.spec.surface_friction,
            "field_lateral_friction": self.lateral_friction,
            "left_field_s": self.left_field_s,  # simulation time the run ended off the field (None: it did not)
        }


def field_lateral_friction(tyre_soil: float, client: int, vehicle_id: int, wheel_link: int = 1) -> float:
    """The field's own coefficient so that tyre x field = `tyre_soil` (pybullet multiplies them);
    with no vehicle in the world (or frictionless tyres) the value itself."""
    if vehicle_id < 0:
        return tyre_soil
    tyre = pb.getDynamicsInfo(vehicle_id, wheel_link, physicsClientId=client)[1]
    return tyre_soil / tyre if tyre > 0.0 else tyre_soil


def encroachment_start(vehicle: VehicleSpec, angle_deg: float, x_m: float = 10.0,
                       gap_m: float = 0.3) -> tuple[tuple[float, float], float]:
    """CG (X, Y) and heading (rad) of a vehicle leaving the road at `angle_deg` towards the
    roadside (-Y), its right front corner `gap_m` inside the road edge at X = x_m (t = 0 is then
    a few hundredths of a second before the first wheel meets the terrain)."""
    layout = vehicle_layout(vehicle)
    psi = -np.radians(angle_deg)
    R = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
    corner = np.array([layout.front_face_x_m, -0.5 * vehicle.overall_width_m])
    cg = np.array([x_m, gap_m]) - R @ corner
    return (float(cg[0]), float(cg[1])), float(psi)


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


# An encroachment takes seconds, not the tenths a barrier strike takes: 3 s covers a climb and
# roll on the shipped berm and the descent of the shipped side slope and ditch at 100 km/h.
TERRAIN_DURATION_S = 3.0
TERRAIN_START_X_M = 5.0  # beyond the end slopes' full-height point, along the field
MIN_ENCROACHMENT_DEG = 1.0  # below this the vehicle would not leave the road in the run


def encroachment_placement(spec: TerrainSpec, vehicle: VehicleSpec, preset, hw_name: str):
    """An encroachment at the preset's speed and angle, whatever its impact type (module doc)."""
    if preset.angle_deg < MIN_ENCROACHMENT_DEG:
        raise InputError(f"test {preset.name} approaches at angle_deg = {preset.angle_deg:g}; terrain {hw_name!r} "
                         f"needs a vehicle leaving the road at an angle of at least {MIN_ENCROACHMENT_DEG:g} deg "
                         "(e.g. --set test.angle_deg=25)")
    full_height_x = spec.x_start_m + spec.geometry.z_max_abs_m * spec.end_slope_h_per_v
    return encroachment_start(vehicle, preset.angle_deg, x_m=full_height_x + TERRAIN_START_X_M)


def _build(spec: TerrainSpec) -> Terrain:
    return Terrain(spec, end_run_on_exit=True)  # a finite model of an endless roadside (module doc)


HARDWARE_TYPE = HardwareType(
    kind="terrain", spec=TerrainSpec, device=Terrain, build=_build, place=encroachment_placement,
    # no support to break away: the occupant-risk and stability limits of barrier tests
    tolerance_class="barrier",
    # converged at 5e-4 s on the terrain mesh: MASH 3-11 side slope and ditch within 1.3 % in OIV
    # and ASI of 2.5e-4 and the ledger within 3 % at both (tests/vehicle/test_impact_terrain_cli.py halves it)
    dt_s=5e-4, duration_s=TERRAIN_DURATION_S,
    response_figures=terrain_figures, adjust_summary=adjust_summary,
)
