"""Sand-barrel crash cushion, one body per barrel: end-on at 100 km/h (centred and MASH 3-30's
1/4 offset), checked barrel row by barrel row against the momentum method counting the barrels
the vehicle's width meets (studies/hand_calc.py), by momentum and energy bookkeeping, and
under step halving."""

import numpy as np
import pytest

from criteria.flail_space import flail_space
from plumbing.constants import G0
from plumbing.errors import InputError
from studies.hand_calc import momentum_method, momentum_pulse, struck_row_masses
from vehicle.datafile import read_toml
from vehicle.impact._pybullet import pb
from vehicle.impact.hardware.catalog import hardware_file, load_hardware_spec
from vehicle.impact.hardware.sand_barrels import SandBarrelArray, SandBarrelSpec
from vehicle.impact.placement import end_on_impact
from vehicle.impact.setup import build_setup
from vehicle.impact.severity_indices import severity_indices
from vehicle.impact.simulate import ImpactSetup, simulate_impact
from vehicle.impact.world import make_world
from vehicle.vehicle_spec import load_vehicle

V0 = 100 / 3.6
DT = 4e-4  # the sand barrels' default step (the sand_barrels type's dt_s); halved below
# MASH 3-30 figures docs/impact-models.md quotes (model output, no measured test behind them): a
# regression pin, re-measure and update the doc and this together (within 3 %).
QUOTED_3_30 = {"oiv_x_mps": 10.66, "ora_x_g": 18.6}


def _centred(vehicle: str, duration_s: float):
    spec = load_vehicle(vehicle)
    barrels = load_hardware_spec("sand-barrels")
    position, heading = end_on_impact(spec, 0.0)
    setup = ImpactSetup(spec, V0, heading_rad=heading, position_m=position,
                        hardware=[SandBarrelArray(barrels, (0.0, 0.0))], duration_s=duration_s, dt_s=DT)
    return spec, barrels, 0.0, simulate_impact(setup)


@pytest.fixture(scope="module")
def mash_3_30():
    """MASH 3-30: 1100C at 100 km/h, centreline 1/4 of its width off the array axis."""
    setup, preset, barrels = build_setup("MASH-3-30", "cushion")
    assert setup.dt_s == DT
    offset = preset.offset_fraction * setup.vehicle.overall_width_m
    return setup.vehicle, barrels, offset, simulate_impact(setup)


def _hand(spec, barrels, offset_m):
    masses = struck_row_masses(barrels, spec.overall_width_m, offset_m)
    hand = momentum_method(spec.mass_kg, V0, masses, barrels.row_spacing_m)
    t, a = momentum_pulse(hand, barrels.row_spacing_m)
    return masses, hand, flail_space(t, a, 0 * a).to_dict()


def _check_barrels_struck_are_those_in_the_path(spec, barrels, offset_m, resp):
    """Every barrel of a row the vehicle reached was struck exactly when its footprint overlaps
    the vehicle's width on its path (barrel by barrel, not row by row)."""
    half = 0.5 * (spec.overall_width_m + barrels.barrel_diameter_m)
    reached = {row["row"] for row in resp["rows"] if row["status"] != "waiting"}
    for b in resp["barrels"]:
        if b["row"] in reached:
            assert (b["status"] != "waiting") == (abs(b["offset_m"] - offset_m) < half), b


def _check_momentum_ledger(spec, barrels, r):
    """Momentum the vehicle lost along the axis = momentum the barrels carried away (at their
    scattering, or still engaged at the end) + external impulses, which are all retarding and at
    most the sand's ground friction mu m g over each barrel's engaged time and the rolling
    resistance Crr M g over the run (plus 1 % of M v0 for the step and the vehicle's vertical
    load on the barrels)."""
    resp = r.hardware_response["sand_barrels"]
    M = spec.mass_kg
    lost = M * (V0 - r.velocity_mps[-1, 0])
    carried = sum(b["momentum_ns"] for b in resp["barrels"])
    t_end = r.time_s[-1]
    friction = sum(barrels.ground_friction * b["sand_mass_kg"] * G0
                   * ((b["dispersed_s"] if b["dispersed_s"] is not None else t_end + r.impact_time_s) - b["engaged_s"])
                   for b in resp["barrels"] if b["status"] != "waiting")
    rolling = spec.wheels.rolling_resistance * M * G0 * (t_end + r.impact_time_s)
    assert -0.01 * M * V0 <= lost - carried <= friction + rolling + 0.01 * M * V0


