"""The figures of one simulated impact: impact severity indices (OIV, ORA, THIV, PHD, ASI), exit
conditions, attitude extremes, hardware response and the energy ledger, as one JSON-ready dict,
for `roadside impact`. `notes` says, per field, why a figure is null or what it means for this
hardware (each hardware type's `adjust_summary`; terrain: vehicle/impact/terrain_summary.py).

Its verdicts take the route the criteria stage of `roadside run` / `roadside batch` takes
(pipeline.stages.compute_criteria) for the same impact: the tolerance class from the hardware's
type (vehicle/impact/hardware/registry.py), `stability` (max roll / pitch, rollover; MASH /
NCHRP 350 criterion F, EN 1317) from criteria.stability.from_impact on the hardware response and
the exact path, and `post_impact_verdicts` (MASH / NCHRP 350 criterion A and M, MASH exit box,
EN 1317-2 containment and CEN box; criteria.exit_box) on the post-impact values of
vehicle.impact.post_impact, which `post_impact` holds with the figures behind them."""

from __future__ import annotations

import numpy as np

from criteria.exit_box import post_impact_verdicts
from criteria.stability import from_impact, stability_verdicts
from vehicle.impact.exit_conditions import STOPPED_MPS, exit_conditions
from vehicle.impact.hardware.registry import hardware_type_of, tolerance_class
from vehicle.impact.post_impact import KEYS as POST_IMPACT_KEYS
from vehicle.impact.post_impact import post_impact_values
from vehicle.impact.severity_indices import severity_indices
from vehicle.impact.simulate import ImpactResult
from vehicle.impact.terrain_summary import ROLLOVER_TILT_DEG, tilt_deg


def stopping_distance_m(r: ImpactResult) -> float | None:
    """CG travel from first contact until the speed falls below 0.5 m/s (None if it never does)."""
    speed = np.linalg.norm(r.velocity_mps[:, :2], axis=1)
    after = np.flatnonzero((r.time_s >= 0.0) & (speed < STOPPED_MPS))
    if after.size == 0:
        return None
    i0 = int(np.searchsorted(r.time_s, 0.0))
    return float(np.linalg.norm(r.position_m[after[0], :2] - r.position_m[i0, :2]))


def hardware_response(r: ImpactResult) -> dict[str, dict]:
    """Each hardware's response (a copy), with the figures its type adds from the vehicle's motion
    (`HardwareType.response_figures`; terrain: attitude extremes, rollover, CG rise)."""
    out = {name: dict(resp) for name, resp in r.hardware_response.items()}
    for device in r.setup.hardware:
        kind = hardware_type_of(device)
        if kind is not None and kind.response_figures is not None:
            out[device.name].update(kind.response_figures(r))
    return out


def secondary_impact(r: ImpactResult) -> dict | None:
    """The released support's strikes on the vehicle at or above the windshield (roof,
    windshield), over the breakaway hardware: first time (s from first contact), lowest contact
    height, contact-point steps, the normal impulse (N s) and the peak force (`peak_force_n`: the
    largest force of one step, summed over its contact points). `compliant` says whether the
    vehicle's roof was the spring-damper of its `[roof]` data (vehicle_spec.RoofSpec): then the peak
    is the physical force of the strike, bounded and converging as dt falls; on a vehicle without
    one the strike is rigid-on-rigid and the peak is impulse / dt, no physical figure (see
    vehicle.impact.hardware.breakaway_sign). None when nothing struck the vehicle that high."""
    t0 = r.impact_time_s or 0.0
    hits = [resp for resp in r.hardware_response.values()
            if str(resp.get("type", "")).startswith("breakaway") and resp.get("secondary_impacts")]
    if not hits:
        return None
    return {"first_time_s": min(resp["first_secondary_impact"]["time_s"] for resp in hits) - t0,
            "height_m": min(resp["first_secondary_impact"]["height_m"] for resp in hits),
            "contact_point_steps": sum(resp["secondary_impacts"] for resp in hits),
            "impulse_ns": sum(resp["secondary_impulse_ns"] for resp in hits),
            "peak_force_n": max(resp["secondary_peak_force_n"] for resp in hits),
            "compliant": all(resp.get("secondary_contact_stiffness_n_per_m") is not None for resp in hits)}


