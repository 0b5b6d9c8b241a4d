"""Slip-base breakaway sign support: releases at low and high speed, momentum and energy balance."""

import functools

import numpy as np
import pytest

from plumbing.constants import G0
from plumbing.errors import InputError
from vehicle.datafile import read_toml
from vehicle.impact.hardware.breakaway_sign import BreakawaySign, BreakawaySignSpec
from vehicle.impact.hardware.catalog import hardware_file, load_hardware_spec
from vehicle.impact.setup import build_setup
from vehicle.impact.simulate import ImpactSetup, simulate_impact
from vehicle.impact.summary import impact_summary
from vehicle.impact.vehicle_layout import vehicle_layout
from vehicle.vehicle_spec import load_vehicle


def _run(speed_kmh: float, duration_s: float):
    spec = load_vehicle("1100C")
    hw = load_hardware_spec("breakaway-sign")
    sign = BreakawaySign(hw, (vehicle_layout(spec).front_face_x_m + 0.08, 0.0))
    return spec, simulate_impact(ImpactSetup(spec, speed_kmh / 3.6, hardware=[sign], duration_s=duration_s, dt_s=1e-4))


@pytest.mark.slow
@pytest.mark.parametrize("speed_kmh", [30.0, 100.0])  # MASH 3-60 and 3-61 speeds, 1100C
def test_slip_base_releases_and_momentum_balances(speed_kmh):
    spec, r = _run(speed_kmh, 0.2)
    resp = r.hardware_response["breakaway_sign"]
    assert resp["released"] and resp["released_s"] < 0.02
    v0 = speed_kmh / 3.6
    dv = v0 - r.velocity_mps[-1, 0]
    # Rolling resistance takes Crr g per second of the run, apart from the sign.
    dv_sign = dv - spec.wheels.rolling_resistance * G0 * (r.time_s[-1] - r.time_s[0])
    # Momentum the vehicle gave up = the post's momentum minus the slip base's impulse on it.
    given = resp["post_momentum_ns"][0] - resp["base_impulse_ns"][0]
    assert spec.mass_kg * dv_sign == pytest.approx(given, rel=0.10)
    assert 0.1 < dv < 2.5  # a visible but small velocity change (a rigid post would stop the car)
    e = r.energy_j
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]
    assert np.all(np.isfinite(r.to_channels().cg.specific_force_mps2))


def test_bad_sign_data_is_refused():
    with pytest.raises(InputError, match="panel_bottom_m"):
        load_hardware_spec("breakaway-sign", ["panel_bottom_m=3.0"])
    with pytest.raises(InputError, match="slip_force_n = 0 must be > 0"):
        load_hardware_spec("breakaway-sign", ["slip_force_n=0"])


def test_slip_force_from_the_bolted_joint():
    # SS-118 base: 3 x 5/8 in bolts at 40 ft-lb, K = 0.2, mu = 0.3 on each of 2 sliding interfaces.
    spec = load_hardware_spec("slip-base-ss118")
    clamp = 54.2 / (0.2 * 0.015875)
    assert spec.slip_force_n == pytest.approx(2 * 0.30 * 3 * clamp, rel=1e-12)
    assert load_hardware_spec("slip-base-ss118", ["slip_base.interfaces=1"]).slip_force_n == pytest.approx(
        0.5 * spec.slip_force_n)
    with pytest.raises(InputError, match="slip_force_n is given together with a \\[slip_base\\] table"):
        BreakawaySignSpec.from_dict({**read_toml(hardware_file("slip-base-ss118")), "slip_force_n": 1e4}, "x.toml")
    with pytest.raises(InputError, match="slip_base.nut_factor = 0 must be >= 0.05"):
        load_hardware_spec("slip-base-ss118", ["slip_base.nut_factor=0"])


