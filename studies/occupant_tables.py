"""The measured tables of docs/occupant-model.md and docs/validation.md, from fresh runs of
today's model.

    PYTHONPATH=. python -m studies.occupant_tables            # rerun, rewrite the blocks
    PYTHONPATH=. python -m studies.occupant_tables --check    # rerun, exit 1 on a difference
    PYTHONPATH=. python -m studies.occupant_tables --only NAME[,NAME] [--check]
    PYTHONPATH=. python -m studies.occupant_tables --only NAME --print  # to stdout only
    PYTHONPATH=. python -m studies.occupant_tables --list

Each table sits in its document (`Table.doc`; docs/validation.md's are studies/validation_tables.py's)
between `<!-- table: NAME -->` and `<!-- /table: NAME -->`
(studies/doc_blocks.py). `--check` reruns and reports every figure that differs from the
document's by more than 2 % or one unit of its last printed digit, whichever is larger, and
every text difference around the figures. The runs are shared between tables (one seated
posture per body and interior, one pybullet impact for the default scenario and one for the
synthetic guardrail scenario); every table of both documents at once costs about 90
CPU-seconds once the kernels are compiled (89.6 s user measured, 120 s wall on the shared 2-core
machine under load; docs/occupant-model.md's alone 67-70 s: the impacts about 16 s each, 17 NBDL
runs of about 2 s, some 75 occupant runs of 0.2-2.5 s; docs/validation.md's add about 20 s),
peak memory 0.9 GB.

The runs and the variants of the shipped model the tables compare are studies/occupant_runs.py's.
"""

from __future__ import annotations

import math
import re
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from studies import validation_tables
from studies.occupant_runs import (
    SLED_PULSE,
    Runs,
    neck_body,
    safer_webbing_block,
    stop_damper,
    tone_body,
    with_webbing,
)

DOC = Path(__file__).resolve().parents[1] / "docs" / "occupant-model.md"
VALIDATION_DOC = validation_tables.DOC
REL_TOL = 0.02
@dataclass(frozen=True)
class Table:
    """One generated block: a Markdown table of `header` and the rows `rows(runs)` returns."""

    name: str
    header: tuple[str, ...]
    rows: Callable[[Runs], list[list[str]]]
    doc: Path = DOC  # the document holding its block

    def render(self, runs: Runs) -> str:
        lines = ["| " + " | ".join(self.header) + " |", "|" + "---|" * len(self.header)]
        for row in self.rows(runs):
            if len(row) != len(self.header):
                raise ValueError(f"table {self.name}: a row of {len(row)} cells, header {len(self.header)}")
            lines.append("| " + " | ".join(row) + " |")
        return "\n".join(lines)


# ---- formatting

def f0(x) -> str:
    return f"{x:.0f}"


def f1(x) -> str:
    return f"{x:.1f}"


def kn(x_n: float, floor_n: float = 100.0) -> str:
    return f"below {floor_n / 1000:.1f} kN" if x_n < floor_n else f"{x_n / 1000:.2g} kN" \
        if x_n < 1000 else f"{x_n / 1000:.1f} kN"


def excursions(s: dict, keys=("head", "t1", "pelvis", "knee")) -> str:
    return " / ".join(f1(s[f"{k}_excursion_x_mm"]) for k in keys)


def belt_figures(result, name: str, t150_s: float = 0.15) -> dict:
    from studies.pelvis_sled import belt_figures as bf

    return bf(result, name, t150_s)


def belt_cell(result, name: str) -> str:
    b = belt_figures(result, name)
    slack = "not slack" if math.isnan(b["slack_ms"]) else f"{b['slack_ms']:.0f} ms"
    return f"{b['peak_n']:.0f} N, {b['peak_ms']:.0f} ms; {slack}; {b['at_150_n']:.0f} N"


# ---- Body sizes

def size_similarity(runs: Runs) -> list[list[str]]:
    """sled_rigid_seat, lap + torso, a 20 g / 100 ms half-sine from 14 m/s over 150 ms, each
    scaled by the body's lambda_t (time) and lambda_a (acceleration), excursions / lambda_L."""
    from occupant.body import load_body

    rows, base = [], None
    for name in ("body_50th_male", "body_5th_female", "body_95th_male"):
        meta = load_body(name).meta
        lam_l, lam_t = float(meta.get("length_scale", 1.0)), float(meta.get("time_scale", 1.0))
        lam_a = lam_l / lam_t**2
        pulse = ("halfsine", 20.0 * lam_a, 0.1 * lam_t, 14.0 * 3.6 * lam_l / lam_t)
        _, _, s = runs.occupant(pulse, name, duration_s=0.15 * lam_t, start_s=0.005 * lam_t)
        x = [s[f"{k}_excursion_x_mm"] / lam_l for k in ("head", "t1", "pelvis", "knee")]
        if base is None:
            base = x
            rows.append([name] + [f"{v:.1f} mm" for v in x])
        else:
            rows.append([name] + [f"{v:.1f} mm ({100 * (v / b - 1):+.0f} %)" for v, b in zip(x, base, strict=True)])
    return rows


SEDAN_PULSE = ("halfsine", 25.0, 0.1, 56.0)


def size_sedan(runs: Runs) -> list[list[str]]:
    """sedan_driver, lap + torso, 25 g / 100 ms half-sine from 56 km/h, 0.2 s; by stature and
    on the 50th male's seat (seat_track fixed)."""
    from occupant.body import load_body
    from occupant.interior import load_interior
    from occupant.seat_track import seat_for

    fixed = runs.interior("sedan_driver", (('seat_track = "by_stature"', 'seat_track = "fixed"'),))
    rows = []
    for name in ("body_50th_male", "body_5th_female", "body_95th_male"):
        for interior in ("sedan_driver", fixed) if name != "body_50th_male" else ("sedan_driver",):
            _, _, s = runs.occupant(SEDAN_PULSE, name, interior, duration_s=0.2)
            if name == "body_50th_male":
                seat = "mid track"
            elif interior == fixed:
                seat = "mid track (fixed)"
            else:
                base = load_interior("sedan_driver")
                dx = seat_for(load_body(name), base).seating.h_point_m[0] - base.seating.h_point_m[0]
                seat = f"{1000 * dx:+.0f} mm (by stature)"
            c = s["max_contact_force_n"]
            rows.append([name, seat, f0(s["hic15"]), f"{s['head_peak_g']:.0f} g",
                         f"{s['chest_3ms_g']:.1f} g",
                         " / ".join(f0(s[f"{k}_excursion_x_mm"]) for k in ("head", "t1", "pelvis", "knee")) + " mm",
                         f"{kn(c['head'])} / {kn(max(c['left_knee'], c['right_knee']))}"])
    return rows


