"""The measured tables of docs/validation.md, from fresh runs of today's model.

studies/occupant_tables.py writes and checks them with docs/occupant-model.md's (`--check`,
`--only`, `--list`), sharing its runs (studies/occupant_runs.py's `Runs`: the NBDL case, the
default run with the rigid and the deflecting chest). Added here: the seed's three cart cases
with the rigid and with the deflecting chest and the two compared ones in five variants (16 runs,
RK4 2e-5 s, about 1 CPU-s each), six NBDL variants (pulse, neck damping, chest; about 2 CPU-s
each), the `make bench` sled with either chest (adaptive) and the component cases of `roadside
validate` (spine, thorax hub and belt: under 1 CPU-s together).
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import numpy as np

from studies.occupant_runs import Runs, neck_body

DOC = Path(__file__).resolve().parents[1] / "docs" / "validation.md"
BENCH_SLED = ("square", 20.0, 0.08, 32.2)  # benchmarks/bench_occupant.py's sled, sedan_driver, 0.2 s
CART_LABELS = {"cart_20mph_unrestrained": "no restraint", "cart_20mph_lap": "lap belt",
               "cart_20mph_lap_torso": "lap + torso"}
CART_SEED = {"cart_20mph_unrestrained": "about 80 g for about 0.03 s (Figure 6: head X)",
             "cart_20mph_lap": "no figures",
             "cart_20mph_lap_torso": "about 40 g for about 0.03 s (Figure 8: head Z; Figure 9: chest X)"}


# ---- runs

def cart(runs: Runs, name: str, chest: str = "rigid", edits: tuple = (), all_springs: bool = False):
    """(CaseResult, OccupantResult) of one of the seed's cart cases as `roadside validate` runs it,
    or with the cart interior edited (`Runs.interior` edits) or the body file's springs in every
    joint (`all_springs`) instead of the seed's two back joints."""
    def make():
        from dataclasses import replace

        from occupant.validation import CASES, case_result, simulate_case

        case = next(c for c in CASES if c.name == name)
        if edits:
            case = replace(case, interior=runs.interior(case.interior, edits))
        if all_springs:
            case = replace(case, spring_joints=None)
        res, restraint = simulate_case(case, chest=chest)
        return case_result(case, res, restraint), res
    return runs._once(("cart", name, chest, edits, all_springs), make)


@cache
def scale_loading(material: str, factor: float):
    """An interior edit: the material's loading forces times factor (its unloading kept)."""
    def edit(text: str) -> str:
        start = text.index(f"[materials.{material}]")
        m = re.compile(r"^loading_force_n = \[(.*)\]$", re.M).search(text, start)
        forces = ", ".join(f"{factor * float(x):.1f}" for x in m.group(1).split(","))
        return text[:m.start()] + f"loading_force_n = [{forces}]" + text[m.end():]
    return edit


def nbdl_variant(runs: Runs, pulse: dict | None = None, body: str = "body_50th_male",
                 chest: str = "rigid"):
    """`nbdl-15g-frontal` with its pulse's fields replaced, another body or chest."""
    def make():
        from occupant.nbdl import run_nbdl

        return run_nbdl(body=body, pulse=pulse, chest=chest)
    if not pulse and chest == "rigid":
        return runs.nbdl(body)
    return runs._once(("nbdl variant", tuple(sorted((pulse or {}).items())), body, chest), make)


def components(runs: Runs) -> dict:
    """The component cases of `roadside validate`: spine, thorax hub, thorax belt."""
    def make():
        from occupant.spine import run_spine
        from occupant.thorax import run_thorax_belt, run_thorax_hub

        return {"spine": run_spine(), "hub": run_thorax_hub(), "belt": run_thorax_belt()}
    return runs._once(("components",), make)


# ---- formatting

def pct(sim: float, ref: float) -> str:
    return f"{100 * (sim / ref - 1):+.0f} %"


def iso_span(isos: list[dict]) -> str:
    lo = min(isos, key=lambda i: i["overall"])
    hi = max(isos, key=lambda i: i["overall"])
    grades = lo["grade"] if lo["grade"] == hi["grade"] else f"{lo['grade']} to {hi['grade']}"
    return f"{lo['overall']:.2f}-{hi['overall']:.2f} ({grades})"


def spread(v: dict, unit: str = "", digits: int = 1) -> str:
    u = f" {unit}" if unit else ""
    return (f"{v['mean']:.{digits}f} ± {v['sd']:.{digits}f}{u} "
            f"[{v['min']:.{digits}f}, {v['max']:.{digits}f}]")


