"""W-beam guardrail (G4(1S)- and MGS-like): a rail with bending and tension on posts in soil.

Rail: one pybullet multibody anchored at its upstream end (fixed base; the first joint's axial
spring is the first segment's in series with the end anchorage's give, `anchor_stiffness_n_per_m`,
and yields at `anchor_capacity_n`, booked as `anchor_plastic`) and closed at the downstream anchor
by a point-to-point constraint (maxForce = anchor capacity; pybullet's default of 500 N would let
the anchor slide away). The rail is a chain of rigid segments of
length L (post spacing / segments_per_span, default 2). Between segments there are two joints:
  - an axial slider (prismatic along the rail): tension T = T0 + k_ax (s - s_p), elastic-plastic
    with return mapping between -compression_limit and +tension_yield (k_ax = EA_eff / L);
  - a bending hinge (revolute about the vertical): moment M = k_b (theta - theta_p), elastic-
    plastic with limit M_p (k_b = EI / L).
  - at the joints nearest the rail splices (every `splice_spacing_m` from `first_splice_x_m`), a
    friction slider in series with the axial spring: the splice bolts slide in their slotted holes
    at `splice_slip_force_n` until they bear, `splice_slack_m` either way (AASHTO M180 splice slot
    28.6 mm long for 15.9 mm bolts: 12.7 mm), booked as `splice_slip`.
Both laws are applied as explicit joint forces in SI (TORQUE_CONTROL), with a light damping
(ratio `rail_damping_ratio` of the segment mode) that keeps the explicit stiff chain quiet; the
damping's work is booked. With `rail_vertical = false` (the shipped default) the rail stays at
its height (no vertical bending or twist): a vehicle cannot vault or underride it, and a leaning
post's blockout face, which rises as the post tilts back, loads the connection vertically. With
`rail_vertical = true` a third joint per segment, a hinge about the segment's horizontal normal
after the plan hinge, bends the rail vertically (moment k_v (phi - phi_p), elastic-plastic with
limit `rail_vertical_plastic_moment_nm`, k_v = EI_v / L): the rail rides up and down with the post
tops and the vehicle. No torsion (the open W-beam's GJ is a few hundred N m^2: a free twist
would need the rail's section shape, which the box segments lack).

Posts: each post is hinged to the ground at `pivot_depth_m` below grade by two hinges, leaning
back (about the rail direction) and downstream (about the horizontal normal to the rail, when a
wheel or bumper pushes it along); all posts are links of one fixed-base multibody, so each
post's dynamics are its own. Each hinge has the same elastic-plastic soil moment (lateral stiffness and yield force
stated at rail height, converted with the lever arm to the pivot). The rail hangs on each post by
a stiff spring-damper (5 MN/m) whose force saturates at the connection capacity; it is removed
when the post has rotated `release_rotation_deg` (the bolt pulls through the slot as the post
lays over). Saturating and releasing on rotation, not on force, avoids the first-contact force
spike tripping the release (issue 5 pitfall).

Response: dynamic deflection (largest rearward displacement of the rail's traffic face), working
width (largest rearward reach of rail, posts or vehicle body behind the original traffic face),
posts yielded / released, energy per element.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import chain
from operator import itemgetter

import numpy as np

from plumbing.constants import G0
from plumbing.errors import InputError
from vehicle.datafile import FieldReader
from vehicle.impact._pybullet import pb
from vehicle.impact.hardware.base import Hardware, HardwareType
from vehicle.impact.hardware.guardrail_kernels import (
    LS_QUAT,
    active_connections,
    connection_update,
    pack_link_states,
    post_joint_arrays,
    post_soil_laws,
    post_tilt,
    rail_joint_laws,
)
from vehicle.impact.hardware.guardrail_post_impact import KEYS as POST_IMPACT_KEYS
from vehicle.impact.hardware.guardrail_post_impact import guardrail_post_impact
from vehicle.impact.hardware.post_soil_slope import resistance_ratio
from vehicle.impact.placement import redirective_placement
from vehicle.impact.world import World

SLIDER_MASS_FRACTION = 0.5
# Rail-to-post connection (bolt, blockout): an explicit stiff spring between the rail's back face
# and the post's face, saturating at the connection capacity. Explicit forces instead of
# pybullet constraints: 15 constraints between the rail chain and the posts cost 0.85 ms a
# step (their Jacobians run over the whole chain), the springs almost nothing.
CONNECTION_STIFFNESS_N_PER_M = 5.0e6
# omega dt of the explicit axial chain (symplectic Euler is stable below 2); a little margin for
# the damping and the contacts, which the bare estimate leaves out.
AXIAL_STABILITY_LIMIT = 1.9
# fields of a getJointStates row: position, velocity
_POSITION, _RATE, _POSITION_RATE = itemgetter(0), itemgetter(1), itemgetter(0, 1)


@dataclass(frozen=True)
class GuardrailSpec:
    name: str
    post_spacing_m: float
    spans: int  # number of post spacings between the anchors
    segments_per_span: int  # rigid rail segments between two posts (hinges at the posts and between)
    rail_height_m: float  # top of the rail above ground
    rail_section_height_m: float
    rail_depth_m: float
    blockout_depth_m: float
    rail_mass_per_m_kg: float
    rail_ea_n: float
    rail_tension_yield_n: float
    rail_compression_limit_n: float
    rail_pretension_n: float
    splice_spacing_m: float  # rail element effective length: one splice per element
    first_splice_x_m: float  # the first splice's distance from the upstream anchor
    splice_slack_m: float  # bolt travel in the slotted splice holes, each way (0: no slip)
    splice_slip_force_n: float  # friction of the splice bolts before they slide
    rail_ei_nm2: float
    rail_plastic_moment_nm: float
    rail_damping_ratio: float
    rail_friction: float
    anchor_capacity_n: float
    post_mass_kg: float
    post_width_m: float
    post_depth_m: float
    post_embedment_m: float
    pivot_depth_m: float
    soil_stiffness_n_per_m: float
    soil_yield_force_n: float
    post_weak_axis_yield_force_n: float  # downstream (weak-axis) yield of the post at rail height
    connection_capacity_n: float
    release_rotation_deg: float  # the plan-only rail lets go of a post tilted this far
    source: str
    rail_vertical: bool = False  # vertical bending joints in the rail (3 joints per segment)
    rail_vertical_ei_nm2: float = 2.0e6
    rail_vertical_plastic_moment_nm: float = 27000.0
    # With rail_vertical the post bolt's force (tension and shear, the rail's bearing on the
    # blockout excluded) is held at this while the bolt head pulls through the rail's slot, and
    # the rail lets go of the post once the head has travelled connection_pull_through_travel_m.
    connection_pull_through_n: float = float("inf")
    # the bolt head's travel through the slot at that load before it is through, m (0: at once)
    connection_pull_through_travel_m: float = 0.0
    # Posts at a fill slope and at another embedment than the bogie tests behind the soil figures
    # (vehicle/impact/hardware/post_soil_slope.py): the soil law is scaled by the ratio of the
    # post's ultimate resistance as installed to the reference post's on level ground.
    soil_friction_angle_deg: float = 40.0
    soil_reference_embedment_m: float = 0.0  # 0: the post_embedment_m (no embedment scaling)
    post_slope_h_per_v: float = 0.0  # fill slope behind the posts, H per 1 V (0: level ground)
    post_slope_offset_m: float = 0.0  # slope break behind the post's back face (negative: under the post)
    post_strong_axis_yield_force_n: float = float("inf")  # the post's own bending limit at rail height
    # the rail's plan bending limit falls with its tension (fully plastic M-N interaction of the
    # section, from its EA, EI and depth: rail_flange_fraction)
    rail_bending_tension_interaction: bool = False
    # The end anchorages' give along the rail before they reach anchor_capacity_n (N/m; inf:
    # rigid). Upstream: the rail's first joint, its axial spring in series with this, yields at
    # anchor_capacity_n; downstream: a constraint that holds up to anchor_capacity_n, rigid.
    anchor_stiffness_n_per_m: float = float("inf")

    @property
    def rail_flange_fraction(self) -> float:
        """Fraction of the section's area at its two extreme fibres (half at each), the rest spread
        evenly over the depth d, from I / A = EI / EA: I / A = c^2 (1 + 2 f) / 3 with c = d / 2."""
        c = 0.5 * self.rail_depth_m
        ratio = self.rail_ei_nm2 / self.rail_ea_n
        return min(max((ratio - c * c / 3.0) / (2.0 * c * c / 3.0), 0.0), 1.0)

    @property
    def joints_per_segment(self) -> int:
        return 3 if self.rail_vertical else 2

    @property
    def segment_length_m(self) -> float:
        return self.post_spacing_m / self.segments_per_span

    @property
    def length_m(self) -> float:
        return self.post_spacing_m * self.spans

    @property
    def rail_centre_height_m(self) -> float:
        return self.rail_height_m - 0.5 * self.rail_section_height_m

    @classmethod
    def from_dict(cls, data: dict, source: str) -> GuardrailSpec:
        r = FieldReader(data, source)
        spans = r.number("spans", low=2, high=200)
        if spans != int(spans):
            raise r.fail("spans", f"= {spans:g} must be a whole number")
        spec = cls(
            name=r.text("name", "guardrail"), post_spacing_m=r.positive("post_spacing_m", high=10.0),
            spans=int(spans), segments_per_span=int(r.number("segments_per_span", low=1, high=4, default=2)),
            rail_height_m=r.positive("rail_height_m", high=2.0),
            rail_section_height_m=r.positive("rail_section_height_m"), rail_depth_m=r.positive("rail_depth_m"),
            blockout_depth_m=r.number("blockout_depth_m", low=0.0), rail_mass_per_m_kg=r.positive("rail_mass_per_m_kg"),
            rail_ea_n=r.positive("rail_ea_n"), rail_tension_yield_n=r.positive("rail_tension_yield_n"),
            rail_compression_limit_n=r.positive("rail_compression_limit_n"),
            rail_pretension_n=r.number("rail_pretension_n", low=0.0),
            splice_spacing_m=r.positive("splice_spacing_m"), first_splice_x_m=r.number("first_splice_x_m", low=0.0),
            splice_slack_m=r.number("splice_slack_m", low=0.0, high=0.1),
            splice_slip_force_n=r.positive("splice_slip_force_n"), rail_ei_nm2=r.positive("rail_ei_nm2"),
            rail_plastic_moment_nm=r.positive("rail_plastic_moment_nm"),
            rail_damping_ratio=r.number("rail_damping_ratio", low=0.0, high=1.0),
            rail_friction=r.number("rail_friction", low=0.0, high=2.0), anchor_capacity_n=r.positive("anchor_capacity_n"),
            post_mass_kg=r.positive("post_mass_kg"), post_width_m=r.positive("post_width_m"),
            post_depth_m=r.positive("post_depth_m"), post_embedment_m=r.positive("post_embedment_m"),
            pivot_depth_m=r.positive("pivot_depth_m"), soil_stiffness_n_per_m=r.positive("soil_stiffness_n_per_m"),
            soil_yield_force_n=r.positive("soil_yield_force_n"),
            post_weak_axis_yield_force_n=r.positive("post_weak_axis_yield_force_n"),
            connection_capacity_n=r.positive("connection_capacity_n"),
            release_rotation_deg=r.positive("release_rotation_deg", high=90.0), source=source,
            rail_vertical=_flag(r, "rail_vertical"),
            rail_vertical_ei_nm2=r.positive("rail_vertical_ei_nm2", default=2.0e6),
            rail_vertical_plastic_moment_nm=r.positive("rail_vertical_plastic_moment_nm", default=27000.0),
            connection_pull_through_n=r.positive("connection_pull_through_n", default=float("inf")),
            connection_pull_through_travel_m=r.number("connection_pull_through_travel_m", low=0.0, high=0.1,
                                                      default=0.0),
            soil_friction_angle_deg=r.number("soil_friction_angle_deg", low=20.0, high=50.0, default=40.0),
            soil_reference_embedment_m=r.number("soil_reference_embedment_m", low=0.0, high=5.0, default=0.0),
            post_slope_h_per_v=r.number("post_slope_h_per_v", low=0.0, high=20.0, default=0.0),
            post_slope_offset_m=r.number("post_slope_offset_m", low=-0.5, high=5.0, default=0.0),
            post_strong_axis_yield_force_n=r.positive("post_strong_axis_yield_force_n", default=float("inf")),
            rail_bending_tension_interaction=_flag(r, "rail_bending_tension_interaction"),
            anchor_stiffness_n_per_m=r.positive("anchor_stiffness_n_per_m", default=float("inf")))
        if 0.0 < spec.post_slope_h_per_v and math.degrees(math.atan(1.0 / spec.post_slope_h_per_v)) >= \
                spec.soil_friction_angle_deg:
            raise r.fail("post_slope_h_per_v", f"= {spec.post_slope_h_per_v:g} is steeper than the soil's friction "
                         f"angle ({spec.soil_friction_angle_deg:g} deg): the slope itself would not stand")
        if spec.post_slope_offset_m < -0.5 * spec.post_depth_m:
            raise r.fail("post_slope_offset_m", f"= {spec.post_slope_offset_m:g} puts the slope break in front of "
                         f"the post's centre line (post_depth_m = {spec.post_depth_m:g})")
        if spec.rail_section_height_m >= spec.rail_height_m:
            raise r.fail("rail_section_height_m", f"= {spec.rail_section_height_m:g} does not fit under "
                         f"rail_height_m = {spec.rail_height_m:g}")
        if spec.pivot_depth_m >= spec.post_embedment_m:
            raise r.fail("pivot_depth_m", f"= {spec.pivot_depth_m:g} is not above the post's foot "
                         f"(post_embedment_m = {spec.post_embedment_m:g})")
        if spec.splice_slip_force_n >= spec.rail_tension_yield_n:
            raise r.fail("splice_slip_force_n", f"= {spec.splice_slip_force_n:g} is not below rail_tension_yield_n")
        if spec.rail_pretension_n >= spec.rail_tension_yield_n:
            raise r.fail("rail_pretension_n", f"= {spec.rail_pretension_n:g} is not below rail_tension_yield_n")
        return spec


def post_soil_factors(spec: GuardrailSpec) -> tuple[float, float]:
    """Factors on the soil law's stiffness and yield force: leaning back (towards the slope, if
    any) and pushed along the rail (level soil either side: embedment only). 1 for the reference
    post on level ground, which costs nothing to build."""
    reference = spec.soil_reference_embedment_m or spec.post_embedment_m
    load_height = spec.rail_centre_height_m
    along = 1.0
    if reference != spec.post_embedment_m:
        along = resistance_ratio(spec.post_embedment_m, reference, load_height, spec.soil_friction_angle_deg)
    back = along
    if spec.post_slope_h_per_v > 0.0:
        back = resistance_ratio(spec.post_embedment_m, reference, load_height, spec.soil_friction_angle_deg,
                                spec.post_slope_h_per_v, spec.post_slope_offset_m)
    return back, along


def _flag(r: FieldReader, key: str) -> bool:
    value = r.data.get(key, False)
    if not isinstance(value, bool):
        raise r.fail(key, f"= {value!r} must be true or false")
    return value


def bolt_load(elastic_on_post: np.ndarray, post_quat_xyzw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The post bolts' share of k connections' elastic forces on the posts (k, 3), given the posts'
    orientations (k, 4): the tension (the rail pulled off the post's face, whose normal is the post
    frame's +Y, towards traffic) and the shear in the face's plane; the rail pressed onto the
    blockout bears on it, not on the bolt. Returns (the bolt's force vectors (k, 3), N; their sizes (k,))."""
    x, y, z, w = np.asarray(post_quat_xyzw, float).T
    normal = np.stack([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)], axis=-1)
    along = np.einsum("ij,ij->i", elastic_on_post, normal)
    bolt = elastic_on_post - np.minimum(along, 0.0)[:, None] * normal
    return bolt, np.linalg.norm(bolt, axis=1)