def seat_gaps(runs: Runs) -> list[list[str]]:
    """Placed on its by-stature seat (occupant.posture.place_seated, before settling), each body's
    chest sphere surface to the wheel hub (the rim's centre) and left knee sphere to the knee
    bolster (occupant.seat_track.seat_gaps_m, the measure tests/occupant/test_seat_track.py
    checks)."""
    from occupant.body import load_body
    from occupant.interior import load_interior
    from occupant.seat_track import seat_gaps_m

    rows = []
    for interior_name in ("sedan_driver", "pickup_driver"):
        base = load_interior(interior_name)
        gaps = [seat_gaps_m(load_body(name), base)
                for name in ("body_5th_female", "body_50th_male", "body_95th_male")]
        hub, knee = [g[0] for g in gaps], [g[1] for g in gaps]
        rows.append([interior_name, " / ".join(f"{1000 * x:.0f}" for x in hub) + " mm",
                     " / ".join(f"{1000 * x:.0f}" for x in knee) + " mm"])
    return rows


def seated_rest(runs: Runs) -> list[list[str]]:
    """The settled seated posture of the 50th male per driver interior (occupant/posture.py), then
    0.3 s at rest in the parked vehicle (RK4 1e-4 s), and the same settling with the joint
    springs resting standing (`seated_rest=False`)."""
    from occupant.body import load_body
    from occupant.interior import load_interior
    from occupant.posture import head_pitch_deg, seated_posture, seated_posture_memo
    from occupant.simulate import simulate, sphere_positions

    rows = []
    body = load_body()
    for name in ("sedan_driver", "pickup_driver"):
        interior = load_interior(name)
        sp = seated_posture_memo(body, interior)
        r = simulate(sp.body, interior, None, None, duration_s=0.3, method="rk4", dt_s=1e-4,
                     output_rate_hz=1000.0, q0=sp.q)
        states = r.raw_state
        held = max(abs(head_pitch_deg(sp.body, y[:sp.body.nq])) for y in states)
        p = [sphere_positions(sp.body, states[k][:sp.body.nq]) for k in (0, 50, 100)]
        hands = [sp.body.sphere_names.index(h) for h in ("left_hand", "right_hand")]
        drop = [max(p[0][h, 2] - p[k][h, 2] for h in hands) for k in (1, 2)]
        moved = np.linalg.norm(p[2] - p[0], axis=1)
        others = [i for i, n in enumerate(sp.body.sphere_names) if not n.endswith(("_hand", "_elbow"))]
        worst = max(others, key=lambda i: moved[i])
        standing = seated_posture(body, interior, seated_rest=False).head_pitch_deg
        rows.append([name, f"{sp.head_pitch_settled_deg:.1f} deg", f"{held:.2f} deg",
                     f"{1000 * drop[0]:.0f} / {1000 * drop[1]:.0f} mm",
                     f"{1000 * moved[worst]:.2f} mm ({sp.body.sphere_names[worst]})",
                     f"{sp.residual_speed_mps * 1000:.1f} mm/s", f"{standing:.1f} deg"])
    return rows


# ---- Femur loads

FEMUR_PULSE = ("square", 20.0, 0.08, 32.2)


def femur(runs: Runs) -> list[list[str]]:
    """sedan_driver, 20 g / 80 ms square from 32.2 km/h."""
    rows = []
    for restraint, span in (("none", 0.12), ("lap+torso", 0.12), ("lap+torso", 0.15)):
        result, _, s = runs.occupant(FEMUR_PULSE, interior="sedan_driver", restraint=restraint,
                                     duration_s=span)
        c = s["max_contact_force_n"]
        rows.append([restraint, f"{span:.2f} s", kn(max(c["left_knee"], c["right_knee"])),
                     f"{s['femur_force_n'] / 1000:.2f} kN"])
    return rows


# ---- Integration

def step_agreement(runs: Runs) -> list[list[str]]:
    """tests/occupant/test_occupant_simulate.py's sled case (sedan_driver, lap + torso, 20 g /
    80 ms square from 32.2 km/h, 0.15 s): head peak (total acceleration) and HIC15 per integrator,
    against RK4 at 5e-5 s."""
    from criteria.head_chest import hic15
    from occupant.body import load_body
    from occupant.interior import load_interior, restraint_for
    from occupant.posture import seated_posture_memo
    from occupant.simulate import simulate
    from pipeline.pulses import pulse_path
    from plumbing.constants import G0

    interior = load_interior("sedan_driver")
    posture = seated_posture_memo(load_body(), interior)
    path = pulse_path("square", 20.0, 0.08, 32.2)
    figs = {}
    for label, method, dt in (("RK4 5e-5 s", "rk4", 5e-5), ("RK4 1e-4 s", "rk4", 1e-4),
                              ("adaptive", "adaptive", 5e-5)):
        r = simulate(posture.body, interior, restraint_for(interior, "lap+torso"), path,
                     duration_s=0.15, method=method, dt_s=dt, q0=posture.q)
        a = r.segment_acceleration("head")
        figs[label] = (float(np.linalg.norm(a, axis=1).max() / G0), float(hic15(r.time_s, a).value))
    ref = figs["RK4 5e-5 s"]
    return [[k, f"{p:.1f} g", f"{h:.0f}", f"{100 * (p / ref[0] - 1):.2f} / {100 * (h / ref[1] - 1):.2f} %"]
            for k, (p, h) in figs.items()]


# ---- Upper-neck loads

def neck_loads(runs: Runs) -> list[list[str]]:
    """Nij and the neck forces (the run's occupant criteria, CFC 600) of the default run and the
    synthetic guardrail scenario."""
    rows = []
    for label, crit in (("default run (MASH 3-11 pickup, belted driver)", runs.default()[1]),
                        ("examples/scenarios/synthetic_guardrail_belted_driver.toml",
                         runs.scenario("examples/scenarios/synthetic_guardrail_belted_driver.toml"))):
        rows.append([label, f"{crit['nij']:.2f} {crit['nij_quadrant']} at {crit['nij_time_s']:.3f} s",
                     f"{crit['neck_tension_n']:.0f} N", f"{crit['neck_compression_n']:.0f} N"])
    return rows


# ---- Thorax: where the load on the sternum comes from

def chest_cases(runs: Runs) -> dict:
    """{case: figures at the largest deflection} (studies/chest_belt_load_paths.py)."""
    def make():
        from occupant.interior import load_interior
        from occupant.thorax import belt_share_for, fitted_law
        from studies import chest_belt_load_paths as cb

        def phi(belts):  # the share the run used (occupant/simulate.py)
            return belt_share_for(len(belts))

        law = fitted_law()
        out = {}
        occ, _ = runs.default(chest="deflecting")
        sc, _, _ = runs.default_source()
        interior = load_interior(sc.occupant.interior)
        belts = {n: cb.belt_ends(b) for n, b in interior.belts.items()
                 if n in {b.name for b in occ.restraint.belts} and b.sphere == "chest"}
        out["default run (pickup, torso belt over the shoulder)"] = cb.figures(occ.result, occ.body, belts, phi(belts), law)
        res, body, belts = cb.run_sled()
        out["`make bench` sedan sled, 20 g (0.12 s, adaptive), over the shoulder"] = cb.figures(res, body, belts, phi(belts), law)
        res, body, belts = cb.run_nbdl()
        out["NBDL harness (one-sphere wrap; spans: each of its 2 straps)"] = cb.figures(res, body, belts, phi(belts), law)
        return out
    return runs._once(("chest cases",), make)