# ---- Summary

def summary_occupant(runs: Runs) -> list[list[str]]:
    un, _ = cart(runs, "cart_20mph_unrestrained")
    lt, _ = cart(runs, "cart_20mph_lap_torso")
    n = runs.nbdl("body_50th_male")
    f, v = n.figures, n.volunteers
    comp = components(runs)
    spine, hub, belt = comp["spine"], comp["hub"], comp["belt"]
    fitted = [rt["iso18571"] for j in spine.joints.values() for rt in j["ratings"].values()]
    dem = spine.demetropoulos_1998
    dm = dem["moment_at_max_nm"]
    lo, hi = hub.speeds["low_speed"], hub.speeds["high_speed"]
    kent = hub.kent_2004_hub
    br, xb = belt.rating, belt.double_belt
    ratios = [s["ratio"] for s in br["subjects"]]
    x, z = un.comparison["head_peak_x_g"], lt.comparison["head_peak_z_g"]
    return [
        ["occupant model: the seed's cart",
         "the seed's cart validation ([below](#the-seeds-cart-validation)) in the seed's model form "
         "(contact force from force-deformation only, springs in the two back joints only), "
         "compared with the component the seed's figures plot",
         f"unrestrained head segment-x peak {x['simulated']:.1f} g vs about {x['reported']:.0f} g "
         f"({pct(x['simulated'], x['reported'])}); lap + torso head segment-z {z['simulated']:.1f} g "
         f"vs about {z['reported']:.0f} g ({pct(z['simulated'], z['reported'])})"],
        ["occupant neck and back: NBDL",
         "NBDL 15 g frontal volunteers (7 subjects; [below](#nbdl-15g-frontal-volunteers)); the "
         "neck's flexion range and damping and the back joints' muscle-tone factor fitted to them",
         f"head x acceleration peak {f['head_peak_x_g']:.1f} g vs {v['head_peak_x_g']['mean']:.1f} ± "
         f"{v['head_peak_x_g']['sd']:.1f} g; head flexion peak {f['head_flexion_peak_deg']:.1f} deg vs "
         f"{spread(v['head_flexion_peak_deg'], 'deg')}; not fitted: head drop "
         f"{f['head_drop_peak_mm']:.0f} mm vs {v['head_drop_peak_mm']['min']:.0f}-"
         f"{v['head_drop_peak_mm']['max']:.0f} mm, z accelerations {f['head_peak_z_down_g']:.1f} / "
         f"{f['head_peak_z_up_g']:.1f} g vs {v['head_peak_z_down_g']['min']:.1f}-"
         f"{v['head_peak_z_down_g']['max']:.1f} / {v['head_peak_z_up_g']['min']:.1f}-"
         f"{v['head_peak_z_up_g']['max']:.1f} g; ISO/TS 18571 of the five head channels "
         f"{iso_span([r['iso18571'] for r in n.ratings.values()])}"],
        ["occupant spine",
         "`spine-component`: the two back joints' law fitted to Yamamoto et al.'s lumbar levels in "
         "series; Demetropoulos et al. 1998 T12-L5 flexion predicted "
         "([occupant-model.md](occupant-model.md#spine))",
         f"fitted: ISO/TS 18571 {iso_span(fitted)} on flexion, extension, lateral bending of both "
         f"joints; predicted: {dem['iso18571']['overall']:.2f} ({dem['iso18571']['grade']}), "
         f"{dm['model']:.1f} N m at {dem['rotation_max_deg']:.1f} deg against the specimens' "
         f"{dm['mean']:.1f} N m ({dm['min']:.1f}-{dm['max']:.1f})"],
        ["thorax law (component; the law of the opt-in sternum)",
         "`thorax-hub-lebarbe2012`: Lebarbe & Petit 2012 mid-sternal hub mean targets, 4.3 and "
         "6.7 m/s, the law's five parameters (its rate ramp among them) FITTED to them "
         "([occupant-model.md](occupant-model.md#the-law-fitted-to-the-hub))",
         f"ISO/TS 18571 of the loading branch {lo['iso18571']['overall']:.3f} "
         f"{lo['iso18571']['grade']} (4.3 m/s) and {hi['iso18571']['overall']:.3f} "
         f"{hi['iso18571']['grade']} (6.7 m/s); largest deflection "
         f"{lo['deflection_max_mm']['model']:.1f} / {lo['deflection_max_mm']['target']:.1f} mm and "
         f"{hi['deflection_max_mm']['model']:.1f} / {hi['deflection_max_mm']['target']:.1f} mm; "
         f"predicted, not fitted: Kent 2004 table-top hub force at the subjects' largest "
         f"deflection, model / measured {kent['ratio_mean']:.2f} ({kent['ratio_min']:.2f}-"
         f"{kent['ratio_max']:.2f})"],
        ["thorax belt share (component)",
         "`thorax-belt-kent2004`: Kent et al. 2004 table-top diagonal belt, 7 male PMHS, and double "
         "diagonal (X) belts, 6 male PMHS; a belt share phi FITTED to each (one belt on the chest, "
         "two belts), the hub law unchanged "
         "([occupant-model.md](occupant-model.md#the-belt-share-fitted-to-the-kent-et-al-2004-table-top-belt))",
         f"one belt: phi = {br['belt_share']:.3f}; against the male mean curve to "
         f"{br['deflection_range_mm']:.1f} mm ISO/TS 18571 {br['iso18571']['overall']:.3f} "
         f"{br['iso18571']['grade']}, force there {br['mean_force_at_range_n']['model']:.0f} / "
         f"{br['mean_force_at_range_n']['target']:.0f} N; at each subject's largest deflection "
         f"model / measured {np.mean(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f}); two "
         f"belts: phi = {xb['double_belt_share']:.3f}, ISO/TS 18571 "
         f"{xb['iso18571_double_share']['overall']:.3f} {xb['iso18571_double_share']['grade']} "
         f"(at the one-belt phi {xb['iso18571']['overall']:.3f} {xb['iso18571']['grade']})"],
    ]


