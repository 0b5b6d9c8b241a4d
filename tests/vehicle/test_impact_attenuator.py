"""Staged crush-force attenuator, end-on at 100 km/h: stroke, ORA and OIV against the hand
calculation (plastic exchange with the nose mass, then constant stage forces), and convergence
under step refinement."""

import functools

import pytest

from criteria.flail_space import flail_space
from plumbing.constants import G0
from plumbing.errors import InputError
from studies.hand_calc import staged_attenuator_hand
from vehicle.impact.hardware.catalog import load_hardware_spec
from vehicle.impact.hardware.staged_attenuator import StagedAttenuator
from vehicle.impact.severity_indices import severity_indices
from vehicle.impact.simulate import ImpactSetup, simulate_impact
from vehicle.impact.summary import impact_summary
from vehicle.impact.vehicle_layout import vehicle_layout
from vehicle.vehicle_spec import load_vehicle

V0 = 100 / 3.6


# every test here shares a module fixture that takes a simulation (seconds): not in make test-fast
pytestmark = pytest.mark.slow


@functools.cache
def _end_on(vehicle: str, duration_s: float, dt_s: float):
    """The vehicle end-on at V0 into the staged attenuator, its nose 0.02 m short of the
    attenuator's face: (vehicle spec, attenuator spec, result); each run made once per module."""
    spec = load_vehicle(vehicle)
    hw = load_hardware_spec("staged-attenuator")
    att = StagedAttenuator(hw, (vehicle_layout(spec).front_face_x_m + 0.02, 0.0))
    return spec, hw, simulate_impact(ImpactSetup(spec, V0, hardware=[att], duration_s=duration_s, dt_s=dt_s))


@pytest.mark.slow
@pytest.mark.parametrize("vehicle, duration_s", [("1100C", 0.4), ("2270P", 0.5)])
def test_attenuator_stroke_and_ridedown_follow_the_stage_forces(vehicle, duration_s):
    spec, hw, r = _end_on(vehicle, duration_s, 2e-4)
    hand = staged_attenuator_hand(spec.mass_kg, V0, hw)
    resp = r.hardware_response["attenuator"]
    assert abs(r.velocity_mps[-1, 0]) < 0.05  # stopped
    assert not resp["bottomed_out"]
    assert resp["max_stroke_m"] == pytest.approx(hand.stop_stroke_m, rel=0.08)
    risk = severity_indices(r.to_channels())
    hand_risk = flail_space(hand.time_s, hand.accel_x_mps2, 0 * hand.accel_x_mps2).to_dict()
    stage_force = hw.force_at(resp["max_stroke_m"] - 1e-6)
    assert risk["ora_x_g"] == pytest.approx(stage_force / ((spec.mass_kg + hw.moving_mass_kg) * G0), rel=0.10)
    assert risk["oiv_x_mps"] == pytest.approx(hand_risk["oiv_x_mps"], rel=0.10)
    e = r.energy_j
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]


@pytest.mark.slow
def test_halving_dt_changes_attenuator_results_less_than_5_percent():
    out = [impact_summary(_end_on("1100C", 0.4, dt)[2]) for dt in (2e-4, 1e-4)]
    for key in ("oiv_x_mps", "ora_x_g", "dynamic_deflection_m"):
        assert out[0][key] == pytest.approx(out[1][key], rel=0.05), key


def test_bad_attenuator_data_is_refused():
    with pytest.raises(InputError, match="stage_stroke_m has 2 entries"):
        load_hardware_spec("staged-attenuator", ["stage_stroke_m=[1.0, 2.0]"])
    with pytest.raises(InputError, match="moving_mass_kg = -1"):
        load_hardware_spec("staged-attenuator", ["moving_mass_kg=-1"])


# --- Calibration: TAU-II-like 10-bay cushion, FHWA letter HSA-10/CC-75A (2002) -----------------
# Measured (modified NCHRP 350 test 3-31, 1991 kg pickup, 109.4 km/h, ten bays, 8978 mm):
MEASURED_OIV_X_MPS = 8.6
MEASURED_ORA_X_G = 16.5
# Simulated figures quoted in docs/impact-models.md (calibration; dt 2e-4 s). Tolerances: regression pins, a few
# per cent (the run is deterministic; they allow small changes in the vehicle data).
SIM_OIV_X_MPS, SIM_ORA_X_G, SIM_STROKE_M, SIM_STOP_M = 10.2, 12.9, 6.35, 6.70
TAU = "tau-ii-10bay"
TAU_TEST = ["test.speed_kmh=109.4", "vehicle.mass_kg=1991", "sim.duration_s=0.6"]


@pytest.fixture(scope="module")
def tau_run():
    from vehicle.impact.setup import build_setup
    from vehicle.impact.summary import impact_summary

    setup, _, hw = build_setup("NCHRP350-3-31", TAU, TAU_TEST)
    r = simulate_impact(setup)
    return r, impact_summary(r), hw


