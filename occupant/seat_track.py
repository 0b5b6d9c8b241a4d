"""Fore-aft seat adjustment by body size: where a driver of a given stature puts the seat.

An interior's [seating] table chooses it (occupant/interior.py, `Seating`):

- `seat_track = "fixed"` (the default; sled fixtures, passenger seats, the validation cart):
  every body sits at `h_point_m`, as a sled puts every subject on the same seat.
- `seat_track = "by_stature"` (the shipped driver interiors): the seat (its `seat_*` surfaces,
  the head restraint and the design H-point, `Interior.seat_shifted`) moves along the vehicle x
  axis by

      dx = -SEAT_REARWARD_PER_STATURE * (stature - seat_track_reference_stature_m)

  clamped to `seat_track_travel_m` = [rearmost, foremost] (m from `h_point_m`, forward +). The
  track is taken horizontal; belt anchors, floor, pedals, wheel and panel stay where they are.
  `h_point_m` is the seat position of a driver of the reference stature (1.75 m, the 50th male,
  whom the FMVSS 208 dummy positioning procedures seat at mid track), so that body's seat does
  not move.

The rule (`SEAT_REARWARD_PER_STATURE`): drivers' own seat choice in the UMTRI / HuMoSim mock-up
study of 38 drivers (the `seatpos` data, Faraway 2005, "Linear Models with R", Chapman & Hall,
ch. 9; data of the HuMoSim laboratory, University of Michigan): the hip-centre position
regressed on bare-foot stature, hipcenter = 556.3 - 4.265 Ht (hipcenter in mm, forward +,
Ht in cm; the least-squares line of the 38 drivers' data, re-derived from a public copy of the
data set: slope -4.26498 mm/cm, intercept 556.255 mm), i.e.
0.4265 m of rearward H-point travel per m of stature. The UMTRI seat-position
models behind SAE J4004 (Flannagan, Manary, Schneider and Reed 1998, SAE 980651) find stature
the dominant term with a slope of the same size; their package terms (seat height H30, wheel
position) are not modelled here. What the rule does not capture (estimates): the spread about
the mean (the residual scatter of drivers' choices is several centimetres), the vertical track
motion, and the dummy procedures' discrete positions (FMVSS 208 seats the 5th female dummy full
forward: with the shipped 0.24 m track that is 0.12 m ahead of mid track, where this rule puts
a 1.501 m driver 0.106 m ahead).
"""

from __future__ import annotations

import numpy as np

from occupant.body import Body
from occupant.interior import Interior

# m of rearward H-point travel per m of stature (module doc: Faraway 2005, seatpos: 4.265 mm/cm)
SEAT_REARWARD_PER_STATURE = 0.4265


def stature_m(body: Body) -> float:
    """The body's standing height (m), from its file's `meta.stature_m` (a scaled body's
    target); NaN if the file does not state it."""
    value = body.meta.get("stature_m")
    return float(value) if isinstance(value, (int, float)) else float("nan")


def track_offset_m(seating, stature: float) -> float:
    """Fore-aft H-point offset (m, forward +) from `seating.h_point_m` for a driver of `stature`
    (m): the stature rule clamped to the seat track's travel; 0 for a fixed seat."""
    if seating.seat_track != "by_stature":
        return 0.0
    rear, front = seating.seat_track_travel_m
    dx = -SEAT_REARWARD_PER_STATURE * (stature - seating.seat_track_reference_stature_m)
    return float(min(front, max(rear, dx)))


def seat_for(body: Body, interior: Interior) -> Interior:
    """The interior with its seat where `body` puts it (module doc); the same interior for a
    fixed seat or a body of the reference stature. A by-stature seat needs the body's stature:
    a body file without `meta.stature_m` is refused (InputError)."""
    if interior.seating.seat_track != "by_stature":
        return interior
    stature = stature_m(body)
    if not np.isfinite(stature):
        from plumbing.errors import InputError

        raise InputError(f"{body.source}: meta.stature_m: the seat of {interior.source} moves "
                         f"by stature (seating.seat_track = \"by_stature\") and the body file "
                         f"states none")
    return interior.seat_shifted([track_offset_m(interior.seating, stature), 0.0, 0.0])


def seat_gaps_m(body: Body, interior: Interior) -> tuple[float, float]:
    """(chest sphere surface to the wheel hub, the rim's centre; left knee sphere surface to the
    knee bolster's plane), m, of `body` placed (occupant.posture.place_seated, before settling)
    on the seat `seat_for` gives it in `interior`, which has a steering wheel and a knee
    bolster."""
    from occupant.posture import place_seated
    from occupant.simulate import sphere_positions

    seated = seat_for(body, interior)
    p = sphere_positions(body, place_seated(body, seated))
    surf = {s.name: s for s in seated.surfaces}
    chest, knee = body.sphere_names.index("chest"), body.sphere_names.index("left_knee")
    hub_gap = np.linalg.norm(surf["steering_wheel"].vertices_m.mean(axis=0) - p[chest]) - body.sphere_radius[chest]
    bolster = surf["knee_bolster"]
    knee_gap = (p[knee] - bolster.vertices_m[0]) @ bolster.normal - body.sphere_radius[knee]
    return float(hub_gap), float(knee_gap)
