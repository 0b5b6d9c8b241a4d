"""Where the belts' load on the deflecting chest comes from, at its largest deflection.

`python -m studies.chest_belt_load_paths [default] [nbdl] [sled]` runs each case with the
deflecting chest (occupant/sternum.py) and prints, at the row of the largest sternal deflection:
the deflection, the load on the sternum and the law's force, the belts' and the frontal contacts'
compressive loads along the upper torso's x axis n (the `sternum` table), and per belt on the
chest sphere its two span tensions, each span's share of the compressive load (-T u . n, u the
span's direction from its tangent point, rebuilt from the belt geometry at the recorded pose) and
where its tangent point lies on the sphere (angle from n, height along the torso's z).

Beside them, three what-ifs that need no rerun:
- the share a *sternal patch* would give: only the belt pressure on the part of its wrap within a
  cone of half-angle alpha about n loads the sternum (the pressure of a belt of tension T on a
  sphere is T per radian of wrap, radial), its half-angle fitted to the Kent et al. 2004 table-top
  case the way phi is (there the belt's ends are pulled straight back, a 180 deg wrap about n, so
  the patch share is sin(alpha) and sin(alpha) = phi, phi the run's share);
- the share that would hold the deflection to 30 mm under the same belt load (the law's static
  force at 30 mm / the belts' compressive load);
- the Kent table-top force that puts the same load on the sternum (Q / phi) and each Kent male
  subject's deflection at that force, extrapolated along the last 10 mm of its loading branch when
  the force is beyond the subject's largest (marked): the subjects of the set-up whose fit gives
  the run's share (one belt on the chest: the single diagonal belt's seven; two: the double
  diagonal belts' six; occupant.thorax.belt_arrangement).

The cases: `default` the embedded default scenario (MASH 3-11 pickup into the MGS-like guardrail,
lap + torso belt; the pybullet impact runs first, about a minute), `nbdl` the NBDL 15 g volunteer
sled (its harness: two shoulder straps on the chest sphere), `sled` the benchmark's belted sedan
sled (20 g for 80 ms from 32.2 km/h, 0.12 s). Add `--json` for one JSON object.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

ALPHA_GRID = (20.0, 30.0, 40.0)
TARGET_MM = 30.0


def chest_pose(result, body, row: int) -> tuple[np.ndarray, np.ndarray]:
    """The chest sphere's centre (vehicle coordinates, m; undeflected) and the upper torso's
    rotation matrix at an output row."""
    from occupant.result import matrix_from_euler_zyx

    ori = result.tables["orientation"]
    ep = result.tables["end_points"]
    R = matrix_from_euler_zyx(*(np.array([ori[f"upper_torso_{a}"].iloc[row]])
                                for a in ("roll", "pitch", "yaw")))[0]
    seg = body.segment("upper_torso")
    prox = np.array([ep[f"upper_torso_proximal_{a}"].iloc[row] for a in "xyz"])
    k = body.sphere_names.index("chest")
    cg = prox - R @ body.ends[seg, 0]
    return cg + R @ body.sphere_center[k], R


def shoulder_point(body, R, chest_centre, shoulder) -> np.ndarray:
    """A belt's shoulder point (vehicle coordinates) at the pose (R, the chest sphere's centre):
    shoulder = (sphere name, offset in its radii), the belt's `shoulder` routing."""
    name, offset = shoulder
    k, kc = body.sphere_names.index(name), body.sphere_names.index("chest")
    local = (body.sphere_center[k] + np.asarray(offset, float) * body.sphere_radius[k]
             - body.sphere_center[kc])
    return chest_centre + R @ local