def impact_summary(r: ImpactResult, variant: str = "mash") -> dict:
    hardware_class = tolerance_class(r.setup.hardware)
    # Past a breakaway support the vehicle coasts on: the flail-space occupant keeps moving
    # after the record until it strikes (criteria.flail_space, coast_after_record).
    risk = severity_indices(r.to_channels(), variant, coast_after_record=hardware_class == "breakaway")
    euler = r.euler_rpy_deg()
    tilt = tilt_deg(r)
    hw = next(iter(r.hardware_response.values()), {})
    deflection = hw.get("dynamic_deflection_m")
    if deflection is None:
        deflection = hw.get("max_stroke_m")
    lost = r.energy_j["vehicle_mechanical_lost"]
    hardware = hardware_response(r)
    summary = {
        "test": r.setup.label,
        "vehicle": r.setup.vehicle.name,
        "impact_speed_kmh": r.setup.speed_mps * 3.6,
        **{k: risk[k] for k in ("oiv_x_mps", "oiv_y_mps", "ora_x_g", "ora_y_g", "flail_time_s", "flail_coasted_s",
                                "thiv_kmh", "phd_g", "asi")},
        "dynamic_deflection_m": deflection,
        "working_width_m": hw.get("working_width_m"),
        "stopping_distance_m": stopping_distance_m(r),
        **exit_conditions(r),
        "delta_v_kmh": float((r.setup.speed_mps - np.linalg.norm(r.velocity_mps[-1, :2])) * 3.6),
        "max_roll_deg": float(np.max(np.abs(euler[:, 0]))),
        "max_pitch_deg": float(np.max(np.abs(euler[:, 1]))),
        "max_tilt_deg": float(np.max(tilt)),
        "rollover": bool(np.any(tilt > ROLLOVER_TILT_DEG)),
        "max_crush_m": float(np.max(r.crush_m)),
        "contact_end_s": r.contact_end_s,
        "energy_j": r.energy_j,
        "energy_residual_fraction": r.energy_j["residual"] / lost if lost > 0 else None,
        "hardware": hardware,
        "dt_s": r.setup.dt_s,
        "duration_s": r.setup.duration_s,
        "notes": {},
    }
    for device in r.setup.hardware:
        kind = hardware_type_of(device)
        if kind is not None and kind.adjust_summary is not None:
            kind.adjust_summary(summary, hardware[device.name])
    summary["secondary_impact"] = secondary_impact(r) if hardware_class == "breakaway" else None
    # the run's criteria stage judges stability on the same values (criteria.stability.from_impact)
    summary["stability"] = stability_verdicts(from_impact(hardware, r.to_path()), hardware_class)
    post, post_notes, not_applicable = post_impact_values(r, exit_conditions(r))
    summary.update({k: post[k] for k in POST_IMPACT_KEYS})
    summary["post_impact"] = post
    summary["notes"].update(post_notes)
    summary["post_impact_verdicts"] = post_impact_verdicts({**post, "not_applicable": not_applicable},
                                                           hardware_class)
    if summary["dynamic_deflection_m"] is None and "dynamic_deflection_m" not in summary["notes"]:
        summary["notes"]["dynamic_deflection_m"] = "the hardware reports no deflection or stroke"
    if summary["flail_coasted_s"] > 0.0:
        coast = (f"the occupant strikes the interior {summary['flail_coasted_s']:.3f} s after the end of the "
                 "run: past the breakaway support the vehicle is taken to coast (no acceleration), so the OIV "
                 "is the occupant's relative velocity at the end of the run")
        summary["notes"].setdefault("oiv_x_mps", coast)
        summary["notes"].setdefault("oiv_y_mps", coast)
        for key in ("ora_x_g", "ora_y_g"):
            summary["notes"].setdefault(key, "the occupant strikes after the run (vehicle coasting): no ridedown "
                                             "is recorded, and a coasting vehicle has none")
    for key in ("oiv_x_mps", "oiv_y_mps", "ora_x_g", "ora_y_g"):
        if summary[key] is None and key not in summary["notes"]:
            summary["notes"][key] = ("the flail-space occupant did not reach the interior within the run "
                                     "(no occupant impact)")
    return summary
