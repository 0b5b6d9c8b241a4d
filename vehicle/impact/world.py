"""The pybullet world: a DIRECT-mode client with gravity, a fixed time step and a ground plane.

One `World` per simulation (pybullet clients are independent, so simulations can run side by
side). Pitfalls handled here and in the body builders (measured in issue 5): bodies get default
linear/angular damping (set to 0 by `no_damping`), constraints default to maxForce 500 N, joint
velocities clamp at 100 rad/s unless maxJointVelocity is raised.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from plumbing.constants import G0
from vehicle.impact._pybullet import pb
from vehicle.impact.readout import Readout


@dataclass
class World:
    client: int
    dt_s: float
    ground_id: int
    vehicle_id: int = -1  # set once the vehicle is built (hardware reads the vehicle's motion)
    vehicle_links: object = None  # the vehicle's link indices (vehicle_body.VehicleLinks) once built
    vehicle_box: tuple | None = None  # (centre in the sprung-body frame, half extents) of the body box
    vehicle_roof: object = None  # the vehicle's roof stiffness (vehicle_spec.RoofSpec), None: rigid
    # (body, link) -> contactProcessingThreshold set on it (m), see `set_processing_threshold`.
    processing_threshold_m: dict = field(default_factory=dict)
    # link and base states as they stand between two steps, read once per body (readout.py)
    readout: Readout = field(init=False)

    def __post_init__(self) -> None:
        self.readout = Readout(self.client)

    def step(self) -> None:
        pb.stepSimulation(physicsClientId=self.client)
        self.readout.clear()

    def set_processing_threshold(self, body_id: int, link: int, threshold_m: float) -> None:
        """Solve this link's contacts only while their distance is at most `threshold_m` (pybullet's
        default solves every point within the breaking threshold: speculative contacts). Set it
        before the first step: Bullet fixes a pair's threshold, the smaller of the two objects',
        when it makes their contact manifold (btCollisionDispatcher::getNewManifold)."""
        pb.changeDynamics(body_id, link, contactProcessingThreshold=threshold_m, physicsClientId=self.client)
        self.processing_threshold_m[(body_id, link)] = threshold_m

    def solved(self, contacts: list) -> list:
        """The points of `contacts` (getContactPoints rows) the last step solved. A point farther
        apart than its pair's processing threshold was not solved, yet pybullet keeps reporting
        the forces it had when it last was (measured: booked as friction they doubled a terrain
        run's contact loss)."""
        th = self.processing_threshold_m
        if not th:
            return contacts
        inf = float("inf")
        return [cp for cp in contacts if cp[8] <= min(th.get((cp[1], cp[3]), inf), th.get((cp[2], cp[4]), inf))]

    def close(self) -> None:
        if pb.isConnected(self.client):
            pb.disconnect(self.client)

    def set_contact_compliance(self, body_id: int, links, stiffness_n_per_m: float, damping_ns_per_m: float) -> None:
        """Make these links' contacts a spring-damper: pybullet's per-link contact stiffness (N/m)
        and damping (N s/m), solved implicitly (the solver's ERP / CFM from k dt and c). Bullet
        gives a contact in which either body has them the two bodies' stiffnesses in series and
        their dampings summed (btManifoldResult::calculateCombinedContactStiffness / Damping); a
        body without them counts as rigid (BT_LARGE_FLOAT) with 0.1 N s/m. The law is per contact
        point: a contact of n points has n k. Checked against the closed form of a mass striking
        the spring (tests/vehicle/test_roof_contact.py)."""
        for link in links:
            pb.changeDynamics(body_id, link, contactStiffness=stiffness_n_per_m, contactDamping=damping_ns_per_m,
                              physicsClientId=self.client)

    def no_damping(self, body_id: int) -> None:
        """Zero pybullet's default linear/angular damping on the base and every link."""
        for link in range(-1, pb.getNumJoints(body_id, physicsClientId=self.client)):
            pb.changeDynamics(body_id, link, linearDamping=0.0, angularDamping=0.0,
                              jointDamping=0.0, physicsClientId=self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_world(dt_s: float, ground_friction: float = 1.0, solver_iterations: int = 50) -> World:
    """A DIRECT client, gravity -Z, fixed step `dt_s`, and a flat ground plane at Z = 0.

    pybullet's contact friction is the product of the two bodies' coefficients; the ground
    (default 1.0) and the vehicle's body parts (1.0) are neutral, so a tyre's or a hardware
    surface's coefficient in the data is the coefficient of the pair."""
    client = pb.connect(pb.DIRECT)
    pb.setGravity(0.0, 0.0, -G0, physicsClientId=client)
    pb.setPhysicsEngineParameter(fixedTimeStep=dt_s, numSubSteps=0, numSolverIterations=solver_iterations,
                                 deterministicOverlappingPairs=1, physicsClientId=client)
    plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client)
    ground = pb.createMultiBody(0.0, plane, physicsClientId=client)
    pb.changeDynamics(ground, -1, lateralFriction=ground_friction, rollingFriction=0.0,
                      spinningFriction=0.0, restitution=0.0, physicsClientId=client)
    return World(client=client, dt_s=dt_s, ground_id=ground)


def quat_xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, float)
    return np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def rotation_matrix_xyzw(q) -> np.ndarray:
    """3x3 matrix rotating body-frame vectors into the world frame, from a pybullet quaternion."""
    return np.asarray(pb.getMatrixFromQuaternion(q), float).reshape(3, 3)