def chest_load_paths(runs: Runs) -> list[list[str]]:
    rows = []
    for case, f in chest_cases(runs).items():
        s = next(iter(f["spans"].values()))
        turn = (f"{s['shoulder_turn_deg']:.0f} deg, {s['shoulder_load_n']:.0f} N "
                f"({s['shoulder_compression_n']:.0f} N along -n)" if "shoulder_load_n" in s else "-")
        rows.append([case, f"{f['deflection_mm']:.1f} mm at {f['time_ms']:.0f} ms",
                     f"{f['sternal_load_n']:.0f} N", f"{f['belt_compression_n']:.0f} N",
                     f"{s['tension_a_n']:.0f} N -> {s['compression_a_n']:.0f} N",
                     f"{s['tension_b_n']:.0f} N -> {s['compression_b_n']:.0f} N", turn,
                     f"{f['torso_pitch_deg']:.0f} deg"])
    return rows


def chest_what_ifs(runs: Runs) -> list[list[str]]:
    rows = []
    for case, f in chest_cases(runs).items():
        spans = f["spans"].values()
        lower = sum(s["compression_b_n"] for s in spans)
        upper = sum(s["compression_a_n"] for s in spans)
        kd = [k["deflection_mm"] for k in f["kent_deflections"] if k["deflection_mm"] is not None]
        rows.append([case.split(" (")[0].split(",")[0], f"{f['kent_patch_share']:.2f}",
                     f"{f['share_for_30mm']:.2f}", f"{f['kent_table_force_n']:.0f} N",
                     f"{min(kd):.0f}-{max(kd):.0f} mm (mean {np.mean(kd):.0f}; "
                     f"{len(f['kent_deflections'])} males, {f['kent_setup']})",
                     f"{100 * lower / (lower + upper):.0f} %"])
    return rows


def hub_fit(runs: Runs) -> list[list[str]]:
    """The thorax law's fit to the Lebarbe & Petit 2012 hub targets (occupant/thorax.py)."""
    from occupant.thorax import rate_hub

    rows = []
    for r in rate_hub().values():
        iso, sg = r["iso18571"], r["sprague_geers"]
        d, f = r["deflection_max_mm"], r["force_peak_n"]
        rows.append([f"{r['speed_mps']:.1f} m/s", f"{d['model']:.1f} / {d['target']:.1f} mm",
                     f"{f['model']:.0f} / {f['target']:.0f} N",
                     f"{iso['overall']:.3f} {iso['grade']} ({iso['corridor']:.2f}, {iso['phase']:.2f}, "
                     f"{iso['magnitude']:.2f}, {iso['slope']:.2f})", f"{sg['m']:.2f} / {sg['p']:.2f}"])
    return rows


# ---- Belts

def webbing_laws(runs: Runs) -> list[list[str]]:
    """Each shipped webbing's elongation at 10 kN and, loaded to a peak and fully unloaded, the
    strain at which it carries no force (its permanent set) and the share of the loading work
    the loop dissipates."""
    from occupant.hysteresis import (
        UNLOAD_CURVE,
        loop_energy,
        table_force,
        table_inverse,
        webbing_force,
    )
    from occupant.interior import load_interior
    from studies.pelvis_sled import ESTIMATED_WEBBING

    estimated = runs.interior("sled_rigid_seat", (with_webbing(ESTIMATED_WEBBING),))
    rows = []
    for label, name in (("sled_rigid_seat (SAFER HBM belt's curves)", "sled_rigid_seat"),
                        ("sedan_driver", "sedan_driver"), ("pickup_driver", "pickup_driver"),
                        ("estimated polyester of the sled studies", estimated)):
        w = load_interior(name).belts["lap"].webbing
        tx, tf = np.asarray(w.strain, float), np.asarray(w.force_n, float)
        ux, uf = np.asarray(w.unload_strain, float), np.asarray(w.unload_force_n, float)
        cells = [label, f"{100 * table_inverse(10000.0, tx, tf, len(tx)):.1f} %"]
        for peak in (4500.0, 7000.0, 10000.0):
            x_max = float(table_inverse(peak, tx, tf, len(tx)))
            xs = np.linspace(0.0, x_max, 4001)
            f = np.array([webbing_force(x, x_max, tx, tf, len(tx), w.unload_mode, w.unload_param,
                                        ux, uf, len(ux)) for x in xs])
            carrying = xs[f > 1e-6]
            set_strain = float(carrying[0]) if len(carrying) else x_max
            work = float(np.trapezoid([table_force(x, tx, tf, len(tx)) for x in xs], xs))
            lost = loop_energy(x_max, tx, tf, w.unload_mode, w.unload_param,
                               ux if w.unload_mode == UNLOAD_CURVE else None,
                               uf if w.unload_mode == UNLOAD_CURVE else None)
            cells.append(f"{100 * set_strain:.2f} %, {100 * lost / work:.0f} %")
        rows.append(cells)
    return rows


def webbing_sled(runs: Runs) -> list[list[str]]:
    from studies.pelvis_sled import ESTIMATED_WEBBING, VARIANTS

    rows = []
    for label, edits in (("SAFER curves, shifted-curve unloading (shipped)", ()),
                         ("SAFER loading curve, elastic", tuple(VARIANTS["webbing elastic"])),
                         ("estimated polyester (7.1 % at 10 kN, a line to a 35 % set)",
                          (with_webbing(ESTIMATED_WEBBING),)),
                         ("SAFER curves, forces x 10", tuple(VARIANTS["webbing 10x stiffer"]))):
        result, _, s = runs.occupant(interior=runs.interior("sled_rigid_seat", edits))
        rows.append([label, belt_cell(result, "lap"), belt_cell(result, "torso_left"),
                     excursions(s, ("pelvis", "knee", "head", "t1"))])
    return rows


def webbing_vehicles(runs: Runs) -> list[list[str]]:
    """The sedan and the pickup with their own webbing and with the SAFER curves, on the sled's
    22 g pulse (0.16 s) and, for the pickup, the default run."""
    from occupant.excursion import excursions_mm

    def slack(result, name):
        b = belt_figures(result, name)
        return "-" if math.isnan(b["slack_ms"]) else f"{b['slack_ms']:.0f}"

    def belts(result):
        return (f"{belt_figures(result, 'lap')['peak_n']:.0f} / "
                f"{belt_figures(result, 'torso_left')['peak_n']:.0f} N",
                f"{slack(result, 'lap')} / {slack(result, 'torso_left')} ms")

    safer = (with_webbing(safer_webbing_block()),)
    rows = []
    for name in ("sedan_driver", "pickup_driver"):
        for label, edits in (("own (estimated polyester)", ()), ("SAFER curves", safer)):
            result, _, s = runs.occupant(interior=runs.interior(name, edits))
            rows.append([f"{name}, 22 g / 90 ms from 40 km/h", label, f1(s["hic15"]),
                         f"{s['head_peak_g']:.1f} g", excursions(s, ("pelvis", "head")), *belts(result)])
    for label, edits in (("own (estimated polyester)", ()), ("SAFER curves", safer)):
        occ, crit = runs.default(interior=runs.interior("pickup_driver", edits) if edits else None)
        rows.append(["default run (pickup)", label, f1(crit["hic15"]), f"{crit['head_peak_g']:.1f} g",
                     excursions(excursions_mm(occ.result, occ.body), ("pelvis", "head")), *belts(occ.result)])
    return rows