def patch_integrals(a, b, c, r, n, alpha_deg) -> tuple[float, float]:
    """(G, g) of a belt from anchor a round the sphere (c, r) to anchor b: g = the integral of
    r_hat . n over its wrap (the belt's compressive load along -n per unit tension, = -(u1 +
    u2) . n), G = the same over the part of the wrap within alpha of n (the sternal patch)."""
    from occupant.belts import belt_geometry

    w = np.zeros((8, 3))
    wrapped, _, psi = belt_geometry(np.asarray(a, float), np.asarray(b, float),
                                    np.asarray(c, float), float(r), np.array([1.0, 0.0, 0.0]), w)
    if not wrapped:
        return 0.0, 0.0
    e1, ey = w[6], w[7]
    p1 = w[0] - c
    th1 = math.atan2(p1 @ ey, p1 @ e1)
    n1, n2 = float(n @ e1), float(n @ ey)
    sn, thn = math.hypot(n1, n2), math.atan2(n2, n1)
    hi = th1 - thn
    hi -= 2.0 * math.pi * math.floor((hi + math.pi) / (2.0 * math.pi))
    lo = hi - psi
    g = sn * (math.sin(hi) - math.sin(lo))
    ca = math.cos(math.radians(alpha_deg))
    G = 0.0
    if sn > ca:
        beta = math.acos(ca / sn)
        for off in (-2.0 * math.pi, 0.0, 2.0 * math.pi):
            a0, a1 = max(lo, off - beta), min(hi, off + beta)
            if a1 > a0:
                G += sn * (math.sin(a1 - off) - math.sin(a0 - off))
    return G, g


def kent_patch_angle(phi: float) -> float:
    """The patch half-angle (deg) whose share in the Kent table-top geometry (a belt across the
    chest, both ends pulled straight back: anchors far behind at either side) is phi."""
    far = 50.0
    a, b, c, n = [-far, 0.3, 0.3], [-far, -0.3, -0.3], np.zeros(3), np.array([1.0, 0.0, 0.0])
    lo, hi = 0.0, 90.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        G, g = patch_integrals(a, b, c, 0.12, n, mid)
        lo, hi = (mid, hi) if G / g < phi else (lo, mid)
    return 0.5 * (lo + hi)


def kent_deflections_at(force_n: float, key: str = "subject") -> list[dict]:
    """Each Kent 2004 male subject's table-top deflection (mm) at a belt force (N): on its loading
    branch, or beyond its largest force along the least-squares line of the last 10 mm of it
    (extrapolated: True; None where that line does not rise). key: the set-up's subjects
    (occupant.thorax.SINGLE_BELT or DOUBLE_BELT)."""
    from occupant.thorax import belt_subjects

    out = []
    for name, d, f in belt_subjects(key=key):
        if force_n <= f.max():
            k = int(np.argmax(f >= force_n))
            out.append({"subject": name, "deflection_mm": float(d[k]), "extrapolated": False,
                        "largest_force_n": float(f.max())})
            continue
        tail = d >= d[-1] - 10.0
        slope = float(np.polyfit(d[tail], f[tail], 1)[0])
        out.append({"subject": name, "extrapolated": True, "largest_force_n": float(f.max()),
                    "deflection_mm": float(d[-1] + (force_n - f[-1]) / slope) if slope > 0 else None})
    return out


