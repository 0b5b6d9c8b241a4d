"""Breakaway supports: the flail-space occupant keeps moving after the record while the vehicle
coasts (criteria.flail_space, coast_after_record), against the closed form of a rectangular
pulse, the same pulse on a long zero-padded record, and one MASH 3-61 sign run."""

import numpy as np
import pytest

from criteria.flail_space import flail_space

DT = 1e-4


def pulse(a_mps2: float, width_s: float, record_s: float, axis: int = 0):
    """A step of `a_mps2` for `width_s`, sampled at DT: the trapezoid rule sees it DT/2 shorter
    (its last sample ramps down over one step), so the closed forms use width_s - DT/2."""
    t = np.arange(0.0, record_s + DT / 2, DT)
    a = np.where(t < width_s, a_mps2, 0.0)
    ax, ay = (a, np.zeros_like(t)) if axis == 0 else (np.zeros_like(t), a)
    return t, ax, ay


def test_rectangular_pulse_closed_form():
    # 0.5 m/s taken off in 10 ms (-50 m/s^2), record 0.25 s: the occupant is 0.1225 m forward at
    # the end, then closes the rest of 0.6 m at 0.5 m/s: t* = T/2 + 0.6 / (A T) = 1.205 s.
    A, width = 50.0, 0.010
    T = width - DT / 2
    t, ax, ay = pulse(-A, width, 0.25)
    assert flail_space(t, ax, ay).flail_time_s is None  # without coasting: no occupant impact
    fs = flail_space(t, ax, ay, coast_after_record=True)
    assert fs.oiv_x_mps == pytest.approx(A * T, rel=1e-4)
    assert fs.oiv_y_mps == pytest.approx(0.0, abs=1e-12)
    assert fs.flail_time_s == pytest.approx(T / 2 + 0.6 / (A * T), rel=1e-4)
    assert fs.coasted_s == pytest.approx(fs.flail_time_s - 0.25, rel=1e-9)
    assert fs.impact_axis == "x" and fs.ora_x_g is None and fs.ora_y_g is None


def test_coasting_equals_a_longer_record_of_zero_acceleration():
    A, T = 80.0, 0.008
    short = flail_space(*pulse(-A, T, 0.2), coast_after_record=True)
    long = flail_space(*pulse(-A, T, 2.0))  # the record itself runs on past the impact
    assert long.coasted_s == 0.0
    assert short.flail_time_s == pytest.approx(long.flail_time_s, abs=2 * DT)
    assert short.oiv_x_mps == pytest.approx(long.oiv_x_mps, rel=1e-6)


def test_lateral_boundary_and_no_relative_motion():
    A, width = 40.0, 0.01  # 0.4 m/s sideways: the 0.3 m side is reached first
    T = width - DT / 2
    fs = flail_space(*pulse(A, width, 0.1, axis=1), coast_after_record=True)
    assert fs.impact_axis == "y"
    assert fs.oiv_y_mps == pytest.approx(-A * T, rel=1e-4)  # occupant moves to -y when the car goes +y
    assert fs.flail_time_s == pytest.approx(T / 2 + 0.3 / (A * T), rel=1e-4)
    t = np.arange(0.0, 0.1, DT)
    still = flail_space(t, np.zeros_like(t), np.zeros_like(t), coast_after_record=True)
    assert still.flail_time_s is None and still.oiv_x_mps is None


def test_an_impact_within_the_record_is_unchanged():
    t, ax, ay = pulse(-100.0, 0.2, 0.4)  # 20 m/s in 0.2 s: contact inside the record
    plain, coast = flail_space(t, ax, ay), flail_space(t, ax, ay, coast_after_record=True)
    assert coast == plain and coast.coasted_s == 0.0 and coast.ora_x_g is not None


@pytest.fixture(scope="module")
def mash_3_61_sign():
    """MASH 3-61 on the shipped breakaway sign at the preset's duration and step, run once for
    the two tests below: (setup, sign spec, impact summary)."""
    from vehicle.impact.setup import build_setup
    from vehicle.impact.simulate import simulate_impact
    from vehicle.impact.summary import impact_summary

    setup, _, spec = build_setup("MASH-3-61", "breakaway-sign", [])
    return setup, spec, impact_summary(simulate_impact(setup))


@pytest.mark.slow
def test_mash_3_61_sign_run_has_an_oiv_after_the_record(mash_3_61_sign):
    _, _, s = mash_3_61_sign
    assert s["oiv_x_mps"] is not None and s["flail_coasted_s"] > 0.0
    assert s["ora_x_g"] is None and "coast" in s["notes"]["oiv_x_mps"]
    # The OIV is the occupant's velocity relative to the car at the end of the run, which is
    # at most the car's speed change (a free occupant keeps the impact speed).
    assert s["oiv_x_mps"] <= s["delta_v_kmh"] / 3.6 + 0.05
    assert s["flail_time_s"] == pytest.approx(s["duration_s"] + s["flail_coasted_s"], abs=2e-3)


@pytest.mark.slow
def test_mash_3_61_roof_strike_is_reported_and_bounded_by_momentum(mash_3_61_sign):
    """The falling post's strikes on the roof: reported with their impulse, which cannot exceed
    what the post and sign bring (their mass x (impact speed + g x time), reversed at most:
    x 2); the 1100C's compliant roof spreads it over many steps (a rigid one: impulse / dt)."""
    setup, spec, s = mash_3_61_sign
    hit = s["secondary_impact"]
    assert hit is not None and 0.0 < hit["first_time_s"] < s["duration_s"]
    assert hit["height_m"] >= spec.windshield_height_m
    mass = spec.post_mass_kg + spec.panel_mass_kg
    bound = 2.0 * mass * (setup.speed_mps + 9.81 * s["duration_s"])
    assert 0.0 < hit["impulse_ns"] <= bound
    assert hit["compliant"] and hit["peak_force_n"] * setup.dt_s < 0.05 * hit["impulse_ns"]
