"""Breakaway sign support: a post with its sign panel on a base that holds it, then lets it go.

The post (box, mass m_post) carries the panel (box, mass m_panel) on a fixed link at its top. Its
base is held to the ground stub by ONE hold-and-release law (`BaseLaw`), parameterised for the two
kinds of published breakaway base:

- slip base (`slip_force_n` or a `[slip_base]` bolted-joint table, `release_slip_m`): rigid until
  the horizontal force reaches the clamping-friction capacity F_slip, then it slides at F_slip and
  lets go once it has slid `release_slip_m` (the bolts leave their slots). Rigid is a pybullet
  point-to-point constraint with maxForce = F_slip: a rigid weld would spike on first contact
  and, if released on force, trip at once (issue 5 pitfalls); saturated, it slides instead.
- frangible base (`[frangible_base]`: coupler, transformer base, weakened post section): elastic,
  a spring of `stiffness_n_per_m` at the base point (explicit force, so the force rises over the
  loading time and a force threshold means something), holding up to `fracture_force_n`; with
  `fracture_energy_j` = 0 it fractures there (brittle), with E_f > 0 it holds at the fracture
  force (tearing) until it has absorbed E_f; with `fracture_impulse_ns` > 0 it also fractures once
  the impulse it transmitted reaches that (the AASHTO 1975 breakaway criterion was a momentum
  change of 4895 N s, couplers such as Pole-Safe were rated against it). The elastic energy in
  the spring at fracture is lost with it (the force vanishes): it is booked, with any tearing
  work, as the base's `fracture` energy.

Either way the base is a pin: it carries shear, not moment. (A fixed constraint's maxForce also
limits its angular rows, numerically, as N m: the base resisted up to F_slip x 1 m, 31 kN m for
the SS-118 base, where a clamped plate lifts at about the clamp force times the bolt pattern's
lever, 51 kN x 0.05-0.1 m; the pin is the nearer bound.) The release state (which part, when,
what triggered it, the energy and impulse it took, its peak force) is in `response()["release"]`.

With `plastic_moment_nm` > 0 the post bends at `hinge_height_m` (where the bumper loads it): two
revolute joints there (about Y, then X) driven by velocity motors held at 0 with their torque
limited to M_p, a rigid-plastic hinge whose work |tau omega| dt is booked as `post_hinge`. The
friction work of a sliding base is integrated from the constraint's force and the base point's
velocity. After release the post and panel fly and fall; once they have separated from the vehicle
(the first step with no contact between them, `separated_s`: the primary impact is over), any
contact with the vehicle at or above `windshield_height_m` is a secondary impact (roof /
windshield): the contact points and steps (`secondary_impacts`), the first, the largest normal
force of the strike in one step, summed over its contact points (`secondary_peak_force_n`), and the
normal impulse summed over all of them (`secondary_impulse_ns`, N s).

Secondary contacts are compliant where the vehicle has a `[roof]` (vehicle_spec.RoofSpec): once the
released support has separated from the vehicle (a step with no contact point between them), its
links get pybullet's per-link contact stiffness k = the roof's platen-test secant stiffness and
damping c = 2 zeta sqrt(k m_support) (`changeDynamics(contactStiffness, contactDamping)`). Bullet
combines the two bodies of a contact in series, 1 / (1 / k_a + 1 / k_b), and sums their damping;
the vehicle's body keeps its default (rigid: BT_LARGE_FLOAT; 0.1 N s/m), so every later contact of
the support (roof, windshield, hood, ground) is the spring-damper k, c, per contact point (a face
lying flat on a face makes 4 points, 4 k), solved implicitly: the peak force is bounded,
v sqrt(k m) undamped, and converges under dt refinement, where a rigid contact's one-step force is
impulse / dt. The support is taken rigid against the roof (its tube wall and panel stiffer than the
roof's secant). The primary impact (the bumper and front on the support until it flies free) keeps
the rigid contact. Without a `[roof]` the strike is rigid-on-rigid and its one-step force scales
with 1 / dt (no physical peak; the impulse is then its measure).

A frangible base may stand on a `[foundation]` in soil (`sign_foundation.py`): a block below
grade tilting about a pivot against an elastic-plastic soil moment; the base spring then joins
the post to the block's top instead of the fixed stub (the two in series), and the block's motion,
soil energy and plastic work (`foundation_soil`) enter the ledger.

The slip force is either given (`slip_force_n`) or derived from the bolted joint in a
`[slip_base]` table: each bolt's clamp force from its installation torque, T = K F d (K the nut
factor), and the friction of every interface the clamp force passes through. The top plate slides
both on the bottom plate and under the washers of the bolts (which stay with one plate or the
other), so a plain slip base has two sliding interfaces in series with the same clamp force:
F_slip = interfaces x mu x n_bolts x T / (K d).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from plumbing.constants import G0
from vehicle.datafile import FieldReader
from vehicle.impact._pybullet import pb
from vehicle.impact.hardware.base import Hardware, HardwareType
from vehicle.impact.hardware.sign_foundation import Foundation, FoundationLaw
from vehicle.impact.placement import end_on_placement
from vehicle.impact.world import World


@dataclass(frozen=True)
class BaseLaw:
    """Static hold-and-release law of the base (see the module doc).

    Horizontal: rigid (stiffness 0) or elastic (k) up to `yield_force_n`, then it slides / tears
    at that force; released at the first of: slide >= `release_slide_m` (0 = on reaching the
    force), absorbed energy >= `release_energy_j` (> 0 only), transmitted impulse >=
    `release_impulse_ns` (> 0 only). Vertical: the same spring, elastic, carrying the weight."""

    part: str  # "slip_base" or "frangible_base": the released part, also its ledger entry's prefix
    yield_force_n: float
    stiffness_n_per_m: float = 0.0
    release_slide_m: float = 0.0
    release_energy_j: float = 0.0
    release_impulse_ns: float = 0.0

    @property
    def rigid(self) -> bool:
        return self.stiffness_n_per_m == 0.0

    @property
    def energy_name(self) -> str:
        """Its entry in the energy ledger: a slip base's friction work, a frangible base's fracture."""
        return "slip_base" if self.part == "slip_base" else "base_fracture"


def frangible_base_law(r: FieldReader) -> BaseLaw:
    """A frangible base from a `[frangible_base]` table: stiffness_n_per_m, fracture_force_n and
    optionally fracture_energy_j (0: brittle at the force) and fracture_impulse_ns (0: unused)."""
    k = r.positive("stiffness_n_per_m", high=1e9)
    force = r.positive("fracture_force_n", high=1e6)
    energy = r.number("fracture_energy_j", low=0.0, default=0.0)
    impulse = r.number("fracture_impulse_ns", low=0.0, default=0.0)
    elastic = 0.5 * force**2 / k
    if 0.0 < energy < elastic:
        raise r.fail("fracture_energy_j", f"= {energy:g} is below the spring's energy at the fracture force "
                     f"(F^2 / 2k = {elastic:.4g} J): give 0 (fracture at the force) or at least that")
    return BaseLaw("frangible_base", force, k, 0.0, energy, impulse)


@dataclass
class BaseState:
    """Evolving state of the base (kept apart from the static `BaseLaw`)."""

    slide_m: float = 0.0  # rigid law: distance slid; elastic law: plastic (tearing) slide
    work_j: float = 0.0  # friction / tearing work so far (the spring's elastic energy is not in it)
    impulse_ns: np.ndarray = field(default_factory=lambda: np.zeros(3))  # on the post, from the base
    impulse_abs_ns: float = 0.0  # integral of |horizontal force| dt (the impulse criterion)
    peak_force_n: float = 0.0  # largest horizontal force
    plastic_xy_m: np.ndarray | None = None  # elastic law: where the horizontal spring is unstretched
    released_s: float | None = None
    trigger: str | None = None  # what released it: "slide", "force", "energy" or "impulse"
    energy_j: float = 0.0  # what the release took: friction / tearing work + elastic energy lost


@dataclass(frozen=True)
class BreakawaySignSpec:
    name: str
    post_mass_kg: float
    post_width_m: float
    post_height_m: float  # from the top of the stub to the top of the post
    stub_height_m: float
    panel_mass_kg: float
    panel_width_m: float
    panel_height_m: float
    panel_bottom_m: float  # above ground
    base: BaseLaw
    friction: float
    windshield_height_m: float
    source: str
    hinge_height_m: float = 0.0  # above ground; 0 = rigid post
    plastic_moment_nm: float = 0.0  # the post section's plastic moment at the hinge
    foundation: FoundationLaw | None = None  # None: the stub is fixed to the ground

    @property
    def hinged(self) -> bool:
        return self.plastic_moment_nm > 0.0

    @property
    def slip_force_n(self) -> float:
        """The force the base holds: slip force of a slip base, fracture force of a frangible one."""
        return self.base.yield_force_n

    @classmethod
    def from_dict(cls, data: dict, source: str) -> BreakawaySignSpec:
        r = FieldReader(data, source)
        if "frangible_base" in data:
            for key in ("slip_base", "slip_force_n", "release_slip_m"):
                if key in data:
                    raise r.fail(key, "is given together with a [frangible_base] table: a base is a slip base "
                                 "or a frangible one")
            base = frangible_base_law(r.table("frangible_base"))
        else:
            if "slip_base" in data:
                if "slip_force_n" in data:
                    raise r.fail("slip_force_n", "is given together with a [slip_base] table: give one or the other")
                slip_force = slip_force_from_bolts(r.table("slip_base"))
            else:
                slip_force = r.positive("slip_force_n")
            base = BaseLaw("slip_base", slip_force, release_slide_m=r.positive("release_slip_m", high=0.5))
        foundation = None
        if "foundation" in data:
            if base.rigid:
                raise r.fail("foundation", "is given with a slip base: a [foundation] in soil is modelled under a "
                             "[frangible_base] only")
            foundation = FoundationLaw.from_table(r.table("foundation"))
        spec = cls(
            name=r.text("name", "breakaway-sign"), post_mass_kg=r.positive("post_mass_kg"),
            post_width_m=r.positive("post_width_m", high=1.0), post_height_m=r.positive("post_height_m"),
            stub_height_m=r.number("stub_height_m", low=0.0, high=0.5), panel_mass_kg=r.number("panel_mass_kg", low=0.0),
            panel_width_m=r.positive("panel_width_m"), panel_height_m=r.positive("panel_height_m"),
            panel_bottom_m=r.positive("panel_bottom_m"), base=base,
            friction=r.number("friction", low=0.0, high=2.0),
            windshield_height_m=r.positive("windshield_height_m"), source=source,
            plastic_moment_nm=r.number("plastic_moment_nm", low=0.0, default=0.0),
            hinge_height_m=r.number("hinge_height_m", low=0.0, default=0.0), foundation=foundation)
        top = spec.stub_height_m + spec.post_height_m
        if spec.hinged and not spec.stub_height_m < spec.hinge_height_m < spec.panel_bottom_m:
            raise r.fail("hinge_height_m", f"= {spec.hinge_height_m:g} must lie between the stub top "
                         f"({spec.stub_height_m:g} m) and the panel bottom ({spec.panel_bottom_m:g} m)")
        if spec.panel_bottom_m + spec.panel_height_m > top + 1e-9:
            raise r.fail("panel_bottom_m", f"= {spec.panel_bottom_m:g} puts the panel top above the post top "
                         f"({top:g} m above ground)")
        return spec


def slip_force_from_bolts(r: FieldReader) -> float:
    """Slip-base friction capacity (N) of a clamped bolted joint, from a `[slip_base]` table:
    bolt_count, bolt_torque_nm, bolt_diameter_m, nut_factor (K in T = K F d; about 0.2 for plain
    steel), friction (per sliding interface) and interfaces (sliding surfaces the clamp passes
    through: 2 for plates sliding on each other and under the washers)."""
    n = r.number("bolt_count", low=1.0)
    torque = r.positive("bolt_torque_nm")
    diameter = r.positive("bolt_diameter_m", high=0.1)
    nut_factor = r.number("nut_factor", low=0.05, high=1.0)
    friction = r.number("friction", low=0.0, high=2.0, low_open=True)
    interfaces = r.number("interfaces", low=1.0, high=4.0)
    return interfaces * friction * n * torque / (nut_factor * diameter)


class BreakawaySign(Hardware):
    """A post at `position_xy_m`; the panel faces along X (traffic approaches along +X)."""

    def __init__(self, spec: BreakawaySignSpec, position_xy_m=(0.0, 0.0)) -> None:
        self.spec = spec
        self.name = "breakaway_sign"
        self.xy = np.asarray(position_xy_m, float)
        self.id = -1
        self.constraint: int | None = None  # the rigid law's point-to-point constraint
        self.state = BaseState()
        self.secondary: list[dict] = []
        self.secondary_impulse_ns = 0.0
        self.secondary_peak_force_n: float | None = None  # largest summed normal force of one step
        self.separated_s: float | None = None  # first step after release with no contact with the vehicle
        self.contact_stiffness_n_per_m: float | None = None  # the secondary contact's, None: rigid
        self.contact_damping_ns_per_m: float | None = None
        self._sample_peak_n = 0.0  # largest step force since the last history sample
        self._client = -1
        self._z0 = 0.0
        self.foundation = Foundation(spec.foundation, self.xy) if spec.foundation is not None else None

    def build(self, world: World) -> None:
        c, s = world.client, self.spec
        self._client = c
        self.vehicle_id = world.vehicle_id
        # Base = the post below the hinge; links: 0 hinge intermediate (about Y), 1 the post above
        # the hinge (about X), 2 the panel fixed to it. A rigid post has fixed joints there.
        top = s.stub_height_m + s.post_height_m
        hinge = s.hinge_height_m if s.hinged else 0.5 * (s.stub_height_m + top)
        low, up = hinge - s.stub_height_m, top - hinge
        per_m = s.post_mass_kg / s.post_height_m
        half_w = 0.5 * s.post_width_m
        lower = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(half_w, half_w, 0.5 * low), physicsClientId=c)
        upper = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(half_w, half_w, 0.5 * up),
                                        collisionFramePosition=(0, 0, 0.5 * up), physicsClientId=c)
        panel = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(0.015, 0.5 * s.panel_width_m, 0.5 * s.panel_height_m),
                                        physicsClientId=c)
        joint = pb.JOINT_REVOLUTE if s.hinged else pb.JOINT_FIXED
        self.id = pb.createMultiBody(
            baseMass=per_m * low, baseCollisionShapeIndex=lower, basePosition=(*self.xy, s.stub_height_m + 0.5 * low),
            linkMasses=[1e-3, per_m * up, max(s.panel_mass_kg, 1e-3)],
            linkCollisionShapeIndices=[-1, upper, panel], linkVisualShapeIndices=[-1] * 3,
            linkPositions=[(0, 0, 0.5 * low), (0, 0, 0),
                           (half_w + 0.015, 0.0, s.panel_bottom_m + 0.5 * s.panel_height_m - hinge)],
            linkOrientations=[(0, 0, 0, 1)] * 3,
            linkInertialFramePositions=[(0, 0, 0), (0, 0, 0.5 * up), (0, 0, 0)],
            linkInertialFrameOrientations=[(0, 0, 0, 1)] * 3, linkParentIndices=[0, 1, 2],
            linkJointTypes=[joint, joint, pb.JOINT_FIXED], linkJointAxis=[(0, 1, 0), (1, 0, 0), (0, 0, 0)],
            physicsClientId=c)
        world.no_damping(self.id)
        pb.changeDynamics(self.id, 0, localInertiaDiagonal=[1e-6] * 3, physicsClientId=c)
        for link in (-1, 1, 2):
            pb.changeDynamics(self.id, link, lateralFriction=s.friction, restitution=0.0, physicsClientId=c)
        if s.hinged:
            # Rigid-plastic hinge: a velocity motor held at 0 with its torque limited to M_p
            # resists bending up to M_p and never springs back (the crush face's pitfall fix).
            for j in (0, 1):
                pb.changeDynamics(self.id, j, maxJointVelocity=1e4, physicsClientId=c)
            pb.setJointMotorControlArray(self.id, [0, 1], pb.VELOCITY_CONTROL, targetVelocities=[0.0, 0.0],
                                         forces=[s.plastic_moment_nm] * 2, physicsClientId=c)
        self._links = (-1, 1, 2)  # the bodies with mass (link 0 is the hinge intermediate)
        self._base_local = np.array([0.0, 0.0, -0.5 * low])
        self._anchor = np.array([*self.xy, s.stub_height_m])
        self.state = BaseState(plastic_xy_m=self._anchor[:2].copy())
        if self.foundation is not None:
            self.foundation.build(world)
            self._anchor_local = self.foundation.local_of(self._anchor)
        if s.base.rigid:
            self.constraint = pb.createConstraint(self.id, -1, -1, -1, pb.JOINT_POINT2POINT, (0, 0, 0),
                                                  self._base_local.tolist(), self._anchor.tolist(), physicsClientId=c)
            pb.changeConstraint(self.constraint, maxForce=s.base.yield_force_n, physicsClientId=c)
        # Elastic law: the vertical spring's rest point sits W / k above the anchor, so that at the
        # anchor it carries the post's weight and the post starts at rest.
        weight = G0 * sum(m for m, *_ in self._link_states())
        self._z_rest = self._anchor[2] + (weight / s.base.stiffness_n_per_m if not s.base.rigid else 0.0)
        self.hinge_energy_j = 0.0
        self.hinge_rotation_rad = 0.0
        self._z0 = self._potential()

    def _link_states(self):
        """(mass, COM position, COM orientation, velocity, angular velocity, inertia diagonal) of
        the base and the massive links."""
        c = self._client
        out = []
        for link in self._links:
            info = pb.getDynamicsInfo(self.id, link, physicsClientId=c)
            if link == -1:
                pos, orn = pb.getBasePositionAndOrientation(self.id, physicsClientId=c)
                v, w = pb.getBaseVelocity(self.id, physicsClientId=c)
            else:
                ls = pb.getLinkState(self.id, link, computeLinkVelocity=1, physicsClientId=c)
                pos, orn, v, w = ls[0], ls[1], ls[6], ls[7]
            out.append((info[0], np.asarray(pos), orn, np.asarray(v), np.asarray(w), np.asarray(info[2])))
        return out

    def _potential(self) -> float:
        return G0 * sum(m * pos[2] for m, pos, *_ in self._link_states())

    def _base_point(self):
        pos, orn = pb.getBasePositionAndOrientation(self.id, physicsClientId=self._client)
        v, w = pb.getBaseVelocity(self.id, physicsClientId=self._client)
        R = np.asarray(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        r = R @ self._base_local
        return np.asarray(pos) + r, np.asarray(v) + np.cross(w, r)

    @property
    def released_s(self) -> float | None:
        return self.state.released_s

    @property
    def intact(self) -> bool:
        return self.state.released_s is None

    def _release(self, world: World, time_s: float, trigger: str, elastic_j: float = 0.0) -> None:
        st = self.state
        if self.constraint is not None:
            pb.removeConstraint(self.constraint, physicsClientId=world.client)
            self.constraint = None
        st.released_s, st.trigger = time_s, trigger
        st.energy_j = st.work_j + elastic_j

    def _anchor_shift(self) -> np.ndarray:
        """How far the stub's top (the base spring's ground end) has moved from where it was built:
        0 on a fixed stub, the foundation's motion there on a foundation in soil."""
        if self.foundation is None:
            return np.zeros(3)
        return self.foundation.point(self._anchor_local) - self._anchor

    def _spring(self, point: np.ndarray) -> tuple[np.ndarray, float]:
        """Elastic law: the force on the post (N) from the base spring at the base point, with the
        plastic (tearing) slide it takes to keep the horizontal force at the yield force, and the
        spring's elastic energy (J). Updates the plastic origin and slide."""
        law, st = self.spec.base, self.state
        k = law.stiffness_n_per_m
        shift = self._anchor_shift()
        point = point - shift  # the spring's stretch is relative to the stub's top
        stretch = point[:2] - st.plastic_xy_m
        f_h = -k * stretch
        size = float(np.linalg.norm(f_h))
        if size > law.yield_force_n and (law.release_energy_j > 0.0 or law.release_slide_m > 0.0):
            # Tearing at the yield force: move the unstretched point so |k stretch| = F_y.
            new_origin = point[:2] - stretch * (law.yield_force_n / size)
            slide = float(np.linalg.norm(new_origin - st.plastic_xy_m))
            st.plastic_xy_m = new_origin
            st.slide_m += slide
            st.work_j += law.yield_force_n * slide
            stretch = point[:2] - new_origin
            f_h = -k * stretch
        f_z = k * (self._z_rest - point[2])
        return np.array([f_h[0], f_h[1], f_z]), self._spring_energy_j(point)

    def _spring_energy_j(self, point: np.ndarray) -> float:
        """Elastic energy (J) of the base spring with the base point at `point` (relative to the
        stub's top as built): k/2 |stretch|^2, horizontally from the plastic origin, vertically from
        the rest height."""
        stretch = point[:2] - self.state.plastic_xy_m
        k = self.spec.base.stiffness_n_per_m
        return 0.5 * k * (float(stretch @ stretch) + (self._z_rest - point[2]) ** 2)

    def _elastic_energy(self) -> float:
        if self.spec.base.rigid or not self.intact:
            return 0.0
        return self._spring_energy_j(self._base_point()[0] - self._anchor_shift())

    def _hold_elastic(self, world: World, time_s: float) -> None:
        """Elastic law, once per step: the spring force from the state now, released at the first
        criterion reached, else applied at the base point for the coming step."""
        law, st = self.spec.base, self.state
        point, _ = self._base_point()
        force, elastic = self._spring(point)
        f_h = float(np.hypot(force[0], force[1]))
        st.peak_force_n = max(st.peak_force_n, f_h)
        if law.release_energy_j > 0.0:
            if st.work_j + elastic >= law.release_energy_j:
                return self._release(world, time_s, "energy", elastic)
        elif f_h >= law.yield_force_n and law.release_slide_m == 0.0:
            return self._release(world, time_s, "force", elastic)
        if law.release_slide_m > 0.0 and st.slide_m >= law.release_slide_m:
            return self._release(world, time_s, "slide", elastic)
        if 0.0 < law.release_impulse_ns <= st.impulse_abs_ns + f_h * world.dt_s:
            return self._release(world, time_s, "impulse", elastic)
        pb.applyExternalForce(self.id, -1, force.tolist(), point.tolist(), pb.WORLD_FRAME, physicsClientId=world.client)
        if self.foundation is not None:  # and its reaction on the foundation, at the stub's top
            pb.applyExternalForce(self.foundation.id, -1, (-force).tolist(), (self._anchor + self._anchor_shift()).tolist(),
                                  pb.WORLD_FRAME, physicsClientId=world.client)
        st.impulse_ns += force * world.dt_s
        st.impulse_abs_ns += f_h * world.dt_s

    def _hold_rigid(self, world: World, time_s: float) -> None:
        """Rigid law, once per step: book the force the constraint applied in the step just taken
        (it saturates at the slip force) and release on the slide (or energy / impulse)."""
        law, st = self.spec.base, self.state
        # A point-to-point constraint reports the force on the ground side: negate for the post's.
        force = -np.asarray(pb.getConstraintState(self.constraint, physicsClientId=world.client)[:3])
        point, vel = self._base_point()
        f_h = float(np.hypot(force[0], force[1]))
        st.peak_force_n = max(st.peak_force_n, f_h)
        st.work_j += abs(float(force @ vel)) * world.dt_s
        st.impulse_ns += force * world.dt_s
        st.impulse_abs_ns += f_h * world.dt_s
        st.slide_m = float(np.linalg.norm(point[:2] - self._anchor[:2]))
        if st.slide_m >= law.release_slide_m:
            self._release(world, time_s, "slide")
        elif 0.0 < law.release_energy_j <= st.work_j:
            self._release(world, time_s, "energy")
        elif 0.0 < law.release_impulse_ns <= st.impulse_abs_ns:
            self._release(world, time_s, "impulse")

    def before_step(self, world: World, time_s: float) -> None:
        if self.foundation is not None:
            self.foundation.before_step(world)
        if self.spec.hinged:
            # Plastic work of the hinge in the step just taken: applied motor torque x rate.
            for q, qd, _, tau in pb.getJointStates(self.id, [0, 1], physicsClientId=world.client):
                self.hinge_energy_j += abs(tau * qd) * world.dt_s
                self.hinge_rotation_rad = max(self.hinge_rotation_rad, abs(q))
        if self.intact:
            if self.spec.base.rigid:
                self._hold_rigid(world, time_s)
            else:
                self._hold_elastic(world, time_s)
        elif pb.getNumBodies(physicsClientId=world.client):
            contacts = pb.getContactPoints(bodyA=self.id, bodyB=self.vehicle_id, physicsClientId=world.client)
            if self.separated_s is None:
                if not contacts:  # the primary impact is over: the support flies free of the vehicle
                    self.separated_s = time_s
                    if world.vehicle_roof is not None:
                        self._make_compliant(world)
                return
            step_force = 0.0
            for cp in contacts:
                if cp[5][2] >= self.spec.windshield_height_m and cp[9] > 0.0:
                    self.secondary.append({"time_s": time_s, "height_m": cp[5][2], "force_n": cp[9]})
                    self.secondary_impulse_ns += cp[9] * world.dt_s
                    step_force += cp[9]
            if step_force > 0.0:
                self.secondary_peak_force_n = max(self.secondary_peak_force_n or 0.0, step_force)
                self._sample_peak_n = max(self._sample_peak_n, step_force)

    def _make_compliant(self, world: World) -> None:
        """The support's links get the roof's contact stiffness and damping (module doc)."""
        roof = world.vehicle_roof
        k = roof.stiffness_n_per_m
        c = roof.damping_ns_per_m(self.spec.post_mass_kg + self.spec.panel_mass_kg)
        world.set_contact_compliance(self.id, self._links, k, c)
        self.contact_stiffness_n_per_m, self.contact_damping_ns_per_m = k, c

    def body_ids(self) -> list[int]:
        return [self.id]

    def momentum_ns(self) -> np.ndarray:
        return sum(m * v for m, _, _, v, _, _ in self._link_states())

    def stored_energy_j(self) -> float:
        kinetic = 0.0
        for m, _, orn, v, w, inertia in self._link_states():
            wb = np.asarray(pb.getMatrixFromQuaternion(orn)).reshape(3, 3).T @ w  # body frame
            kinetic += 0.5 * m * float(v @ v) + 0.5 * float(wb @ (inertia * wb))
        ground = self.foundation.stored_energy_j() if self.foundation is not None else 0.0
        return kinetic + self._potential() - self._z0 + self._elastic_energy() + ground

    def absorbed_energy_j(self) -> dict[str, float]:
        st = self.state
        out = {self.spec.base.energy_name: st.work_j if self.intact else st.energy_j}
        if self.spec.hinged:
            out["post_hinge"] = self.hinge_energy_j
        if self.foundation is not None:
            out["foundation_soil"] = self.foundation.state.work_j
        return out

    def history_sample(self) -> dict[str, float]:
        """The response now, for its time history: the base's slide (m), the hinge's largest
        rotation so far (deg), whether the post is released (0 / 1) and the largest force of a
        secondary impact (roof / windshield) in one step since the last sample, summed over its
        contact points (N, 0 without one)."""
        peak, self._sample_peak_n = self._sample_peak_n, 0.0
        return {"base_slide_m": float(self.state.slide_m),
                "hinge_rotation_deg": float(np.degrees(self.hinge_rotation_rad)),
                "released": 0.0 if self.intact else 1.0,
                "secondary_impact_force_n": float(peak)}

    def response(self) -> dict[str, object]:
        """`released_s` and `release["sim_time_s"]` are simulation times (the hardware does not
        know when the vehicle first touched it): the result's time axis is that minus
        `ImpactResult.impact_time_s`. `release` is None while the base holds."""
        law, st = self.spec.base, self.state
        release = None if self.intact else {
            "part": law.part, "sim_time_s": st.released_s, "trigger": st.trigger, "energy_j": st.energy_j,
            "impulse_ns": st.impulse_ns.tolist(), "peak_force_n": st.peak_force_n}
        return {"type": "breakaway_sign", "base": law.part, "released": not self.intact, "released_s": st.released_s,
                "release": release, "base_slide_m": st.slide_m, "base_energy_j": st.work_j if self.intact else st.energy_j,
                "base_peak_force_n": st.peak_force_n, "base_impulse_ns": st.impulse_ns.tolist(),
                "post_momentum_ns": self.momentum_ns().tolist(),
                "hinge_rotation_deg": float(np.degrees(self.hinge_rotation_rad)), "hinge_energy_j": self.hinge_energy_j,
                "secondary_impacts": len(self.secondary),
                "first_secondary_impact": self.secondary[0] if self.secondary else None,
                "secondary_peak_force_n": self.secondary_peak_force_n,
                "secondary_impulse_ns": self.secondary_impulse_ns,
                "separated_s": self.separated_s,
                "secondary_contact_stiffness_n_per_m": self.contact_stiffness_n_per_m,
                "secondary_contact_damping_ns_per_m": self.contact_damping_ns_per_m,
                "foundation": self.foundation.response() if self.foundation is not None else None}


def _build(spec: BreakawaySignSpec) -> BreakawaySign:
    return BreakawaySign(spec, (0.5 * spec.post_width_m, 0.0))  # the post's front face at X = 0


def stub_post_impact(result, sign: BreakawaySign, exit: dict) -> tuple[dict, dict[str, str]]:
    """The stub height left after the impact (post-impact key `stub_height_m`)."""
    return ({"stub_height_m": float(sign.spec.stub_height_m)},
            {"stub_height_m": ("the installed stub height: the model's stub is rigid (it neither bends "
                               "nor breaks), so what remains after the impact is the stub as built")})


HARDWARE_TYPE = HardwareType(
    kind="breakaway_sign", spec=BreakawaySignSpec, device=BreakawaySign, build=_build, place=end_on_placement,
    tolerance_class="breakaway",
    # the SS-60 velocity change moves < 5 % from 1e-4 to 5e-5 s (tests/vehicle/test_impact_breakaway.py)
    dt_s=1e-4,
    aliases=(("sign", "breakaway-sign"), ("breakaway", "breakaway-sign")),
    post_impact=stub_post_impact, post_impact_keys=("stub_height_m",),
)