def figures(result, body, belts: dict, phi: float, law) -> dict:
    """The figures at the row of the largest sternal deflection (module doc); belts: name ->
    (anchor A, anchor B) of the belts on the chest sphere (vehicle coordinates); the Kent
    subjects compared are those of the set-up whose fit gives the share of that many belts
    (occupant.thorax.belt_arrangement)."""
    from occupant.belts import belt_path
    from occupant.thorax import belt_arrangement

    setup, _, subjects = belt_arrangement(len(belts))

    st = result.tables["sternum"]
    d = st["deflection_m"].to_numpy()
    i = int(np.argmax(d))
    c, R = chest_pose(result, body, i)
    n = R[:, 0]
    r = float(body.sphere_radius[body.sphere_names.index("chest")])
    c_belt = c - phi * d[i] * n  # where the belts see the chest (occupant/rhs.py)
    bf = result.tables["belt_force"]
    spans, G_sum, g_sum = {}, dict.fromkeys(ALPHA_GRID, 0.0), 0.0
    for name, (a, b, sh) in belts.items():
        shoulder = None if sh is None else shoulder_point(body, R, c, sh)
        p = belt_path(a, b, c_belt, r, shoulder=shoulder)
        ta, tb = float(bf[f"{name}_span_a_n"].iloc[i]), float(bf[f"{name}_span_b_n"].iloc[i])

        def where(t):
            u = (t - c_belt) / r
            return {"angle_from_n_deg": math.degrees(math.acos(float(np.clip(u @ n, -1, 1)))),
                    "height_mm": float(u @ R[:, 2]) * r * 1e3}

        if p["on_shoulder"]:  # the shoulder's load, frictionless estimate from span A's tension
            f_sh = ta * (p["to_anchor"] + p["to_next"])
            spans_sh = {"shoulder_turn_deg": math.degrees(p["theta_rad"]),
                        "shoulder_load_n": float(np.linalg.norm(f_sh)),
                        "shoulder_compression_n": float(-f_sh @ n)}
        else:
            spans_sh = {}
        spans[name] = {"tension_a_n": ta, "tension_b_n": tb, **spans_sh,
                       "compression_a_n": float(-ta * p["u1"] @ n),
                       "compression_b_n": float(-tb * p["u2"] @ n),
                       "wrap_deg": math.degrees(p["psi_rad"]),
                       "tangent_a": where(p["t1"]), "tangent_b": where(p["t2"])}
        start = a if shoulder is None else shoulder  # the patch what-if on the one-sphere wrap
        for al in ALPHA_GRID:
            G, g = patch_integrals(start, b, c_belt, r, n, al)
            G_sum[al] += G
        g_sum += patch_integrals(start, b, c_belt, r, n, 90.0)[1]
    alpha_kent = kent_patch_angle(phi)
    G_kent = sum(patch_integrals(a, b, c_belt, r, n, alpha_kent)[0]
                 for a, b, _ in belts.values())
    p_b = float(st["belt_compression_n"].iloc[i])
    q = float(st["load_n"].iloc[i])
    f30 = float(law.force(np.array([TARGET_MM / 1e3]), np.array([0.0]))[0])
    return {
        "time_ms": float(result.time_s[i] * 1e3), "deflection_mm": float(d[i] * 1e3),
        "rate_mps": float(st["rate_mps"].iloc[i]), "sternal_load_n": q,
        "law_force_n": float(st["law_force_n"].iloc[i]),
        "belt_compression_n": p_b, "contact_compression_n": float(st["contact_compression_n"].iloc[i]),
        "torso_pitch_deg": math.degrees(math.asin(-R[2, 0])), "belt_share": phi,
        "spans": spans,
        "patch_share": {f"{al:g}": G_sum[al] / g_sum for al in ALPHA_GRID} if g_sum > 0 else {},
        "kent_patch_alpha_deg": alpha_kent,
        "kent_patch_share": G_kent / g_sum if g_sum > 0 else 0.0,
        "share_for_30mm": f30 / p_b if p_b > 0 else float("nan"),
        "kent_table_force_n": q / phi, "kent_setup": setup,
        "kent_deflections": kent_deflections_at(q / phi, subjects),
    }


def belt_ends(belt):
    """(anchor A, anchor B, shoulder routing or None) of a belt."""
    sh = (belt.shoulder_sphere, belt.shoulder_offset_radii) if belt.shoulder_sphere else None
    return belt.anchor_a_m, belt.anchor_b_m, sh


def run_default():
    from dataclasses import replace

    from pipeline.scenario import default_scenario
    from pipeline.stages import compute_occupant, compute_path, compute_source, occupant_setting

    sc = default_scenario()
    sc = replace(sc, occupant=replace(sc.occupant, chest="deflecting"))
    path = compute_path(sc, compute_source(sc))
    out = compute_occupant(sc, path)
    _, interior = occupant_setting(sc)
    belts = {n: belt_ends(b) for n, b in interior.belts.items()
             if n in {b.name for b in out.restraint.belts} and b.sphere == "chest"}
    return out.result, out.body, belts


def run_nbdl():
    import occupant.nbdl as nb
    from occupant.body import load_body
    from occupant.interior import load_interior
    from occupant.posture import seated_posture_memo
    from occupant.simulate import simulate

    body = load_body()
    interior = load_interior(nb.INTERIOR)
    posture = seated_posture_memo(body, interior)
    res = simulate(posture.body, interior, nb.harness(interior), nb.pulse_path(),
                   duration_s=nb.DURATION_S, q0=posture.q, chest="deflecting")
    belts = {n: belt_ends(b) for n, b in interior.belts.items() if b.sphere == "chest"}
    return res, posture.body, belts