def test_ss118_base_saturates_before_release_and_impulses_balance():
    """FHWA letter SS-118, TTI test UAS P4: 820 kg at 33.6 km/h into the triangular slip base.
    The base holds at the slip force for the whole slide (release is on slip, not on the first
    contact's force spike), and the vehicle's momentum loss in the primary impact equals the
    slip base's impulse plus the momentum of post and sign."""
    setup, _, hw = build_setup("NCHRP350-3-60", "slip-base-ss118", ["test.speed_kmh=33.6", "test.duration_s=0.06"])
    r = simulate_impact(setup)
    resp = r.hardware_response["breakaway_sign"]
    hold_s = resp["released_s"] - r.impact_time_s
    # 25 mm of slide takes ~8 ms at 30.7 kN; a release on the contact force would come in 1-2 steps.
    assert hold_s > 50 * setup.dt_s
    # Saturated throughout: the base's impulse is the slip force times the hold time.
    assert -resp["base_impulse_ns"][0] == pytest.approx(hw.slip_force_n * hold_s, rel=0.03)
    i0 = int(np.searchsorted(r.time_s, 0.0))
    dv = (r.velocity_mps[i0, 0] - r.velocity_mps[-1, 0]
          - setup.vehicle.wheels.rolling_resistance * G0 * r.time_s[-1])
    given = resp["post_momentum_ns"][0] - resp["base_impulse_ns"][0]
    assert setup.vehicle.mass_kg * dv == pytest.approx(given, rel=0.05)
    # The pipe bends at the bumper: rigid-plastic hinge work = M_p x rotation (bending one way).
    assert resp["hinge_rotation_deg"] > 2.0
    assert resp["hinge_energy_j"] == pytest.approx(hw.plastic_moment_nm * np.radians(resp["hinge_rotation_deg"]),
                                                   rel=0.05)
    assert r.energy_j["hardware_breakaway_sign_post_hinge"] == resp["hinge_energy_j"]
    assert abs(r.energy_j["residual"]) < 0.05 * r.energy_j["vehicle_mechanical_lost"]
    # Calibration figure (docs/impact-models.md): 0.47 m/s simulated against 0.59 m/s measured. Pinned to +-10 %
    # so a change in the model shows; the 10 kN slip force assumed before gave 0.22 m/s, the
    # sourced joint on a rigid post with a moment-resisting base 0.43 m/s.
    assert dv == pytest.approx(0.47, rel=0.10)


def test_slip_base_is_a_pin_not_a_moment_connection():
    """A pure moment on the post (no shear) turns it about the slip base: the base carries
    shear up to the slip force but no moment (a fixed constraint resisted F_slip x 1 m)."""
    from vehicle.impact._pybullet import pb
    from vehicle.impact.world import make_world

    spec = load_hardware_spec("slip-base-ss118", ["plastic_moment_nm=0"])  # rigid post
    world = make_world(1e-4)
    try:
        world.vehicle_id = -1
        sign = BreakawaySign(spec, (0.0, 0.0))
        sign.build(world)
        torque = 2000.0  # N m about Y: 7 % of F_slip x 1 m, a third of the pipe's M_p
        for i in range(200):
            pb.applyExternalTorque(sign.id, -1, (0.0, torque, 0.0), pb.WORLD_FRAME, physicsClientId=world.client)
            sign.before_step(world, i * 1e-4)
            world.step()
        _, w = pb.getBaseVelocity(sign.id, physicsClientId=world.client)
        assert sign.released_s is None and sign.state.slide_m < 1e-3  # the base held in shear
        # Turning about the pin: omega = torque t / I_pin, I_pin of post + panel about the base
        # (> I about the COM, so omega is bounded above by torque t / I_com).
        assert w[1] > 0.2
    finally:
        world.close()


# ---------------------------------------------------------------- frangible base (fracture law)

