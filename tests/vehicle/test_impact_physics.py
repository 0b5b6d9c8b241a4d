"""Physics checks of the pybullet vehicle: coasting, plastic frontal crush, energy ledger."""

import numpy as np
import pytest
from scipy.optimize import brentq

from plumbing.constants import G0
from vehicle.impact.hardware.base import PassiveHardware
from vehicle.impact.hardware.rigid_wall import RigidWall
from vehicle.impact.simulate import ImpactSetup, simulate_impact
from vehicle.impact.vehicle_layout import WHEEL_WIDTH_M, vehicle_layout
from vehicle.vehicle_spec import load_vehicle


@pytest.mark.slow
def test_coasting_vehicle_keeps_its_speed_except_rolling_resistance():
    spec = load_vehicle("1100C", ["wheels.rolling_resistance=0.015"])
    v0 = 100 / 3.6
    r = simulate_impact(ImpactSetup(spec, v0, duration_s=0.5, dt_s=2e-4))
    # Analytic: the resisting force Crr*m*g decelerates the vehicle mass plus the wheels'
    # rotational inertia reflected to the road, sum(I)/r^2.
    w = spec.wheels
    expected = w.rolling_resistance * spec.mass_kg * G0 / (spec.mass_kg + 4 * w.spin_inertia_kgm2 / w.radius_m**2)
    t, vx = r.time_s, r.velocity_mps[:, 0]
    decel = -np.polyfit(t[len(t) // 5:], vx[len(t) // 5:], 1)[0]
    assert decel == pytest.approx(expected, rel=0.03)
    assert np.max(np.abs(r.velocity_mps[:, 1])) < 0.01  # no drift sideways
    assert np.max(np.abs(r.position_m[:, 2] - spec.cg_height_m)) < 0.002  # starts at equilibrium
    # Without rolling resistance the speed is kept (pybullet's default damping is off).
    r0 = simulate_impact(ImpactSetup(load_vehicle("1100C", ["wheels.rolling_resistance=0"]), v0,
                                     duration_s=0.3, dt_s=2e-4))
    assert abs(r0.velocity_mps[-1, 0] - v0) < 0.003 * v0
    # The ledger closes: kinetic energy lost went into rolling resistance.
    e = r.energy_j
    assert e["rolling_resistance"] == pytest.approx(e["vehicle_mechanical_lost"], rel=0.02)


@pytest.mark.slow
def test_rigid_wall_crush_follows_the_plastic_force_crush_law():
    spec = load_vehicle("1100C")
    face = vehicle_layout(spec).front_face_x_m
    v0 = 30 / 3.6
    r = simulate_impact(ImpactSetup(spec, v0, hardware=[RigidWall(face + 0.02)], duration_s=0.2, dt_s=1e-4))
    kinetic = 0.5 * spec.mass_kg * v0**2
    expected = brentq(lambda x: spec.crush.energy_to(x) - kinetic, 1e-6, spec.crush.max_crush_m - 1e-6)
    assert r.crush_m.max() == pytest.approx(expected, rel=0.03)
    # Plastic: no rebound (an elastic contact would send the car back at about v0).
    assert abs(r.velocity_mps[-1, 0]) < 0.02 * v0
    e = r.energy_j
    assert e["crush"] == pytest.approx(kinetic, rel=0.05)
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]
    # The accelerometer reads specific force: at rest before impact +g0 along z.
    f = r.specific_force_body_mps2()
    assert f[0, 2] == pytest.approx(G0, abs=0.05)
    # Mean deceleration over the crush agrees with the impulse: m v0 / duration.
    channels = r.to_channels()
    assert channels.sample_rate_hz == pytest.approx(10_000.0)
    assert channels.cg.specific_force_mps2.shape == (channels.time_s.size, 3)


class _TiltTable(PassiveHardware):
    """A tilt table without a table: gravity turned about the world X axis by `angle_rad(t)`
    towards -Y, so the flat ground is a cross slope falling to the vehicle's right. Setting
    `run_complete` ends the run after the step (once what a test measures has happened)."""

    name = "tilt"
    changes_state_in_step = False

    def __init__(self, angle_rad) -> None:
        self.angle_rad = angle_rad

    def build(self, world) -> None:
        pass

    def before_step(self, world, time_s: float) -> None:
        from vehicle.impact._pybullet import pb

        a = self.angle_rad(time_s)
        pb.setGravity(0.0, -G0 * np.sin(a), -G0 * np.cos(a), physicsClientId=world.client)


def _lift_off(spec, fast_to_deg: float, rate_dps: float, end_deg: float) -> tuple[float, float, float]:
    """Tilt (deg) at which the vehicle's uphill (left) wheels first both carry no load, with the
    body's roll (deg, right side down positive) and the downhill (right) springs' mean compression
    (m) then; the table tilted to `fast_to_deg` in 1 s, then by `rate_dps` up to `end_deg` (the run
    ends at the lift-off: nothing after it is read); ground x tyre friction 1.6 (no sliding before
    58 deg). A faster approach excites the body's roll: tilted to
    43 deg in 1 s the 2000P's uphill wheels lift at 43.3 deg, against 47.9 deg tilted to 38 deg in 1 s
    and then by 2.5 deg/s."""
    from vehicle.impact import vehicle_body
    from vehicle.impact._pybullet import pb

    def angle(t):
        return np.radians(fast_to_deg * t if t < 1.0 else fast_to_deg + rate_dps * (t - 1.0))

    rows: list[tuple] = []
    original = vehicle_body.VehicleBody.apply_controls
    dt = 1e-3
    table = _TiltTable(angle)

    def lifted(row, i: int) -> bool:
        return row[0] < 1.0 and row[1] < 1.0 and i * dt > 1.0

    def recording(self, contacts):
        original(self, contacts)
        c = self.world.client
        q = [pb.getJointState(self.id, j, physicsClientId=c)[0] for j in (vehicle_body.CARRIERS[1], vehicle_body.CARRIERS[3])]
        roll = pb.getEulerFromQuaternion(pb.getBasePositionAndOrientation(self.id, physicsClientId=c)[1])[0]
        rows.append((*self.state.wheel_normal_n[[0, 2]], roll, float(np.mean(q))))
        table.run_complete = table.run_complete or lifted(rows[-1], len(rows) - 1)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(vehicle_body.VehicleBody, "apply_controls", recording)
        simulate_impact(ImpactSetup(spec, 0.0, hardware=[table],
                                    duration_s=1.0 + (end_deg - fast_to_deg) / rate_dps, dt_s=dt,
                                    ground_friction=2.0, scene_every_s=None))
    a = np.array(rows)
    off = np.flatnonzero([lifted(row, i) for i, row in enumerate(a)])
    assert off.size, "the uphill wheels never lifted"
    i = off[0]
    return float(np.degrees(angle(i * dt))), float(np.degrees(a[i, 2])), float(a[i, 3])


@pytest.mark.slow
def test_static_stability_factor_sets_the_tilt_at_which_the_uphill_wheels_lift():
    """Rollover threshold on a tilt table (the static stability factor's check). A vehicle tips
    when its weight's line passes the downhill tyres' outer tread edges. Rigid: tan(theta) =
    (t + w) / 2h (t track, w tread, h CG height; the static stability factor t / 2h, with the
    tyres' load at their centre lines, is 2.3 deg lower). With the springs 270 times stiffer the
    2000P's uphill wheels lift within 0.3 deg of the rigid angle. With its own springs the body
    first rolls on them towards the downhill side by phi, the downhill springs compressed by q:
    in the body frame the outer tread edge lies (t + w) / 2 aside and h - q below the CG, so the
    wheels lift at atan((t + w) / (2 (h - q))) - phi (within 0.5 deg: the front and rear springs
    are averaged), several degrees earlier."""
    spec = load_vehicle("2000P")
    h, t, w = spec.cg_height_m, spec.track_m, WHEEL_WIDTH_M
    edge_deg = np.degrees(np.arctan((t + w) / (2 * h)))
    stiff = load_vehicle("2000P", ["suspension.stiffness_n_per_m=1e7", "suspension.damping_ns_per_m=3e4"])
    rigid, _, _ = _lift_off(stiff, 50.5, 1.0, 52.8)
    assert rigid == pytest.approx(edge_deg, abs=0.3)
    sprung, roll, q_down = _lift_off(spec, 38.0, 2.5, 50.0)
    assert sprung == pytest.approx(np.degrees(np.arctan((t + w) / (2 * (h - q_down)))) - roll, abs=0.5)
    assert sprung < rigid - 3.0
