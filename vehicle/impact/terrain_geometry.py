"""Roadside terrain as an analytic height z(x, y): earth berm, side slope, ditch (no pybullet).

Frame (as vehicle/impact/placement.py puts a longitudinal barrier): the road runs along +X, its
edge is the line Y = 0, the road is on Y > 0 and the roadside on Y < 0. A terrain is a
cross-section profile z = p(u) in the offset u = -Y from the road edge (outward), made of
segments laid one after another, extruded along X between `x_start_m` and `x_end_m`.

Each segment is a piecewise-linear run of breakpoints starting at its `offset_m` and at the
level where the previous segment ended (so a ditch after a side slope starts at the slope's toe):

  berm        (o, 0) -> (o + f h, h) -> (+ crest, h) -> (+ b h, 0)          1V:fH front, 1V:bH back
  side_slope  (o, 0) -> (o + s d, -d), then flat at -d                       1V:sH, depth d
  ditch       (o, 0) -> (o + f d, -d) -> (+ bottom, -d) -> (+ b d, 0)        bottom 0 = V-ditch

Slopes are given as H per V ("1V:4H" -> 4.0). Before the first breakpoint p = 0 (road level),
after the last p stays at the last level. At the two ends in X the terrain is cut by end slopes
1V:eH back to road level: z = clip(p(u), -e(x), +e(x)), e(x) = distance inside the end / eH, so
the surface is continuous everywhere (a height field has no walls). With `rounding_m` = L > 0
every breakpoint (hinge, toe, crest edges) becomes a parabolic vertical curve of horizontal
length L centred on it, as road designers round hinges and toes: value and slope continuous,
curvature |slope change| / L, the profile unchanged farther than L/2 from the breakpoint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# A field reaching below the road (side slope, ditch) carries the road itself; the world's flat
# ground plane is then lowered this far below the field's lowest point (Terrain.build), and the
# recording draws it there.
PLANE_DROP_M = 2.0


@dataclass(frozen=True)
class TerrainGeometry:
    offsets_m: np.ndarray  # profile breakpoints u (m from the road edge, outward), increasing
    heights_m: np.ndarray  # profile z at the breakpoints (m, road level = 0)
    x_start_m: float
    x_end_m: float
    end_slope_h_per_v: float
    rounding_m: float = 0.0  # length of the parabolic vertical curve at every breakpoint (0: sharp)

    def profile(self, u) -> np.ndarray:
        """p(u): the cross-section height (m) at offset u from the road edge."""
        u = np.asarray(u, float)
        p = np.interp(u, self.offsets_m, self.heights_m)
        if self.rounding_m > 0.0:
            for uk, sk in zip(*self.kinks, strict=True):
                d = u - uk
                p = p + sk * (_vertical_curve(d, self.rounding_m) - np.maximum(d, 0.0))
        return p

    def profile_slope(self, u) -> np.ndarray:
        """dp/du (one-sided, the segment beyond, at a sharp breakpoint)."""
        u = np.asarray(u, float)
        k = np.clip(np.searchsorted(self.offsets_m, u, side="right") - 1, 0, self.offsets_m.size - 2)
        inside = (u >= self.offsets_m[0]) & (u < self.offsets_m[-1])
        slope = np.where(inside, (np.diff(self.heights_m) / np.diff(self.offsets_m))[k], 0.0)
        if self.rounding_m > 0.0:
            half = 0.5 * self.rounding_m
            for uk, sk in zip(*self.kinks, strict=True):
                d = u - uk
                ramp = np.clip((d + half) / self.rounding_m, 0.0, 1.0)
                slope = slope + sk * (ramp - (d >= 0.0))
        return slope

    def end_limit(self, x) -> np.ndarray:
        """e(x) (m): the largest |z| the end slopes allow at X = x (0 outside [x_start, x_end])."""
        x = np.asarray(x, float)
        inside = np.minimum(x - self.x_start_m, self.x_end_m - x)
        return np.maximum(inside, 0.0) / self.end_slope_h_per_v

    def z(self, x, y) -> np.ndarray:
        """Terrain height (m) at (X, Y); vectorised over broadcastable x, y."""
        e = self.end_limit(x)
        return np.clip(self.profile(-np.asarray(y, float)), -e, e)

    def gradient(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(dz/dX, dz/dY) where z is differentiable (one-sided at breakpoints: the segment beyond)."""
        x = np.asarray(x, float)
        u = -np.asarray(y, float)
        p = self.profile(u)
        e = self.end_limit(x)
        slope_u = self.profile_slope(u)
        clipped = np.abs(p) > e
        near_start = (x - self.x_start_m) < (self.x_end_m - x)
        de_dx = np.where(near_start, 1.0, -1.0) / self.end_slope_h_per_v
        dzdx = np.where(clipped, np.sign(p) * de_dx, 0.0)
        dzdy = np.where(clipped, 0.0, -slope_u)
        return dzdx, dzdy

    @property
    def z_min_m(self) -> float:
        return float(min(0.0, self.heights_m.min()))

    @property
    def z_max_m(self) -> float:
        return float(max(0.0, self.heights_m.max()))

    @property
    def z_max_abs_m(self) -> float:
        return float(np.max(np.abs(self.heights_m), initial=0.0))

    @property
    def kinks(self) -> tuple[np.ndarray, np.ndarray]:
        """(offset u, slope jump dp/du) at every interior breakpoint of the profile."""
        s = np.diff(self.heights_m) / np.diff(self.offsets_m)
        slopes = np.concatenate([[0.0], s, [0.0]])
        return self.offsets_m, np.diff(slopes)


