"""One call per family of criteria, for the CLI (`roadside criteria`) and the pipeline.

    values = vehicle_based(time_s, accel_mps2, yaw_rate_radps)        # OIV, ORA, THIV, PHD, ASI
    values |= occupant_based(time_s, head_accel_mps2=..., chest_accel_mps2=...)  # HIC, 3 ms
    assessment = assess(merge(vehicle, occupant), standards, hardware)    # criteria.assessment
    print(assessment.to_dict())

Both return flat dicts of magnitudes (keys carry the unit) plus "windows" (key -> (t1, t2), s),
"notes" (list of str) and "not_applicable" (keys that are None because the event did not
produce them, not because a channel is missing). `merge` joins them for `assess`.
Filtering: the functions apply the SAE J211 CFC given (None = the data are already filtered):
CFC 180 for vehicle accelerations and rates, 1000 for head and 180 for chest accelerations,
the classes NCHRP 350 / MASH / EN 1317 / FMVSS 208 use.
"""

from __future__ import annotations

import numpy as np

from criteria.assessment import NOT_APPLICABLE
from criteria.en1317 import asi, thiv
from criteria.filters import cfc_filter
from criteria.flail_space import flail_space
from criteria.head_chest import clip, gadd_severity_index, hic, peak_resultant
from criteria.neck import nij, occipital_moment
from criteria.series import check_channel, check_time, cumulative_integral, start_index
from plumbing.errors import InputError

VEHICLE_CFC = 180
HEAD_CFC = 1000
CHEST_CFC = 180


def filtered(x: np.ndarray, dt: float, cfc: int | None) -> np.ndarray:
    """x filtered at SAE J211 class `cfc` (None: as it is), as every criterion here conditions
    its input; reports and recordings plot what this returns."""
    return x if cfc is None else cfc_filter(x, 1.0 / dt, cfc)


_filtered = filtered


# The value keys each function below returns (besides windows / notes / not_applicable):
# tests/pipeline/test_bad_input_cli.py::test_the_criteria_names_are_what_the_criteria_code_returns
# checks them against what the functions return.
VEHICLE_BASED_KEYS = (
    "oiv_x_mps", "oiv_y_mps", "flail_time_s", "flail_coasted_s", "ora_x_g", "ora_y_g", "flail_axis", "thiv_kmh",
    "thiv_time_s", "phd_g", "asi", "asi_time_s", "asi_method", "asi_butterworth13",
    "asi_average50", "delta_v_x_mps", "delta_v_y_mps",
)
OCCUPANT_BASED_KEYS = (  # with every channel given; each group only when its channels are
    "hic15", "hic36", "head_3ms_g", "head_3ms_continuous_g", "head_peak_g", "head_peak_time_s",
    "head_gadd_si", "chest_3ms_g", "chest_3ms_continuous_g", "chest_peak_g", "chest_peak_time_s",
    "femur_force_n", "nij", "nij_time_s", "nij_quadrant", "neck_tension_n", "neck_compression_n",
)


