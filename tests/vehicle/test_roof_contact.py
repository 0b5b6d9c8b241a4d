"""The compliant roof contact of a released breakaway support (World.set_contact_compliance, the
vehicles' `[roof]`): alone against the closed form of a mass striking a spring-damper, then on
the MASH 3-61 roof strike, whose peak force is bounded and converges under dt halving."""

import numpy as np
import pytest

from vehicle.impact._pybullet import pb
from vehicle.impact.setup import build_setup
from vehicle.impact.simulate import simulate_impact
from vehicle.impact.world import make_world
from vehicle.vehicle_spec import RoofSpec, load_vehicle

MASS_KG, SPEED_MPS = 50.0, 5.0


def _strike(stiffness: float | None, damping: float, dt_s: float = 1e-4) -> tuple[np.ndarray, float]:
    """A sphere of MASS_KG (one contact point) striking a fixed rigid box at SPEED_MPS, gravity
    off; the sphere's link carries the compliance (or none). The normal force of each step (N)
    and the rebound speed (m/s)."""
    with make_world(dt_s) as world:
        c = world.client
        pb.setGravity(0.0, 0.0, 0.0, physicsClientId=c)
        box = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(0.5, 0.5, 0.1), physicsClientId=c)
        ball = pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.05, physicsClientId=c)
        target = pb.createMultiBody(0.0, box, basePosition=(0.0, 0.0, 1.0), physicsClientId=c)
        body = pb.createMultiBody(
            1e-3, -1, basePosition=(0.0, 0.0, 1.151), linkMasses=[MASS_KG], linkCollisionShapeIndices=[ball],
            linkVisualShapeIndices=[-1], linkPositions=[(0, 0, 0)], linkOrientations=[(0, 0, 0, 1)],
            linkInertialFramePositions=[(0, 0, 0)], linkInertialFrameOrientations=[(0, 0, 0, 1)],
            linkParentIndices=[0], linkJointTypes=[pb.JOINT_FIXED], linkJointAxis=[(0, 0, 0)], physicsClientId=c)
        world.no_damping(body)
        pb.changeDynamics(body, 0, restitution=0.0, physicsClientId=c)
        if stiffness is not None:
            world.set_contact_compliance(body, [0], stiffness, damping)
        pb.resetBaseVelocity(body, (0.0, 0.0, -SPEED_MPS), physicsClientId=c)
        force = []
        for _ in range(int(0.1 / dt_s)):
            world.step()
            force.append(sum(cp[9] for cp in pb.getContactPoints(bodyA=body, bodyB=target, physicsClientId=c)))
        return np.array(force), pb.getBaseVelocity(body, physicsClientId=c)[0][2]


def _kelvin_voigt(k: float, c: float, dt_s: float = 1e-7) -> tuple[float, float]:
    """Reference: m x'' = -max(0, k x + c x') from x = 0, x' = SPEED_MPS (semi-implicit Euler at a
    fine step), until the force vanishes. (peak force N, rebound speed m/s)."""
    x, v, peak = 0.0, SPEED_MPS, 0.0
    while True:
        f = k * x + c * v
        if x > 0.0 and f <= 0.0:
            return peak, -v
        peak = max(peak, f)
        v -= f / MASS_KG * dt_s
        x += v * dt_s


def test_undamped_strike_meets_the_closed_form():
    k = load_vehicle("1100C").roof.stiffness_n_per_m
    force, rebound = _strike(k, 1e-6)
    dt = 1e-4
    assert force.max() == pytest.approx(SPEED_MPS * np.sqrt(k * MASS_KG), rel=0.02)
    assert np.count_nonzero(force) * dt == pytest.approx(np.pi * np.sqrt(MASS_KG / k), rel=0.02)
    assert force.sum() * dt == pytest.approx(2.0 * MASS_KG * SPEED_MPS, rel=0.02)  # elastic: 2 m v
    assert rebound == pytest.approx(SPEED_MPS, rel=0.02)
    # the stiffness is what sets it: without it the contact is rigid, its force impulse / dt
    rigid, _ = _strike(None, 0.0)
    assert rigid.max() > 20.0 * force.max()


