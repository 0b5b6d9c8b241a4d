"""The `nbdl-15g-frontal` validation case: the NBDL 15 g frontal volunteer sleds.

Seven volunteers (Ewing & Thomas 1972; data: occupant/data/calibration/nbdl_15g_frontal.toml,
which states its sources) sat erect on a rigid seat, held by a tight harness, on a sled stopped
from about 17 m/s at about 15 g; the head and neck responded to the torso's motion without
striking anything. The case seats the body in occupant/data/interior_nbdl_sled.toml (upright rigid
seat, lap belt and two shoulder straps, hands held beside the thighs: all belts of that file are
worn at once) and decelerates it with the trapezoid fitted to the sled acceleration recovered from
the volunteers' own head data (the data file's [pulse]: 16.5 g plateau, 28 ms ramps, 16.88 m/s).

What is compared (like for like with the data set):
- head_peak_x_g: the largest deceleration of the head CG in laboratory (sled) axes, g: the
  inertial acceleration of the head CG rotated into the vehicle frame (the sled does not rotate);
- head_flexion_peak_deg: the head's rotation about the lateral axis from its seated attitude,
  flexion positive (the pitch of the head segment relative to the sled, z-y'-x'' angles);
- head_peak_z_down_g / head_peak_z_up_g: the extremes of the vertical (z up) head acceleration;
- head_drop_peak_mm: the largest downward displacement of the head CG relative to the sled;
- their times on the data set's time base (model time + the pulse onset, 53 ms).
Each is printed beside the volunteers' mean, SD and range. The model's time histories of the five
channels are rated against the volunteers' mean curves over the data set's window (40-250 ms)
with ISO/TS 18571 and Sprague-Geers (criteria/comparison; the 5 ms mean curves resampled to
10 kHz as that module does). The model has one neck joint at the
base of the neck (T1): the head cannot translate relative to T1 without rotating, so the head's
early translation (the volunteers' sharp first x peak at about 97 ms, with the head rotated only
about 5 deg) has no counterpart; the model's x peak comes from the head's deceleration as it
rotates. The peak times are reported so this shows.

The neck's range of motion in flexion and its damping are fitted to this case (docs/
occupant-model.md "Calibration"); the other figures (z accelerations, the drop, the times) are
not fitted.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from occupant.belts import Restraint
from occupant.body import load_body
from occupant.calibration import load_calibration, volunteer_stats
from occupant.interior import load_interior
from occupant.posture import seated_posture_memo
from occupant.result import matrix_from_euler_zyx as euler_zyx_to_matrix
from plumbing.constants import G0

NAME = "nbdl-15g-frontal"
DATA = "nbdl_15g_frontal"
INTERIOR = "nbdl_sled"
DURATION_S = 0.22  # onset + 220 ms: past the volunteers' flexion peak (about 112 ms after onset)
COMPARED = ("head_peak_x_g", "head_flexion_peak_deg", "head_peak_z_down_g", "head_peak_z_up_g",
            "head_drop_peak_mm", "head_peak_x_time_ms", "head_flexion_peak_time_ms",
            "head_drop_peak_time_ms")
# the figures the issue asks to be shown: (figure, test) with test "sd" (within one SD of the
# volunteers' mean) or "range" (within their range)
REQUIRED = (("head_peak_x_g", "sd"), ("head_flexion_peak_deg", "range"))


def pulse_path(doc: dict | None = None):
    """The case's sled path: the fitted trapezoid, deceleration starting at t = 0."""
    from occupant.sled_pulse import trapezoid_pulse
    from vehicle.path import VehiclePath

    p = (doc or load_calibration(DATA))["pulse"]
    v0 = float(p["velocity_change_mps"])
    t, ax = trapezoid_pulse(v0, float(p["plateau_g"]), float(p["ramp_ms"]) / 1000.0,
                            DURATION_S + 0.01)
    return VehiclePath.from_longitudinal_pulse(t, ax, v0)


# The neck's two fitted parameters (docs/occupant-model.md, Calibration, Neck) were fitted with
# the rigid chest, so the case runs with it; with the deflecting chest (occupant/sternum.py) the
# harness's two shoulder straps compress the sternum about 100 mm and the head's x peak
# leaves the volunteers' spread (docs/occupant-model.md, Thorax; docs/validation.md, What the
# deflecting chest changes): the neck is not refitted to it.
CHEST = "rigid"


def harness(interior) -> Restraint:
    """Every belt of the NBDL interior, worn together (lap belt, both shoulder straps, hands)."""
    return Restraint(option="nbdl_harness", belts=tuple(interior.belts.values()))