def bolt_force_n(elastic_on_post: np.ndarray, post_quat_xyzw: np.ndarray) -> np.ndarray:
    """(k,) force in the post bolts (N): the sizes of bolt_load."""
    return bolt_load(elastic_on_post, post_quat_xyzw)[1]


def post_link(j: int) -> int:
    """The link of post j in the guardrail's post body (link 2j is its hinge's intermediate)."""
    return 2 * j + 1


def _pairs(rows):
    """Consecutive pairs of a sequence: the two hinge states of each post."""
    return zip(rows[0::2], rows[1::2], strict=True)


def _quat_matrices(quats_xyzw: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotation matrices from (n, 4) pybullet quaternions (x, y, z, w)."""
    x, y, z, w = np.asarray(quats_xyzw, float).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def _points_state(link_states, locals_in_link_frame: np.ndarray):
    """World positions and velocities (n, 3) of points fixed in links (given in each link frame)."""
    R = _quat_matrices([ls[5] for ls in link_states])
    origin = np.array([ls[4] for ls in link_states])
    com = np.array([ls[0] for ls in link_states])
    v = np.array([ls[6] for ls in link_states])
    w = np.array([ls[7] for ls in link_states])
    points = origin + np.einsum("nij,nj->ni", R, locals_in_link_frame)
    return points, v + np.cross(w, points - com)


def _splice_slip(stretch, s_p, u, k, pretension, slip_force, slack):
    """Splice bolts sliding in their slots (friction `slip_force`, travel +-`slack`, zero where a
    joint has no splice) in series with the axial spring: the new slip u, which only moves the
    way the force pushes it and only while |force| exceeds the friction."""
    force = pretension + k * (stretch - s_p - u)
    over = (np.abs(force) > slip_force) & (slack > 0.0)
    target = stretch - s_p - (np.sign(force) * slip_force - pretension) / k
    return np.where(over, np.clip(target, -slack, slack), u)


def _elastic_plastic(x: np.ndarray, x_p: np.ndarray, k: float, low: float, high: float):
    """Force k (x - x_p) clipped to [low, high] with return mapping; returns (force, new x_p)."""
    trial = k * (x - x_p)
    force = np.clip(trial, low, high)
    x_p = np.where(trial > high, x - high / k, np.where(trial < low, x - low / k, x_p))
    return force, x_p


class Guardrail(Hardware):
    """Rail along +X from (0, 0); traffic face at Y = 0 facing +Y; posts behind it (Y < 0)."""

    changes_state_in_step = False  # before_step reads states and queues forces only

    def __init__(self, spec: GuardrailSpec) -> None:
        self.spec = spec
        self.name = "guardrail"
        self._client = -1
        self.rail = -1
        self.post_body = -1  # one multibody holding every post (see _build_posts)
        self.post_links: tuple[int, ...] = ()  # its link of post j: post_link(j)
        self.connections: list[bool] = []  # rail still hangs on the post
        self._conn_rail_link: list[int] = []
        self._conn_post_local: list[np.ndarray] = []
        self.vehicle_box = None

    # ---- construction -------------------------------------------------------------------
    def build(self, world: World) -> None:
        c, s = world.client, self.spec
        self._client = c
        self.vehicle_id = world.vehicle_id
        self.vehicle_box = world.vehicle_box
        L = s.segment_length_m
        n = s.segments_per_span * s.spans
        J = s.joints_per_segment
        self.J = J
        n_max = 60 if J == 2 else 42  # pybullet multibodies hold at most 128 links (J per segment)
        if n > n_max:
            raise InputError(f"{s.source}: spans x segments_per_span = {n} rail segments; at most {n_max} fit one "
                             f"pybullet multibody with {J} joints a segment (use fewer spans or segments_per_span = 1)")
        self.n_segments = n
        m_seg = s.rail_mass_per_m_kg * L
        self.y_c = -0.5 * s.rail_depth_m  # rail centre line
        z_c = s.rail_centre_height_m
        # Each segment: a box from its hinge to the next, and a vertical cylinder of the rail's depth
        # at its hinge. At a kink the boxes' corners lie on the cylinder, so the traffic face stays
        # smooth in plan (a chain of capsules). Square, overlapping box ends would leave a
        # corner standing proud at every kink that turns back towards traffic: the pickup's bumper
        # strikes that end face head-on (0.4-0.5 MN along X at 0.28 s, MASH 3-11 with 0.89 m
        # deflection) and the car snags (ORA_x 26 g, exit 26 km/h).
        h = s.rail_section_height_m
        seg_shape = pb.createCollisionShapeArray(
            [pb.GEOM_BOX, pb.GEOM_CYLINDER], halfExtents=[(0.5 * L, 0.5 * s.rail_depth_m, 0.5 * h), (0.0, 0.0, 0.0)],
            radii=[0.0, 0.5 * s.rail_depth_m], lengths=[0.0, h], collisionFramePositions=[(0.5 * L, 0.0, 0.0), (0.0, 0.0, 0.0)],
            physicsClientId=c)
        masses, shapes, positions, parents, types, axes, inertial = [], [], [], [], [], [], []
        # Per segment: slider (axial), plan hinge (about Z) and, with rail_vertical, a vertical hinge
        # about the plan-rotated Y on a light intermediate link (taken from the slider's mass).
        m_link = 0.01 * m_seg if J == 3 else 0.0
        for k in range(n):
            masses += [SLIDER_MASS_FRACTION * m_seg - m_link] + [m_link] * (J - 2) + [(1 - SLIDER_MASS_FRACTION) * m_seg]
            shapes += [-1] * (J - 1) + [seg_shape]
            positions += [(0.0 if k == 0 else L, 0.0, 0.0)] + [(0.0, 0.0, 0.0)] * (J - 1)
            parents += [J * k + i for i in range(J)]
            types += [pb.JOINT_PRISMATIC] + [pb.JOINT_REVOLUTE] * (J - 1)
            axes += [(1, 0, 0), (0, 0, 1), (0, 1, 0)][:J]
            inertial += [(0.0, 0.0, 0.0)] * (J - 1) + [(0.5 * L, 0.0, 0.0)]
        self.rail = pb.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, basePosition=(0.0, self.y_c, z_c), linkMasses=masses,
            linkCollisionShapeIndices=shapes, linkVisualShapeIndices=[-1] * (J * n), linkPositions=positions,
            linkOrientations=[(0, 0, 0, 1)] * (J * n), linkInertialFramePositions=inertial,
            linkInertialFrameOrientations=[(0, 0, 0, 1)] * (J * n), linkParentIndices=parents, linkJointTypes=types,
            linkJointAxis=axes, physicsClientId=c)
        world.no_damping(self.rail)
        seg_inertia = (1 - SLIDER_MASS_FRACTION) * m_seg * L * L / 12.0
        for k in range(n):
            seg = self._segment_link(k)
            # Inertia in a call of its own: pybullet misroutes it when combined with other fields.
            for link in range(J * k, seg):
                pb.changeDynamics(self.rail, link, localInertiaDiagonal=[1e-3, 1e-3, 1e-3], physicsClientId=c)
            pb.changeDynamics(self.rail, seg, localInertiaDiagonal=[1e-2, seg_inertia, seg_inertia],
                              physicsClientId=c)
            for link in range(J * k, seg + 1):
                pb.changeDynamics(self.rail, link, maxJointVelocity=500.0, physicsClientId=c)
            pb.changeDynamics(self.rail, seg, lateralFriction=s.rail_friction, restitution=0.0,
                              physicsClientId=c)
        pb.setJointMotorControlArray(self.rail, range(J * n), pb.VELOCITY_CONTROL, forces=[0.0] * (J * n),
                                     physicsClientId=c)
        if J == 2:
            # Without vertical hinges every joint moves the rail in its horizontal plane: it keeps
            # its height, h - section height above the ground, and cannot touch it. Its segments'
            # collision pairs with the ground plane (which overlaps every box's bounding box)
            # would cost a narrowphase test each a step for no contact.
            for k in range(n):
                pb.setCollisionFilterPair(self.rail, world.ground_id, self._segment_link(k), -1, 0, physicsClientId=c)
        # createConstraint frames are relative to the link's centre of mass (segment middle).
        self.anchor = pb.createConstraint(self.rail, self._segment_link(n - 1), -1, -1, pb.JOINT_POINT2POINT, (0, 0, 0), (0.5 * L, 0, 0),
                                          (n * L, self.y_c, z_c), physicsClientId=c)
        pb.changeConstraint(self.anchor, maxForce=s.anchor_capacity_n, physicsClientId=c)
        self.k_ax = s.rail_ea_n / L
        self.k_b = s.rail_ei_nm2 / L
        self.k_v = s.rail_vertical_ei_nm2 / L
        self._check_axial_stability(world.dt_s, m_seg)
        m_half = 0.5 * m_seg
        self.c_ax = 2 * s.rail_damping_ratio * np.sqrt(self.k_ax * m_half)
        # joint 0 is the upstream anchorage: the first segment's axial spring in series with the
        # anchorage's give, yielding at the weaker of the rail and the anchorage
        self.k_anchor = 1.0 / (1.0 / self.k_ax + 1.0 / s.anchor_stiffness_n_per_m)
        self.c_anchor = 2 * s.rail_damping_ratio * np.sqrt(self.k_anchor * m_half)
        self.anchor_yield_n = min(s.rail_tension_yield_n, s.anchor_capacity_n)
        self.anchor_plastic_j = 0.0
        self.c_b = 2 * s.rail_damping_ratio * np.sqrt(self.k_b * seg_inertia)
        self.c_v = 2 * s.rail_damping_ratio * np.sqrt(self.k_v * seg_inertia)
        self.s_p = np.zeros(n)
        self.splice_u = np.zeros(n)  # splice bolt slip at each axial joint
        self.splice_slack = np.zeros(n)
        x = s.first_splice_x_m
        while x < s.length_m - 0.5 * L:
            j = int(round(x / L))  # joint j joins segment j to segment j - 1 (j = 0: the anchor)
            if 0 < j < n:
                self.splice_slack[j] = s.splice_slack_m
            x += s.splice_spacing_m
        self.th_p = np.zeros(n)
        self.phi_p = np.zeros(n)  # plastic vertical bending (rail_vertical only)
        self.interaction_f = s.rail_flange_fraction if s.rail_bending_tension_interaction else -1.0
        self._build_posts(world, z_c)
        self.rail_plastic_j = 0.0
        self.splice_slip_j = 0.0
        self.rail_damping_j = 0.0
        self.post_plastic_j = 0.0
        self.post_damping_j = 0.0
        self.connection_slip_j = 0.0
        self.connection_damping_j = 0.0
        self.connection_release_j = 0.0  # elastic energy of the connections let go
        self.bolt_force_max_n = 0.0  # largest post bolt force (tension and shear), vertical rail
        self.max_deflection_m = 0.0
        self.max_deflection_x_m = 0.0
        self.deflection_now_m = 0.0  # the traffic face's largest deflection at the last tracking
        self.working_width_m = 0.0
        self.anchor_force_max_n = 0.0
        self.rail_rise_max_m = 0.0  # largest up / down displacement of the rail's face centre line
        self.rail_drop_max_m = 0.0
        self._step = 0
        self._dt = world.dt_s
        self._rail_joints = list(range(J * n))
        # only the segments and the posts carry shapes: the readout reads those links alone
        world.readout.contact_links(self.rail, tuple(self._segment_link(k) for k in range(n)))
        world.readout.contact_links(self.post_body, self.post_links)
        self.self_colliding_bodies = (self.post_body,)
        self._potential0 = self._potential()

    def _segment_link(self, k: int) -> int:
        """Link index of rail segment k (the last of its J links, which carries the shape)."""
        return self.J * k + self.J - 1

    def _check_axial_stability(self, dt_s: float, m_seg: float) -> None:
        """The axial springs are explicit: the chain's highest mode, 2 sqrt(k_ax / m) with m the
        half-segment bodies (slider, segment), must satisfy omega dt < 2 or the rail blows up
        (measured: 0.476 m segments at 1e-4 s, omega dt = 3.0, gained 46 MJ in 0.6 s; 0.95 m
        segments, omega dt = 1.5, hold). Refused with the dt that would work."""
        s = self.spec
        omega = 2.0 * np.sqrt(self.k_ax / (SLIDER_MASS_FRACTION * m_seg))
        if omega * dt_s >= AXIAL_STABILITY_LIMIT:
            raise InputError(
                f"{s.source}: rail segments of post_spacing_m / segments_per_span = {s.segment_length_m:.3g} m "
                f"(rail_ea_n = {s.rail_ea_n:g}) are unstable at dt = {dt_s:g} s (axial mode {omega:.0f} rad/s); "
                f"use --set sim.dt_s={0.9 * AXIAL_STABILITY_LIMIT / omega:.1e} or fewer segments_per_span")

    def _build_posts(self, world: World, z_c: float) -> None:
        c, s = world.client, self.spec
        self.y_post = -s.rail_depth_m - s.blockout_depth_m - 0.5 * s.post_depth_m
        top = s.rail_height_m
        half = (0.5 * s.post_width_m, 0.5 * s.post_depth_m, 0.5 * (top + s.post_embedment_m))
        zc_local = 0.5 * (top - s.post_embedment_m) + s.pivot_depth_m  # box centre above the pivot
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, collisionFramePosition=(0, 0, zc_local),
                                        physicsClientId=c)
        self.lever_m = z_c + s.pivot_depth_m
        back, along = post_soil_factors(s)
        self.soil_factor_back, self.soil_factor_along = back, along
        self.k_rot = s.soil_stiffness_n_per_m * back * self.lever_m**2
        # Yield moments about the pivot: leaning back the soil fails first (the strong axis holds
        # more, see the data files); leaning downstream the post's weak axis yields first.
        yield_back = min(s.soil_yield_force_n * back, s.post_strong_axis_yield_force_n)
        yield_along = min(s.soil_yield_force_n * along, s.post_weak_axis_yield_force_n)
        self.soil_yield_back_n = yield_back
        self.m_yield = np.array([yield_back, yield_along]) * self.lever_m
        length = top + s.post_embedment_m
        i_post = s.post_mass_kg * (length**2 / 12.0 + zc_local**2)  # about the pivot
        self.c_rot = 2 * s.rail_damping_ratio * np.sqrt(self.k_rot * i_post)
        self.post_x = [j * s.post_spacing_m for j in range(1, s.spans)]
        # All posts are links of one fixed-base multibody, each on two hinges at its pivot: lean
        # back (about X, away from traffic) and lean downstream (about Y, when a wheel or bumper
        # pushes the post along the rail). With the base fixed the posts' dynamics are independent
        # (the mass matrix is block diagonal), and one joint read, one torque call and one link
        # read serve every post. Post j is links 2j (hinge, massless intermediate) and 2j + 1
        # (the post). The posts collide with each other as separate bodies would (self-collision
        # on: a post laid over strikes its neighbour at close spacing); a post and its own
        # intermediate link have no shape to collide. The rail's
        # 60 segments at most bound the posts to 59: 118 links, within pybullet's 128.
        n_posts = len(self.post_x)
        self.post_links = tuple(post_link(j) for j in range(n_posts))
        self._post_joints = list(range(2 * n_posts))
        self.post_body = pb.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, basePosition=(0.0, self.y_post, -s.pivot_depth_m),
            linkMasses=[0.05, s.post_mass_kg] * n_posts, linkCollisionShapeIndices=[-1, shape] * n_posts,
            linkVisualShapeIndices=[-1] * (2 * n_posts),
            linkPositions=[p for x in self.post_x for p in ((x, 0.0, 0.0), (0.0, 0.0, 0.0))],
            linkOrientations=[(0, 0, 0, 1)] * (2 * n_posts),
            linkInertialFramePositions=[(0, 0, 0), (0, 0, zc_local)] * n_posts,
            linkInertialFrameOrientations=[(0, 0, 0, 1)] * (2 * n_posts),
            linkParentIndices=[i for j in range(n_posts) for i in (0, 2 * j + 1)],
            linkJointTypes=[pb.JOINT_REVOLUTE] * (2 * n_posts), linkJointAxis=[(1, 0, 0), (0, 1, 0)] * n_posts,
            flags=pb.URDF_USE_SELF_COLLISION, physicsClientId=c)
        world.no_damping(self.post_body)
        pb.setJointMotorControlArray(self.post_body, self._post_joints, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * (2 * n_posts), physicsClientId=c)
        for j, x in enumerate(self.post_x):
            link = post_link(j)
            pb.changeDynamics(self.post_body, link - 1, localInertiaDiagonal=[1e-3] * 3, physicsClientId=c)
            pb.changeDynamics(self.post_body, link, lateralFriction=0.3, restitution=0.0, physicsClientId=c)
            # Each pair call gives every collider of both bodies a new broadphase proxy, and the
            # proxies' history orders the pairs pybullet solves: fewer or reordered calls (collision
            # groups, only the links with a shape) move the figures at roundoff (docs/performance.md).
            pb.setCollisionFilterPair(self.post_body, world.ground_id, link, -1, 0, physicsClientId=c)
            for rail_link in range(self.J * self.n_segments):
                pb.setCollisionFilterPair(self.post_body, self.rail, link, rail_link, 0, physicsClientId=c)
            # Hang the rail on the post: the rail's back face at the post's position.
            k = int(round(x / s.segment_length_m))
            world_point = np.array([x, -s.rail_depth_m, z_c])
            self.connections.append(True)
            self._conn_rail_link.append(self._segment_link(k))
            self._conn_post_local.append(world_point - np.array([x, self.y_post, -s.pivot_depth_m]))
        self._conn_rail_links = tuple(self._conn_rail_link)
        self._post_links_list = list(self.post_links)
        self._post_links_arr = np.array(self.post_links, dtype=np.int64)
        self._conn_slip = np.zeros((n_posts, 3))
        self._conn_force = np.zeros(n_posts)
        self._conn_elastic_n = np.zeros(n_posts)  # |elastic force| of each connection at its last update
        self._bolt_travel_m = np.zeros(n_posts)  # how far each post bolt's head has pulled through
        self._conn_post_local_arr = np.array(self._conn_post_local).reshape(-1, 3)
        self._conn_rail_offset = np.array([0.0, -0.5 * s.rail_depth_m, 0.0])  # the rail's back face
        m_eff = i_post / self.lever_m**2
        self.c_conn = 2 * s.rail_damping_ratio * np.sqrt(CONNECTION_STIFFNESS_N_PER_M * m_eff)
        n = n_posts
        self.post_th_p = np.zeros((n, 2))  # plastic rotation: back (about X), downstream (about Y)
        self.post_released_s: list[float | None] = [None] * n
        self.post_max_rotation = np.zeros(n)

    # ---- per step ----------------------------------------------------------------------
    def before_step(self, world: World, time_s: float) -> None:
        c, s, dt = world.client, self.spec, world.dt_s
        n, J = self.n_segments, self.J
        js = pb.getJointStates(self.rail, self._rail_joints, physicsClientId=c)
        q = np.fromiter(map(_POSITION, js), float, J * n)
        qd = np.fromiter(map(_RATE, js), float, J * n)
        forces = np.empty(J * n)
        # joint 0, the upstream anchorage, by the same law with its own axial spring and limit
        # (the plan bending limit at the anchor is the rail's, without the tension interaction)
        s_p0 = float(self.s_p[0])
        slip0, plastic0, damping0, plastic_v0, damping_v0 = rail_joint_laws(
            q[:J], qd[:J], J, self.s_p[:1], self.th_p[:1], self.phi_p[:1], self.splice_u[:1], self.splice_slack[:1],
            self.k_anchor, self.k_b, self.k_v, self.c_anchor, self.c_b, self.c_v, s.rail_pretension_n,
            s.splice_slip_force_n, s.rail_compression_limit_n, self.anchor_yield_n, s.rail_plastic_moment_nm,
            s.rail_vertical_plastic_moment_nm, forces[:J], -1.0)
        anchor_work = 0.0
        if s.anchor_capacity_n < s.rail_tension_yield_n and self.s_p[0] > s_p0:  # the anchorage gives, not the rail
            anchor_work = self.anchor_yield_n * (float(self.s_p[0]) - s_p0)
        self.anchor_plastic_j += anchor_work
        slip, plastic, damping, plastic_v, damping_v = rail_joint_laws(
            q[J:], qd[J:], J, self.s_p[1:], self.th_p[1:], self.phi_p[1:], self.splice_u[1:], self.splice_slack[1:],
            self.k_ax, self.k_b, self.k_v, self.c_ax, self.c_b, self.c_v, s.rail_pretension_n,
            s.splice_slip_force_n, s.rail_compression_limit_n, s.rail_tension_yield_n, s.rail_plastic_moment_nm,
            s.rail_vertical_plastic_moment_nm, forces[J:], self.interaction_f)
        slip, plastic, damping = slip + slip0, plastic + plastic0 - anchor_work, damping + damping0
        plastic_v, damping_v = plastic_v + plastic_v0, damping_v + damping_v0
        self.splice_slip_j += s.splice_slip_force_n * slip
        self.rail_plastic_j += plastic
        self.rail_damping_j += damping * dt
        if J == 3:
            self.rail_plastic_j += plastic_v
            self.rail_damping_j += damping_v * dt
        pb.setJointMotorControlArray(self.rail, self._rail_joints, pb.TORQUE_CONTROL, forces=forces.tolist(),
                                     physicsClientId=c)
        self._posts_step(c, dt, time_s, world.readout)
        self._step += 1
        if self._step % 10 == 1:
            self._track_deflection(c, world.readout)

    def _posts_step(self, c: int, dt: float, time_s: float, readout) -> None:
        s = self.spec
        # per post: back hinge angle and rate, then the downstream hinge's (joints 2j, 2j + 1)
        flat = np.fromiter(chain.from_iterable(map(_POSITION_RATE, pb.getJointStates(
            self.post_body, self._post_joints, physicsClientId=c))), float, 2 * len(self._post_joints))
        # rot[:, 0]: leaning back (towards -Y) is th < 0 about X; rot[:, 1]: downstream about Y.
        n = len(self.post_links)
        rot, rate, torque = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
        post_joint_arrays(flat, rot, rate)
        plastic, damping = post_soil_laws(rot, rate, self.post_th_p, self.k_rot, self.m_yield, self.c_rot, torque)
        self.post_plastic_j += plastic
        self.post_damping_j += damping * dt
        # Joint torques last one step (pybullet clears them after each): all zero needs no call.
        if torque.any():
            torque[:, 1] *= -1.0
            pb.setJointMotorControlArray(self.post_body, self._post_joints, pb.TORQUE_CONTROL,
                                         forces=torque.ravel().tolist(), physicsClientId=c)
        tilt, moving = np.empty(n), np.empty(n, dtype=np.bool_)
        self.post_rotation_now_rad = float(post_tilt(rot, rate, self.post_max_rotation, tilt, moving))
        if self.J == 2:
            # The plan-only rail cannot follow a post down: it lets go at a tilt instead.
            release = np.radians(s.release_rotation_deg)
            for j in np.flatnonzero(tilt >= release):
                if self.connections[j]:
                    self._release(j, time_s)
        self._connection_forces(c, moving, readout, time_s)

    def _release(self, j: int, time_s: float) -> None:
        """The rail lets go of post j: the connection spring's elastic energy goes with it."""
        self.connections[j] = False
        self.post_released_s[j] = time_s
        self.connection_release_j += 0.5 * self._conn_elastic_n[j] ** 2 / CONNECTION_STIFFNESS_N_PER_M

    def _connection_points(self, c: int, active: list[int]):
        """World positions and velocities (k, 3) of the rail and post ends of active connections.
        Measured: without computeForwardKinematics the rail's link states here are those of the
        previous step (1.5 mm behind at 11-15 m/s and 1e-4 s) while the posts' are current to
        2e-5 m, so the connection spring sees the rail one step late. Reading both with forward
        kinematics moved the MASH 3-11 figures by < 0.5 % (ledger residual 0.9 -> 1.2 %), as does
        halving dt, so the cheaper read stays."""
        links = [self._conn_rail_link[j] for j in active]
        rail = pb.getLinkStates(self.rail, links, computeLinkVelocity=1, physicsClientId=c)
        posts = pb.getLinkStates(self.post_body, [self.post_links[j] for j in active], computeLinkVelocity=1,
                                 physicsClientId=c)
        offset = np.array([0.0, -0.5 * self.spec.rail_depth_m, 0.0])
        p_rail, v_rail = _points_state(rail, np.broadcast_to(offset, (len(active), 3)))
        p_post, v_post = _points_state(posts, np.array([self._conn_post_local[j] for j in active]))
        return p_rail, v_rail, p_post, v_post

    def _connection_forces(self, c: int, post_moving: np.ndarray, readout, time_s: float) -> None:
        # Connections whose post and rail point are both still and that carry no force need no
        # update (most of a long rail during a local impact): skipping them is exact. The rail's
        # connection links are read in one call, and only when a connection still hangs.
        if not any(self.connections):
            return
        rail_all = pack_link_states(readout.rows(self.rail, self._conn_rail_links))
        active_idx = active_connections(np.array(self.connections), post_moving, self._conn_force, rail_all)
        if not active_idx.size:
            return
        posts = pack_link_states(readout.rows(self.post_body, tuple(self._post_links_arr[active_idx].tolist())))
        force, p_post, p_rail, elastic, slip_work, damping = connection_update(
            active_idx, rail_all, self._conn_rail_offset, posts, self._conn_post_local_arr, self._conn_slip,
            self._conn_force, self._conn_elastic_n, CONNECTION_STIFFNESS_N_PER_M, self.spec.connection_capacity_n,
            self.c_conn)
        if slip_work >= 0.0:
            self.connection_slip_j += slip_work
        self.connection_damping_j += damping * self._dt
        if self.J == 3:
            active = active_idx.tolist()
            self._pull_through(active, elastic, self._conn_slip[active], force, posts[:, LS_QUAT:LS_QUAT + 4], time_s)
        # pybullet has no batched external force: two calls a connection, arguments prepared once
        apply, world_frame, post_body, rail = pb.applyExternalForce, pb.WORLD_FRAME, self.post_body, self.rail
        for j, f, p_p, p_r in zip(active_idx.tolist(), force.tolist(), p_post.tolist(), p_rail.tolist(), strict=True):
            apply(post_body, self._post_links_list[j], f, p_p, world_frame, physicsClientId=c)
            apply(rail, self._conn_rail_link[j], [-f[0], -f[1], -f[2]], p_r, world_frame, physicsClientId=c)

    def _pull_through(self, active: list[int], elastic: np.ndarray, slip: np.ndarray, force: np.ndarray,
                      post_quats: np.ndarray, time_s: float) -> None:
        """The post bolts of the vertical rail: a bolt loaded to its pull-through load pulls its head
        through the rail's slot at that load (return mapping of the bolt's share, the travel booked as
        connection slip), and the rail lets go of the post once the head has travelled
        `connection_pull_through_travel_m`. `elastic`, `force` (on the posts) and `slip` of the
        active connections are updated in place."""
        s = self.spec
        bolt, size = bolt_load(elastic, post_quats)
        self.bolt_force_max_n = max(self.bolt_force_max_n, float(size.max()))
        over = np.flatnonzero(size >= s.connection_pull_through_n)
        if not over.size:
            return
        k_c = CONNECTION_STIFFNESS_N_PER_M
        for k in over.tolist():
            j = active[k]
            excess = bolt[k] * (1.0 - s.connection_pull_through_n / size[k])
            moved = float(np.linalg.norm(excess)) / k_c
            self.connection_slip_j += s.connection_pull_through_n * moved
            self._bolt_travel_m[j] += moved
            slip[k] += excess / k_c
            elastic[k] -= excess
            force[k] -= excess
            self._conn_slip[j] = slip[k]
            self._conn_elastic_n[j] = float(np.linalg.norm(elastic[k]))
            if self._bolt_travel_m[j] >= s.connection_pull_through_travel_m:
                self._release(j, time_s)
                force[k] = 0.0

    def _track_deflection(self, c: int, readout) -> None:
        s = self.spec
        n = self.n_segments
        states = readout.rows(self.rail, tuple(self._segment_link(k) for k in range(n)))
        L = s.segment_length_m
        # Two points of each segment's traffic face (its hinge and its middle), segment by
        # segment; the batched matmul multiplies each 3x3 as `R @ v` does.
        R = np.array([pb.getMatrixFromQuaternion(ls[5]) for ls in states]).reshape(-1, 1, 3, 3)
        origin = np.array([ls[4] for ls in states]).reshape(-1, 1, 3)
        local = np.array([[0.0, 0.5 * s.rail_depth_m, 0.0], [0.5 * L, 0.5 * s.rail_depth_m, 0.0]])
        face = (origin + (R @ local[:, :, None])[..., 0]).reshape(-1, 3)
        rise = face[:, 2] - s.rail_centre_height_m
        self.rail_rise_max_m = max(self.rail_rise_max_m, float(rise.max()))
        self.rail_drop_max_m = max(self.rail_drop_max_m, float(-rise.min()))
        k = int(np.argmin(face[:, 1]))
        self.deflection_now_m = max(0.0, float(-face[k, 1]))
        if -face[k, 1] > self.max_deflection_m:
            self.max_deflection_m = float(-face[k, 1])
            self.max_deflection_x_m = float(face[k, 0])
        reach = -face[:, 1].min() + s.rail_depth_m
        if self.post_links:
            posts = readout.rows(self.post_body, self.post_links)
            R_post = np.array([pb.getMatrixFromQuaternion(ls[5]) for ls in posts]).reshape(-1, 3, 3)
            top = np.array([ls[4] for ls in posts]) + R_post @ np.array(
                [0.0, -0.5 * s.post_depth_m, s.pivot_depth_m + s.rail_height_m])
            reach = max(reach, (-top[:, 1]).max())
        if self.vehicle_box is not None:
            centre, half = self.vehicle_box
            pos, orn, _, _ = readout.base(self.vehicle_id)
            R = np.asarray(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
            signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
            corners = np.asarray(pos) + (centre + signs * half) @ R.T
            reach = max(reach, float(-corners[:, 1].min()))
        self.working_width_m = max(self.working_width_m, reach)
        force = np.asarray(pb.getConstraintState(self.anchor, physicsClientId=c))
        self.anchor_force_max_n = max(self.anchor_force_max_n, float(np.linalg.norm(force[:3])))

    # ---- energy and response -----------------------------------------------------------
    def body_ids(self) -> list[int]:
        return [self.rail, self.post_body]

    def _potential(self) -> float:
        c = self._client
        e = 0.0
        for body in self.body_ids():
            nj = pb.getNumJoints(body, physicsClientId=c)
            for ls, link in zip(pb.getLinkStates(body, range(nj), physicsClientId=c), range(nj), strict=True):
                e += pb.getDynamicsInfo(body, link, physicsClientId=c)[0] * G0 * ls[0][2]
        return e

    def stored_energy_j(self) -> float:
        c, s = self._client, self.spec
        kinetic = 0.0
        for body in self.body_ids():
            nj = pb.getNumJoints(body, physicsClientId=c)
            states = pb.getLinkStates(body, range(nj), computeLinkVelocity=1, physicsClientId=c)
            for link, ls in enumerate(states):
                info = pb.getDynamicsInfo(body, link, physicsClientId=c)
                R = np.asarray(pb.getMatrixFromQuaternion(ls[1])).reshape(3, 3)
                w = R.T @ np.asarray(ls[7])
                kinetic += 0.5 * info[0] * float(np.dot(ls[6], ls[6])) + 0.5 * float(w @ (np.asarray(info[2]) * w))
        n, J = self.n_segments, self.J
        js = pb.getJointStates(self.rail, range(J * n), physicsClientId=c)
        q = np.array([j[0] for j in js])
        k = np.full(n, self.k_ax)
        k[0] = self.k_anchor
        t_el = k * (q[0::J] - self.splice_u - self.s_p)
        elastic = float(np.sum(0.5 * t_el**2 / k + s.rail_pretension_n * (q[0::J] - self.splice_u - self.s_p)))
        elastic += float(np.sum(0.5 * self.k_b * (q[1::J] - self.th_p) ** 2))
        if J == 3:
            elastic += float(np.sum(0.5 * self.k_v * (q[2::3] - self.phi_p) ** 2))
        for j, post_js in enumerate(_pairs(pb.getJointStates(self.post_body, self._post_joints, physicsClientId=c))):
            rot = np.array([-post_js[0][0], post_js[1][0]])
            elastic += 0.5 * self.k_rot * float(np.sum((rot - self.post_th_p[j]) ** 2))
        elastic += self._connection_elastic_j(c)
        return kinetic + elastic + self._potential() - self._potential0

    def _connection_elastic_j(self, c: int) -> float:
        active = [j for j, on in enumerate(self.connections) if on]
        if not active:
            return 0.0
        p_rail, _, p_post, _ = self._connection_points(c, active)
        stretch = p_rail - p_post - self._conn_slip[active]
        return 0.5 * CONNECTION_STIFFNESS_N_PER_M * float(np.sum(stretch**2))

    def absorbed_energy_j(self) -> dict[str, float]:
        return {"rail_plastic": self.rail_plastic_j, "rail_damping": self.rail_damping_j, "splice_slip": self.splice_slip_j, "anchor_plastic": self.anchor_plastic_j,
                "post_soil_plastic": self.post_plastic_j, "post_damping": self.post_damping_j,
                "connection_slip": self.connection_slip_j, "connection_damping": self.connection_damping_j,
                "connection_release": self.connection_release_j}

    def history_sample(self) -> dict[str, float]:
        """The response now, for its time history: the traffic face's largest deflection (m,
        tracked every 10 steps), the largest post tilt (deg) and the posts released so far."""
        return {"rail_deflection_m": self.deflection_now_m,
                "post_rotation_deg": float(np.degrees(getattr(self, "post_rotation_now_rad", 0.0))),
                "posts_released": float(sum(t is not None for t in self.post_released_s))}

    def response(self) -> dict[str, object]:
        yielded = [i for i, p in enumerate(self.post_th_p) if np.max(np.abs(p)) > 1e-4]
        released = [i for i, t in enumerate(self.post_released_s) if t is not None]
        return {
            "type": "guardrail",
            "dynamic_deflection_m": self.max_deflection_m,
            "deflection_at_x_m": self.max_deflection_x_m,
            "working_width_m": self.working_width_m,
            "posts_yielded": [f"post{i + 1}@{self.post_x[i]:.2f}m" for i in yielded],
            "posts_released": [f"post{i + 1}@{self.post_x[i]:.2f}m" for i in released],
            "max_post_rotation_deg": float(np.degrees(self.post_max_rotation.max())) if len(self.post_links) else 0.0,
            "rail_segments_yielded_bending": int(np.sum(np.abs(self.th_p) > 1e-6)),
            "rail_segments_yielded_vertical": int(np.sum(np.abs(self.phi_p) > 1e-6)),
            "post_bolt_force_max_n": self.bolt_force_max_n,
            "rail_rise_max_m": self.rail_rise_max_m,
            "rail_drop_max_m": self.rail_drop_max_m,
            # Net plastic axial set: stretched past the tension yield (+) or buckled (-).
            "rail_segments_yielded_tension": int(np.sum(self.s_p > 1e-7)),
            "rail_segments_buckled": int(np.sum(self.s_p < -1e-7)),
            "splices": int(np.sum(self.splice_slack > 0.0)),
            "splices_at_full_slip": int(np.sum((self.splice_slack > 0.0) & (np.abs(self.splice_u) >= self.splice_slack - 1e-9))),
            "splice_slip_max_m": float(np.max(np.abs(self.splice_u))) if len(self.splice_u) else 0.0,
            "anchor_force_max_n": self.anchor_force_max_n,
            "post_soil_factor": self.soil_factor_back,
            "post_soil_yield_n": self.soil_yield_back_n,
        }


def _place(spec: GuardrailSpec, vehicle, preset, hw_name: str):
    return redirective_placement(spec.length_m, vehicle, preset, hw_name)


HARDWARE_TYPE = HardwareType(
    kind="guardrail", spec=GuardrailSpec, device=Guardrail, build=Guardrail, place=_place,
    tolerance_class="barrier",
    # the stiff rail chain needs 1e-4 s (explicit axial springs)
    dt_s=1e-4,
    aliases=(("guardrail", "guardrail-mgs"), ("mgs", "guardrail-mgs"), ("g4-1s", "guardrail-g4-1s")),
    post_impact=guardrail_post_impact, post_impact_keys=POST_IMPACT_KEYS,
)