def _frangible_post(mass_kg: float, k: float, force_n: float, **base) -> BreakawaySignSpec:
    """A short 0.6 m post (no panel to speak of) on a frangible base, for the closed forms."""
    data = dict(name="closed-form", post_mass_kg=mass_kg, post_width_m=0.1, post_height_m=0.6, stub_height_m=0.05,
                panel_mass_kg=0.0, panel_width_m=0.1, panel_height_m=0.2, panel_bottom_m=0.4, friction=0.0,
                windshield_height_m=5.0, frangible_base={"stiffness_n_per_m": k, "fracture_force_n": force_n, **base})
    return BreakawaySignSpec.from_dict(data, "closed-form.toml")


def _rigid_car_into_post(spec: BreakawaySignSpec, car_mass_kg: float, v0: float, dt: float, duration_s: float):
    """A rigid frictionless box (the car, weightless world so that only the base acts) touching
    the post's face at t = 0 and moving at v0 into it. Returns (car speed at the end, first
    contact time, post momentum at the end, sign)."""
    from vehicle.impact._pybullet import pb
    from vehicle.impact.world import make_world

    world = make_world(dt)
    c = world.client
    try:
        pb.setGravity(0, 0, 0, physicsClientId=c)
        box = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(0.5, 0.5, 0.4), physicsClientId=c)
        car = pb.createMultiBody(baseMass=car_mass_kg, baseCollisionShapeIndex=box,
                                 basePosition=(-0.5 * spec.post_width_m - 0.5, 0.0, 0.45), physicsClientId=c)
        world.no_damping(car)
        pb.changeDynamics(car, -1, lateralFriction=0.0, restitution=0.0, physicsClientId=c)
        pb.resetBaseVelocity(car, (v0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=c)
        world.vehicle_id = car
        sign = BreakawaySign(spec, (0.0, 0.0))
        sign.build(world)
        first = None
        for i in range(int(round(duration_s / dt))):
            if first is None and pb.getContactPoints(bodyA=car, bodyB=sign.id, physicsClientId=c):
                first = i * dt
            sign.before_step(world, i * dt)
            world.step()
        return pb.getBaseVelocity(car, physicsClientId=c)[0][0], first, sign.momentum_ns(), sign
    finally:
        world.close()


def test_frangible_base_closed_form_rigid_car():
    """A rigid 1000 kg car at 3 m/s into a 10 kg post whose base is a 2 MN/m spring fracturing at
    30 kN. After the plastic contact (v1 = M v0 / (M + m_e)) car and post ride the spring,
    x = v1 / w sin(w t), w^2 = k / (M + m_e), until k x = F: loading time t_f = asin(F w / (k v1)) / w,
    impulse J = (M + m_e) v1 (1 - cos w t_f) and the spring's energy F^2 / 2k is lost with the
    fracture. m_e, the post's mass as seen at its base, lies between m / 4 (a slender post free to
    turn about its COM) and m; with M = 100 m the closed forms differ by < 1 % between the two.
    The car's delta-V is (J + post momentum) / M by momentum, and close to (J + m v0) / (M + m)
    (post carried along at the car's speed). Measured here: t_f 5.1 ms (1 % long), J 77.7 N s
    (+1.5..2 %, the contact's compliance lengthens the loading), energy 227.8 J (+1.2 %)."""
    M, v0, k, F, m, dt = 1000.0, 3.0, 2e6, 3e4, 10.0, 1e-4
    spec = _frangible_post(m, k, F)
    v_end, first, post_momentum, sign = _rigid_car_into_post(spec, M, v0, dt, 0.03)
    st = sign.state
    assert st.trigger == "force" and sign.spec.base.part == "frangible_base"
    closed = []
    for m_e in (0.25 * m, m):
        v1 = M * v0 / (M + m_e)
        w = np.sqrt(k / (M + m_e))
        t_f = np.arcsin(F * w / (k * v1)) / w
        closed.append((t_f, (M + m_e) * v1 * (1.0 - np.cos(w * t_f))))
    t_f, J = np.mean(closed, axis=0)
    assert st.released_s - first == pytest.approx(t_f, rel=0.03, abs=dt)
    assert -st.impulse_ns[0] == pytest.approx(J, rel=0.04)
    assert st.energy_j == pytest.approx(0.5 * F**2 / k, rel=0.03)  # one step's overshoot: k v dt = 600 N
    # The force at release exceeds F by at most one step's load increase.
    assert F <= st.peak_force_n <= F + k * v0 * dt
    dv = v0 - v_end
    assert M * dv == pytest.approx(-st.impulse_ns[0] + post_momentum[0], rel=0.005)
    assert dv == pytest.approx((J + m * v0) / (M + m), rel=0.03)


def test_frangible_base_tears_until_its_energy_then_releases():
    """With fracture_energy_j > 0 the base holds at the fracture force (tearing) until it has
    absorbed E_f: elastic F^2 / 2k plus F x tearing slide."""
    M, v0, k, F, E = 1000.0, 3.0, 2e6, 3e4, 900.0
    _, _, _, sign = _rigid_car_into_post(_frangible_post(10.0, k, F, fracture_energy_j=E), M, v0, 1e-4, 0.05)
    st = sign.state
    assert st.trigger == "energy"
    assert st.peak_force_n == pytest.approx(F, rel=1e-9)  # capped at the fracture force while tearing
    assert st.energy_j == pytest.approx(E, rel=0.02)
    assert st.work_j == pytest.approx(F * st.slide_m, rel=1e-9)
    assert st.slide_m == pytest.approx((E - 0.5 * F**2 / k) / F, rel=0.05)


def test_frangible_base_impulse_criterion():
    """fracture_impulse_ns: released once the impulse it transmitted reaches J_f, before its force."""
    _, _, _, sign = _rigid_car_into_post(_frangible_post(10.0, 2e6, 3e4, fracture_impulse_ns=40.0), 1000.0, 3.0,
                                      1e-4, 0.03)
    st = sign.state
    assert st.trigger == "impulse" and st.peak_force_n < 3e4
    assert st.impulse_abs_ns == pytest.approx(40.0, abs=st.peak_force_n * 1e-4)


@pytest.mark.parametrize(("override", "message"), [
    ("frangible_base.fracture_force_n=-1000", "fracture_force_n = -1000 must be > 0"),
    ("frangible_base.stiffness_n_per_m=0", "stiffness_n_per_m = 0 must be > 0"),
    ("frangible_base.fracture_energy_j=-5", "fracture_energy_j = -5 must be >= 0"),
    ("frangible_base.fracture_energy_j=10", "fracture_energy_j = 10 is below the spring's energy"),
    ("frangible_base.fracture_impulse_ns=-1", "fracture_impulse_ns = -1 must be >= 0"),
    ("post_mass_kg=-70", "post_mass_kg = -70 must be > 0"),
])
def test_bad_frangible_data_is_refused(override, message):
    with pytest.raises(InputError, match=message) as err:
        load_hardware_spec("frangible-coupler-ss60", [override])
    assert "frangible-coupler-ss60.toml" in str(err.value)


def test_frangible_and_slip_base_together_are_refused():
    data = {**read_toml(hardware_file("frangible-coupler-ss60")), "slip_force_n": 1e4}
    with pytest.raises(InputError, match="slip_force_n is given together with a \\[frangible_base\\] table"):
        BreakawaySignSpec.from_dict(data, "x.toml")


# ------------------------------------------ SS-60 frangible couplings (second calibration case)

SS60_SETS = ("vehicle.mass_kg=816", "test.duration_s=0.3")  # the letter's 816 kg pendulum; 35 km/h (3-60)


@functools.cache
def _ss60_run(dt_s: float, *extra: str):
    """NCHRP 350 3-60 (820C at 816 kg, 35 km/h) into the SS-60 coupler support: (setup, result,
    summary, car velocity change by 0.1 s and by the end of the run)."""
    setup, _, _ = build_setup("NCHRP350-3-60", "frangible-coupler-ss60", [*SS60_SETS, f"sim.dt_s={dt_s}", *extra])
    r = simulate_impact(setup)
    v = r.velocity_mps[:, 0]
    i0, i1 = np.searchsorted(r.time_s, [0.0, 0.1])
    return setup, r, impact_summary(r), float(v[i0] - v[i1]), float(v[i0] - v[-1])


@pytest.mark.slow
def test_ss60_couplings_fracture_at_once_and_the_ledger_closes():
    setup, r, _, dv_primary, dv_end = _ss60_run(1e-4)
    resp = r.hardware_response["breakaway_sign"]
    rel = resp["release"]
    assert resp["released"] and rel["part"] == "frangible_base" and rel["trigger"] == "force"
    # The 20 kg bumper gives the post its speed on first contact; the 3 mm of give to the
    # fracture force goes in under 2 ms (0.6 ms measured).
    assert 0.0 < rel["sim_time_s"] - r.impact_time_s < 2e-3
    law = setup.hardware[0].spec.base
    # Fracture detected at the first step past the force: k v dt above it at most (v < v0).
    assert law.yield_force_n <= rel["peak_force_n"] <= law.yield_force_n + law.stiffness_n_per_m * setup.speed_mps * 1e-4
    assert rel["energy_j"] == pytest.approx(0.5 * rel["peak_force_n"] ** 2 / law.stiffness_n_per_m, rel=0.10)
    e = r.energy_j
    assert e["hardware_breakaway_sign_base_fracture"] == rel["energy_j"]
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]
    # Calibration figures (docs/impact-models.md): primary impact 0.41 m/s by 0.1 s, 0.65 m/s by 0.3 s with the
    # falling post's strikes on the car; measured 4.5 m/s (FHWA letter SS-60A). Pinned to +-10 %
    # so a change in the model shows; the measured value is far outside (the verdict in docs/impact-models.md).
    assert dv_primary == pytest.approx(0.41, rel=0.10)
    assert dv_end == pytest.approx(0.65, rel=0.10)
    assert dv_end < 0.5 * 4.5