def test_damped_strike_meets_the_kelvin_voigt_reference():
    roof = load_vehicle("1100C").roof
    k, c = roof.stiffness_n_per_m, roof.damping_ns_per_m(MASS_KG)
    force, rebound = _strike(k, c)
    peak, out = _kelvin_voigt(k, c)
    assert force.max() == pytest.approx(peak, rel=0.03)
    assert rebound == pytest.approx(out, rel=0.03)
    assert 0.3 < out / SPEED_MPS < 0.5  # the data file's "gives back about 0.4 of the approach speed"


def test_two_compliant_bodies_act_in_series():
    """Bullet's combination: both bodies at 2 k act as one spring of k."""
    k = 2.5e5
    with make_world(1e-4) as world:
        pb.changeDynamics(world.ground_id, -1, contactStiffness=2 * k, contactDamping=1e-6,
                          physicsClientId=world.client)
        pb.setGravity(0.0, 0.0, 0.0, physicsClientId=world.client)
        ball = pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.05, physicsClientId=world.client)
        body = pb.createMultiBody(MASS_KG, ball, basePosition=(0.0, 0.0, 0.051), physicsClientId=world.client)
        world.no_damping(body)
        pb.changeDynamics(body, -1, restitution=0.0, physicsClientId=world.client)
        world.set_contact_compliance(body, [-1], 2 * k, 1e-6)
        pb.resetBaseVelocity(body, (0.0, 0.0, -SPEED_MPS), physicsClientId=world.client)
        peak = 0.0
        for _ in range(1000):
            world.step()
            peak = max(peak, sum(cp[9] for cp in pb.getContactPoints(bodyA=body, physicsClientId=world.client)))
    assert peak == pytest.approx(SPEED_MPS * np.sqrt(k * MASS_KG), rel=0.02)


def test_roof_data_are_checked():
    roof = RoofSpec(crush_force_n=32370.0, crush_travel_m=0.127, damping_ratio=0.35)
    assert roof.stiffness_n_per_m == pytest.approx(254882, rel=1e-4)
    assert roof.damping_ns_per_m(56.0) == pytest.approx(2 * 0.35 * np.sqrt(254882 * 56.0), rel=1e-4)
    from plumbing.errors import InputError
    with pytest.raises(InputError, match=r"roof\.crush_travel_m"):
        load_vehicle("1100C", ["roof.crush_travel_m=0"])


def _roof_strike(dt_s: float) -> dict:
    """MASH 3-61 on the shipped sign, run to just past the roof strike (0.137-0.164 s)."""
    setup, _, _ = build_setup("MASH-3-61", "breakaway-sign", [f"sim.dt_s={dt_s}", "sim.duration_s=0.17"])
    setup.scene_every_s = None
    return simulate_impact(setup).hardware_response["breakaway_sign"]


@pytest.mark.slow
def test_roof_strike_peak_is_bounded_and_converges_under_dt_halving():
    coarse, fine = _roof_strike(1e-4), _roof_strike(5e-5)
    roof = load_vehicle("1100C").roof
    assert coarse["secondary_contact_stiffness_n_per_m"] == pytest.approx(roof.stiffness_n_per_m)
    assert coarse["separated_s"] < coarse["first_secondary_impact"]["time_s"]
    for resp, dt in ((coarse, 1e-4), (fine, 5e-5)):
        # spread over many steps: a rigid strike puts its whole impulse into one (peak = J / dt)
        assert resp["secondary_peak_force_n"] * dt < 0.05 * resp["secondary_impulse_ns"]
    assert coarse["secondary_peak_force_n"] == pytest.approx(fine["secondary_peak_force_n"], rel=0.03)
    assert coarse["secondary_impulse_ns"] == pytest.approx(fine["secondary_impulse_ns"], rel=0.03)
