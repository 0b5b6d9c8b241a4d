"""Tolerance tables, as data, each limit with its source.

A `Limit` says: a value above `limit` fails; a value above `preferred` (when the standard has a
preferred value) passes but above the preferred value. Criterion keys are the value keys of
`criteria.assessment` (units in the key). Values are magnitudes.

How the figures were established (be careful with the ones marked `verified=False`):
- FMVSS 208 occupant limits (HIC15 700, chest 3 ms 60 g, chest deflection 63 mm, Nij 1.0, neck
  tension 4170 N / compression 4000 N, femur 10 008 N for the Hybrid III 50th male) were
  confirmed against an independent public implementation (jonaskeller14/pyisomme,
  pyisomme/report/fmvss/fmvss_208.py, which cites S6.2(b), S6.3, S6.4(b), S6.5, S6.6).
- NCHRP 350 OIV 9 / 12 m/s: also stated by a secondary source (grokipedia "Flail space model").
- The other MASH, NCHRP 350 and EN 1317 / EN 12767 values are quoted from the documents as the
  author knows them; no searchable page with their tables was found, so they are marked
  verified=False until someone checks them against the documents. (EN 12767's structure, HE / LE / NE, 50 / 70 / 100 km/h plus a 35 km/h test,
  ASI and THIV, is confirmed by zippole.com/en12767; its numbers are not.)
  (The issue text states the MASH values 9.1 / 12.2 m/s and 15.0 / 20.49 g and the EN 1317
  class limits, which agree with what is here.)
- Vehicle stability (criterion F; `criteria.stability`): NCHRP 350's wording "The vehicle should
  remain upright during and after collision, although moderate rolling, pitching, and yawing are
  acceptable" is quoted in a National Academies report on barrier tests (nap.edu openbook
  record 13849, p. 84), so verified=True for the wording; it states no angle, so this table's
  rule "rollover (tilt, |roll| or |pitch| past 90 deg, or the impact's own rollover flag)
  fails" is this project's reading, not the report's. That MASH TL-3 barrier tests 3-10 / 3-11
  are judged on criteria A, D, F, H, I is confirmed by "Development of a MASH Barrier to Shield
  Pedestrians, Bicyclists, and Other Vulnerable Users" (National Academies 2024,
  nationalacademies.org/read/27896, Table 50); the 75 deg roll and pitch limit of MASH's
  criterion F was not found in a searchable page (verified=False), nor was it confirmed that F
  applies to support structures (assumed here for MASH and NCHRP 350 alike). EN 1317-2's "the
  vehicle shall not roll over (including onto its side)" is quoted from the document as the
  author knows it; only a secondary page (memi-ali.com, "must stay on its wheels") was found
  (verified=False). Rollover is a flag judged as 1 / 0 against FLAG_LIMIT 0.5.
- Post-impact trajectory and structural adequacy (criteria.exit_box, vehicle.impact.post_impact):
  containment (criterion A; `not_contained`, a flag), the exit box (`exit_box_ratio`: MASH
  preferred, EN 1317-2 CEN box; its B is sourced for MASH, its A is not), NCHRP 350's exit angle
  under 60 % of the impact angle (`exit_angle_ratio`, preferred, verified) and MASH's breakaway
  stub height (`stub_height_m`, not verified); each Limit's note says what was checked where.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Limit:
    criterion: str  # value key, e.g. "oiv_x_mps"
    limit: float  # fail above this
    preferred: float | None  # "pass_above_preferred" above this, when the standard has one
    unit: str
    source: str
    note: str = ""
    verified: bool = False  # confirmed against an independent source while writing


MASH_SRC = "AASHTO MASH, 2nd ed. (2016), Section 5.2.2 / Table 5-1, evaluation criteria H (OIV) and I (ORA)"
MASH_SUPPORT_SRC = "AASHTO MASH, 2nd ed. (2016), evaluation criteria for support structures (criterion H)"
NCHRP_SRC = "NCHRP Report 350 (1993), Table 5.1, evaluation criteria H (OIV) and I (ORA)"
EN1317_SRC = "EN 1317-2:2010, Table 1 (impact severity levels A / B / C) with EN 1317-1:2010 definitions"
EN1317_1998_SRC = "EN 1317-2:1998, Table 1 (PHD <= 20 g for all levels)"
FMVSS208 = "49 CFR 571.208 (FMVSS 208), Hybrid III 50th male"
MASH_F_SRC = "AASHTO MASH, 2nd ed. (2016), Table 5-1, evaluation criterion F (vehicle stability)"
NCHRP_F_SRC = "NCHRP Report 350 (1993), Table 5.1, evaluation criterion F (vehicle stability)"
EN1317_F_SRC = "EN 1317-2:2010, impact test acceptance criteria (the vehicle shall not roll over)"
_NCHRP_F_CHECK = "wording quoted at nap.edu openbook record 13849, p. 84; it states no angle"
R94_SRC = "UN Regulation No. 94, 5.2.1.1 (head resultant above 80 g for no more than 3 ms cumulative)"

# Criterion F (vehicle stability): "remain upright"; MASH adds roll and pitch <= 75 deg.
FLAG_LIMIT = 0.5  # a yes/no criterion (rollover) is judged as 1 / 0: True fails, False passes
_MASH_STABILITY = (
    Limit("max_roll_deg", 75.0, None, "deg", MASH_F_SRC, "maximum roll angle not to exceed 75 deg"),
    Limit("max_pitch_deg", 75.0, None, "deg", MASH_F_SRC, "maximum pitch angle not to exceed 75 deg"),
    Limit("rollover", FLAG_LIMIT, None, "flag", MASH_F_SRC, "the vehicle should remain upright: rollover fails"),
)
_NCHRP_STABILITY = (
    Limit("rollover", FLAG_LIMIT, None, "flag", NCHRP_F_SRC,
          "remain upright, moderate roll / pitch / yaw acceptable; no angle limit: rollover "
          "(tilt, |roll| or |pitch| > 90 deg, or the impact's flag) fails. " + _NCHRP_F_CHECK,
          verified=True),
)
_EN1317_STABILITY = (
    Limit("rollover", FLAG_LIMIT, None, "flag", EN1317_F_SRC, "rolling over, including onto its side, fails"),
)
# Post-impact trajectory and structural adequacy (criteria.exit_box, vehicle.impact.post_impact).
# A limit of inf means the standard states a preferred value only (a recommendation): above it
# the verdict is "pass_above_preferred", never "fail".
NO_LIMIT = float("inf")
MASH_A_SRC = "AASHTO MASH, 2nd ed. (2016), Table 5-1, evaluation criterion A (structural adequacy)"
NCHRP_A_SRC = "NCHRP Report 350 (1993), Table 5.1, evaluation criterion A (structural adequacy)"
EN1317_CONTAIN_SRC = "EN 1317-2:2010, impact test acceptance criteria (the barrier shall contain the vehicle)"
MASH_EXIT_SRC = ("AASHTO MASH, 2nd ed. (2016), exit box (preferred post-impact trajectory; Section 5.2.2 as "
                 "recalled, the section number not checked)")
NCHRP_M_SRC = "NCHRP Report 350 (1993), Table 5.1, evaluation criterion M (exit angle)"
EN1317_BOX_SRC = "EN 1317-2:2010, vehicle exit box (CEN box)"
MASH_STUB_SRC = "AASHTO MASH, 2nd ed. (2016), support structures: stub height above grade (4 in)"
_CONTAIN_NOTE = ("contain and redirect; not penetrate, underride or override (controlled lateral "
                 "deflection acceptable): a wheel or the CG through or over the deflected rail, or "
                 "past its end behind it, fails (vehicle.impact.post_impact)")
_NCHRP_A_CHECK = ("wording ending 'installation although controlled lateral deflection of the test article "
                  "is acceptable' quoted at nap.edu openbook record 13849, p. 84")
_MASH_A_CHECK = ("criterion A applies to MASH 3-10 / 3-11: nationalacademies.org/read/27896, Table 50; "
                 "the wording is taken to be NCHRP 350's")
_BOX_NOTE = ("largest wheel-track offset from the original traffic face within B downstream of loss of "
             "contact, over A (criteria.exit_box): B = 10 m for cars and pickups is sourced for MASH "
             "(nationalacademies.org/read/27896, Tables 53 / 63: 'not less than 32.8 ft downstream from "
             "loss of contact for cars and pickups is optimal'); A = 2.2 m + width + 0.16 x length is not "
             "confirmed by any source found")
_MASH_POST_IMPACT = (
    Limit("not_contained", FLAG_LIMIT, None, "flag", MASH_A_SRC, _CONTAIN_NOTE + ". " + _MASH_A_CHECK),
    Limit("exit_box_ratio", NO_LIMIT, 1.0, "-", MASH_EXIT_SRC,
          _BOX_NOTE + "; MASH lists the exit box as optimal (preferred), not among criteria A, D, F, H, I"),
)
_MASH_BREAKAWAY_STUB = (
    Limit("stub_height_m", 0.102, None, "m", MASH_STUB_SRC,
          "4 in (102 mm) as recalled; not confirmed against the document. The model's "
          "stub is rigid: the value is the installed stub height"),
)
_NCHRP_POST_IMPACT = (
    Limit("not_contained", FLAG_LIMIT, None, "flag", NCHRP_A_SRC, _CONTAIN_NOTE + ". " + _NCHRP_A_CHECK,
          verified=True),
    Limit("exit_angle_ratio", NO_LIMIT, 0.6, "-", NCHRP_M_SRC,
          "'The exit angle from the test article preferably should be less than 60% of the test impact "
          "angle, measured at time of vehicle loss of contact with test device', quoted at nap.edu "
          "openbook record 13849, p. 84 (preferred only)", verified=True),
)
_EN1317_POST_IMPACT = (
    Limit("not_contained", FLAG_LIMIT, None, "flag", EN1317_CONTAIN_SRC, _CONTAIN_NOTE),
    Limit("exit_box_ratio", 1.0, None, "-", EN1317_BOX_SRC,
          _BOX_NOTE + "; B = 10 m for cars is taken to be EN 1317's as well (not confirmed)"),
)
# ORA limits are the same for barriers and breakaway supports (one row each per standard)
_MASH_ORA = (
    Limit("ora_x_g", 20.49, 15.0, "g", MASH_SRC),
    Limit("ora_y_g", 20.49, 15.0, "g", MASH_SRC),
)
_MASH_BARRIER = (
    Limit("oiv_x_mps", 12.2, 9.1, "m/s", MASH_SRC, "30 ft/s preferred, 40 ft/s maximum"),
    Limit("oiv_y_mps", 12.2, 9.1, "m/s", MASH_SRC, "30 ft/s preferred, 40 ft/s maximum"),
) + _MASH_ORA + _MASH_STABILITY + _MASH_POST_IMPACT
_MASH_BREAKAWAY = (
    Limit("oiv_x_mps", 4.9, 3.0, "m/s", MASH_SUPPORT_SRC,
          "10 ft/s preferred, 16 ft/s (4.88 m/s) maximum, longitudinal; NCHRP 350 has 5 m/s"),
    Limit("oiv_y_mps", 12.2, 9.1, "m/s", MASH_SRC, "lateral: the general limits"),
) + _MASH_ORA + _MASH_STABILITY + _MASH_BREAKAWAY_STUB
_NCHRP_OIV_CHECK = "9 / 12 m/s also stated by the grokipedia.com 'Flail space model' page"
_NCHRP_ORA = (
    Limit("ora_x_g", 20.0, 15.0, "g", NCHRP_SRC),
    Limit("ora_y_g", 20.0, 15.0, "g", NCHRP_SRC),
)
_NCHRP_BARRIER = (
    Limit("oiv_x_mps", 12.0, 9.0, "m/s", NCHRP_SRC, _NCHRP_OIV_CHECK, verified=True),
    Limit("oiv_y_mps", 12.0, 9.0, "m/s", NCHRP_SRC, _NCHRP_OIV_CHECK, verified=True),
) + _NCHRP_ORA + _NCHRP_STABILITY + _NCHRP_POST_IMPACT
_NCHRP_BREAKAWAY = (
    Limit("oiv_x_mps", 5.0, 3.0, "m/s", NCHRP_SRC, "longitudinal OIV for support structures"),
    Limit("oiv_y_mps", 12.0, 9.0, "m/s", NCHRP_SRC, "lateral: the general limits"),
) + _NCHRP_ORA + _NCHRP_STABILITY
_EN1317_BARRIER = (
    Limit("asi", 1.9, 1.0, "-", EN1317_SRC, "A: ASI <= 1.0, B: <= 1.4, C: <= 1.9"),
    Limit("thiv_kmh", 33.0, None, "km/h", EN1317_SRC, "all levels"),
    Limit("phd_g", 20.0, None, "g", EN1317_1998_SRC, "1998 edition only; dropped in 2010"),
) + _EN1317_STABILITY + _EN1317_POST_IMPACT
_OCCUPANT = (
    Limit("hic15", 700.0, None, "-", FMVSS208 + ", S6.2(b)", verified=True),
    Limit("hic36", 1000.0, None, "-", "49 CFR 571.208 S6.2 as before the 2000 advanced air bag rule"),
    Limit("head_3ms_g", 80.0, None, "g", R94_SRC),
    Limit("chest_3ms_g", 60.0, None, "g", FMVSS208 + ", S6.3", verified=True),
    Limit("chest_deflection_mm", 63.0, None, "mm", FMVSS208 + ", S6.4(b)", verified=True),
    Limit("femur_force_n", 10_008.0, None, "N", FMVSS208 + ", S6.5 (2250 lbf, compression)", verified=True),
    Limit("nij", 1.0, None, "-", FMVSS208 + ", S6.6(a)", verified=True),
    Limit("neck_tension_n", 4170.0, None, "N", FMVSS208 + ", S6.6(b)", verified=True),
    Limit("neck_compression_n", 4000.0, None, "N", FMVSS208 + ", S6.6(c)", verified=True),
    Limit("chest_vc_mps", 1.0, None, "m/s", "UN Regulation No. 94, 5.2.1.4 (thorax viscous criterion)",
          "clause not checked; 1.0 m/s as the 25 % AIS >= 4 thoracic-injury level: SAE 861882 "
          "(Lobdell / Viano & Lau) abstract, and the IIHS VC 1.0 m/s on websat's VC page"),
)

# standard -> hardware -> limits. "occupant" applies whatever the hardware.
TOLERANCES: dict[str, dict[str, tuple[Limit, ...]]] = {
    "mash": {"barrier": _MASH_BARRIER, "breakaway": _MASH_BREAKAWAY},
    "nchrp350": {"barrier": _NCHRP_BARRIER, "breakaway": _NCHRP_BREAKAWAY},
    "en1317": {"barrier": _EN1317_BARRIER},
    "occupant": {"barrier": _OCCUPANT, "breakaway": _OCCUPANT},
}
STANDARDS = tuple(TOLERANCES)
HARDWARE = ("barrier", "breakaway")

# EN 1317-2 impact severity levels: level -> (max ASI, max THIV km/h, max PHD g or None).
EN1317_SEVERITY_2010 = {"A": (1.0, 33.0, None), "B": (1.4, 33.0, None), "C": (1.9, 33.0, None)}
EN1317_SEVERITY_1998 = {"A": (1.0, 33.0, 20.0), "B": (1.4, 33.0, 20.0), "C": (1.9, 33.0, 20.0)}

# EN 12767:2007 (passive safety of support structures), Table 3, as recalled (verified=False):
# energy-absorption category -> occupant safety level -> (ASI, THIV km/h) at the class impact
# speed (50, 70 or 100 km/h); every level also requires the 35 km/h test, ASI <= 1.0 and
# THIV <= 27 km/h (NE level 3: ASI <= 0.6, THIV <= 11 km/h). Level 3 is the safest.
EN12767_2007_SRC = "EN 12767:2007, Table 3 (values not verified against the document)"
EN12767_2007 = {
    "HE": {1: (1.4, 44.0), 2: (1.2, 33.0), 3: (1.0, 27.0)},
    "LE": {1: (1.4, 44.0), 2: (1.2, 33.0), 3: (1.0, 27.0)},
    "NE": {1: (1.2, 33.0), 2: (1.0, 27.0), 3: (0.6, 11.0)},
}
EN12767_SPEED_CLASSES_KMH = (50, 70, 100)


def limits_for(standard: str, hardware: str = "barrier") -> tuple[Limit, ...]:
    """The limits of one standard for one kind of hardware (empty when it does not apply)."""
    return TOLERANCES.get(standard, {}).get(hardware, ())


def en1317_severity_level(asi: float | None, thiv_kmh: float | None, phd_g: float | None = None,
                          edition: int = 2010) -> str | None:
    """EN 1317-2 impact severity level "A", "B" or "C", or None (above C or values missing)."""
    if asi is None or thiv_kmh is None:
        return None
    table = EN1317_SEVERITY_2010 if edition == 2010 else EN1317_SEVERITY_1998
    for level, (max_asi, max_thiv, max_phd) in table.items():
        if asi <= max_asi and thiv_kmh <= max_thiv and (max_phd is None or phd_g is None or phd_g <= max_phd):
            return level
    return None


def en12767_safety_level(asi: float | None, thiv_kmh: float | None, category: str = "NE") -> int | None:
    """Highest EN 12767:2007 occupant safety level (3 safest) met at the class impact speed."""
    if asi is None or thiv_kmh is None:
        return None
    best = None
    for level, (max_asi, max_thiv) in EN12767_2007[category].items():
        if asi <= max_asi and thiv_kmh <= max_thiv:
            best = level
    return best