def _vertical_curve(d, length_m: float) -> np.ndarray:
    """A unit slope change smoothed over `length_m` centred on d = 0: 0 before, d after, the
    parabola (d + L/2)^2 / (2 L) between (value and slope continuous, curvature 1/L)."""
    half = 0.5 * length_m
    inside = np.clip(d + half, 0.0, length_m)
    return np.where(d >= half, d, inside * inside / (2.0 * length_m))


def berm_points(offset_m, height_m, front_h_per_v, crest_m, back_h_per_v) -> list[tuple[float, float]]:
    u1 = offset_m + front_h_per_v * height_m
    u2 = u1 + crest_m
    return [(offset_m, 0.0), (u1, height_m), (u2, height_m), (u2 + back_h_per_v * height_m, 0.0)]


def side_slope_points(offset_m, slope_h_per_v, depth_m) -> list[tuple[float, float]]:
    return [(offset_m, 0.0), (offset_m + slope_h_per_v * depth_m, -depth_m)]


def ditch_points(offset_m, fore_h_per_v, bottom_m, back_h_per_v, depth_m) -> list[tuple[float, float]]:
    u1 = offset_m + fore_h_per_v * depth_m
    pts = [(offset_m, 0.0), (u1, -depth_m)]
    if bottom_m > 0.0:
        pts.append((u1 + bottom_m, -depth_m))
    pts.append((pts[-1][0] + back_h_per_v * depth_m, 0.0))
    return pts


