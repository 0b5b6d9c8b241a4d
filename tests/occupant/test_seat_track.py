"""The by-stature seat track (occupant/seat_track.py) and the settling harness
(seating.settle_belts, occupant/posture.py): the rule against its source's regression, the
50th male's seat unmoved, what moves with the seat, and bad [seating] fields refused."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from occupant.body import load_body
from occupant.interior import DATA_DIR, load_interior
from occupant.seat_track import (
    SEAT_REARWARD_PER_STATURE,
    seat_for,
    seat_gaps_m,
    stature_m,
    track_offset_m,
)
from plumbing.errors import InputError

SEDAN = DATA_DIR / "interior_sedan_driver.toml"


def hipcenter_mm(stature_cm: float) -> float:
    """The source's regression (Faraway 2005, seatpos data of the UMTRI / HuMoSim mock-up study):
    hip-centre fore-aft position, mm, forward +, on bare-foot stature in cm."""
    return 556.3 - 4.265 * stature_cm


@pytest.fixture(scope="module")
def sedan():
    return load_interior("sedan_driver")


@pytest.mark.parametrize("stature", [1.55, 1.62, 1.70, 1.80, 1.88])
def test_offset_follows_the_regression(sedan, stature):
    """Inside the travel the seat moves as the regression moves the hip centre between the
    reference stature (1.75 m at h_point_m) and this one."""
    want = (hipcenter_mm(100 * stature) - hipcenter_mm(175.0)) / 1000.0
    assert track_offset_m(sedan.seating, stature) == pytest.approx(want, abs=1e-9)


def test_offset_is_clamped_to_the_travel(sedan):
    rear, front = sedan.seating.seat_track_travel_m
    assert (rear, front) == (-0.12, 0.12)
    assert track_offset_m(sedan.seating, 1.20) == front  # a very short driver: full forward
    assert track_offset_m(sedan.seating, 2.20) == rear  # a very tall one: full rearward
    assert track_offset_m(_with_seating(sedan, seat_track="fixed").seating, 1.50) == 0.0


def test_shipped_tracks():
    """The driver interiors adjust by stature; sleds and the cart seat every subject alike."""
    tracks = {p.stem.removeprefix("interior_"): load_interior(p.stem.removeprefix("interior_")).seating.seat_track
              for p in DATA_DIR.glob("interior_*.toml")}
    assert tracks == {"sedan_driver": "by_stature", "pickup_driver": "by_stature",
                      "nbdl_sled": "fixed", "sled_rigid_seat": "fixed", "validation_cart": "fixed"}


def test_the_50th_male_seat_does_not_move(sedan):
    assert seat_for(load_body("body_50th_male"), sedan) is sedan


@pytest.mark.parametrize("name, dx", [("body_5th_female", 0.4265 * (1.75 - 1.501)),
                                      ("body_95th_male", -0.4265 * (1.88 - 1.75))])
def test_the_seat_moves_and_the_car_stays(sedan, name, dx):
    """The seat's surfaces, its head restraint and the design H-point move by dx along x; the
    floor, pedals, wheel, panel and belt anchors stay."""
    body = load_body(name)
    assert SEAT_REARWARD_PER_STATURE == 0.4265
    assert stature_m(body) == pytest.approx(body.meta["stature_m"])
    moved = seat_for(body, sedan)
    shift = np.array([dx, 0.0, 0.0])
    np.testing.assert_allclose(moved.seating.h_point_m - sedan.seating.h_point_m, shift, atol=1e-12)
    for a, b in zip(sedan.surfaces, moved.surfaces, strict=True):
        seat = a.name.startswith("seat_") or a.name == "head_restraint"
        np.testing.assert_allclose(b.vertices_m - a.vertices_m,
                                   np.broadcast_to(shift if seat else np.zeros(3), a.vertices_m.shape),
                                   atol=1e-12)
    assert moved.belts == sedan.belts


def _edit(tmp_path, old, new):
    text = SEDAN.read_text()
    assert old in text
    p = tmp_path / "interior_bad.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def _with_seating(interior, **fields):
    return dataclasses.replace(interior, seating=dataclasses.replace(interior.seating, **fields))


@pytest.mark.parametrize("old, new, field, value", [
    ('seat_track = "by_stature"', 'seat_track = "sliding"', "seating.seat_track", "sliding"),
    ("seat_track_travel_m = [-0.12, 0.12]", "seat_track_travel_m = [0.12, -0.12]",
     "seating.seat_track_travel_m", "0.12"),
    ("seat_track_travel_m = [-0.12, 0.12]", "seat_track_travel_m = [-0.4, 0.4]",
     "seating.seat_track_travel_m", "0.4"),
    ("seat_track_reference_stature_m = 1.75", "seat_track_reference_stature_m = 17.5",
     "seating.seat_track_reference_stature_m", "17.5"),
    ('seat_track = "by_stature"', 'seat_track = "by_stature"\nsettle_belts = ["harness"]',
     "seating.settle_belts", "harness"),
])
def test_bad_seating_fields_are_refused(tmp_path, old, new, field, value):
    p = _edit(tmp_path, old, new)
    with pytest.raises(InputError) as err:
        load_interior(p)
    msg = str(err.value)
    assert "\n" not in msg and p.name in msg and field in msg and value in msg


def test_a_body_without_stature_on_a_moving_seat(sedan):
    body = load_body("body_50th_male")
    bare = dataclasses.replace(body, meta={k: v for k, v in body.meta.items() if k != "stature_m"})
    with pytest.raises(InputError, match=re.escape("meta.stature_m")):
        seat_for(bare, sedan)
    assert seat_for(bare, load_interior("nbdl_sled")).name == "nbdl_sled"  # a fixed seat needs none


def _trunk_lean_deg(body, q) -> float:
    """Forward lean of the upper torso's z axis from vertical (deg, top forward +)."""
    from occupant.posture import _placements

    z = _placements(body, q)[0][body.segment("upper_torso")][:, 2]
    return float(np.degrees(np.arctan2(z[0], z[2])))


