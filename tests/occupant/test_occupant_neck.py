"""Upper-neck virtual load cell (occupant/neck.py): where the cut is, SAE J211 signs, a static
and a constant-deceleration case in closed form through the real simulation, Newton-Euler on
the head alone from the recorded head motion in a sled run, and `roadside run` end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from criteria.neck import H3_50M_CONDYLE_OFFSET_M as D
from occupant.body import load_body
from occupant.neck import NECK_SLICE_MASS_KG, OC_FROM_HEAD_CG_M, upper_neck_cut
from occupant.simulate import simulate
from plumbing.constants import G0
from tests.kinematics import segment_rotation

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def body():
    return load_body()


@pytest.fixture(scope="module")
def cut(body):
    return upper_neck_cut(body)


def test_cut_geometry_splits_the_head_segment(body, cut):
    """The cut lies between the neck joint (base of the neck, 0.13 m below the head segment's CG)
    and the CG; the head and the slice keep the segment's mass and CG; the OC sits at the
    published offset from the head's own CG; the load cell D = 17.78 mm above the OC."""
    h = body.segment("head")
    assert cut.head == h == body.joint("neck")
    assert np.allclose(cut.joint_m, [0.0, 0.0, -0.13])
    assert cut.joint_m[2] < cut.condyle_m[2] < 0.0
    assert cut.head_mass_kg + cut.slice_mass_kg == pytest.approx(body.mass[h])
    assert cut.slice_mass_kg == NECK_SLICE_MASS_KG
    assert np.allclose(cut.head_mass_kg * cut.head_cg_m + cut.slice_mass_kg * cut.slice_cg_m, 0.0,
                       atol=1e-15)
    assert np.allclose(cut.condyle_m - cut.head_cg_m, OC_FROM_HEAD_CG_M, atol=1e-15)
    assert np.allclose(cut.load_cell_m - cut.condyle_m, [0.0, 0.0, D])
    assert np.all(np.linalg.eigvalsh(cut.head_inertia_kgm2) > 0.0)


def _hold(body, accel_mps2, skip=("head",)):
    """Applied forces (vehicle coordinates) m (a - g) at the CG of every segment but `skip`, so
    each moves with the vehicle (acceleration accel_mps2) and no joint but the neck carries load."""
    need = np.asarray(accel_mps2, float) - np.array([0.0, 0.0, -G0])
    return [(seg, (0.0, 0.0, 0.0), lambda t, f=body.mass[i] * need: np.tile(f, (len(t), 1)))
            for i, seg in enumerate(body.segment_names) if seg not in skip]


def _head_on_the_neck(body, accel_x_mps2):
    """Standing body in a vehicle with constant x acceleration (level, no rotation), every
    segment held as in `_hold` except the head, which hangs on the neck: the upper torso also
    takes the head segment's m (a - g) at the neck joint and the couple that balances the neck
    joint torque; the neck joint torque is the moment the head segment needs (its CG is above
    the joint). Nothing moves relative to the vehicle; returns the result."""
    from vehicle.path import VehiclePath

    a = np.array([accel_x_mps2, 0.0, 0.0])
    h, ut = body.segment("head"), body.segment("upper_torso")
    F_J = body.mass[h] * (a - np.array([0.0, 0.0, -G0]))  # torso on head at the joint
    M_J = np.cross(-body.joint_child_point[h], F_J)  # about the joint: (CG - J) x F_J
    loads = _hold(body, a)
    loads.append(("upper_torso", tuple(body.joint_parent_point[h]),
                  lambda t: np.tile(F_J, (len(t), 1))))
    d = 0.1  # the couple +M_J on the torso (M_J is about y): forces +-f x at z = +-d
    f = np.array([M_J[1] / (2 * d), 0.0, 0.0])
    loads += [("upper_torso", (0.0, 0.0, d), lambda t: np.tile(f, (len(t), 1))),
              ("upper_torso", (0.0, 0.0, -d), lambda t: np.tile(-f, (len(t), 1)))]
    assert abs(M_J[0]) < 1e-12 and abs(M_J[2]) < 1e-12 and ut != h
    k = body.v_index[h]

    def torques(t):
        tau = np.zeros((len(t), body.nv))
        tau[:, k:k + 3] = M_J  # generalised force of the neck ball joint, head frame
        return tau

    t = np.linspace(0.0, 0.06, 601)
    path = VehiclePath.from_longitudinal_pulse(t, np.full(t.size, accel_x_mps2), 20.0)
    # a rigid chest: the holding loads carry each segment's own mass, and a free sternum would
    # swing under the deceleration (occupant/sternum.py)
    r = simulate(body, None, None, path, duration_s=0.04, method="rk4", dt_s=1e-4,
                 applied_forces=loads, joint_torques=torques, chest="rigid")
    assert np.abs(r.raw_state[:, body.nq:]).max() < 1e-7  # at rest relative to the vehicle
    return r


def test_static_head_on_the_neck_compresses_it_by_the_head_weight(body, cut):
    """Vehicle at rest, 1 g: the upright head (CG 26.4 mm ahead of the OC) on the neck. Upper
    neck Fz = -m_head g = -41.68 N (compression), Fx = Fy = 0, and My about the OC = +m_head g
    0.0264 = +1.100 N m (flexion positive: the neck holds the head from nodding forward)."""
    r = _head_on_the_neck(body, 0.0)
    n = r.upper_neck()
    m_h = cut.head_mass_kg
    assert m_h == pytest.approx(4.25)
    assert np.allclose(n["fz_n"], -m_h * G0, rtol=1e-9)
    assert np.abs(n["fx_n"]).max() < 1e-8 and np.abs(n["fy_n"]).max() < 1e-8
    assert np.allclose(n["mocy_nm"], m_h * G0 * 0.0264, rtol=1e-9)
    assert np.allclose(n["my_nm"], n["mocy_nm"], atol=1e-8)  # no shear: no load-cell offset term
    assert np.abs(n["mx_nm"]).max() < 1e-8 and np.abs(n["mz_nm"]).max() < 1e-8
    # the model's own neck joint (base of the neck) carries the whole head segment, 5.0 kg
    assert np.allclose(r.joint_loads["neck_fz"], body.mass[cut.head] * G0, rtol=1e-9)


def test_constant_deceleration_gives_the_dalembert_shear_and_flexion(body, cut):
    """10 g braking, 1 g gravity, the head carried rigidly by the neck: the neck pulls the head
    back with m_head a = -416.8 N (J211 Fx: the head moves forward relative to the torso, so
    negative), compresses it by m_head g, and holds its forward-pitching inertia with a flexion
    moment about the OC (H - P) x m_head (a - g): +26.94 N m; the load cell 17.78 mm higher reads
    My = Mocy + D Fx = 19.53 N m, and My - D Fx gives the OC moment back (FMVSS 208 S6.6)."""
    a = -10.0 * G0
    r = _head_on_the_neck(body, a)
    n = r.upper_neck()
    m_h = cut.head_mass_kg
    arm = -np.asarray(OC_FROM_HEAD_CG_M)  # head CG from the OC
    mocy = arm[2] * (-m_h * a) + arm[0] * (m_h * G0)  # -(arm x m_h (a - g))_y, J211 y right
    assert mocy == pytest.approx(26.94, abs=0.01)
    assert np.allclose(n["fx_n"], m_h * a, rtol=1e-9)
    assert n["fx_n"][0] == pytest.approx(-416.78, abs=0.01)
    assert np.allclose(n["fz_n"], -m_h * G0, rtol=1e-9)
    assert np.allclose(n["mocy_nm"], mocy, rtol=1e-9)
    assert np.allclose(n["my_nm"], mocy + D * m_h * a, rtol=1e-9)
    assert np.allclose(n["my_nm"] - D * n["fx_n"], n["mocy_nm"], rtol=1e-12)
    assert np.abs(n["fy_n"]).max() < 1e-8 and np.abs(n["mx_nm"]).max() < 1e-8


@pytest.fixture(scope="module")
def sled(body):
    """Belted (lap + torso) and unbelted drivers in the sedan, 20 g / 80 ms square pulse."""
    from occupant.interior import load_interior, restraint_for
    from occupant.posture import seated_posture
    from pipeline.pulses import pulse_path

    interior = load_interior("sedan_driver")
    path = pulse_path("square", 20.0, 0.08, 48.0)
    # belted: the driver as the crash runs seat it (springs resting at the seated posture, head
    # level); unbelted: with springs resting at the standing posture (head settled 31 deg back),
    # and a rigid chest, whose head strikes the wheel rim at 0.104 s and so exercises the contact
    # term (with the deflecting chest the sternum takes the rim and the head does not reach it
    # within 0.12 s); the level head flexes onto the rim late (about 0.095 s). The unbelted body
    # keeps only its neck and back springs: resting standing, the hips' and knees' springs would
    # pull the seated legs toward straight (about 20 N m each) and the head misses the rim.
    out = {}
    spine = body.with_springs_only(["neck", "lower_back", "upper_back"])
    for name, seated_rest, chest, b in (("lap+torso", True, "deflecting", body),
                                        ("none", False, "rigid", spine)):
        posture = seated_posture(b, interior, seated_rest=seated_rest)
        out[name] = simulate(posture.body, interior, restraint_for(interior, name), path,
                             duration_s=0.12, output_rate_hz=5000.0, q0=posture.q, chest=chest)
    return out


@pytest.mark.parametrize("restraint", ["lap+torso", "none"])
def test_cut_is_newton_euler_on_the_head_alone(body, cut, sled, restraint):
    """From the recorded head motion (accelerometer at the segment CG, angular velocity and
    acceleration, head frame) and the head sphere's contact force: F = m_h (a_H - g) - F_contact
    and, while the head touches nothing, M_OC = I_h alpha + w x I_h w + (H - P) x m_h (a_H - g),
    with the head's mass, CG and inertia above the cut. Agrees with the cut (computed from the
    slice below it and the neck joint load) to 1e-6 of the peak."""
    r = sled[restraint]
    seg = "head"
    w = r.angular_velocity[[f"{seg}_{a}" for a in "xyz"]].to_numpy()
    al = r.angular_acceleration[[f"{seg}_{a}" for a in "xyz"]].to_numpy()
    H, P = cut.head_cg_m, cut.condyle_m
    a_H = r.accelerometer(seg) + np.cross(al, H) + np.cross(w, np.cross(w, H))  # a - g at H
    R = segment_rotation(r.orientation, seg)  # head -> vehicle
    f_contact = np.einsum("nji,nj->ni", R, r.contact_force[["head_fx", "head_fy", "head_fz"]].to_numpy())
    F = cut.head_mass_kg * a_H - f_contact
    I = cut.head_inertia_kgm2
    M = al @ I + np.cross(w, w @ I) + np.cross(H - P, cut.head_mass_kg * a_H)
    n = r.upper_neck()
    sign = np.array([1.0, -1.0, -1.0])
    got_F = np.stack([n["fx_n"], n["fy_n"], n["fz_n"]], axis=1) * sign
    peak = np.abs(got_F).max()
    print(restraint, "peak |F|", peak, "head contact", r.contact_force["head_force_n"].max(),
          "Nij inputs: Fz", n["fz_n"].min(), n["fz_n"].max(), "Mocy", n["mocy_nm"].min(),
          n["mocy_nm"].max())
    assert peak > 300.0  # the neck is loaded
    assert np.abs(got_F - F).max() < 1e-6 * peak
    free = r.contact_force["head_force_n"].to_numpy() == 0.0
    assert free.sum() > 100
    assert np.abs(-n["mocy_nm"][free] - M[free, 1]).max() < 1e-6 * np.abs(M[:, 1]).max()
    if restraint == "none":
        assert r.contact_force["head_force_n"].max() > 500.0  # the contact term is exercised


def test_frontal_sled_neck_signs(sled):
    """Belted driver in a frontal pulse: the torso is held, the head goes on forward, so until
    the head touches anything the neck pulls it back (Fx < 0 at the peak shear) and bends it
    forward (flexion, Mocy > 0). (With the calibrated neck's flexion range the flexed head meets
    the wheel rim late in this pulse, about 95 ms: that strike loads the neck the other way.)"""
    r = sled["lap+torso"]
    n = r.upper_neck()
    touched = np.flatnonzero(r.contact_force["head_force_n"].to_numpy() > 0.0)
    free = slice(0, touched[0] if touched.size else len(n["fx_n"]))
    fx, mocy = n["fx_n"][free], n["mocy_nm"][free]
    assert len(fx) > 100
    i = int(np.argmax(np.abs(fx)))
    assert fx[i] < -300.0
    assert mocy.max() > abs(mocy.min())


@pytest.mark.slow
def test_roadside_run_gives_neck_and_chest_deflection_verdicts(tmp_path):
    """`roadside run` on the shipped belted-driver guardrail scenario (occupant 0.2 s) with the
    opt-in deflecting chest (occupant.chest = "deflecting"): Nij, neck tension and compression
    are finite with verdicts in summary.json and the table; chest deflection and VC come from the
    model's sternum with verdicts (no n/a note), and the run warns (stderr and JSON `warnings`)
    that belted deflections overestimate; timeseries.parquet carries the upper-neck columns."""
    import pandas as pd
    from typer.testing import CliRunner

    from pipeline.cli import app
    from pipeline.timeseries import frame_for

    text = (ROOT / "examples" / "scenarios" / "synthetic_guardrail_belted_driver.toml").read_text()
    scenario = tmp_path / "s.toml"
    data = ROOT / "examples" / "data"
    text = text.replace('"../data/', f'"{data}/')
    assert "duration_s" in text and "[occupant]\n" in text and "\nchest" not in text
    text = text.replace("[occupant]\n", '[occupant]\nchest = "deflecting"\n')
    assert "[outputs]" not in text
    scenario.write_text(_with_duration(text, 0.2) + "[outputs]\nreport = false\n")  # summary and time series are read
    res = CliRunner().invoke(app, ["run", str(scenario), "-o", str(tmp_path / "run"), "--no-cache",
                                   "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    c, v = summary["criteria"], summary["verdicts"]["occupant"]
    print({k: c[k] for k in ("nij", "nij_quadrant", "neck_tension_n", "neck_compression_n")})
    for key in ("nij", "neck_tension_n", "neck_compression_n"):
        assert np.isfinite(c[key]) and c[key] >= 0.0
        assert v[key] in {"pass", "above preferred", "fail"}
    # floors that show the load cell reads a load in this belted run (not figures of a test)
    assert c["nij"] > 0.1 and c["neck_tension_n"] > 300.0
    print({k: c[k] for k in ("chest_deflection_mm", "chest_vc_mps")})
    for key in ("chest_deflection_mm", "chest_vc_mps"):
        assert np.isfinite(c[key]) and c[key] > 0.0
        assert v[key] in {"pass", "above preferred", "fail"}
    assert not any("rigid chest" in note for note in summary["notes"])
    row = [r for r in summary["table"] if r.get("criterion") == "chest_deflection_mm"]
    assert row and row[0]["verdict"] != "n/a"
    assert len(summary["warnings"]) == 1 and "overestimate" in summary["warnings"][0]
    assert f"warning: {summary['warnings'][0]}" in res.stderr.splitlines()
    occ = frame_for(pd.read_parquet(tmp_path / "run" / "timeseries.parquet"), "occupant")
    for col in ("fx_n", "fz_n", "my_nm", "mocy_nm"):
        assert np.all(np.isfinite(occ[f"occupant_joint_upper_neck_{col}"]))


def _with_duration(text: str, duration_s: float) -> str:
    lines = [f"duration_s = {duration_s}" if line.strip().startswith("duration_s") else line
             for line in text.splitlines()]
    return "\n".join(lines) + "\n"


def test_roadside_occupant_json_prints_nij_from_the_condyle_moment(tmp_path):
    """`roadside occupant --json` (belted, 20 g / 80 ms from 48 km/h, 0.1 s) prints Nij and the
    neck tension / compression; Nij from the load-cell My - D Fx (what the command does, as for
    a dummy) equals Nij from the written condyle moment column (both CFC 600)."""
    from typer.testing import CliRunner

    from criteria.filters import cfc_filter
    from criteria.neck import nij
    from occupant.result import OccupantResult
    from pipeline.cli import app

    res = CliRunner().invoke(app, ["occupant", "pulse:square:20:0.08:48", "--duration", "0.1",
                                   "-o", str(tmp_path / "occ"), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    r = OccupantResult.read_parquet(tmp_path / "occ")
    n = r.upper_neck()
    fs = 1.0 / (r.time_s[1] - r.time_s[0])
    direct = nij(r.time_s, cfc_filter(n["fz_n"], fs, 600), cfc_filter(n["mocy_nm"], fs, 600))
    print({k: out[k] for k in ("nij", "nij_quadrant", "neck_tension_n", "neck_compression_n")})
    assert out["nij"] == pytest.approx(direct.value, rel=1e-9)
    assert out["nij_quadrant"] == direct.quadrant
    assert out["neck_tension_n"] == pytest.approx(direct.tension_n, rel=1e-9)
    assert out["nij"] > 0.05 and out["neck_tension_n"] > 100.0