def chain_segments(segments: list[list[tuple[float, float]]]) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints of consecutive segments (each relative to the level the previous one ended
    at) -> one profile; segments must not overlap (checked by the caller, which names fields)."""
    us: list[float] = []
    zs: list[float] = []
    level = 0.0
    for pts in segments:
        for u, dz in pts:
            if us and abs(u - us[-1]) < 1e-12:  # a segment starting where the last one ended
                zs[-1] = level + dz
                continue
            us.append(u)
            zs.append(level + dz)
        level = zs[-1]
    return np.asarray(us, float), np.asarray(zs, float)


@dataclass(frozen=True)
class HeightGrid:
    """Nodes of a tensor grid over (part of) the terrain's footprint and z at each; uniform from
    `height_grid` (then dx_m, dy_m are its spacings), rows of any spacing in a `TerrainMesh` patch."""

    x_m: np.ndarray  # (nx,) node X, increasing
    y_m: np.ndarray  # (ny,) node Y, increasing
    z_m: np.ndarray  # (ny, nx): z_m[j, i] = z(x_m[i], y_m[j])

    @property
    def dx_m(self) -> float:
        return float(self.x_m[1] - self.x_m[0])

    @property
    def dy_m(self) -> float:
        return float(self.y_m[1] - self.y_m[0])


def height_grid(geom: TerrainGeometry, u_min_m: float, u_max_m: float, dx_m: float, dy_m: float) -> HeightGrid:
    """Grid over X in [x_start, x_end] and offsets u in [u_min, u_max]. Spacings are shrunk to
    fit the spans exactly; the Y nodes are laid from u = 0 (the road edge) outward and inward so
    breakpoints on multiples of dy fall on nodes (then the extruded part is reproduced exactly)."""
    nx = max(2, int(np.ceil((geom.x_end_m - geom.x_start_m) / dx_m - 1e-9)) + 1)
    x = np.linspace(geom.x_start_m, geom.x_end_m, nx)
    k_lo = int(np.floor(u_min_m / dy_m + 1e-9))
    k_hi = int(np.ceil(u_max_m / dy_m - 1e-9))
    u = dy_m * np.arange(k_lo, k_hi + 1)
    y = -u[::-1]
    return HeightGrid(x_m=x, y_m=y, z_m=geom.z(x[None, :], y[:, None]))


@dataclass(frozen=True)
class TerrainMesh:
    """A static triangle mesh of the terrain (what pybullet collides with): tensor-product patches
    along X, each a `HeightGrid` with its own node rows (not uniform), two triangles per cell.

    Why not one uniform grid (a pybullet height field): every internal edge a wheel rolls over
    can cost it speed (Bullet's speculative contacts on the triangle just ahead; see
    vehicle/impact/hardware/terrain.py), and the ledger's contact bookings grow with the edges
    crossed. The end patches, where the end slopes cut the profile along lines no row follows,
    keep the uniform grid (dx, dy, plus the profile's breakpoints as extra rows); between them z
    depends on y alone and is exact with rows only at the breakpoints (and at dy inside vertical
    curves), subdivided so that no cell side exceeds `max_cell_m` (Bullet's GJK gives false
    contacts on 63 m triangles). The patches share their boundary lines' coarse nodes; the end
    patch's finer nodes lie on the middle patch's edges (T-junctions: no gap, z being linear
    there)."""

    patches: tuple[HeightGrid, ...]

    def vertices_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """(n, 3) vertices (duplicates on shared lines merged) and (m, 3) triangles wound
        counter-clockwise seen from above (normals up)."""
        verts, tris, offset = [], [], 0
        for g in self.patches:
            ny, nx = g.z_m.shape
            X, Y = np.meshgrid(g.x_m, g.y_m)
            verts.append(np.stack([X.ravel(), Y.ravel(), g.z_m.ravel()], axis=1))
            idx = offset + np.arange(nx * ny).reshape(ny, nx)
            a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
            tris.append(np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)]))
            offset += nx * ny
        v = np.concatenate(verts)
        unique, inverse = np.unique(v, axis=0, return_inverse=True)
        return unique, inverse.reshape(-1)[np.concatenate(tris)]

    def patch_index(self, x) -> np.ndarray:
        """Index of the patch holding each X (the earlier one on a shared line)."""
        edges = np.array([g.x_m[-1] for g in self.patches[:-1]])
        return np.searchsorted(edges, np.asarray(x, float), side="left")


def skirt(geom: TerrainGeometry, mesh: TerrainMesh, width_m: float, depth_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of a strip `width_m` wide around the mesh's footprint that falls
    `depth_m` from the boundary outward, wound upward, the corners left open. For a field standing
    on the ground plane (a berm): its boundary edge then lies below the plane instead of on it
    (a body part pressed into both there gets no push from the coincident edge and is driven out
    by the plane's position correction, putting energy in: docs/impact-models.md "Terrain")."""
    first, last = mesh.patches[0], mesh.patches[-1]
    xs = np.unique(np.concatenate([g.x_m for g in mesh.patches]))
    x0, x1, y0, y1 = first.x_m[0], last.x_m[-1], first.y_m[0], first.y_m[-1]
    sides = [(np.column_stack([xs, np.full(xs.size, y0)]), (0.0, -1.0)),
             (np.column_stack([xs, np.full(xs.size, y1)]), (0.0, 1.0)),
             (np.column_stack([np.full(first.y_m.size, x0), first.y_m]), (-1.0, 0.0)),
             (np.column_stack([np.full(last.y_m.size, x1), last.y_m]), (1.0, 0.0))]
    verts, tris, offset = [], [], 0
    for p, n in sides:
        z = geom.z(p[:, 0], p[:, 1])
        q = p + width_m * np.asarray(n)
        k = p.shape[0]
        verts.append(np.concatenate([np.column_stack([p, z]), np.column_stack([q, z - depth_m])]))
        i = offset + np.arange(k - 1)
        t = np.concatenate([np.stack([i, i + 1, i + 1 + k], -1), np.stack([i, i + 1 + k, i + k], -1)])
        tris.append(t)
        offset += 2 * k
    v, t = np.concatenate(verts), np.concatenate(tris)
    e1, e2 = v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]
    down = np.cross(e1, e2)[:, 2] < 0.0
    t[down] = t[down][:, ::-1]
    return v, t