@dataclass
class NBDLResult:
    name: str
    figures: dict  # model figures (COMPARED and model-only ones)
    volunteers: dict  # figure -> {mean, sd, min, max, n, values}
    comparison: dict  # figure -> {simulated, mean, sd, min, max, within_sd, within_range, z}
    required: dict  # figure -> {"test": "sd" | "range", "met": bool}
    curves: dict  # data-time grid (ms) with the model's and the volunteers' mean/sd curves
    ratings: dict  # channel -> {"iso18571": {...}, "sprague_geers": {m, p, c}} vs the mean curve
    source: str = ""
    notes: str = ""
    wall_s: float = 0.0
    method: str = "rk4"
    reported: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def head_kinematics(res, onset_ms: float, head_proximal_m) -> dict[str, np.ndarray]:
    """Head CG acceleration (g, sled axes), flexion (deg), displacement (mm) relative to the
    sled, and the upper torso's pitch change (deg), on the data set's time base (ms).
    head_proximal_m: the head segment's proximal end point in its own frame from its CG (the
    body file's ends_m[0]), to recover the CG from the end-point table."""
    ori = res.tables["orientation"]
    R = euler_zyx_to_matrix(ori["head_roll"].to_numpy(), ori["head_pitch"].to_numpy(),
                            ori["head_yaw"].to_numpy())
    acc = np.einsum("nij,nj->ni", R, res.segment_acceleration("head")) / G0
    ep = res.tables["end_points"]
    prox = ep[[f"head_proximal_{a}" for a in "xyz"]].to_numpy()
    cg = prox - np.einsum("nij,j->ni", R, np.asarray(head_proximal_m, float))
    pitch = ori["head_pitch"].to_numpy()
    torso = ori["upper_torso_pitch"].to_numpy()
    return {
        "time_ms": res.time_s * 1000.0 + onset_ms,
        "head_ax_g": acc[:, 0], "head_az_g": acc[:, 2],
        "head_flexion_deg": np.degrees(pitch - pitch[0]),
        "head_dx_mm": (cg[:, 0] - cg[0, 0]) * 1000.0, "head_dz_mm": (cg[:, 2] - cg[0, 2]) * 1000.0,
        "t1_flexion_deg": np.degrees(torso - torso[0]),
        "neck_flexion_deg": np.degrees((pitch - pitch[0]) - (torso - torso[0])),
    }


def figures_of(k: dict) -> dict:
    t = k["time_ms"]
    i, j, m = int(np.argmin(k["head_ax_g"])), int(np.argmax(k["head_flexion_deg"])), \
        int(np.argmin(k["head_dz_mm"]))
    return {
        "head_peak_x_g": float(-k["head_ax_g"][i]), "head_peak_x_time_ms": float(t[i]),
        "head_flexion_peak_deg": float(k["head_flexion_deg"][j]),
        "head_flexion_peak_time_ms": float(t[j]),
        "head_peak_z_down_g": float(-k["head_az_g"].min()),
        "head_peak_z_up_g": float(k["head_az_g"].max()),
        "head_drop_peak_mm": float(-k["head_dz_mm"][m]), "head_drop_peak_time_ms": float(t[m]),
        "t1_flexion_peak_deg": float(k["t1_flexion_deg"].max()),
        "neck_flexion_peak_deg": float(k["neck_flexion_deg"].max()),
    }


CHANNELS = ("head_ax_g", "head_az_g", "head_flexion_deg", "head_dx_mm", "head_dz_mm")


def compare_curves(kin: dict, curves_doc: dict) -> tuple[dict, dict]:
    """The model's channels on the data file's grid beside the volunteers' mean and SD, and the
    ISO/TS 18571 and Sprague-Geers ratings of the model against the mean (10 kHz, as
    criteria.comparison.iso18571.rate resamples). Before the pulse onset the model is at rest."""
    from criteria.comparison.iso18571 import rate, resample_10khz
    from criteria.comparison.sprague_geers import sprague_geers

    grid = np.asarray(curves_doc["time_ms"], float)
    if kin["time_ms"][-1] < grid[-1]:
        raise ValueError(f"NBDL: the run ends at {kin['time_ms'][-1]:.0f} ms, before the data "
                         f"window's {grid[-1]:.0f} ms")
    curves, ratings = {"time_ms": grid.tolist()}, {}
    for ch in CHANNELS:
        mean = np.asarray(curves_doc[f"{ch}_mean"], float)
        model = np.interp(grid, kin["time_ms"], kin[ch], left=0.0)
        curves[ch] = {"model": model.tolist(), "mean": mean.tolist(),
                      "sd": list(curves_doc[f"{ch}_sd"])}
        t10, ref10 = resample_10khz(grid / 1000.0, mean)
        mod10 = np.interp(t10 * 1000.0, kin["time_ms"], kin[ch], left=0.0)
        iso = rate(t10, ref10, mod10)
        ratings[ch] = {"iso18571": iso.to_dict() | {"shift_ms": iso.shift_samples * 0.1},
                       "sprague_geers": sprague_geers(ref10, mod10).to_dict()}
    return curves, ratings