def rebound_ledger(runs: Runs) -> list[list[str]]:
    """studies/rebound_energy.py's ledger on the shipped sled run, at the marks: the centre of
    mass stopping relative to the sled, the pulse's end, 115 ms, 150 ms."""
    from pipeline.pulses import pulse_path
    from studies.rebound_energy import ledger

    result, body, _ = runs.occupant()
    series = ledger(result, body, "sled_rigid_seat", pulse_path(*SLED_PULSE, start_s=0.005))
    t, v = series["t"], series["v_cm_x"]
    forward = np.nonzero((v[:-1] > 0) & (v[1:] <= 0))[0]
    marks = [("the centre of mass stops moving forward", float(t[forward[0] + 1])),
             ("the pulse ends", SLED_PULSE[2] + 0.005), ("", 0.115), ("", 0.15)]
    rows = []
    for label, m in marks:
        k = int(np.argmin(np.abs(t - m)))
        joints = sum(float(series[key][k]) for key in series
                     if key.startswith(("spine_", "neck_")) and key.endswith("_j"))
        rows.append([f"{1000 * m:.1f} ms" + (f" ({label})" if label else ""), f"{0.0 if abs(v[k]) < 0.005 else v[k]:.2f} m/s",
                     f"{series['belt_lap_recoverable_j'][k]:.0f} / "
                     f"{series['belt_torso_left_recoverable_j'][k]:.0f} J", f"{joints:.0f} J"])
    return rows


# ---- Belts: what makes the body rebound (studies/rebound_sources.py)

REBOUND_MARKS_S = (0.0, 0.06, 0.0766, 0.095, 0.105, 0.12, 0.15)
REBOUND_LABELS = {
    "webbing gives nothing back": "webbing gives nothing back (unloads 100 x steeper than its steepest "
                                  "loading segment)",
    "seat pan gives nothing back": "seat pan gives nothing back (unloads on 50 MN/m)",
    "back joints' damping x 4": "back joints' damping x 4 (20 N m s/rad)",
    "back stops' damping x 5": "back stops' damping x 5 (100 N m s/rad)",
    "back stops' stiffness x 30": "back stops' stiffness x 30 (2.2 / 2.7 kN m/rad)",
    "back joints' axial springs x 0.05": "back joints' axial springs x 0.05 (7.5 N m/rad: a torso free to "
                                         "twist about the belt)",
    "deflecting chest": "deflecting chest (opt-in sternum)",
    "webbing forces x 0.5": "webbing forces x 0.5 (a stand-in for an elastic compliance in series on "
                            "the body's side)",
    "SAFER set-up's belt end springs": "the SAFER set-up's belt end springs in series (rigid-plastic; "
                                       "the study's doc)",
}


def rebound_setup(runs: Runs):
    """(seated posture, interior, restraint, path, shipped result) of studies/rebound_sources.py."""
    def make():
        from occupant.posture import seated_posture_memo
        from studies.rebound_sources import sled_case

        return sled_case(seated_posture_memo)
    return runs._once(("rebound setup",), make)


def rebound_kinematics(runs: Runs) -> list[list[str]]:
    """The shipped run's torso and belt-path kinematics at the marks (rebound_sources.kinematics)."""
    from studies.rebound_sources import kinematics

    posture, interior, restraint, _, shipped = rebound_setup(runs)
    rows = []
    for r in kinematics(shipped, posture.body, restraint, REBOUND_MARKS_S,
                        interior.seating.cushion_angle_deg):
        rows.append([f"{r['t_ms']:.1f} ms",
                     f"{r['lower_torso_pitch_deg']:.1f} / {r['upper_torso_pitch_deg']:.1f} deg",
                     f"{r['lower_back_flexion_deg']:.1f} / {r['upper_back_flexion_deg']:.1f} deg",
                     f"{r['t1_dx_mm']:.1f}, {-r['t1_dz_mm']:.1f} mm",
                     f"{r['shoulder_point_dx_mm']:.1f}, {-r['shoulder_point_dz_mm']:.1f} mm",
                     f"{r['lap_length_mm']:+.1f}; {r['torso_upper_span_mm']:+.1f}, "
                     f"{r['torso_rest_mm']:+.1f} mm",
                     f"{r['pelvis_along_pan_mm']:+.1f}, {r['pelvis_rolling_mm']:+.1f} mm; "
                     f"{r['pelvis_pan_force_n']:.0f} N"])
    return rows


def rebound_variants(runs: Runs) -> list[list[str]]:
    """rebound_sources.variants, one change at a time (none shipped)."""
    from occupant.simulate import simulate
    from studies.rebound_sources import DURATION_S, figures, variants

    posture, interior, restraint, path, _ = rebound_setup(runs)
    rows = []
    for label, body, inter, rest, chest in variants(posture.body, interior, restraint, posture.q):
        result = simulate(body, inter, rest, path, duration_s=DURATION_S, method="adaptive",
                          q0=posture.q, chest=chest)
        f = figures(result, body)
        exc = " / ".join(f"{f[k][0]:.1f} at {f[k][1]:.0f}" for k in ("pelvis", "T1", "head"))
        belts = [", ".join(("-" if math.isnan(x) else f"{x:.0f}") for x in f[b]) for b in ("lap", "torso_left")]
        rows.append([REBOUND_LABELS.get(label, label), exc, *belts])
    return rows


# ---- Spine and limbs: the shipped body against the estimated joints

def spine_fit(runs: Runs) -> list[list[str]]:
    """The back joints' law against Yamamoto's levels in series (occupant/spine.py)."""
    from occupant.spine import JOINTS, fit_joint, rate_joint

    rows = []
    for j in JOINTS:
        r = rate_joint(fit_joint(j))
        cells = [j]
        for d in ("flexion", "extension", "lateral_bending"):
            iso, rot = r[d]["iso18571"], r[d]["rotation_at_10nm_deg"]
            cells.append(f"{iso['overall']:.3f} {iso['grade']}, {rot['model']:.1f} / {rot['data']:.1f} deg")
        rows.append(cells)
    return rows