def terrain_mesh(geom: TerrainGeometry, u_min_m: float, u_max_m: float, dx_m: float, dy_m: float,
                 max_cell_m: float) -> TerrainMesh:
    """The mesh `TerrainMesh` describes over X in [x_start, x_end], offsets u in [u_min, u_max].
    End patches: X nodes every dx (exactly) across the end slopes' reach plus one cell, Y rows at
    the multiples of dy from the road edge (as `height_grid`) and at every breakpoint. Middle
    patch: rows at the breakpoints (and at the multiples of dy inside vertical curves, with the
    curves' ends), rows and X nodes subdivided evenly to at most `max_cell_m` apart. A field
    too short for a middle patch is one uniform patch."""
    u_nodes = _row_offsets(geom, u_min_m, u_max_m, dy_m)
    u_nodes = _merged(np.concatenate([np.linspace(a, b, int(np.ceil((b - a) / max_cell_m - 1e-9)) + 1)
                                      for a, b in zip(u_nodes[:-1], u_nodes[1:], strict=True)]))
    reach = geom.z_max_abs_m * geom.end_slope_h_per_v  # the end slopes act within this of the ends
    n_end = int(np.ceil(reach / dx_m - 1e-9)) + 1
    x0, x1 = geom.x_start_m, geom.x_end_m
    if x1 - x0 <= 2 * n_end * dx_m + dx_m:
        grid = height_grid(geom, u_min_m, u_max_m, dx_m, dy_m)
        return TerrainMesh(patches=(_patch(geom, grid.x_m, _merged(np.concatenate([-grid.y_m, u_nodes]))),))
    xa, xb = x0 + n_end * dx_m, x1 - n_end * dx_m
    multiples = dy_m * np.arange(int(np.floor(u_min_m / dy_m + 1e-9)), int(np.ceil(u_max_m / dy_m - 1e-9)) + 1)
    fine_u = _merged(np.concatenate([multiples[(multiples > u_min_m) & (multiples < u_max_m)], u_nodes]))
    return TerrainMesh(patches=(
        _patch(geom, x0 + dx_m * np.arange(n_end + 1), fine_u),
        _patch(geom, np.linspace(xa, xb, max(1, int(np.ceil((xb - xa) / max_cell_m - 1e-9))) + 1), u_nodes),
        _patch(geom, xb + dx_m * np.arange(n_end + 1), fine_u),
    ))


def _row_offsets(geom: TerrainGeometry, u_min_m: float, u_max_m: float, dy_m: float) -> np.ndarray:
    """Offsets u where the extruded part needs a row: the span's ends, every breakpoint, and, for
    vertical curves, their ends and the multiples of dy inside them."""
    rows = [u_min_m, u_max_m, *geom.offsets_m]
    if geom.rounding_m > 0.0:
        half = 0.5 * geom.rounding_m
        for uk in geom.offsets_m:
            inside = dy_m * np.arange(np.ceil((uk - half) / dy_m - 1e-9), np.floor((uk + half) / dy_m + 1e-9) + 1)
            rows += [uk - half, uk + half, *inside]
    u = _merged(np.asarray(rows, float))
    return u[(u >= u_min_m - 1e-9) & (u <= u_max_m + 1e-9)]


def _merged(u: np.ndarray, tol_m: float = 1e-9) -> np.ndarray:
    """Sorted offsets with near-duplicates (a breakpoint on a multiple of dy) merged, the first kept."""
    u = np.sort(np.asarray(u, float))
    keep = np.concatenate([[True], np.diff(u) > tol_m])
    return u[keep]


def _patch(geom: TerrainGeometry, x_m: np.ndarray, u_m: np.ndarray) -> HeightGrid:
    y = -np.asarray(u_m, float)[::-1]
    return HeightGrid(x_m=np.asarray(x_m, float), y_m=y, z_m=geom.z(np.asarray(x_m, float)[None, :], y[:, None]))