# ---- The seed's cart validation

def _contact_kn(r) -> str:
    c = r.contact_peak_n
    return " / ".join(f"{c[k] / 1000:.1f}" for k in ("head", "chest", "knee"))


def cart_cases(runs: Runs) -> list[list[str]]:
    rows = []
    for name, label in CART_LABELS.items():
        r, _ = cart(runs, name)
        hit = f"head on {r.head_first_contact}" if r.head_first_contact else "no head contact"
        belts = ", ".join(f"{k} {v:.0f}" for k, v in (("lap", r.lap_belt_peak_n),
                                                      ("torso", r.torso_belt_peak_n)) if v)
        rows.append([label, f"{r.head_peak_g:.1f} ({hit}, peak {1000 * r.head_peak_time_s:.0f} ms)",
                     f"{r.head_peak_x_g:.1f}, {1000 * r.head_x_duration_s:.1f}",
                     f"{r.head_peak_z_g:.1f}, {1000 * r.head_z_duration_s:.1f}", f"{r.hic15:.0f}",
                     f"{r.chest_peak_g:.1f} / {r.chest_peak_x_g:.1f}", belts or "-", _contact_kn(r),
                     CART_SEED[name]])
    return rows


def cart_compared(runs: Runs) -> list[list[str]]:
    """The seed's figures against the component its figures plot: unfiltered accelerometer, the
    same from the total acceleration, and filtered at CFC 1000 / 180 / 60."""
    from criteria.filters import cfc_filter
    from plumbing.constants import G0

    rows = []
    for name, seg, axis, label, seed in (
            ("cart_20mph_unrestrained", "head", 0, "no restraint: head segment x", 80.0),
            ("cart_20mph_lap_torso", "head", 2, "lap + torso: head segment z", 40.0),
            ("cart_20mph_lap_torso", "upper_torso", 0, "lap + torso: chest segment x", 40.0)):
        _, res = cart(runs, name)
        t = res.time_s
        rate = 1.0 / float(t[1] - t[0])
        a = res.accelerometer(seg)[:, axis] / G0
        total = float(np.abs(res.segment_acceleration(seg)[:, axis]).max() / G0)
        peak = float(np.abs(a).max())
        filtered = " / ".join(f"{np.abs(cfc_filter(a, rate, c)).max():.1f}" for c in (1000, 180, 60))
        from occupant.validation import half_peak_duration

        rows.append([label, f"{peak:.1f} g", f"about {seed:.0f} g", pct(peak, seed),
                     f"{1000 * half_peak_duration(t, np.abs(a)):.1f} ms", f"{total:.1f} g",
                     filtered + " g"])
    return rows


CART_VARIANTS = (("the seed's form (shipped)", (), False),
                 ("springs in every joint of the body file (neck, hips, knees too)", (), True),
                 ("head target (panel) loading forces x 0.5", (scale_loading("head_target", 0.5),), False),
                 ("head target loading forces x 2", (scale_loading("head_target", 2.0),), False),
                 ("chest target (wheel rim) loading forces x 0.5", (scale_loading("chest_target", 0.5),), False),
                 ("chest target loading forces x 2", (scale_loading("chest_target", 2.0),), False))


