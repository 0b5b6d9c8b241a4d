"""Figures of a terrain encroachment (berm, side slope, ditch) that a barrier strike does not
have: attitude extremes, rollover, CG rise and fall, the vertical acceleration peak, and why
some of the barrier figures are null for terrain.

Rollover is judged on the vehicle's tilt (angle between its z axis and the vertical, free of
the Euler angles' ambiguity past 90 deg): tilt > 90 deg at any time means it went onto its side
or roof. The vertical acceleration is the CG accelerometer's z (vehicle frame, gravity included:
1 g at rest) after SAE J211 CFC 60, as vehicle accelerations are judged in crash tests; the
terrain mesh adds up to 0.007 g of raw contact noise on flat ground (the plane 0.001 g; a
uniform height field 0.03-0.06 g), 0.002 g after CFC 60 (tests/vehicle/test_impact_terrain.py).
"""

from __future__ import annotations

import numpy as np

from criteria.filters import cfc_filter
from plumbing.constants import G0
from vehicle.impact.simulate import ImpactResult

ROLLOVER_TILT_DEG = 90.0
# Figures dominated by what follows a rollover: a rigid body landing on rigid soil, which no crash
# test measures. They do not converge as the step is halved (MASH 3-11, dt 5e-4 -> 2.5e-4 s), on
# a uniform height field (berm ORA x 37 -> 22 g, ditch ORA x 8.6 -> 110 g) nor on the terrain mesh
# with the berm lifted off the plane (berm ORA x 113 -> 47 g, ASI 3.69 -> 2.0), so they are withheld.
ROLLOVER_WITHHELD = ("ora_x_g", "ora_y_g", "phd_g", "asi")


def tilt_deg(r: ImpactResult) -> np.ndarray:
    """(n,) angle between the vehicle's z axis and the inertial vertical (deg)."""
    return np.degrees(np.arccos(np.clip(r.rotation[:, 2, 2], -1.0, 1.0)))


def terrain_figures(r: ImpactResult) -> dict[str, float | bool | None]:
    euler = r.euler_rpy_deg()
    tilt = tilt_deg(r)
    dt = float(r.time_s[1] - r.time_s[0])
    f_z = cfc_filter(r.specific_force_body_mps2()[:, 2], 1.0 / dt, 60) / G0
    z = r.position_m[:, 2]
    rolled = tilt > ROLLOVER_TILT_DEG
    return {
        "max_roll_deg": float(np.max(np.abs(euler[:, 0]))),
        "max_pitch_deg": float(np.max(np.abs(euler[:, 1]))),
        "max_tilt_deg": float(np.max(tilt)),
        "rollover": bool(np.any(rolled)),
        "rollover_time_s": float(r.time_s[np.argmax(rolled)]) if np.any(rolled) else None,
        "max_cg_rise_m": float(np.max(z) - z[0]),
        "max_cg_drop_m": float(z[0] - np.min(z)),
        "vertical_accel_peak_g": float(np.max(f_z)),
        "vertical_accel_peak_time_s": float(r.time_s[int(np.argmax(f_z))]),
        "vertical_accel_min_g": float(np.min(f_z)),
        "final_speed_kmh": float(np.linalg.norm(r.velocity_mps[-1, :2]) * 3.6),
        "end_time_s": float(r.time_s[-1]),
    }


def terrain_notes(summary: dict, response: dict) -> dict[str, str]:
    """Why a barrier figure is null or what it means on terrain (keyed by the summary field)."""
    notes = {
        "dynamic_deflection_m": "terrain is rigid in this model (no soil deformation or furrowing): no deflection",
        "working_width_m": "terrain is not a barrier: no working width",
        "time_origin": "t = 0 is the first wheel contact with the terrain (for a side slope or "
                       "ditch, whose field carries the road strip, the start of the run)",
        "occupant_risk": "OIV/ORA/THIV/ASI from the CG accelerometer as for a barrier test; on terrain its x and y "
                         "include the gravity component of the vehicle's tilt, as a test accelerometer's would",
        "impact": "an encroachment at the preset's speed and angle, whatever the preset's impact type",
    }
    if summary.get("in_contact_at_end"):
        notes["exit_speed_kmh"] = notes["exit_angle_deg"] = (
            "the vehicle is still on the terrain at the end of the run: no exit (see terrain.final_speed_kmh)")
    else:
        notes["exit_speed_kmh"] = notes["exit_angle_deg"] = (
            "speed and trajectory angle (to +X, along the road) at the last contact with the terrain field")
    if response.get("left_field_s") is not None:
        notes["end_time_s"] = "the run ended when the vehicle left the modelled height field"
    return notes


def withhold_after_rollover(summary: dict, response: dict) -> None:
    """After a rollover, null the figures the landings dominate (ROLLOVER_WITHHELD), keeping the
    computed value and the reason in `notes`. OIV and THIV (taken when the flail-space occupant
    first reaches the interior) stay, with a note."""
    if not response.get("rollover"):
        return
    when = response.get("rollover_time_s")
    for key in ROLLOVER_WITHHELD:
        value = summary.get(key)
        if value is None:
            continue
        summary["notes"][key] = (f"withheld after the rollover at t = {when:.2f} s: computed {value:.3g}, but the "
                                 "peaks then come from rigid-body landings on rigid soil and change by factors when "
                                 "dt is halved")
        summary[key] = None
    for key in ("oiv_x_mps", "oiv_y_mps"):
        if summary.get(key) is not None:
            summary["notes"][key] = ("kept after a rollover (from the occupant's first contact; within 20 % at half "
                                     "dt in the shipped cases), but a rollover fails MASH whatever the occupant risk")


def adjust_summary(summary: dict, response: dict) -> None:
    """A terrain encroachment's notes on the impact summary (`response` with terrain_figures),
    the figures withheld after a rollover, and no exit while the vehicle is still on the terrain."""
    summary["notes"].update(terrain_notes(summary, response))
    withhold_after_rollover(summary, response)
    if summary["in_contact_at_end"]:
        summary["exit_speed_kmh"] = summary["exit_angle_deg"] = summary["exit_heading_deg"] = None