def interpolation_bound(geom: TerrainGeometry, grid: HeightGrid, x, y) -> np.ndarray:
    """Largest |z - z_grid| the triangulated grid can have at (x, y) (m): the smaller of two bounds.

    1. Away from the end slopes z depends on y alone, so on any triangle of a grid cell (its
       vertices span one row step in y) the interpolant is the 1-D linear interpolation across
       that row step. Sharp breakpoints: exact unless a kink lies strictly inside the step, where
       the error at the point is |jump| * min(a, t) * (1 - max(a, t)) * dy (a, t the kink's and
       the point's fractions of the step; at most |jump| dy / 4, at t = a). Rounded (vertical
       curves of length L, curvature |jump| / L): |jump| / L * t (1 - t) dy^2 / 2.
    2. Anywhere: the interpolant at p is sum(l_i z(v_i)) over the vertices v_i of its triangle
       (l_i >= 0, sum 1), and any linear function is reproduced exactly, so with g the gradient
       at p, |I z(p) - z(p)| = |sum l_i e_i| <= max |e_i| over the cell's four corners, where
       e_i = z(v_i) - z(p) - g . (v_i - p) (the corners cover both triangles of the cell).
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    x, y = np.broadcast_arrays(x, y)
    j = np.clip(np.searchsorted(grid.y_m, y, side="right") - 1, 0, grid.y_m.size - 2)
    i = np.clip(np.searchsorted(grid.x_m, x, side="right") - 1, 0, grid.x_m.size - 2)
    y0 = grid.y_m[j]
    dy = grid.y_m[j + 1] - y0  # rows need not be uniform (TerrainMesh patches)
    t = (y - y0) / dy
    profile_bound = np.zeros(x.shape)
    ku, jump = geom.kinks
    for uk, sk in zip(ku, jump, strict=True):
        if geom.rounding_m > 0.0:
            # p = linear + sum jump_k q_k with q_k'' = 1/L on the curve: the linear interpolation
            # error is at most |jump| / L * t (1 - t) dy^2 / 2 in a row step touching the curve.
            half = 0.5 * geom.rounding_m
            touches = (-y0 - dy < uk + half) & (-y0 > uk - half)  # the step spans u in [-y0-dy, -y0]
            err = np.abs(sk) / geom.rounding_m * t * (1.0 - t) * dy * dy / 2.0
            profile_bound = profile_bound + np.where(touches, err, 0.0)
            continue
        a = (-uk - y0) / dy  # kink position as a fraction of the row step holding the point
        inside = (a > 1e-9) & (a < 1 - 1e-9)
        err = np.abs(sk) * np.minimum(a, t) * (1.0 - np.maximum(a, t)) * dy
        profile_bound = profile_bound + np.where(inside, err, 0.0)
    # The end slopes clip the profile within `reach` of the ends: a cell reaching in there is
    # not an extrusion (then only bound 2 holds).
    reach = geom.z_max_abs_m * geom.end_slope_h_per_v
    end_zone = np.minimum(grid.x_m[i] - geom.x_start_m, geom.x_end_m - grid.x_m[i + 1]) < reach + 1e-9
    profile_bound = np.where(end_zone, np.inf, profile_bound)

    zp = geom.z(x, y)
    gx, gy = geom.gradient(x, y)
    corner_bound = np.zeros(x.shape)
    for di in (0, 1):
        for dj in (0, 1):
            vx, vy = grid.x_m[i + di], grid.y_m[j + dj]
            e = geom.z(vx, vy) - zp - gx * (vx - x) - gy * (vy - y)
            corner_bound = np.maximum(corner_bound, np.abs(e))
    return np.minimum(profile_bound, corner_bound)


def mesh_interpolation_bound(geom: TerrainGeometry, mesh: TerrainMesh, x, y) -> np.ndarray:
    """`interpolation_bound` of each point in the mesh patch holding it (m)."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    k = mesh.patch_index(x)
    out = np.empty(x.shape)
    for n, g in enumerate(mesh.patches):
        sel = k == n
        out[sel] = interpolation_bound(geom, g, x[sel], y[sel])
    return out


def attitude_on_plane(dzdx, dzdy, yaw_rad) -> tuple[np.ndarray, np.ndarray]:
    """(roll, pitch) in rad, ZYX Euler as `ImpactResult.euler_rpy_deg` reports them, of a frame
    resting on the plane of gradient (dz/dX, dz/dY): z along the plane's upward normal, x the
    heading `yaw_rad` (angle of the horizontal projection of x from +X) carried onto the plane.
    Positive pitch is nose down, positive roll is left side up (right-handed about x, y)."""
    gx, gy, yaw = (np.asarray(a, float) for a in (dzdx, dzdy, yaw_rad))
    n = np.stack([-gx, -gy, np.ones_like(gx + gy)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    c, s = np.cos(yaw), np.sin(yaw)
    f = np.stack([c, s, gx * c + gy * s], axis=-1)
    f /= np.linalg.norm(f, axis=-1, keepdims=True)
    left = np.cross(n, f)
    pitch = -np.arcsin(np.clip(f[..., 2], -1.0, 1.0))
    roll = np.arctan2(left[..., 2], n[..., 2])
    return roll, pitch