def cart_variants(runs: Runs) -> list[list[str]]:
    """The two compared cases with one model-form choice or one estimated target changed."""
    rows = []
    for label, edits, springs in CART_VARIANTS:
        un, _ = cart(runs, "cart_20mph_unrestrained", edits=edits, all_springs=springs)
        lt, _ = cart(runs, "cart_20mph_lap_torso", edits=edits, all_springs=springs)
        rows.append([label, f"{un.head_peak_g:.1f} / {un.head_peak_x_g:.1f} g, {1000 * un.head_x_duration_s:.1f} ms",
                     f"{lt.head_peak_g:.1f} / {lt.head_peak_z_g:.1f} g, {1000 * lt.head_z_duration_s:.1f} ms",
                     f"{un.contact_peak_n['head'] / 1000:.1f} / {un.contact_peak_n['chest'] / 1000:.1f} kN"])
    return rows


CART_FRONT = ("knee_panel", "lower_panel", "instrument_panel", "panel_top", "steering_wheel")


def cart_sequence(runs: Runs) -> list[list[str]]:
    """When each sphere group first carries 100 N on a surface of the cart's front (CART_FRONT;
    ms from the pulse's start; the surface of the sample's largest contact)."""
    groups = (("knees", ("left_knee", "right_knee")), ("hands", ("left_hand", "right_hand")),
              ("abdomen", ("abdomen",)), ("chest", ("chest",)), ("head", ("head",)))
    rows = []
    for name, label in CART_LABELS.items():
        _, res = cart(runs, name)
        cf, t = res.tables["contact_force"], res.time_s
        names = res.metadata["surface_names"]
        cells = []
        for _, spheres in groups:
            first = None
            for sph in spheres:
                f, surface = cf[f"{sph}_force_n"].to_numpy(), cf[f"{sph}_surface"].to_numpy()
                front = np.array([s >= 0 and names[int(s)] in CART_FRONT for s in surface])
                above = np.nonzero((f > 100.0) & front)[0]
                if len(above) and (first is None or above[0] < first[0]):
                    first = (int(above[0]), names[int(surface[above[0]])])
            cells.append("-" if first is None else f"{1000 * float(t[first[0]]):.0f} ({first[1]})")
        rows.append([label, *cells])
    return rows


# ---- NBDL

NBDL_ROWS = (("head_peak_x_g", "head x acceleration peak, g (fitted)"),
             ("head_flexion_peak_deg", "head flexion peak, deg (fitted)"),
             ("head_peak_z_down_g", "head z acceleration, largest downward, g"),
             ("head_peak_z_up_g", "head z acceleration, largest upward, g"),
             ("head_drop_peak_mm", "head drop (largest downward displacement), mm"),
             ("head_peak_x_time_ms", "time of the x peak, ms"),
             ("head_flexion_peak_time_ms", "time of the flexion peak, ms"),
             ("head_drop_peak_time_ms", "time of the largest drop, ms"))


def _verdict(x: float, v: dict) -> str:
    if abs(x - v["mean"]) <= v["sd"]:
        return "within 1 SD"
    if v["min"] <= x <= v["max"]:
        return "within the range"
    return "below the range" if x < v["min"] else "above the range"


def nbdl_case(runs: Runs) -> list[list[str]]:
    n = runs.nbdl("body_50th_male")
    rows = [[label, f"{n.figures[k]:.1f}", spread(n.volunteers[k]),
             _verdict(n.figures[k], n.volunteers[k])] for k, label in NBDL_ROWS]
    rows.append(["T1 (upper torso) flexion peak, deg", f"{n.figures['t1_flexion_peak_deg']:.1f}",
                 "no T1 data", "-"])
    return rows


NBDL_CHANNELS = (("head_flexion_deg", "head flexion"), ("head_dx_mm", "head x displacement"),
                 ("head_dz_mm", "head z displacement"), ("head_az_g", "head z acceleration"),
                 ("head_ax_g", "head x acceleration"))


def nbdl_ratings(runs: Runs) -> list[list[str]]:
    n = runs.nbdl("body_50th_male")
    rows = []
    for ch, label in NBDL_CHANNELS:
        iso, sg = n.ratings[ch]["iso18571"], n.ratings[ch]["sprague_geers"]
        rows.append([label, f"{iso['overall']:.3f} {iso['grade']} ({iso['corridor']:.2f}, "
                            f"{iso['phase']:.2f}, {iso['magnitude']:.2f}, {iso['slope']:.2f})",
                     f"{sg['m']:+.2f} / {sg['p']:.2f}"])
    return rows