def run_sled():
    from occupant.body import load_body
    from occupant.interior import load_interior, restraint_for
    from occupant.posture import seated_posture_memo
    from occupant.simulate import simulate
    from pipeline.pulses import pulse_path

    body = load_body()
    interior = load_interior("sedan_driver")
    posture = seated_posture_memo(body, interior)
    res = simulate(posture.body, interior, restraint_for(interior, "lap+torso"),
                   pulse_path("square", 20.0, 0.08, 32.2), duration_s=0.12, q0=posture.q,
                   chest="deflecting")
    b = interior.belts["torso_left"]
    return res, posture.body, {"torso_left": belt_ends(b)}


CASES = {"default": run_default, "nbdl": run_nbdl, "sled": run_sled}


def describe(name: str, f: dict) -> str:
    lines = [f"{name}: largest deflection {f['deflection_mm']:.1f} mm at {f['time_ms']:.0f} ms "
             f"(rate {f['rate_mps']:+.2f} m/s); load on the sternum {f['sternal_load_n']:.0f} N, "
             f"law {f['law_force_n']:.0f} N; compressive loads along n: belts "
             f"{f['belt_compression_n']:.0f} N (x phi {f['belt_share']:.3f}), frontal contacts "
             f"{f['contact_compression_n']:.0f} N; upper torso pitch {f['torso_pitch_deg']:.0f} deg"]
    for b, s in f["spans"].items():
        ta, tb = s["tangent_a"], s["tangent_b"]
        if "shoulder_load_n" in s:
            lines.append(f"  {b}: over the shoulder (turn {s['shoulder_turn_deg']:.0f} deg): "
                         f"its load about {s['shoulder_load_n']:.0f} N, "
                         f"{s['shoulder_compression_n']:.0f} N of it along -n (frictionless "
                         f"estimate); span A below is the diagonal at the chest")
        lines.append(f"  {b}: wrap {s['wrap_deg']:.0f} deg; span A (upper) {s['tension_a_n']:.0f} N "
                     f"-> {s['compression_a_n']:.0f} N compressive, tangent point "
                     f"{ta['angle_from_n_deg']:.0f} deg from n at {ta['height_mm']:+.0f} mm; span B "
                     f"(lower) {s['tension_b_n']:.0f} N -> {s['compression_b_n']:.0f} N, "
                     f"{tb['angle_from_n_deg']:.0f} deg at {tb['height_mm']:+.0f} mm")
    ps = ", ".join(f"{k} deg {v:.2f}" for k, v in f["patch_share"].items())
    lines.append(f"  sternal patch share (cone about n): {ps}; fitted to Kent the way phi is "
                 f"(alpha {f['kent_patch_alpha_deg']:.1f} deg): {f['kent_patch_share']:.2f} "
                 f"(phi {f['belt_share']:.3f}); share that would hold d to {TARGET_MM:.0f} mm: "
                 f"{f['share_for_30mm']:.2f}")
    kd = [k["deflection_mm"] for k in f["kent_deflections"] if k["deflection_mm"] is not None]
    ext = sum(k["extrapolated"] for k in f["kent_deflections"])
    top = [k["largest_force_n"] for k in f["kent_deflections"]]
    lines.append(f"  the same sternal load in the Kent table-top: {f['kent_table_force_n']:.0f} N "
                 f"on the table (the subjects reached {min(top):.0f}-{max(top):.0f} N); the {len(top)} "
                 f"males of the {f['kent_setup']} there: {min(kd):.0f}-{max(kd):.0f} mm (mean "
                 f"{np.mean(kd):.0f}; {ext} of {len(top)} extrapolated past their largest force)")
    return "\n".join(lines)


def main(argv: list[str]) -> None:
    from occupant.thorax import belt_share_for, fitted_law

    as_json = "--json" in argv
    names = [a for a in argv if not a.startswith("--")] or list(CASES)
    law = fitted_law()
    out = {}
    for name in names:
        res, body, belts = CASES[name]()
        # the share the run used: that of the number of belts on the chest (occupant/simulate.py)
        out[name] = figures(res, body, belts, belt_share_for(len(belts)), law)
        if not as_json:
            print(describe(name, out[name]), flush=True)
    if as_json:
        print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