@pytest.mark.slow
def test_ss60_dt_halving():
    """Halving dt (1e-4 -> 5e-5 s) moves the velocity change by < 5 % (measured 0.2 % primary,
    1.8 % by 0.3 s); with a tearing base (E_f = 10 kJ, where the occupant reaches the flail
    distance) OIV and velocity change by < 5 % (measured 0.1 %)."""
    for extra in ((), ("hardware.frangible_base.fracture_energy_j=10000",)):
        _, _, s1, p1, e1 = _ss60_run(1e-4, *extra)
        _, _, s2, p2, e2 = _ss60_run(5e-5, *extra)
        assert p2 == pytest.approx(p1, rel=0.05) and e2 == pytest.approx(e1, rel=0.05)
        if extra:
            assert s1["oiv_x_mps"] is not None and s2["oiv_x_mps"] == pytest.approx(s1["oiv_x_mps"], rel=0.05)
            assert p1 == pytest.approx(2.94, rel=0.10)  # sensitivity figure of docs/impact-models.md (by 0.1 s)


# ---------------------------------------------------- SS-50 wood post (third calibration case)

# No. 2 Southern Pine lumber with pith, 12 % moisture (Forest Products Journal 73(4): 312), as
# the header of wood-post-ss50.toml states them.
SS50_MOR_PA, SS50_MOE_PA, SS50_SG, SS50_MC = 36.4e6, 10.0e9, 0.52, 0.12