def limb_fit(onsets: str):
    """The hips' and knees' law against Riener & Edrich's curves (occupant/limbs.py), the stops
    at the living ranges or fitted inside them."""
    def rows(runs: Runs) -> list[list[str]]:
        from occupant.limbs import fit_joint, rate_fit

        out = []
        for joint in ("knee", "hip"):
            law, curve = fit_joint(joint, onsets=onsets)
            r = rate_fit(law, curve)
            iso = r["iso18571"]
            fit = f"{iso['overall']:.3f} {iso['grade']}"
            rms = f"{r['rms_nm']:.1f} / {r['max_abs_nm']:.1f} N m"
            if onsets == "living":
                out.append([joint if joint == "knee" else "hip (y)", curve.coupling,
                            f"{law.k_nm_per_rad:.2f} N m/rad", fit, rms])
            else:
                sign = 1.0 if joint == "knee" else -1.0  # flexion + (the hips' body-file y is - in flexion)
                lo, hi = sorted(sign * math.degrees(x) for x in (law.lower_rad, law.upper_rad))
                out.append([joint, f"{law.k_nm_per_rad:.2f} N m/rad", f"{lo:.1f} to {hi:.1f} deg",
                            f"{law.k_stop_nm_per_rad:.2f} N m/rad", fit, rms])
        return out
    return rows


def _extremes(result, body) -> dict:
    from studies.limb_joints import joint_extremes

    return joint_extremes(result, body)


def _back_reached(result, body, joint: str) -> str:
    """The flexion-extension (y) angles a back joint reaches and its range (deg)."""
    from studies.limb_joints import relative_rotvec

    j = body.joint(joint)
    phi = np.degrees(relative_rotvec(result, body, joint)[:, 1])
    return (f"{phi.max():.1f} / {phi.min():.1f} deg ({math.degrees(body.rom_upper[j][1]):.1f} / "
            f"{math.degrees(body.rom_lower[j][1]):.1f})")


def _variant_figures(runs: Runs, variant: str, limbs: bool) -> dict:
    """The cells of one column of the spine / limb tables (a SimulationError fills its cells)."""
    from occupant.excursion import excursions_mm
    from plumbing.errors import SimulationError

    b = runs.body(variant)
    c = {}
    try:
        n = runs.nbdl(b).figures
        c["nbdl"] = (f"{n['head_peak_x_g']:.1f} g at {n['head_peak_x_time_ms']:.0f} ms, "
                     f"{n['head_flexion_peak_deg']:.1f} deg (T1 {n['t1_flexion_peak_deg']:.1f} deg)")
    except SimulationError as e:
        c["nbdl"] = _failed(e)
    try:
        result, body, s = runs.occupant(body=b, duration_s=0.15)
        c["sled_x"] = excursions(s)
        c["sled"] = (f"{s['hic15']:.1f}, {s['head_peak_g']:.1f} g, {s['femur_force_n']:.0f} N, "
                     f"{s['head_flexion_peak_deg']:.1f} deg")
        c["belts"] = f"{s['lap_belt_peak_n']:.0f} / {s['torso_belt_peak_n']:.0f} N"
        if limbs:
            e = _extremes(result, body)
            c["joints"] = (f"{e['left_knee'][0]:.1f} / {e['right_knee'][0]:.1f} deg, "
                           f"{-e['left_hip'][0]:.1f} / {-e['right_hip'][0]:.1f} deg")
            c["elbows"] = f"{e['left_elbow'][1]:.1f} / {e['right_elbow'][1]:.1f} deg"
        else:
            c["back"] = " / ".join(_back_reached(result, body, j) for j in ("lower_back", "upper_back"))
    except SimulationError as e:
        for k in ("sled_x", "sled", "belts", "joints", "elbows", "back"):
            c[k] = _failed(e)
    if limbs:
        try:
            occ, crit = runs.default(body=b)
            e = _extremes(occ.result, occ.body)
            c["default_x"] = excursions(excursions_mm(occ.result, occ.body))
            c["default"] = (f"{crit['hic15']:.1f}, {crit['head_peak_g']:.1f} g, "
                            f"{crit['femur_force_n']:.0f} N, {e['right_knee'][0]:.1f} deg")
            c["default_elbows"] = f"{e['left_elbow'][1]:.1f} / {e['right_elbow'][1]:.1f} deg"
        except SimulationError as e:
            for k in ("default_x", "default", "default_elbows"):
                c[k] = _failed(e)
    return c


def _failed(e: Exception) -> str:
    """A table cell for a run the instability checks stopped: where and when."""
    m = re.search(r"t = ([0-9.]+) s", str(e))
    return "SimulationError" + (f" at {1000 * float(m.group(1)):.0f} ms" if m else "")


def limb_soft_stops(runs: Runs) -> list[list[str]]:
    """`nbdl-15g-frontal` with a fitted-onset law whose stop damper has the shipped damping ratio."""
    from occupant.limbs import fit_joint
    from plumbing.errors import SimulationError

    rows = []
    for joint in ("knee", "hip"):
        k_stop = fit_joint(joint, onsets="fitted")[0].k_stop_nm_per_rad
        try:
            f = runs.nbdl(runs.body(f"fitted-onset {joint}, damper scaled")).figures
            out = f"{f['head_peak_x_g']:.1f} g, {f['head_flexion_peak_deg']:.1f} deg"
        except SimulationError as e:
            out = _failed(e) + f": {str(e).split(': ', 1)[-1]}"
        rows.append([f"fitted-onset {joint}", f"{stop_damper(k_stop):.1f} N m s/rad", out])
    return rows


def body_changes(runs: Runs, variants: tuple[str, ...], limbs: bool) -> list[list[str]]:
    cols = {v: _variant_figures(runs, v, limbs) for v in variants}
    sled = "`sled_rigid_seat`, lap + torso, 22 g / 90 ms half-sine from 40 km/h, 0.15 s"
    labels = [("nbdl", "`nbdl-15g-frontal` (RK4 2e-5 s): head x peak (volunteers 29.6 +- 4.2 g), "
                       "flexion peak (77.9-93.5 deg)"),
              ("sled_x", f"{sled}: head / T1 / pelvis / knee excursion (mm)"),
              ("sled", "same: HIC15, head peak, femur force, head flexion peak"),
              ("belts", "same: lap / torso belt peak")]
    if not limbs:
        labels.append(("back", "same: flexion (+) / extension (-) reached, lower back / upper back "
                               "(its range)"))
    else:
        labels += [("joints", "same: knee flexion least reached (left / right), hip flexion reached"),
                   ("elbows", "same: elbows past straight (left / right)"),
                   ("default_x", "default run (MASH 3-11 pickup, belted driver): head / T1 / pelvis / "
                                 "knee excursion (mm)"),
                   ("default", "same: HIC15, head peak, femur force, right knee flexion least reached"),
                   ("default_elbows", "same: elbows past straight (left / right)")]
    return [[label, *(cols[v][key] for v in variants)] for key, label in labels]


# ---- Pelvis