def run_nbdl(dt_s: float = 2e-5, method: str = "rk4", rtol: float = 1e-6,
             body: str = "body_50th_male", output_rate_hz: float = 10000.0,
             pulse: dict | None = None, chest: str = CHEST) -> NBDLResult:
    """Simulate the case (seated posture settled first) and compare with the volunteers.

    pulse: fields of the data file's [pulse] table replaced (plateau_g, ramp_ms,
    velocity_change_mps), for sensitivity studies; chest: the shipped case's is CHEST."""
    from occupant.simulate import simulate

    doc = load_calibration(DATA)
    if pulse:
        unknown = set(pulse) - set(doc["pulse"])
        if unknown:
            raise ValueError(f"run_nbdl: no pulse field {sorted(unknown)[0]!r}")
        doc = {**doc, "pulse": {**doc["pulse"], **pulse}}
    onset_ms = float(doc["pulse"]["onset_ms"])
    b = load_body(body)
    interior = load_interior(INTERIOR)
    posture = seated_posture_memo(b, interior)
    t0 = time.perf_counter()
    res = simulate(posture.body, interior, harness(interior), pulse_path(doc),
                   duration_s=DURATION_S, method=method, dt_s=dt_s, output_rate_hz=output_rate_hz,
                   q0=posture.q, rtol=rtol, atol_q=0.1 * rtol, atol_v=10.0 * rtol,
                   chest=chest)
    wall = time.perf_counter() - t0
    kin = head_kinematics(res, onset_ms, b.ends[b.segment("head"), 0])
    figs = figures_of(kin)
    stats = volunteer_stats(DATA)
    comparison = {}
    for key in COMPARED:
        s = stats[key]
        x = figs[key]
        comparison[key] = {"simulated": x, "mean": s.mean, "sd": s.sd, "min": s.low,
                           "max": s.high, "within_sd": s.within_sd(x),
                           "within_range": s.within_range(x), "z": (x - s.mean) / s.sd}
    required = {key: {"test": test, "met": bool(comparison[key]["within_sd" if test == "sd"
                                                                 else "within_range"])}
                for key, test in REQUIRED}
    curves, ratings = compare_curves(kin, doc["curves"])
    src = doc.get("meta", {}).get("name", DATA)
    return NBDLResult(
        name=NAME, figures=figs, volunteers={k: s.as_dict() for k, s in stats.items()},
        comparison=comparison, required=required, curves=curves, ratings=ratings,
        source=f"occupant/data/calibration/{src}.toml (Ewing & Thomas 1972 volunteers, ARCGen-"
               f"Python NBDL data set)",
        notes="neck flexion range of motion and damping fitted to this case; one neck joint at "
              "T1, so the head's early translation (first x peak) has no counterpart",
        wall_s=wall, method=method,
        reported={k: comparison[k]["mean"] for k in COMPARED})


def describe_nbdl(r: NBDLResult) -> str:
    """Each compared figure beside the volunteers' mean, SD and range."""
    lines = [f"{r.name:26s} NBDL 15 g frontal volunteers (n = {r.volunteers['head_peak_x_g']['n']}),"
             f" model vs volunteers' mean +- SD [range]"]
    for key in COMPARED:
        c = r.comparison[key]
        unit = key.rsplit("_", 1)[-1]
        flag = "within 1 SD" if c["within_sd"] else ("within range" if c["within_range"]
                                                    else "outside range")
        lines.append(f"  {key:28s} {c['simulated']:7.1f} {unit:3s} vs {c['mean']:6.1f} +- "
                     f"{c['sd']:4.1f} [{c['min']:.1f}, {c['max']:.1f}]  {flag}")
    f = r.figures
    lines.append(f"  model only: T1 (upper torso) flexion peak {f['t1_flexion_peak_deg']:.1f} deg, "
                 f"neck (head relative to T1) {f['neck_flexion_peak_deg']:.1f} deg")
    for ch, rt in r.ratings.items():
        iso, sg = rt["iso18571"], rt["sprague_geers"]
        lines.append(f"  {ch:28s} ISO/TS 18571 {iso['overall']:.3f} ({iso['grade']}: corridor "
                     f"{iso['corridor']:.2f}, phase {iso['phase']:.2f}, magnitude "
                     f"{iso['magnitude']:.2f}, slope {iso['slope']:.2f}), Sprague-Geers M "
                     f"{sg['m']:+.2f} P {sg['p']:.2f} C {sg['c']:.2f} vs the mean curve")
    req = "; ".join(f"{k} {'within 1 SD' if v['test'] == 'sd' else 'within the range'}: "
                    f"{'yes' if v['met'] else 'NO'}" for k, v in r.required.items())
    lines.append(f"  required: {req}")
    return "\n".join(lines)


__all__ = ["NAME", "NBDLResult", "run_nbdl", "describe_nbdl", "pulse_path", "harness",
           "head_kinematics", "figures_of", "compare_curves", "euler_zyx_to_matrix", "CHANNELS"]