@pytest.mark.slow
def test_the_95th_male_tips_forward_on_the_nbdl_seat_unharnessed():
    """The cause the harness removes (docs/occupant-model.md "Body sizes"): in the first second
    of settling without the NBDL harness the 95th male's trunk leaves the upright seat back and
    tips forward (about 15 deg); in the harness it stays within 2 deg of where it was placed."""
    from occupant import posture

    nbdl = load_interior("nbdl_sled")
    assert nbdl.seating.settle_belts == ("lap", "torso_left", "torso_right")
    body = load_body("body_95th_male")
    q0 = posture.place_seated(body, nbdl)
    body = body.with_joint_rest(q0)
    calm = posture.settling_interior(nbdl)
    lean0 = _trunk_lean_deg(body, q0)
    bare, _ = posture.settle(body, calm, q0, 1.0)
    held, _ = posture.settle(body, calm, q0, 1.0, restraint=posture.settling_restraint(nbdl))
    assert _trunk_lean_deg(body, bare) - lean0 > 8.0
    assert abs(_trunk_lean_deg(body, held) - lean0) < 2.0


@pytest.mark.slow
def test_the_harness_leaves_a_body_that_stays_put_unchanged():
    """Settling in the slack-free harness gives the 50th male, who barely moves away from the
    seat back while settling, nearly the posture of settling unbelted (measured: 1.9e-3 at most
    over q, m and quaternion components, with the hips' and knees' springs): the straps act only
    on a body that leaves the seat."""
    from occupant.posture import seated_posture

    nbdl = load_interior("nbdl_sled")
    bare = _with_seating(nbdl, settle_belts=())
    body = load_body("body_50th_male")
    assert np.abs(seated_posture(body, nbdl).q - seated_posture(body, bare).q).max() < 3e-3


@pytest.mark.parametrize("interior_name", ["sedan_driver", "pickup_driver"])
def test_each_size_sits_clear_of_the_wheel_and_the_knee_bolster(interior_name):
    """On its by-stature seat (placed posture) every body's chest sphere is at least 0.25 m
    from the wheel hub (the distance NHTSA advises drivers to keep, 10 in) and its knees clear
    the knee bolster; the smaller the driver, the closer both."""
    base = load_interior(interior_name)
    gaps = [seat_gaps_m(load_body(name), base)
            for name in ("body_5th_female", "body_50th_male", "body_95th_male")]
    hub_gaps, knee_gaps = [g[0] for g in gaps], [g[1] for g in gaps]
    assert min(hub_gaps) >= 0.25 and min(knee_gaps) > 0.0
    assert hub_gaps == sorted(hub_gaps) and knee_gaps == sorted(knee_gaps)