def test_tau_data_follow_their_derivation_from_the_70_mph_rating():
    """The file's force is the one that stops a 2000 kg truck at 70 mph (112.65 km/h) in the full
    10-bay stroke by the hand calculation with its stage masses (the derivation in its comment)."""
    from studies.hand_calc import force_scale_for_full_stroke

    hw = load_hardware_spec(TAU)
    assert force_scale_for_full_stroke(2000.0, 112.65 / 3.6, hw) == pytest.approx(1.0, abs=0.005)
    # ... and that scale does stop the hand calculation at the full stroke.
    from dataclasses import replace

    k = force_scale_for_full_stroke(2000.0, 112.65 / 3.6, hw)
    scaled = replace(hw, stage_force_n=tuple(1.001 * k * f for f in hw.stage_force_n))
    stop_m = staged_attenuator_hand(2000.0, 112.65 / 3.6, scaled).stop_stroke_m
    assert stop_m == pytest.approx(hw.total_stroke_m, rel=0.005)
    assert hw.initial_moving_mass_kg + sum(hw.stage_mass_kg[1:]) == pytest.approx(1100.0)


@pytest.mark.slow
def test_tau_stage_masses_join_as_in_the_hand_calculation(tau_run):
    r, summary, hw = tau_run
    hand = staged_attenuator_hand(1991.0, 109.4 / 3.6, hw)
    resp = r.hardware_response["attenuator"]
    assert summary["stopped"] and not resp["bottomed_out"]
    assert resp["moving_mass_final_kg"] == pytest.approx(1100.0)  # all ten bays started
    assert resp["max_stroke_m"] == pytest.approx(hand.stop_stroke_m, rel=0.03)  # 6.35 vs 6.38 m
    # The simulation books the stack-alone share of each exchange (113 vs 117 kJ by hand); the
    # vehicle catching the slowed stack takes the rest of the hand's 159 kJ in its crush and contact.
    assert resp["mass_exchange_energy_j"] == pytest.approx(hand.exchange_stack_share_j, rel=0.10)
    assert hand.exchange_stack_share_j < hand.exchange_energy_j
    hand_risk = flail_space(hand.time_s, hand.accel_x_mps2, 0 * hand.accel_x_mps2).to_dict()
    assert summary["oiv_x_mps"] == pytest.approx(hand_risk["oiv_x_mps"], rel=0.05)  # 10.2 vs 10.1
    assert summary["ora_x_g"] == pytest.approx(hand_risk["ora_x_g"], rel=0.10)  # 12.9 vs 13.4
    e = r.energy_j
    assert abs(e["residual"]) < 0.05 * e["vehicle_mechanical_lost"]


@pytest.mark.slow
def test_tau_calibration_figures_quoted_in_readme(tau_run):
    """Regression pin of the calibration row of docs/impact-models.md, with the measured values beside: the model
    is outside the test (OIV 19 % high, ORA 22 % low), and this says by how much."""
    _, summary, _ = tau_run
    assert summary["oiv_x_mps"] == pytest.approx(SIM_OIV_X_MPS, abs=0.3)
    assert summary["ora_x_g"] == pytest.approx(SIM_ORA_X_G, abs=0.8)
    assert summary["dynamic_deflection_m"] == pytest.approx(SIM_STROKE_M, abs=0.10)
    assert summary["stopping_distance_m"] == pytest.approx(SIM_STOP_M, abs=0.15)
    assert 1.10 < summary["oiv_x_mps"] / MEASURED_OIV_X_MPS < 1.30
    assert 0.70 < summary["ora_x_g"] / MEASURED_ORA_X_G < 0.85


@pytest.mark.slow
def test_tau_halving_dt_changes_the_calibration_figures_less_than_5_percent(tau_run):
    from vehicle.impact.setup import build_setup
    from vehicle.impact.summary import impact_summary

    _, coarse, _ = tau_run
    setup, _, _ = build_setup("NCHRP350-3-31", TAU, [*TAU_TEST, "sim.dt_s=1e-4"])
    fine = impact_summary(simulate_impact(setup))
    for key in ("oiv_x_mps", "ora_x_g", "dynamic_deflection_m", "stopping_distance_m"):
        assert fine[key] == pytest.approx(coarse[key], rel=0.05), key


def test_bad_stage_masses_are_refused():
    with pytest.raises(InputError, match="stage_mass_kg has 2 entries"):
        load_hardware_spec(TAU, ["stage_mass_kg=[0.0, 110.0]"])
    with pytest.raises(InputError, match=r"stage_mass_kg\[1\] = -5 must be >= 0"):
        load_hardware_spec(TAU, ["stage_mass_kg=[0.0, -5.0, 0, 0, 0, 0, 0, 0, 0, 0]"])