def nbdl_sensitivity(runs: Runs) -> list[list[str]]:
    """One change at a time to the case (RK4 2e-5 s): the pulse's ramps (the per-subject fits
    span 20-38 ms), its plateau at the same velocity change, the neck damping +- 20 %."""
    from occupant.body import load_body

    body = load_body()
    j = body.joint("neck")
    rng, c = float(body.rom_upper[j, 1]), float(np.atleast_1d(body.damping[j])[0])
    variants = [("as shipped", None, "body_50th_male"),
                ("pulse ramps 20 ms", {"ramp_ms": 20.0}, "body_50th_male"),
                ("pulse ramps 38 ms", {"ramp_ms": 38.0}, "body_50th_male"),
                ("plateau 15 g, same velocity change", {"plateau_g": 15.0}, "body_50th_male"),
                (f"neck damping {0.8 * c:.1f} N m s/rad", None, neck_body(runs, round(rng, 2), 0.8 * c)),
                (f"neck damping {1.2 * c:.1f} N m s/rad", None, neck_body(runs, round(rng, 2), 1.2 * c))]
    rows = []
    for label, pulse, b in variants:
        r = nbdl_variant(runs, pulse, b)
        f, v = r.figures, r.volunteers
        rows.append([label, f"{f['head_peak_x_g']:.1f} g ({_verdict(f['head_peak_x_g'], v['head_peak_x_g'])})",
                     f"{f['head_flexion_peak_deg']:.1f} deg "
                     f"({_verdict(f['head_flexion_peak_deg'], v['head_flexion_peak_deg'])})"])
    return rows


# ---- The deflecting chest

def _occupant_cells(s: dict, chest: bool) -> str:
    cells = [f"HIC15 {s['hic15']:.1f}", f"head {s['head_peak_g']:.1f} g", f"chest 3 ms {s['chest_3ms_g']:.1f} g",
             f"torso belt {s['torso_belt_peak_n']:.0f} N", f"lap belt {s['lap_belt_peak_n']:.0f} N"]
    if chest:
        cells += [f"chest deflection {s['chest_deflection_mm']:.1f} mm", f"VC {s['chest_vc_mps']:.2f} m/s"]
    return ", ".join(cells)


def chest_changes(runs: Runs) -> list[list[str]]:
    """Rigid against deflecting chest: the default run, the bench sled, the seed's cart cases
    (`roadside occupant` figures, occupant_summary; the cart's as `roadside validate` prints)."""
    from pipeline.occupant_alone import occupant_summary

    rows = []
    cells = []
    for chest in ("rigid", "deflecting"):
        occ, _ = runs.default(chest=chest)
        cells.append(_occupant_cells(occupant_summary(occ.result, occ.body), chest == "deflecting"))
    rows.append(["`roadside run` default (MASH 3-11 pickup into the MGS-like guardrail, belted driver)", *cells])
    cells = []
    for chest in ("rigid", "deflecting"):
        _, _, s = runs.occupant(BENCH_SLED, interior="sedan_driver", duration_s=0.2, chest=chest)
        cells.append(_occupant_cells(s, chest == "deflecting"))
    rows.append(["`make bench` sled (sedan_driver, lap + torso, 20 g / 80 ms from 32.2 km/h, 0.2 s, "
                 "adaptive)", *cells])
    cells = []
    for chest in ("rigid", "deflecting"):
        f = nbdl_variant(runs, chest=chest).figures
        cells.append(f"head x peak {f['head_peak_x_g']:.1f} g, flexion peak {f['head_flexion_peak_deg']:.1f} deg")
    rows.append(["`nbdl-15g-frontal` (RK4 2e-5 s; volunteers 29.6 ± 4.2 g, 77.9-93.5 deg)", *cells])
    for name, label in CART_LABELS.items():
        cells = []
        for chest in ("rigid", "deflecting"):
            r, _ = cart(runs, name, chest)
            cells.append(f"head {r.head_peak_g:.1f} g, x {r.head_peak_x_g:.1f} g for "
                         f"{1000 * r.head_x_duration_s:.1f} ms above half, z {r.head_peak_z_g:.1f} g, "
                         f"HIC15 {r.hic15:.0f}, chest {r.chest_peak_g:.1f} g")
        rows.append([f"seed cart, {label} (RK4 2e-5 s)", *cells])
    return rows