@pytest.mark.slow
@pytest.mark.parametrize("vehicle, duration_s", [("1100C", 0.9), ("2270P", 1.0)])
def test_sand_barrels_stop_the_vehicle_as_the_momentum_method_says(vehicle, duration_s):
    spec, barrels, offset, r = _centred(vehicle, duration_s)
    masses, hand, hand_risk = _hand(spec, barrels, offset)
    # Centred, both vehicles meet every barrel of every row (side barrels of the 3-wide rows too).
    assert masses == pytest.approx(barrels.row_sand_mass_kg)
    resp = r.hardware_response["sand_barrels"]
    _check_barrels_struck_are_those_in_the_path(spec, barrels, offset, resp)
    rows = resp["rows"]
    done = [row for row in rows if row["status"] == "dispersed"]
    assert len(done) >= 6 and resp["barrels_bottomed_out"] == 0
    for b in resp["barrels"]:
        if b["status"] == "dispersed" and not b["glanced"]:
            # Barrel by barrel: it scattered at the vehicle's speed, carrying (m + plate) v (it
            # scatters once the closing speed is below 1 % of the approach speed; the CG's speed
            # and the nose's differ by up to 0.5 % of it as the car pitches).
            m = b["sand_mass_kg"] + barrels.face_mass_kg
            assert b["momentum_ns"] == pytest.approx(m * b["vehicle_speed_out_mps"], abs=0.015 * m * b["approach_speed_mps"])
    starts = [row["engaged_s"] for row in rows[1:]] + [np.inf]
    clean = [row for row, nxt in zip(rows, starts, strict=True) if row in done and not row["glanced"] and row["dispersed_s"] <= nxt]
    assert len(clean) >= 3
    for row in clean:
        # Row by row where its exchange ends before the next row's starts: M v_in = (M + m) v_out.
        m = row["struck_mass_kg"]
        exchange = row["vehicle_speed_in_mps"] * spec.mass_kg / (spec.mass_kg + m)
        # External forces during the exchange (duration T) also slow the car: the sand's ground
        # friction (pushed through the plate) and rolling resistance, at most
        # g T (mu_ground m / M + Crr); plus 1 % of v_in for the exchange itself.
        duration = row["dispersed_s"] - row["engaged_s"]
        external = G0 * duration * (barrels.ground_friction * m / spec.mass_kg + spec.wheels.rolling_resistance)
        tol = 0.01 * row["vehicle_speed_in_mps"] + external
        assert exchange - tol <= row["vehicle_speed_out_mps"] <= exchange + 0.01 * row["vehicle_speed_in_mps"]
    external = 0.0
    for row in done:
        # Cumulatively from 100 km/h: above the hand figure by at most 3 % of v0 (the 1100C's
        # corners push the 3-wide rows' side barrels partly aside: up to 0.7 m/s), below it by
        # at most that plus the external losses so far (sand friction, rolling resistance: the
        # slow last rows' long exchanges take the 2270P 0.8 m/s below).
        m = row["struck_mass_kg"]
        external += G0 * (row["dispersed_s"] - row["engaged_s"]) * (
            barrels.ground_friction * m / spec.mass_kg + spec.wheels.rolling_resistance)
        expected = hand[row["row"]].speed_out_mps
        assert expected - 0.03 * V0 - external <= row["vehicle_speed_out_mps"] <= expected + 0.03 * V0
    _check_momentum_ledger(spec, barrels, r)
    # Stopped: below 2 m/s at the end, and no faster than the hand calculation after the last row.
    last = done[-1]["row"]
    speed = float(np.linalg.norm(r.velocity_mps[-1]))
    assert speed < 2.0 and speed <= hand[last].speed_out_mps * 1.05
    # Occupant risk: OIV as from the hand calculation's pulse (deceleration spread over the rows).
    risk = severity_indices(r.to_channels())
    assert risk["oiv_x_mps"] == pytest.approx(hand_risk["oiv_x_mps"], rel=0.08)
    # ORA follows from the strongest row exchange: the struck barrels' sand momentum flux
    # sum(m v_a^2 / D) over the vehicle mass (the hand calculation's row-averaged deceleration is
    # lower; see docs/impact-models.md).
    strongest = max(row["force_n"] for row in done) / (spec.mass_kg * G0)
    assert risk["ora_x_g"] == pytest.approx(strongest, rel=0.15)
    assert risk["ora_x_g"] > hand_risk["ora_x_g"]
    # Energy: what the vehicle lost went into crush (vehicle, barrels), friction and sand motion.
    e = r.energy_j
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]