def pelvis_decomposition(runs: Runs) -> list[list[str]]:
    from occupant.excursion import joint_centre_track
    from occupant.interior import load_interior
    from studies.pelvis_sled import ESTIMATED_WEBBING
    from studies.pelvis_sled import pelvis_decomposition as decompose

    cols, after = [], []
    for edits in ((with_webbing(ESTIMATED_WEBBING),), ()):
        file = runs.interior("sled_rigid_seat", edits)
        result, body, summary = runs.occupant(interior=file)
        cols.append(decompose(result, body, load_interior(file)))
        t = result.time_s
        cf = result.tables["contact_force"]
        pelvis = np.linalg.norm(cf[["pelvis_fx", "pelvis_fy", "pelvis_fz"]].to_numpy(), axis=1)
        hips = 0.5 * (joint_centre_track(result, body, "left_hip") + joint_centre_track(result, body, "right_hip"))
        c = summary["max_contact_force_n"]
        after.append({"contact_max": c["pelvis"], "knees_max": max(c["left_knee"], c["right_knee"]),
                      "contact_100": float(np.interp(0.100, t, pelvis)),
                      "contact_110": float(np.interp(0.110, t, pelvis)),
                      "hips_150": 1000 * float(np.interp(0.150, t, hips[:, 0] - hips[0, 0]))})
    e, s = cols
    ea, sa = after
    return [["time of the peak", f"{e['t_ms']:.1f} ms", f"{s['t_ms']:.1f} ms"],
            ["pelvis (hip centres) forward", f"{e['pelvis_mm']:.1f} mm", f"{s['pelvis_mm']:.1f} mm"],
            ["= pelvis sphere centre forward", f"{e['centre_mm']:.1f} mm", f"{s['centre_mm']:.1f} mm"],
            [f"+ hip centres about the sphere centre (the pelvis pitches {e['pitch_deg']:.1f} / "
             f"{s['pitch_deg']:.1f} deg forward)", f"{e['hips_about_centre_mm']:.1f} mm",
             f"{s['hips_about_centre_mm']:.1f} mm"],
            ["the centre along the pan / into the pan", f"{e['along_pan_mm']:.1f} / {e['into_pan_mm']:.1f} mm",
             f"{s['along_pan_mm']:.1f} / {s['into_pan_mm']:.1f} mm"],
            ["of the centre's travel along the pan: rolling, r x pitch", f"{e['rolling_mm']:.1f} mm",
             f"{s['rolling_mm']:.1f} mm"],
            ["of it: sliding at the contact", f"{e['sliding_mm']:.1f} mm", f"{s['sliding_mm']:.1f} mm"],
            ["lap belt: geometric length increase", f"{e['lap_length_increase_mm']:.1f} mm",
             f"{s['lap_length_increase_mm']:.1f} mm"],
            ["hip centres' highest point above the seated one", f"{e['hip_rise_max_mm']:.0f} mm",
             f"{s['hip_rise_max_mm']:.0f} mm"],
            ["the pelvis sphere's largest contact force", f"{ea['contact_max'] / 1000:.1f} kN",
             f"{sa['contact_max'] / 1000:.1f} kN"],
            ["the knee spheres' largest contact force", f"{ea['knees_max']:.0f} N", f"{sa['knees_max']:.0f} N"],
            ["the pelvis sphere's contact force at 100 / 110 ms", f"{ea['contact_100']:.0f} / {ea['contact_110']:.0f} N",
             f"{sa['contact_100']:.0f} / {sa['contact_110']:.0f} N"],
            ["hip centres forward at 150 ms", f"{ea['hips_150']:.1f} mm", f"{sa['hips_150']:.1f} mm"]]


def pan_loop(runs: Runs) -> list[list[str]]:
    """The rigid-seat sled's pan law loaded to a deflection and unloaded: the share of the loading
    work the loop dissipates (occupant/hysteresis.py)."""
    from occupant.hysteresis import loop_energy, table_force
    from occupant.interior import load_interior

    pan = next(x for x in load_interior("sled_rigid_seat").surfaces if x.name == "seat_cushion").table
    rows = []
    for d in (0.025, 0.05):
        xs = np.linspace(0.0, d, 20001)
        work = float(np.trapezoid([table_force(x, pan.x, pan.force_n, len(pan.x)) for x in xs], xs))
        lost = loop_energy(d, pan.x, pan.force_n, pan.unload_mode, pan.unload_param)
        rows.append([f"{1000 * d:.0f} mm", f"{work:.0f} J", f"{100 * lost / work:.0f} %"])
    return rows


def pelvis_sensitivity(runs: Runs) -> list[list[str]]:
    from studies.pelvis_sled import VARIANTS

    rows = []
    for label, edits in VARIANTS.items():
        if label.startswith("webbing estimated"):
            continue  # in the decomposition table
        result, _, s = runs.occupant(interior=runs.interior("sled_rigid_seat", tuple(edits)))
        rows.append([label, f1(s["pelvis_excursion_x_mm"]), f1(s["knee_excursion_x_mm"]),
                     f"{belt_figures(result, 'lap')['peak_n']:.0f} N",
                     f"{belt_figures(result, 'torso_left')['peak_n']:.0f} N"])
    return rows


def pelvis_predicted(runs: Runs) -> list[list[str]]:
    rows = []
    for pulse in (SLED_PULSE, ("halfsine", 15.0, 0.12, 40.0)):
        result, _, s = runs.occupant(pulse)
        rows.append([f"{pulse[1]:.0f} g / {1000 * pulse[2]:.0f} ms half-sine, {pulse[3]:.0f} km/h",
                     excursions(s, ("pelvis", "knee", "head", "t1")),
                     belt_cell(result, "lap"), belt_cell(result, "torso_left")])
    return rows


# ---- Neck: the NBDL volunteers

def nbdl_neck(runs: Runs) -> list[list[str]]:
    """The `nbdl-15g-frontal` case's peaks beside the volunteers' and its curve ratings."""
    r = runs.nbdl("body_50th_male")
    f, v = r.figures, r.volunteers
    rows = []
    for key, label in (("head_peak_x_g", "head x acceleration peak"),
                       ("head_peak_x_time_ms", "its time"),
                       ("head_flexion_peak_deg", "head flexion peak"),
                       ("head_flexion_peak_time_ms", "its time"),
                       ("head_drop_peak_mm", "head drop (downward displacement) peak"),
                       ("head_peak_z_down_g", "head z acceleration peak, downward"),
                       ("head_peak_z_up_g", "head z acceleration peak, upward")):
        unit = key.rsplit("_", 1)[-1]
        s = v[key]
        rows.append([label, f"{f[key]:.1f} {unit}",
                     f"{s['mean']:.1f} +- {s['sd']:.1f} {unit} ({s['min']:.1f}-{s['max']:.1f})"])
    for ch, label in (("head_flexion_deg", "flexion"), ("head_dx_mm", "x displacement"),
                      ("head_dz_mm", "z displacement"), ("head_az_g", "z acceleration"),
                      ("head_ax_g", "x acceleration")):
        iso = r.ratings[ch]["iso18571"]
        rows.append([f"ISO/TS 18571 against the mean curve: {label}",
                     f"{iso['overall']:.3f} {iso['grade']}", "-"])
    return rows


