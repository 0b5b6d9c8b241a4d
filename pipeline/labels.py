"""Every key a report, a batch report or a recording shows, in words with its unit: the one
mapping from code keys (`oiv_x_mps`, `hardware.guardrail.dynamic_deflection_m`) to what a reader
sees ("longitudinal occupant impact velocity, OIV x", "m/s").

    label("oiv_y_mps")              -> Label("lateral occupant impact velocity (OIV y)", "m/s")
    text("hardware.guardrail.working_width_m")  -> "working width (m)"
    show(label("rollover"), False)  -> "no"

A key not in the table is turned into words from its name: the unit suffix (`_m`, `_kmh`, ...)
becomes the unit and the underscores spaces, so a design parameter such as
`source.overrides.hardware.post_spacing_m` reads "post spacing (m)". `scale` converts the stored
value (SI or the key's unit) into the unit shown (N -> kN, J -> kJ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Label:
    words: str
    unit: str = ""  # "" for a pure number (HIC, ASI, a ratio)
    scale: float = 1.0  # shown value = stored value x scale
    kind: str = "number"  # "number", "flag" (yes / no), "text", "count"
    digits: int = 3  # significant digits shown

    def text(self) -> str:
        """"words (unit)", or the words alone for a pure number."""
        return f"{self.words} ({self.unit})" if self.unit else self.words


_L = Label
TABLE: dict[str, Label] = {
    # vehicle-based occupant risk (flail space, THIV, PHD, ASI)
    "oiv_x_mps": _L("longitudinal occupant impact velocity (OIV x)", "m/s"),
    "oiv_y_mps": _L("lateral occupant impact velocity (OIV y)", "m/s"),
    "flail_time_s": _L("occupant impact time (flail space)", "s", digits=4),
    "flail_axis": _L("flail-space axis reached first", kind="text"),
    "flail_coasted_s": _L("occupant impact after the end of the record (vehicle coasting past a breakaway support)",
                          "s", digits=4),
    "ora_x_g": _L("longitudinal ridedown acceleration (ORA x, 10 ms average)", "g"),
    "ora_y_g": _L("lateral ridedown acceleration (ORA y, 10 ms average)", "g"),
    "thiv_kmh": _L("theoretical head impact velocity (THIV)", "km/h"),
    "thiv_time_s": _L("theoretical head impact time", "s", digits=4),
    "phd_g": _L("post-impact head deceleration (PHD, 10 ms average)", "g"),
    "asi": _L("acceleration severity index (ASI)"),
    "asi_time_s": _L("time of the ASI maximum", "s", digits=4),
    "asi_method": _L("ASI filter", kind="text"),
    "asi_butterworth13": _L("ASI, 13 Hz Butterworth (EN 1317-1:2010)"),
    "asi_average50": _L("ASI, 50 ms moving average (EN 1317-1:1998)"),
    "delta_v_x_mps": _L("longitudinal velocity change", "m/s"),
    "delta_v_y_mps": _L("lateral velocity change", "m/s"),
    "en1317_severity_level": _L("EN 1317 impact severity level", kind="text"),
    "hardware_class": _L("tolerance tables used", kind="text"),
    # occupant (dummy or occupant model)
    "hic15": _L("head injury criterion HIC15"),
    "hic36": _L("head injury criterion HIC36"),
    "head_3ms_g": _L("head 3 ms clip (cumulative)", "g"),
    "head_3ms_continuous_g": _L("head 3 ms clip (continuous)", "g"),
    "head_peak_g": _L("head peak resultant acceleration", "g"),
    "head_peak_time_s": _L("time of the head peak", "s", digits=4),
    "head_gadd_si": _L("head Gadd severity index"),
    "chest_3ms_g": _L("chest 3 ms clip (cumulative)", "g"),
    "chest_3ms_continuous_g": _L("chest 3 ms clip (continuous)", "g"),
    "chest_peak_g": _L("chest peak resultant acceleration", "g"),
    "chest_peak_time_s": _L("time of the chest peak", "s", digits=4),
    "chest_deflection_mm": _L("chest (sternum) deflection", "mm"),
    "chest_vc_mps": _L("viscous criterion (VC)", "m/s"),
    "femur_force_n": _L("femur axial compression", "kN", 1e-3),
    "nij": _L("neck injury criterion Nij"),
    "nij_time_s": _L("time of the Nij maximum", "s", digits=4),
    "nij_quadrant": _L("Nij load case", kind="text"),
    "neck_tension_n": _L("upper-neck tension", "kN", 1e-3),
    "neck_compression_n": _L("upper-neck compression", "kN", 1e-3),
    "pelvis_peak_g": _L("pelvis peak resultant acceleration", "g"),
    "seated_residual_speed_mps": _L("settled posture: residual segment speed", "m/s"),
    "max_contact_force_n": _L("largest contact force per body part", "kN", 1e-3),
    "lap_belt_peak_n": _L("lap belt peak tension", "kN", 1e-3),
    "torso_left_belt_peak_n": _L("torso belt (left shoulder) peak tension", "kN", 1e-3),
    "torso_right_belt_peak_n": _L("torso belt (right shoulder) peak tension", "kN", 1e-3),
    "body": _L("occupant body", kind="text"),
    "interior": _L("interior", kind="text"),
    "restraint": _L("restraint", kind="text"),
    "t0_s": _L("occupant start time", "s"),
    "duration_s": _L("duration", "s"),
    "output_rate_hz": _L("output rate", "Hz", digits=5),
    "wall_s": _L("computing time", "s"),
    # stability and post-impact trajectory
    "max_roll_deg": _L("maximum roll angle", "deg"),
    "max_pitch_deg": _L("maximum pitch angle", "deg"),
    "max_yaw_deg": _L("maximum yaw angle", "deg"),
    "max_tilt_deg": _L("maximum tilt (roll and pitch combined)", "deg"),
    "rollover": _L("rollover", kind="flag"),
    "not_contained": _L("vehicle not contained (through, over or past the end)", kind="flag"),
    "exit_box_ratio": _L("exit box: largest wheel-track offset over box width A"),
    "exit_angle_ratio": _L("exit angle over impact angle"),
    "stub_height_m": _L("stub height", "m"),
    # vehicle path
    "t_start_s": _L("record start", "s", digits=4),
    "t_end_s": _L("record end", "s", digits=4),
    "n_stations": _L("path stations", kind="count"),
    "delta_v_mps": _L("velocity change (magnitude)", "m/s"),
    "speed_start_mps": _L("speed at the start", "m/s"),
    "speed_end_mps": _L("speed at the end", "m/s"),
    # source
    "samples": _L("samples", kind="count"),
    "sample_rate_hz": _L("sample rate", "Hz", digits=5),
    "impact_speed_kmh": _L("impact speed", "km/h"),
    # test conditions (vehicle.impact.test_record)
    "test_designation": _L("test designation", kind="text"),
    "test_standard": _L("test standard", kind="text"),
    "test_description": _L("test", kind="text"),
    "impact_type": _L("impact type", kind="text"),
    "vehicle": _L("test vehicle", kind="text"),
    "vehicle_class": _L("vehicle standard", kind="text"),
    "test_inertial_mass_kg": _L("test inertial mass", "kg", digits=4),
    "vehicle_length_m": _L("vehicle length", "m"),
    "vehicle_width_m": _L("vehicle width", "m"),
    "wheelbase_m": _L("wheelbase", "m"),
    "track_width_m": _L("track width", "m"),
    "cg_height_m": _L("CG height", "m"),
    "nominal_speed_kmh": _L("nominal impact speed", "km/h"),
    "impact_angle_deg": _L("impact angle", "deg"),
    "nominal_angle_deg": _L("nominal impact angle", "deg"),
    "impact_severity_kj": _L("impact severity IS = 1/2 M (V sin theta)^2", "kJ"),
    "kinetic_energy_kj": _L("kinetic energy at impact", "kJ"),
    "exit_time_s": _L("loss of contact", "s", digits=4),
    "contact_end_s": _L("loss of contact", "s", digits=4),
    "exit_speed_kmh": _L("exit speed", "km/h"),
    "exit_angle_deg": _L("exit angle (trajectory)", "deg"),
    "exit_heading_deg": _L("exit heading (yaw)", "deg"),
    "in_contact_at_end": _L("still in contact at the end of the run", kind="flag"),
    "stopped": _L("vehicle stopped", kind="flag"),
    # hardware response
    "dynamic_deflection_m": _L("dynamic deflection", "m"),
    "deflection_at_x_m": _L("location of the largest deflection along the rail", "m"),
    "working_width_m": _L("working width", "m"),
    "posts_yielded": _L("posts yielded", kind="text"),
    "posts_released": _L("posts released from the rail", kind="text"),
    "max_post_rotation_deg": _L("largest post rotation", "deg"),
    "rail_segments_yielded_bending": _L("rail segments yielded in bending", kind="count"),
    "rail_segments_yielded_vertical": _L("rail segments yielded vertically", kind="count"),
    "rail_segments_yielded_tension": _L("rail segments yielded in tension", kind="count"),
    "rail_segments_buckled": _L("rail segments buckled", kind="count"),
    "rail_rise_max_m": _L("largest rail rise", "m"),
    "rail_drop_max_m": _L("largest rail drop", "m"),
    "splices": _L("splices", kind="count"),
    "splices_at_full_slip": _L("splices at full slip", kind="count"),
    "splice_slip_max_m": _L("largest splice slip", "m"),
    "anchor_force_max_n": _L("largest anchor force", "kN", 1e-3),
    "post_soil_factor": _L("post soil resistance against level-ground reference post (slope, embedment)", digits=3),
    "post_soil_yield_n": _L("post soil yield force at rail height, leaning back", "kN", 1e-3),
    "max_stroke_m": _L("cushion stroke", "m"),
    "stages_used": _L("stages used", kind="count"),
    "bottomed_out": _L("bottomed out", kind="flag"),
    "energy_absorbed_j": _L("energy absorbed", "kJ", 1e-3),
    "moving_mass_final_kg": _L("moving mass at the end", "kg"),
    "mass_exchange_energy_j": _L("energy lost joining stage masses", "kJ", 1e-3),
    "released": _L("support released", kind="flag"),
    "released_s": _L("release time (simulation clock)", "s", digits=4),
    "base": _L("breakaway base", kind="text"),
    "base_slide_m": _L("base slide", "m"),
    "base_energy_j": _L("base energy", "kJ", 1e-3),
    "base_peak_force_n": _L("base peak force", "kN", 1e-3),
    "hinge_rotation_deg": _L("hinge rotation", "deg"),
    "hinge_energy_j": _L("hinge energy", "kJ", 1e-3),
    "secondary_impacts": _L("secondary impacts: roof / windshield contact points x solver steps", kind="count"),
    "secondary_impulse_ns": _L("secondary impacts: normal impulse on the roof / windshield", "N s"),
    "secondary_peak_force_n": _L("secondary impacts: peak force of one step, all contact points (on the vehicle's "
                                 "compliant roof the strike's force; on a rigid roof impulse / time step, not a "
                                 "physical peak)", "kN", 1e-3),
    "secondary_contact_stiffness_n_per_m": _L("secondary impacts: roof contact stiffness (platen-test secant; "
                                              "none: rigid)", "kN/m", 1e-3),
    "secondary_contact_damping_ns_per_m": _L("secondary impacts: roof contact damping", "N s/m"),
    "separated_s": _L("support clear of the vehicle (simulation clock)", "s", digits=4),
    "first_secondary_impact.force_n": _L("first secondary impact: force at its first contact point and step",
                                         "kN", 1e-3),
    "first_secondary_impact.time_s": _L("first secondary impact: time (simulation clock)", "s", digits=4),
    "first_secondary_impact.height_m": _L("first secondary impact: height", "m"),
    "release.peak_force_n": _L("release: peak base force", "kN", 1e-3),
    "release.energy_j": _L("release: base energy", "kJ", 1e-3),
    "release.sim_time_s": _L("release time (simulation clock)", "s", digits=4),
    "rows_dispersed": _L("barrel rows scattered", kind="count"),
    "rows_bottomed_out": _L("barrel rows bottomed out", kind="count"),
    "barrels_struck": _L("barrels struck", kind="count"),
    "barrels_bottomed_out": _L("barrels bottomed out", kind="count"),
    "dispersed_kinetic_energy_j": _L("kinetic energy of scattered sand", "kJ", 1e-3),
    "max_terrain_z_under_cg_m": _L("highest ground under the CG", "m"),
    "min_terrain_z_under_cg_m": _L("lowest ground under the CG", "m"),
    "min_terrain_z_under_wheels_m": _L("lowest ground under a wheel centre", "m"),
    "max_wheel_offset_m": _L("farthest wheel centre behind the road edge", "m"),
    "max_wheel_offset_by_wheel_m": _L("farthest each wheel centre got behind the road edge (FL, FR, RL, RR)", "m"),
    "min_terrain_z_by_wheel_m": _L("lowest ground under each wheel centre (FL, FR, RL, RR)", "m"),
    "suspension_travel_least_m": _L("least suspension travel, compression positive (FL, FR, RL, RR)", "m"),
    "suspension_travel_greatest_m": _L("greatest suspension travel, compression positive (FL, FR, RL, RR)", "m"),
    "max_barrier_lift_n": _L("largest upward force of the barrier on the vehicle", "kN", 1e-3),
    "max_barrier_lift_by_wheel_n": _L("largest upward force of the barrier on each wheel (FL, FR, RL, RR)", "kN", 1e-3),
    "barrier_lift_impulse_ns": _L("upward impulse of the barrier on the vehicle", "N s"),
    "barrier_lift_impulse_by_wheel_ns": _L("upward impulse of the barrier on each wheel (FL, FR, RL, RR)", "N s"),
    "max_body_strike_force_n": _L("largest body strike force on the ground", "kN", 1e-3),
    # hardware response over time (vehicle.impact hardware history_sample)
    "rail_deflection_m": _L("rail deflection (traffic face)", "m"),
    "post_rotation_deg": _L("largest post rotation", "deg"),
    "stroke_m": _L("cushion stroke", "m"),
    "secondary_impact_force_n": _L("secondary impact: peak force of one step, all contact points (impulse / time "
                                   "step on a rigid roof)", "kN", 1e-3),
    "barrels_dispersed": _L("barrels scattered", kind="count"),
    # hardware key dimensions (vehicle.impact.test_record.KEY_DIMENSIONS)
    "length_m": _L("length", "m"),
    "post_spacing_m": _L("post spacing", "m"),
    "rail_height_m": _L("rail height (top)", "m"),
    "rail_depth_m": _L("rail depth", "m"),
    "blockout_depth_m": _L("blockout depth", "m"),
    "post_embedment_m": _L("post embedment", "m"),
    "post_mass_kg": _L("post mass", "kg"),
    "total_stroke_m": _L("available stroke", "m"),
    "width_m": _L("width", "m"),
    "moving_mass_kg": _L("moving mass", "kg"),
    "face_bottom_m": _L("face bottom height", "m"),
    "face_top_m": _L("face top height", "m"),
    "post_height_m": _L("post height above the stub", "m"),
    "post_width_m": _L("post width", "m"),
    "panel_mass_kg": _L("panel mass", "kg"),
    "panel_width_m": _L("panel width", "m"),
    "panel_height_m": _L("panel height", "m"),
    "panel_bottom_m": _L("panel bottom height", "m"),
    "windshield_height_m": _L("windshield height (secondary impact above)", "m"),
    "hinge_height_m": _L("hinge height (0: rigid post)", "m"),
    "barrel_diameter_m": _L("barrel diameter", "m"),
    "barrel_height_m": _L("barrel height", "m"),
    "row_spacing_m": _L("row spacing", "m"),
    "lateral_spacing_m": _L("barrel spacing within a row", "m"),
    "container_crush_force_n": _L("container crush force", "kN", 1e-3),
    "rows": _L("rows", kind="count"),
    "barrels": _L("barrels", kind="count"),
    "sand_mass_kg": _L("sand mass", "kg"),
    "x_start_m": _L("start of the slope", "m"),
    "road_width_m": _L("road width", "m"),
    "end_slope_h_per_v": _L("end slope", "H per V"),
    # the run report's sheet
    "scenario": _L("scenario", kind="text"),
    "description": _L("scenario description", kind="text"),
    "source_kind": _L("source", kind="text"),
    "synthetic": _L("synthetic data", kind="text"),
    "hardware_requested": _L("hardware", kind="text"),
    "hardware_type": _L("item", kind="text"),
    "occupant_mass_kg": _L("occupant model mass", "kg"),
    "seat_offset_m": _L("seat offset (x, y, z)", "m"),
    "roadside_version": _L("roadside version", kind="text"),
    "git_commit": _L("git commit", kind="text"),
    "numba_version": _L("numba", kind="text"),
    "pybullet_version": _L("pybullet", kind="text"),
    "rerun_version": _L("rerun-sdk (a viewer of the same version opens the recording)", kind="text"),
    "exit_box_offset_m": _L("exit box: largest wheel-track offset from the face", "m"),
    "exit_box_a_m": _L("exit box width A (not confirmed by a source)", "m"),
    "exit_box_b_m": _L("exit box length B", "m"),
    "secondary_impact_first_s": _L("first secondary impact (roof / windshield)", "s", digits=4),
    "secondary_impact_impulse_ns": _L("secondary impacts: normal impulse on the roof / windshield", "N s"),
    "secondary_impact_peak_force_n": _L("secondary impacts: peak force on the compliant roof", "kN", 1e-3),
    "secondary_impact_height_m": _L("height of the first secondary contact", "m"),
    # batch
    "score": _L("weighted score (sum of weight x value / limit)"),
    "rank": _L("rank", kind="text"),
    "failed_criteria": _L("failed criteria", kind="text"),
    "n_failed_criteria": _L("failed criteria", kind="count"),
    "variant": _L("variant", kind="text"),
    "status": _L("status", kind="text"),
}

STANDARD_NAMES = {
    "mash": "MASH 2016",
    "nchrp350": "NCHRP Report 350",
    "en1317": "EN 1317-2",
    "occupant": "occupant tolerance (FMVSS 208 / human)",
}

# unit suffixes of a key's last part (longest first) -> (unit shown, scale)
_SUFFIXES = (
    ("_h_per_v", "H per V", 1.0), ("_kmh", "km/h", 1.0), ("_mps2", "m/s²", 1.0), ("_mps", "m/s", 1.0),
    ("_radps", "rad/s", 1.0), ("_dps", "deg/s", 1.0), ("_deg", "deg", 1.0), ("_kg", "kg", 1.0),
    ("_kn", "kN", 1.0), ("_mm", "mm", 1.0), ("_hz", "Hz", 1.0), ("_nm", "N m", 1.0), ("_ns", "N s", 1.0),
    ("_kj", "kJ", 1.0), ("_n", "kN", 1e-3), ("_j", "kJ", 1e-3), ("_m", "m", 1.0), ("_s", "s", 1.0),
    ("_g", "g", 1.0),
)


def _from_name(last: str) -> Label:
    for suffix, unit, scale in _SUFFIXES:
        if last.endswith(suffix) and len(last) > len(suffix):
            return Label(last[: -len(suffix)].replace("_", " "), unit, scale)
    return Label(last.replace("_", " "))


def label(key: str) -> Label:
    """The label of a key: the table's entry for its last dotted part (or the whole key), else
    words from its name (module doc). Energy-ledger and verdict keys of the batch table are
    worded from their parts."""
    if key in TABLE:
        return TABLE[key]
    parts = key.split(".")
    if len(parts) >= 2 and ".".join(parts[-2:]) in TABLE:  # a nested figure: first_secondary_impact.force_n
        return TABLE[".".join(parts[-2:])]
    if key.startswith("verdict_") or parts[0] == "verdict":
        std = key.removeprefix("verdict_").removeprefix("verdict.")
        return Label(f"{STANDARD_NAMES.get(std, std)} verdict", kind="text")
    if key.startswith("overall_"):
        std = key.removeprefix("overall_")
        return Label(f"{STANDARD_NAMES.get(std, std)} overall verdict", kind="text")
    last = parts[-1]
    if len(parts) > 2 and parts[-2] == "energy_j":
        words = last.replace("hardware_", "hardware: ").replace("_", " ")
        return Label(f"energy: {words}", "kJ", 1e-3)
    return TABLE.get(last) or _from_name(last)


def text(key: str) -> str:
    """"words (unit)" of a key."""
    return label(key).text()


def number(value: Any, digits: int = 3) -> str:
    """A number with `digits` significant digits, no exponent for ordinary magnitudes."""
    v = float(value)
    if not math.isfinite(v):
        return "–"
    if v == 0.0:
        return "0"
    magnitude = math.floor(math.log10(abs(v)))
    if magnitude >= 7 or magnitude < -4:
        return f"{v:.{digits - 1}e}"
    decimals = max(0, digits - 1 - magnitude)
    return f"{v:.{decimals}f}"


def show(lab: Label, value: Any) -> str:
    """A value as the label presents it: scaled number, yes / no for a flag, lists joined."""
    if value is None:
        return "–"
    if lab.kind == "flag" or isinstance(value, bool):
        return "yes" if bool(value) else "no"
    if isinstance(value, (list, tuple)):
        if not value:
            return "none"
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return ", ".join(number(float(v) * lab.scale, lab.digits) for v in value)
        return ", ".join(str(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k.replace('_', ' ')}: {show(lab, v)}" for k, v in value.items())
    if lab.kind == "count" and isinstance(value, (int, float)):
        return f"{int(round(float(value)))}"
    if isinstance(value, (int, float)):
        return number(float(value) * lab.scale, lab.digits)
    return str(value)


def show_with_unit(key: str, value: Any) -> str:
    """The value and the unit of `key` ("0.886 m"), "yes" / "no" for a flag."""
    lab = label(key)
    shown = show(lab, value)
    return f"{shown} {lab.unit}" if lab.unit and value is not None and lab.kind == "number" else shown