@pytest.mark.slow
def test_mash_3_30_offset_meets_only_the_barrels_in_its_path(mash_3_30):
    spec, barrels, offset, r = mash_3_30
    masses, hand, hand_risk = _hand(spec, barrels, offset)
    # The 1100C 0.41 m off the axis misses the far barrel of every 3-wide row.
    full = barrels.row_sand_mass_kg
    assert [round(m / b) for m, b in zip(masses, barrels.barrel_mass_kg, strict=True)] == [
        n - 1 if n == 3 else n for n in barrels.barrels_per_row]
    assert sum(masses) < sum(full)
    resp = r.hardware_response["sand_barrels"]
    _check_barrels_struck_are_those_in_the_path(spec, barrels, offset, resp)
    # No row is shoved as a whole any more: nothing bottoms out (6 of 10 rows did with row bodies).
    assert resp["barrels_bottomed_out"] == 0 and resp["rows_bottomed_out"] == 0
    done = [row for row in resp["rows"] if row["status"] == "dispersed"]
    assert len(done) >= 5
    for row in done:
        assert row["struck_mass_kg"] == pytest.approx(masses[row["row"]])
        assert row["vehicle_speed_out_mps"] == pytest.approx(hand[row["row"]].speed_out_mps, abs=0.06 * V0)
    _check_momentum_ledger(spec, barrels, r)
    assert float(np.linalg.norm(r.velocity_mps[-1])) < 2.0
    # OIV / ORA from the momentum exchange with the barrels struck (not the whole rows).
    risk = severity_indices(r.to_channels())
    assert risk["oiv_x_mps"] == pytest.approx(hand_risk["oiv_x_mps"], rel=0.10)
    strongest = max(row["force_n"] for row in done) / (spec.mass_kg * G0)
    assert risk["ora_x_g"] == pytest.approx(strongest, rel=0.15)
    # The offset pushes the car sideways a little and yaws it (struck barrels off its centreline).
    assert abs(risk["oiv_y_mps"]) < 0.2 * risk["oiv_x_mps"]
    for key, quoted in QUOTED_3_30.items():
        assert risk[key] == pytest.approx(quoted, rel=0.03), key
    e = r.energy_j
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]


@pytest.mark.slow
def test_mash_3_30_converges_when_dt_is_halved(mash_3_30):
    _, _, _, coarse = mash_3_30
    setup, _, _ = build_setup("MASH-3-30", "cushion", [f"sim.dt_s={DT / 2}"])
    fine = simulate_impact(setup)
    a, b = severity_indices(coarse.to_channels()), severity_indices(fine.to_channels())
    for key in ("oiv_x_mps", "ora_x_g"):
        assert a[key] == pytest.approx(b[key], rel=0.05), key
    stop = [float(np.linalg.norm(x.position_m[-1, :2] - x.position_m[0, :2])) for x in (coarse, fine)]
    assert stop[0] == pytest.approx(stop[1], rel=0.05)


# MwRSF's momentum-method design check for sand-barrel arrays, MASH 3-40 / 3-41 end-on (Q&A 32861,
# 2024, "consistent with section 8.4.3 in the RDG"): below 10 mph by the end of the array, OIV
# below 40 ft/s, average deceleration below 12 g.
DESIGN_END_SPEED_MPS = 10 * 0.44704
DESIGN_OIV_MPS = 40 * 0.3048
DESIGN_MEAN_DECEL_G = 12.0


@pytest.mark.parametrize("vehicle", ["1100C", "2270P"])
def test_shipped_layout_meets_its_design_claim_by_the_momentum_method(vehicle):
    """sand-barrels.toml says its layout was chosen with the momentum method so that the 1100C and
    the 2270P are brought below 1 m/s from 100 km/h with a mean row deceleration under 12 g;
    it also passes MwRSF's three design criteria (above). The hand calculation only: the
    simulated array against it is the slow test above."""
    spec, barrels = load_vehicle(vehicle), load_hardware_spec("sand-barrels")
    masses, hand, hand_risk = _hand(spec, barrels, 0.0)
    assert masses == pytest.approx(barrels.row_sand_mass_kg)  # centred, every barrel is met
    assert hand[-1].speed_out_mps < min(1.0, DESIGN_END_SPEED_MPS)
    assert max(row.decel_g for row in hand) < DESIGN_MEAN_DECEL_G
    assert hand_risk["oiv_x_mps"] < DESIGN_OIV_MPS
    # The method's closed form end to end: each row keeps M v, so v_end = v0 prod M / (M + m_i).
    assert hand[-1].speed_out_mps == pytest.approx(V0 * np.prod([spec.mass_kg / (spec.mass_kg + m) for m in masses]))