def neck_grid(runs: Runs) -> list[list[str]]:
    """The NBDL fit's grid on today's body: head x peak and flexion peak, each as a z-score
    against the volunteers (mean, SD), and the sum of their squares (the grid keeps the least)."""
    from occupant.body import load_body

    body = load_body()
    j = body.joint("neck")
    shipped = (round(float(body.rom_upper[j, 1]), 2), round(float(np.atleast_1d(body.damping[j])[0]), 2))
    rows = []
    for rng in (1.35, 1.42, 1.50):
        for c in (3.0, 3.5, 4.0):
            r = runs.nbdl(neck_body(runs, rng, c))
            zx = r.comparison["head_peak_x_g"]["z"]
            zf = r.comparison["head_flexion_peak_deg"]["z"]
            rows.append([f"{rng:.2f} rad" + (" (shipped)" if (rng, c) == shipped else ""),
                         f"{c:.1f} N m s/rad", f"{r.figures['head_peak_x_g']:.1f} g",
                         f"{r.figures['head_flexion_peak_deg']:.1f} deg", f"{zx:.2f} / {zf:.2f}",
                         f"{zx**2 + zf**2:.2f}"])
    return rows


def spine_tone(runs: Runs) -> list[list[str]]:
    """`nbdl-15g-frontal` with the back joints' tone at 1, 2 (shipped), 3 m g L."""
    rows = []
    for factor in (1.0, 2.0, 3.0):
        f = runs.nbdl(tone_body(runs, factor)).figures
        rows.append([f"{factor:.0f}" + (" (shipped)" if factor == 2.0 else ""),
                     f"{f['head_peak_x_g']:.1f} g at {f['head_peak_x_time_ms']:.0f} ms",
                     f"{f['head_flexion_peak_deg']:.1f} deg"])
    return rows


# ---- The sedan end to end (tests/occupant/test_sedan_restraints.py's set-up)

FOAM_FACTOR = 'unloading = "slope_factor"\nunloading_slope_factor = 2.0'
FOAM_VARIANTS = {
    "slope factor 2.0 (shipped)": (),
    "slope factor 1.5": ((FOAM_FACTOR, FOAM_FACTOR.replace("2.0", "1.5")),),
    "slope factor 3.0": ((FOAM_FACTOR, FOAM_FACTOR.replace("2.0", "3.0")),),
    "a fixed 250 kN/m line": ((FOAM_FACTOR, 'unloading = "slope"\nunloading_slope_n_per_m = 250000.0'),),
}


def sedan_run(runs: Runs, restraint: str, edits: tuple = (), dt_s: float = 2e-5) -> tuple[float, float]:
    """(HIC15, chest resultant peak g) from the total accelerations: sedan_driver, 56 km/h, 25 g
    trapezoid (15 ms ramps, 0.21 s), RK4, 0.2 s, left shoulder."""
    def make():
        from criteria.head_chest import hic
        from occupant.body import load_body
        from occupant.interior import load_interior, restraint_for
        from occupant.simulate import simulate
        from occupant.validation import posture_for, trapezoid_pulse
        from vehicle.path import VehiclePath

        interior = load_interior(runs.interior("sedan_driver", edits))
        posture = posture_for(load_body("body_50th_male"), interior)
        v = 56 / 3.6
        t, ax = trapezoid_pulse(v, 25.0, 0.015, 0.21)
        r = simulate(posture.body, interior, restraint_for(interior, restraint, "left"),
                     VehiclePath.from_longitudinal_pulse(t, ax, v), duration_s=0.2, dt_s=dt_s,
                     q0=posture.q)
        return (float(hic(r.time_s, r.segment_acceleration("head"), 0.015).value),
                float(r.resultant_g("upper_torso").max()))
    return runs._once(("sedan", restraint, edits, dt_s), make)


def sedan_restraints(runs: Runs) -> list[list[str]]:
    rows = []
    for (label, edits), dt in [*((v, 2e-5) for v in FOAM_VARIANTS.items()),
                               (("slope factor 2.0 (shipped)", ()), 1e-5)]:
        shipped = not edits and dt == 2e-5
        out = {r: sedan_run(runs, r, edits, dt) for r in (("none", "lap", "lap+torso") if shipped
                                                          else ("lap", "lap+torso"))}
        hic15 = [f0(out[r][0]) if r in out else "-" for r in ("none", "lap", "lap+torso")]
        chest = " / ".join(f"{out[r][1]:.0f}" if r in out else "-" for r in ("none", "lap", "lap+torso"))
        rows.append([label, f"{dt:.0e}".replace("e-05", "e-5") + " s", *hic15, chest + " g"])
    return rows