def vehicle_based(
    time_s,
    accel_mps2,
    yaw_rate_radps=None,
    *,
    cfc: int | None = VEHICLE_CFC,
    z_includes_gravity: bool = False,
    t_start_s: float | None = None,
    asi_method: str = "butterworth13",
    coast_after_record: bool = False,
) -> dict:
    """Vehicle-based occupant risk: flail space (NCHRP 350 / MASH), THIV, PHD, ASI.

    time_s: (n,) uniform, s (t = 0 at impact when the record has pre-event data).
    accel_mps2: (n, 3) CG acceleration, vehicle frame (x forward, y left, z up), m/s^2. Absent
        axes as zeros. z must exclude gravity unless z_includes_gravity=True (raw specific
        force, +g0 at rest), which subtracts g0 for the ASI.
    yaw_rate_radps: (n,) yaw rate about z (up), rad/s, or None (THIV then assumes no yaw and a
        note says so).
    cfc: J211 class applied to accelerations and yaw rate first; None = already filtered.
    t_start_s: occupant / head release time (default: t = 0 with pre-event data, else start).
    asi_method: which ASI filter gives "asi" ("butterworth13" EN 1317-1:2010, "average50"
        EN 1317-1:1998); both are also returned as "asi_butterworth13" / "asi_average50".
    coast_after_record: breakaway supports (criteria.flail_space): the flail-space occupant
        still inside the box at the end of the record keeps its relative velocity, the vehicle
        coasting, until it strikes; flail_coasted_s is how long after the record (0: within it)
        and the ORA is not applicable. THIV and PHD are not coasted (criteria.en1317.thiv).
    Returns keys: oiv_x_mps, oiv_y_mps, flail_time_s, flail_coasted_s, flail_axis, ora_x_g, ora_y_g, thiv_kmh,
        thiv_time_s, phd_g, asi, asi_time_s, asi_butterworth13, asi_average50, delta_v_x_mps,
        delta_v_y_mps, plus windows / notes / not_applicable.
    """
    t, dt = check_time(time_s)
    a = check_channel(accel_mps2, t.size, "accel_mps2", ncols=3)
    a = _filtered(a, dt, cfc)
    rate = None
    notes: list[str] = []
    if yaw_rate_radps is not None:
        rate = _filtered(check_channel(yaw_rate_radps, t.size, "yaw_rate_radps"), dt, cfc)
    else:
        notes.append("no yaw-rate channel: THIV computed with zero yaw rate")
    if cfc is not None:
        notes.append(f"vehicle channels filtered with SAE J211 CFC {cfc}")

    fs = flail_space(t, a[:, 0], a[:, 1], t_start_s=t_start_s, coast_after_record=coast_after_record)
    th = thiv(t, a[:, 0], a[:, 1], rate, t_start_s=t_start_s)
    asi_b = asi(t, a, method="butterworth13", z_includes_gravity=z_includes_gravity)
    asi_a = asi(t, a, method="average50", z_includes_gravity=z_includes_gravity)
    chosen = {"butterworth13": asi_b, "average50": asi_a}.get(asi_method)
    if chosen is None:
        raise InputError(f"ASI method must be 'butterworth13' or 'average50', got {asi_method!r}")

    i0 = start_index(t, t_start_s)
    dv = cumulative_integral(a[i0:, :2], dt)
    not_applicable = []
    if fs.flail_time_s is None:
        not_applicable += ["oiv_x_mps", "oiv_y_mps", "flail_time_s", "ora_x_g", "ora_y_g"]
        notes.append("the flail-space occupant did not reach 0.6 m / 0.3 m within the record")
    elif fs.coasted_s > 0.0:
        not_applicable += ["ora_x_g", "ora_y_g"]
        coast = (f"the flail-space occupant strikes the interior {fs.coasted_s:.3f} s after the end of the "
                 "record: past the breakaway support the vehicle is taken to coast (no acceleration), so "
                 "the OIV is the occupant's relative velocity at the end of the record")
        notes += [f"oiv_x_mps: {coast}", f"oiv_y_mps: {coast}"]
        notes += [f"{key}: the occupant strikes after the record (vehicle coasting): no ridedown is "
                  "recorded, and a coasting vehicle has none" for key in ("ora_x_g", "ora_y_g")]
    if th.thiv_kmh is None:
        not_applicable += ["thiv_kmh", "thiv_time_s", "phd_g"]
        notes.append("the theoretical head did not reach 0.6 m / 0.3 m within the record")
    out = fs.to_dict()
    out.update(
        flail_coasted_s=fs.coasted_s,
        flail_axis=fs.impact_axis,
        thiv_kmh=th.thiv_kmh,
        thiv_time_s=th.thiv_time_s,
        phd_g=th.phd_g,
        asi=chosen.asi,
        asi_time_s=chosen.time_s,
        asi_method=asi_method,
        asi_butterworth13=asi_b.asi,
        asi_average50=asi_a.asi,
        delta_v_x_mps=float(np.max(np.abs(dv[:, 0]))),
        delta_v_y_mps=float(np.max(np.abs(dv[:, 1]))),
    )
    out["windows"] = {
        "ora_x_g": fs.ora_x_window_s,
        "ora_y_g": fs.ora_y_window_s,
        "flail_time_s": None if fs.flail_time_s is None else (fs.start_time_s, fs.flail_time_s),
        "thiv_time_s": None if th.thiv_time_s is None else (th.start_time_s, th.thiv_time_s),
        "phd_g": th.phd_window_s,
    }
    out["notes"] = notes
    out[NOT_APPLICABLE] = not_applicable
    return out