def test_struck_row_masses_counts_barrels_whose_footprint_meets_the_width():
    barrels = load_hardware_spec("sand-barrels", ["lateral_spacing_m=1.0", "barrel_diameter_m=0.9"])
    # 3-wide rows at y = -1, 0, +1 (edges 0.55 from the axis): a 1.0 m wide car centred meets
    # only the middle barrel, 0.6 m to the left it meets the middle and the left one.
    row = barrels.barrels_per_row.index(3)
    m = barrels.barrel_mass_kg[row]
    assert struck_row_masses(barrels, 1.0, 0.0)[row] == pytest.approx(m)
    assert struck_row_masses(barrels, 1.0, 0.6)[row] == pytest.approx(2 * m)
    assert struck_row_masses(barrels, 1.2, 0.0)[row] == pytest.approx(3 * m)


def test_an_untouched_array_stands_still_when_awake():
    """Barrels sleep until struck (a speed-up); awake, they must rest just as still (raised
    plates once let them tip forward, which sleeping hid)."""
    world = make_world(DT)
    try:
        array = SandBarrelArray(load_hardware_spec("sand-barrels"), (0.0, 0.0))
        array.build(world)
        c = world.client
        for b in array.barrels:
            pb.changeDynamics(b.body, -1, activationState=pb.ACTIVATION_STATE_WAKE_UP, physicsClientId=c)
        start = [pb.getBasePositionAndOrientation(b.body, physicsClientId=c) for b in array.barrels]
        for _ in range(500):  # 0.2 s
            world.step()
        for b, (p0, q0) in zip(array.barrels, start, strict=True):
            p1, q1 = pb.getBasePositionAndOrientation(b.body, physicsClientId=c)
            assert np.linalg.norm(np.subtract(p1, p0)) < 1e-3
            assert abs(abs(np.dot(q0, q1)) - 1.0) < 1e-6  # no tilt
    finally:
        world.close()


def test_barrel_masses_as_barrel_or_row_figures_give_the_same_layout():
    data = read_toml(hardware_file("sand-barrels"))
    per_barrel = {k: v for k, v in data.items() if k != "row_sand_mass_kg"}
    per_barrel["barrel_mass_kg"] = [m / n for m, n in zip(data["row_sand_mass_kg"], data["barrels_per_row"], strict=True)]
    a, b = SandBarrelSpec.from_dict(data, "rows"), SandBarrelSpec.from_dict(per_barrel, "barrels")
    assert a.barrel_mass_kg == pytest.approx(b.barrel_mass_kg)
    assert a.row_sand_mass_kg == pytest.approx(data["row_sand_mass_kg"])
    assert a.barrel_offsets_m(4) == pytest.approx((-0.96, 0.0, 0.96))
    with pytest.raises(InputError, match="give exactly one of the two \\(found both\\)"):
        SandBarrelSpec.from_dict({**per_barrel, "row_sand_mass_kg": data["row_sand_mass_kg"]}, "both")
    with pytest.raises(InputError, match="found neither"):
        SandBarrelSpec.from_dict({k: v for k, v in per_barrel.items() if k != "barrel_mass_kg"}, "neither")


def test_bad_barrel_layout_is_refused():
    with pytest.raises(InputError, match="row_spacing_m"):
        load_hardware_spec("sand-barrels", ["row_spacing_m=0.5"])
    with pytest.raises(InputError, match="lateral_spacing_m = 0.5 is less than barrel_diameter_m"):
        load_hardware_spec("sand-barrels", ["lateral_spacing_m=0.5"])
    with pytest.raises(InputError, match=r"row_sand_mass_kg\[1\] = -5"):
        load_hardware_spec("sand-barrels", ["row_sand_mass_kg=[90, -5, 100, 100, 100, 100, 100, 100, 100, 100]"])
    with pytest.raises(InputError, match="barrels_per_row has 3 entries"):
        load_hardware_spec("sand-barrels", ["barrels_per_row=[1, 1, 2]"])
    with pytest.raises(InputError, match="barrels_per_row .* whole numbers"):
        load_hardware_spec("sand-barrels", ["barrels_per_row=[1, 1, 2, 2, 3, 3, 3, 3, 3, 2.5]"])
    with pytest.raises(InputError, match=r"unknown \(known: .*sand-barrels"):
        load_hardware_spec("sandbags")