TABLES = {t.name: t for t in (
    Table("size_similarity", ("body", "head", "T1", "pelvis", "knee"), size_similarity),
    Table("size_sedan", ("body", "seat", "HIC15", "head peak", "chest 3 ms",
                         "head / T1 / pelvis / knee excursion", "head / knee sphere contact peak"), size_sedan),
    Table("seated_rest", ("interior", "head pitch settled (+ top forward)", "then held 0.3 s: largest from level",
                          "hands' drop at 50 / 100 ms", "largest move off the arms in 100 ms",
                          "residual sphere speed", "springs resting standing: head pitch"), seated_rest),
    Table("seat_gaps", ("interior", "chest sphere to wheel hub (5th female / 50th male / 95th male)",
                        "knee sphere to knee bolster"), seat_gaps),
    Table("femur", ("restraint", "span", "knee sphere contact peak", "femur force (largest compression)"), femur),
    Table("step_agreement", ("integrator", "head peak", "HIC15", "difference from RK4 5e-5 s (peak / HIC15)"),
          step_agreement),
    Table("neck_loads", ("run", "Nij", "neck tension", "neck compression"), neck_loads),
    Table("chest_load_paths", ("case", "largest d", "load on the sternum Q", "belts' compressive load p_b",
                               "upper span (tension -> compressive part)", "lower span",
                               "shoulder: turn, load", "upper torso pitch"), chest_load_paths),
    Table("chest_what_ifs", ("case", "sternal-patch share (Kent-fitted cone)", "share holding d to 30 mm",
                             "Kent table force Q / phi", "Kent's males of the share's set-up at that force",
                             "lower span's part of the compressive load"), chest_what_ifs),
    Table("hub_fit", ("speed", "largest deflection, model / target", "peak force, model / target",
                      "ISO/TS 18571 (Z, E_P, E_M, E_S)", "Sprague-Geers M / P"), hub_fit),
    Table("webbing_laws", ("webbing", "elongation at 10 kN", "from 4.5 kN: set, dissipated",
                           "from 7 kN", "from 10 kN"), webbing_laws),
    Table("webbing_sled", ("webbing", "lap peak, time; slack at; at 150 ms",
                           "torso peak, time; slack at; at 150 ms",
                           "pelvis / knee / head / T1 excursion (mm)"), webbing_sled),
    Table("webbing_vehicles", ("run", "webbing", "HIC15", "head peak", "pelvis / head excursion (mm)",
                               "lap / torso belt peak", "lap / torso slack at"), webbing_vehicles),
    Table("rebound_ledger", ("time", "centre of mass x velocity rel. sled",
                             "webbing's recoverable energy, lap / torso", "spine and neck springs and stops"),
          rebound_ledger),
    Table("rebound_kinematics", ("t", "pitch lower / upper torso", "flexion lower / upper back",
                                 "T1 forward, down", "shoulder point forward, down",
                                 "belt paths from the start: lap; torso A to shoulder point, "
                                 "shoulder point to buckle",
                                 "pelvis sphere along the pan, rolling; its pan force"), rebound_kinematics),
    Table("rebound_variants", ("variant", "pelvis / T1 / head peak, mm at ms", "lap: peak N, slack ms, at 150 ms",
                               "torso: same"), rebound_variants),
    Table("spine_fit", ("joint", "flexion", "extension", "lateral bending"), spine_fit),
    Table("limb_fit_living", ("joint", "coupling", "k", "ISO/TS 18571 against the curve",
                              "RMS / largest difference"), limb_fit("living")),
    Table("limb_fit_onsets", ("joint", "k", "range (flexion angles)", "k_stop", "ISO/TS 18571",
                              "RMS / largest"), limb_fit("fitted")),
    Table("spine_changes", ("run", "estimated back", "calibrated back (shipped)"),
          lambda runs: body_changes(runs, ("estimated back", "shipped"), limbs=False)),
    Table("limb_changes", ("run", "estimated limbs", "calibrated limbs (shipped)", "fitted-onset knee",
                           "fitted-onset hip"),
          lambda runs: body_changes(runs, ("estimated limbs", "shipped", "fitted-onset knee",
                                           "fitted-onset hip"), limbs=True)),
    Table("limb_soft_stops", ("law", "stop damper", "`nbdl-15g-frontal`"), limb_soft_stops),
    Table("pelvis_decomposition", ("at the pelvis excursion peak", "estimated webbing", "shipped"),
          pelvis_decomposition),
    Table("pan_loop", ("deflection", "loading work", "dissipated by the loop"), pan_loop),
    Table("pelvis_sensitivity", ("one change to the shipped fixture", "pelvis excursion (mm)",
                                 "knee excursion (mm)", "lap belt peak", "torso belt peak"), pelvis_sensitivity),
    Table("pelvis_predicted", ("pulse", "pelvis / knee / head / T1 excursion (mm)",
                               "lap belt peak, time; slack at; at 150 ms",
                               "torso belt peak, time; slack at; at 150 ms"), pelvis_predicted),
    Table("sedan_restraints", ("seat foams' unloading", "RK4 step", "HIC15 none", "HIC15 lap",
                               "HIC15 lap + torso", "chest peak none / lap / lap + torso"), sedan_restraints),
    Table("nbdl_neck", ("figure", "model", "volunteers: mean +- SD (range)"), nbdl_neck),
    Table("neck_grid", ("flexion range", "damping", "head x peak", "head flexion peak",
                        "z-scores x / flexion", "sum of squares"), neck_grid),
    Table("spine_tone", ("tone factor (x m g L)", "NBDL head x peak (29.6 +- 4.2 g)",
                         "head flexion peak (77.9-93.5 deg)"), spine_tone),
    # docs/validation.md (studies/validation_tables.py)
    Table("summary_occupant", ("stage", "checked against", "today's result"),
          validation_tables.summary_occupant, VALIDATION_DOC),
    Table("cart_cases", ("case", "head resultant (g)", "head segment x (g), above half (ms)",
                         "head segment z (g), above half (ms)", "HIC15", "chest resultant / segment x (g)",
                         "belt peaks (N)", "head / chest / knee contact peak (kN)", "seed reports"),
          validation_tables.cart_cases, VALIDATION_DOC),
    Table("cart_compared", ("compared", "model", "seed", "difference", "above half its peak",
                            "from the total acceleration", "CFC 1000 / 180 / 60"),
          validation_tables.cart_compared, VALIDATION_DOC),
    Table("cart_sequence", ("case", "knees", "hands", "abdomen", "chest", "head"),
          validation_tables.cart_sequence, VALIDATION_DOC),
    Table("cart_variants", ("one change", "no restraint: head resultant / segment x, above half",
                            "lap + torso: head resultant / segment z, above half",
                            "no restraint: head / chest contact peak"),
          validation_tables.cart_variants, VALIDATION_DOC),
    Table("nbdl_case", ("figure", "model", "volunteers mean ± SD [range]", "the model"),
          validation_tables.nbdl_case, VALIDATION_DOC),
    Table("nbdl_ratings", ("against the mean curve, 40-250 ms", "ISO/TS 18571 (corridor, phase, "
                           "magnitude, slope)", "Sprague-Geers M / P"),
          validation_tables.nbdl_ratings, VALIDATION_DOC),
    Table("nbdl_sensitivity", ("one change to the case", "head x peak (29.6 ± 4.2 g)",
                               "head flexion peak (77.9-93.5 deg)"),
          validation_tables.nbdl_sensitivity, VALIDATION_DOC),
    Table("chest_changes", ("case", "rigid chest (default)", "deflecting chest"),
          validation_tables.chest_changes, VALIDATION_DOC),
)}


def main(argv: list[str]) -> int:
    from studies.doc_blocks import blocks, compare, replace_blocks

    if "--list" in argv:
        print("\n".join(TABLES))
        return 0
    names = list(TABLES)
    if "--only" in argv:
        names = argv[argv.index("--only") + 1].split(",")
        unknown = [n for n in names if n not in TABLES]
        if unknown:
            print(f"occupant_tables: no table {unknown[0]!r} (--list names them)", file=sys.stderr)
            return 2
    docs = sorted({TABLES[n].doc for n in names})
    texts = {d: d.read_text() for d in docs}
    have = {d: blocks(t) for d, t in texts.items()}
    with tempfile.TemporaryDirectory() as tmp:
        runs = Runs(Path(tmp))
        fresh = {}
        for n in names:
            fresh[n] = TABLES[n].render(runs)
            print(f"{n}: done", file=sys.stderr, flush=True)
    if "--print" in argv:
        for n in names:
            print(f"<!-- table: {n} -->\n{fresh[n]}\n<!-- /table: {n} -->\n")
        return 0
    if "--check" in argv:
        bad = 0
        for n in names:
            doc = TABLES[n].doc
            diffs = (["no block in the document"] if n not in have[doc]
                     else compare(have[doc][n], fresh[n], REL_TOL))
            for d in diffs:
                print(f"{doc.name}: table {n}: {d}")
            bad += bool(diffs)
        print(f"{len(names) - bad} of {len(names)} tables agree with a fresh run")
        return 1 if bad else 0
    for d in docs:
        d.write_text(replace_blocks(texts[d], {n: b for n, b in fresh.items() if TABLES[n].doc == d}))
        print(f"{d}: {sum(TABLES[n].doc == d for n in fresh)} tables written")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