def test_ss50_wood_post_figures_follow_from_the_lumber_data():
    """The fracture force, stiffness and mass of wood-post-ss50.toml are those its header derives
    from the lumber data: M_f = MOR b^3 / 6 set as base shear at the 820C bumper's mid-height,
    a cantilever 3 E I / L^3 to that height, mass b^2 H x SG (1 + MC) x 1000."""
    spec = load_hardware_spec("wood-post-ss50")
    crush = load_vehicle("820C").crush
    b = spec.post_width_m
    lever = 0.5 * (crush.bumper_bottom_m + crush.bumper_top_m) - spec.stub_height_m
    law = spec.base
    assert law.part == "frangible_base" and law.release_energy_j == 0.0 and law.release_impulse_ns == 0.0
    assert law.yield_force_n == pytest.approx(SS50_MOR_PA * b**3 / 6.0 / lever, rel=0.01)
    assert law.stiffness_n_per_m == pytest.approx(3.0 * SS50_MOE_PA * b**4 / 12.0 / lever**3, rel=0.01)
    assert spec.post_mass_kg == pytest.approx(b * b * spec.post_height_m * SS50_SG * (1 + SS50_MC) * 1000.0, rel=0.01)


@functools.cache
def _ss50_run(test: str, speed_kmh: float, dt_s: float):
    """The matrix's SS-50 case (839 kg, 0.1 s): (setup, result, car velocity change in m/s)."""
    setup, _, _ = build_setup(test, "wood-post-ss50", [f"test.speed_kmh={speed_kmh}", "vehicle.mass_kg=839",
                                                       "sim.duration_s=0.1", f"sim.dt_s={dt_s}"])
    r = simulate_impact(setup)
    return setup, r, impact_summary(r)["delta_v_kmh"] / 3.6