def occupant_based(
    time_s,
    head_accel_mps2=None,
    chest_accel_mps2=None,
    *,
    femur_forces_n=(),
    neck_fz_n=None,
    neck_my_nm=None,
    neck_fx_n=None,
    head_cfc: int | None = HEAD_CFC,
    chest_cfc: int | None = CHEST_CFC,
    femur_cfc: int | None = 600,
    neck_cfc: int | None = 600,
) -> dict:
    """Dummy-based criteria: HIC15, HIC36, head / chest 3 ms clip, Gadd SI, peaks, femur.

    time_s: (n,) uniform, s. head_accel_mps2, chest_accel_mps2: (n, 3) segment-frame
    accelerations (or (n,) resultants), m/s^2, or None when the dummy channel is absent.
    femur_forces_n: iterable of (n,) femur axial forces, N, J211 sign (compression negative);
    femur_force_n is the largest compression.
    neck_fz_n, neck_my_nm, neck_fx_n: (n,) upper-neck load cell Fz (tension +), My (flexion +)
    and Fx, J211 signs; with Fx the moment is moved to the occipital condyle, without it My is
    used as it is (a note says so). Hybrid III 50th male intercepts (`criteria.neck`).
    *_cfc: J211 class applied first (None = already filtered; FMVSS 208 uses 1000 head,
    180 chest, 600 femur and neck).
    Returns keys: hic15, hic36, head_3ms_g (cumulative), head_3ms_continuous_g, head_peak_g,
        head_gadd_si, chest_3ms_g (cumulative), chest_3ms_continuous_g, chest_peak_g,
        femur_force_n (when forces given), nij, nij_quadrant, neck_tension_n,
        neck_compression_n (when neck Fz and My given), plus windows / notes.
    """
    t, dt = check_time(time_s)
    out: dict = {"windows": {}, "notes": [], NOT_APPLICABLE: []}
    if head_accel_mps2 is not None:
        head = np.asarray(head_accel_mps2, dtype=float)
        head = _filtered(check_channel(head, t.size, "head_accel_mps2", None if head.ndim == 1 else 3), dt, head_cfc)
        h15 = hic(t, head, 0.015)
        h36 = hic(t, head, 0.036)
        cum = clip(t, head, "cumulative")
        cont = clip(t, head, "continuous")
        peak = peak_resultant(t, head)
        out.update(hic15=h15.value, hic36=h36.value, head_3ms_g=cum.value_g,
                   head_3ms_continuous_g=cont.value_g, head_peak_g=peak.value_g,
                   head_peak_time_s=peak.time_s, head_gadd_si=gadd_severity_index(t, head))
        out["windows"].update(hic15=(h15.t1_s, h15.t2_s), hic36=(h36.t1_s, h36.t2_s),
                              head_3ms_continuous_g=cont.window_s)
    if chest_accel_mps2 is not None:
        chest = np.asarray(chest_accel_mps2, dtype=float)
        chest = _filtered(check_channel(chest, t.size, "chest_accel_mps2", None if chest.ndim == 1 else 3), dt,
                          chest_cfc)
        cum = clip(t, chest, "cumulative")
        cont = clip(t, chest, "continuous")
        peak = peak_resultant(t, chest)
        out.update(chest_3ms_g=cum.value_g, chest_3ms_continuous_g=cont.value_g,
                   chest_peak_g=peak.value_g, chest_peak_time_s=peak.time_s)
        out["windows"]["chest_3ms_continuous_g"] = cont.window_s
    forces = [check_channel(f, t.size, "femur force") for f in femur_forces_n]
    if forces:
        compression = max(float(np.max(-_filtered(f, dt, femur_cfc))) for f in forces)
        out["femur_force_n"] = max(compression, 0.0)
    if neck_fz_n is not None and neck_my_nm is not None:
        fz = _filtered(check_channel(neck_fz_n, t.size, "neck_fz_n"), dt, neck_cfc)
        my = _filtered(check_channel(neck_my_nm, t.size, "neck_my_nm"), dt, neck_cfc)
        if neck_fx_n is not None:
            my = occipital_moment(my, _filtered(check_channel(neck_fx_n, t.size, "neck_fx_n"), dt, neck_cfc))
        else:
            out["notes"].append("no neck Fx: Nij uses the load-cell My without the condyle offset")
        n = nij(t, fz, my)
        out.update(nij=n.value, nij_time_s=n.time_s, nij_quadrant=n.quadrant,
                   neck_tension_n=n.tension_n, neck_compression_n=n.compression_n)
    return out


def merge(*results: dict) -> dict:
    """Join the dicts of vehicle_based / occupant_based (windows, notes, not_applicable merged)."""
    out: dict = {"windows": {}, "notes": [], NOT_APPLICABLE: []}
    for r in results:
        for key, value in r.items():
            if key == "windows":
                out["windows"].update(value)
            elif key in ("notes", NOT_APPLICABLE):
                out[key] = out[key] + list(value)
            else:
                out[key] = value
    return out