@pytest.mark.slow
@pytest.mark.parametrize(("test", "speed_kmh", "dv_mps", "measured_mps"),
                         [("NCHRP350-3-60", 36.3, 0.16, 1.5), ("NCHRP350-3-61", 100.4, 0.40, 1.3)])
def test_ss50_wood_post_breaks_brittle_and_the_ledger_closes(test, speed_kmh, dv_mps, measured_mps):
    setup, r, dv = _ss50_run(test, speed_kmh, 1e-4)
    rel = r.hardware_response["breakaway_sign"]["release"]
    assert rel["part"] == "frangible_base" and rel["trigger"] == "force"
    assert 0.0 <= rel["sim_time_s"] - r.impact_time_s < 2e-3
    law = setup.hardware[0].spec.base
    # Detected at the first step past the force: at most k v dt above it.
    assert law.yield_force_n <= rel["peak_force_n"] <= law.yield_force_n + law.stiffness_n_per_m * setup.speed_mps * 1e-4
    assert rel["energy_j"] == pytest.approx(0.5 * rel["peak_force_n"] ** 2 / law.stiffness_n_per_m, rel=0.10)
    e = r.energy_j
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]
    # Calibration figures (docs/impact-models.md), pinned to +-10 % so a change in the model
    # shows; the measured velocity change (FHWA letter SS-50) is far above them.
    assert dv == pytest.approx(dv_mps, rel=0.10)
    assert dv < 0.5 * measured_mps
    # Halving dt moves the velocity change by < 2 % (measured 0.4 % and 0.2 %).
    assert _ss50_run(test, speed_kmh, 5e-5)[2] == pytest.approx(dv, rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize(("test", "speed_kmh"), [("NCHRP350-3-60", 36.3), ("NCHRP350-3-61", 100.4)])
def test_ss50_broken_post_takes_the_impulse_of_a_free_rigid_body(test, speed_kmh):
    """Broken 0.5 / 0.1 ms after contact, the post and sign answer the bumper as a free rigid body:
    the car's impulse over its speed lies between the free body's effective mass at the bumper's
    mid-height (plastic contact, studies/ss50_post_flight.py) and twice it (elastic), far below the
    613 kg of a post held at its base (measured 13.2 / 11.9 kg against 9.7 kg)."""
    from studies.ss50_post_flight import effective_masses

    setup, _, dv = _ss50_run(test, speed_kmh, 1e-4)  # the run of the test above (cached)
    crush = load_vehicle("820C").crush
    free = effective_masses(setup.hardware[0].spec, 0.5 * (crush.bumper_bottom_m + crush.bumper_top_m))["free_kg"]
    m_eff = setup.vehicle.mass_kg * dv / setup.speed_mps
    assert free <= m_eff <= 2.0 * free
