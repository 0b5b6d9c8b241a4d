"""The deflecting chest (occupant/sternum.py) in the occupant model: closed forms of the coupled
sternum, its energy ledger, step convergence, the hub component through the sternum's kernel,
and the chest figures the command and the criteria report."""

from __future__ import annotations

import numpy as np
import pytest

from occupant.body import load_body
from occupant.interior import load_interior
from occupant.simulate import simulate
from occupant.thorax import (
    ThoraxLaw,
    fitted_law,
    hub_impact,
    hub_impact_sternum,
    sternum_for,
)

PLATE_FORCE_N = 200.0


def _standing_interior(tmp_path, name, description, body_text):
    """An interior for the standing body at the origin: its [meta] and [seating] tables (no
    offset, the seated angles only nominal) followed by body_text (materials, surfaces, belts),
    written to tmp_path and loaded."""
    text = f"""
[meta]
name = "{name}"
description = "{description}"
offset_m = [0.0, 0.0, 0.0]
slip_speed_mps = 0.02

[seating]
h_point_m = [0.0, 0.0, 0.0]
seat_back_angle_deg = 20.0
cushion_angle_deg = 5.0
thigh_angle_deg = 5.0
knee_angle_deg = 100.0
elbow_angle_deg = 120.0
""" + body_text
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return load_interior(path)


def _plate_interior(tmp_path, damping=0.0):
    """A vertical plate touching only the chest sphere of the standing body (centre at x = 0,
    z = 0.38 m, radius 0.12 m), 40 mm deep at the start, with a flat force table: a constant
    force PLATE_FORCE_N once deeper than 1 mm, no damping, no friction, elastic."""
    text = f"""
[materials.flat]
loading_deflection_m = [0.0, 0.001, 0.5]
loading_force_n = [0.0, {PLATE_FORCE_N}, {PLATE_FORCE_N}]
unloading = "elastic"
damping_nspm = {damping}
friction = 0.0

[[surfaces]]
name = "plate"
material = "flat"
vertices_m = [[0.08, -0.05, 0.33], [0.08, 0.05, 0.33], [0.08, 0.05, 0.43], [0.08, -0.05, 0.43]]
inward = [-1.0, 0.0, 0.0]
thickness_m = 0.3
spheres = ["chest"]
"""
    return _standing_interior(tmp_path, "plate", "constant-force plate on the chest", text)


def _plate_run(tmp_path, law, duration_s=0.1, method="rk4", dt_s=2e-5):
    """The standing body, no gravity, pressed on the chest by the plate and held by an equal
    applied force at the chest sphere's centre: the upper torso stays (nearly) put while the
    sternum takes the plate's load."""
    body = load_body()
    st = sternum_for(body, law=law)
    return simulate(body, _plate_interior(tmp_path), None, None, duration_s=duration_s,
                    method=method, dt_s=dt_s, gravity=False, chest=st,
                    applied_forces=[("upper_torso", (0.0, 0.0, 0.0),
                                     lambda t: np.tile([PLATE_FORCE_N, 0.0, 0.0], (len(t), 1)))]), st


def test_constant_load_on_a_linear_sternum_oscillates_about_F_over_k1(tmp_path):
    """k1 only, a step load P: d(t) = (P / k1)(1 - cos w t), w = sqrt(k1 / m_s) (the torso's
    motion adds m_s / M_torso-ish, < 1 %): mean P / k1 within 0.5 %, peak 2 P / k1 within 1 %,
    period within 1 %."""
    k1 = 20000.0
    r, st = _plate_run(tmp_path, ThoraxLaw(k1, 0.0, 0.0, 0.0), duration_s=0.1)
    t = r.time_s
    d = r.tables["sternum"]["deflection_m"].to_numpy()
    static = PLATE_FORCE_N / k1
    period = 2 * np.pi / np.sqrt(k1 / st.mass_kg)
    assert d.max() == pytest.approx(2 * static, rel=1e-2)
    # period from the upward crossings of the static deflection; the mean over whole periods
    x = d - static
    up = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    assert len(tc) >= 3
    assert np.mean(np.diff(tc)) == pytest.approx(period, rel=1e-2)
    span = (t >= tc[0]) & (t < tc[-1])
    assert np.mean(d[span]) == pytest.approx(static, rel=5e-3)
    # the load the sternum carries is the plate's
    load = r.tables["sternum"]["load_n"].to_numpy()
    assert np.abs(load[10:] - PLATE_FORCE_N).max() < 1e-6 * PLATE_FORCE_N


def test_damped_sternum_settles_at_the_static_deflection_of_the_fitted_law(tmp_path):
    """The fitted law (cubic + rate terms) under the constant load settles where
    k1 d + k3 d^3 = P (solved here by Newton), within 0.2 %."""
    law = fitted_law()
    r, _ = _plate_run(tmp_path, law, duration_s=0.15, method="adaptive")
    d_end = r.tables["sternum"]["deflection_m"].to_numpy()[-1]
    d = PLATE_FORCE_N / law.k1_n_per_m
    for _ in range(30):
        d -= (law.k1_n_per_m * d + law.k3_n_per_m3 * d ** 3 - PLATE_FORCE_N) / \
             (law.k1_n_per_m + 3 * law.k3_n_per_m3 * d * d)
    assert d_end == pytest.approx(d, rel=2e-3)


BELT_TENSION_N = 300.0


def _table_top_belt_interior(tmp_path, extra_belts: str = ""):
    """The Kent table-top belt on the standing body: one belt round the chest sphere (centre at
    x = 0, z = 0.38 m), both anchors 5 m behind it at y = +-0.3 m, so its spans pull straight
    back (a 180 deg wrap about the torso's x axis), at a constant tension: a flat webbing table
    held at its pretension by a retractor that never locks, no friction."""
    text = f"""
[materials.far]
loading_deflection_m = [0.0, 0.01]
loading_force_n = [0.0, 100.0]
unloading = "elastic"
damping_nspm = 0.0
friction = 0.0

[[surfaces]]
name = "far_floor"                  # out of the body's reach (an interior needs a surface)
material = "far"
vertices_m = [[-1.0, -1.0, -5.0], [1.0, -1.0, -5.0], [1.0, 1.0, -5.0], [-1.0, 1.0, -5.0]]
inward = [0.0, 0.0, 1.0]

[webbing.flat]
strain = [0.0, 0.0001, 0.5]
force_n = [0.0, {BELT_TENSION_N}, {BELT_TENSION_N}]
unloading = "elastic"
friction = 0.0
slip_speed_mps = 0.02

[belts.torso_left]
anchors_m = [[-5.0, 0.3, 0.38], [-5.0, -0.3, 0.38]]
sphere = "chest"
webbing = "flat"
pretension_n = {BELT_TENSION_N}
retractor = {{ lock_payout_m = 1.0 }}
""" + extra_belts
    return _standing_interior(tmp_path, "table_top_belt",
                              "a constant-tension belt pulled straight back on the chest", text)


def test_static_deflection_under_a_known_belt_load_is_the_table_top_component(tmp_path):
    """The standing body, no gravity, its torso held by an applied force equal to the belt's
    pull: the sternum settles where the thorax law's static force equals phi times the belt's
    compressive load 2 T cos(spans' angle) (belt_path at the final pose), within 0.1 %: the
    table-top component's F(d, 0) / phi (`table_top_belt_force`) through the whole model."""
    from occupant.belts import Restraint, belt_path
    from occupant.result import matrix_from_euler_zyx
    from occupant.thorax import table_top_belt_force

    body = load_body()
    interior = _table_top_belt_interior(tmp_path)
    law = fitted_law()
    st = sternum_for(body, law=law)
    pull = 2.0 * BELT_TENSION_N
    belts = Restraint(option="table_top", belts=tuple(interior.belts.values()))
    r = simulate(body, interior, belts, None, duration_s=0.15, method="adaptive", gravity=False,
                 chest=st,
                 applied_forces=[("upper_torso", (0.0, 0.0, 0.0),
                                  lambda t: np.tile([pull, 0.0, 0.0], (len(t), 1)))])
    tab = r.tables["sternum"]
    d_end = float(tab["deflection_m"].iloc[-1])
    assert abs(float(tab["rate_mps"].iloc[-1])) < 1e-4  # settled
    b = interior.belts["torso_left"]
    ori = r.tables["orientation"]
    R = matrix_from_euler_zyx(*(ori[f"upper_torso_{a}"].to_numpy()[-1:] for a in ("roll", "pitch", "yaw")))[0]
    n = R[:, 0]
    ep = r.tables["end_points"]
    seg = body.segment("upper_torso")
    centre = np.array([ep[f"upper_torso_proximal_{a}"].iloc[-1] for a in "xyz"]) - R @ body.ends[seg, 0]
    p = belt_path(b.anchor_a_m, b.anchor_b_m, centre - st.belt_share * d_end * n, 0.12)
    p_b = -BELT_TENSION_N * float((p["u1"] + p["u2"]) @ n)
    assert p_b == pytest.approx(pull, rel=2e-3)  # the spans pull (nearly) straight back
    assert float(tab["belt_compression_n"].iloc[-1]) == pytest.approx(p_b, rel=1e-6)
    component = float(table_top_belt_force(law, st.belt_share, [d_end * 1e3], 0.0)[0])
    assert component == pytest.approx(p_b, rel=1e-3)


SECOND_CHEST_BELT = f"""
[belts.torso_right]
anchors_m = [[-5.0, -0.3, 0.36], [-5.0, 0.3, 0.36]]
sphere = "chest"
webbing = "flat"
pretension_n = {BELT_TENSION_N}
retractor = {{ lock_payout_m = 1.0 }}
"""
LAP_BELT = f"""
[belts.lap]
anchors_m = [[-5.0, 0.3, 0.0], [-5.0, -0.3, 0.0]]
sphere = "pelvis"
webbing = "flat"
pretension_n = {BELT_TENSION_N}
retractor = {{ lock_payout_m = 1.0 }}
"""


def test_belt_share_follows_the_belts_on_the_chest(tmp_path):
    """chest="deflecting": the share the run applies (the sternum table's (load - contact
    compression) / belt compression) is the single diagonal belt's with one belt on the chest
    sphere (a lap belt beside it, on the pelvis, does not count) and the double diagonal belts'
    with two; a given Sternum keeps its own share."""
    from occupant.belts import Restraint
    from occupant.calibration import load_calibration

    fit = load_calibration("thorax_belt_kent2004")["fit"]
    assert fit["double_belt_share"] < 0.8 * fit["belt_share"]  # the two differ: the test can tell
    body = load_body()

    def share(extra, chest):
        interior = _table_top_belt_interior(tmp_path, extra)
        r = simulate(body, interior, Restraint("t", tuple(interior.belts.values())), None,
                     duration_s=0.005, method="rk4", dt_s=1e-4, gravity=False, chest=chest,
                     output_rate_hz=1000.0)
        tab = r.tables["sternum"].iloc[-1]
        assert tab["belt_compression_n"] > 100.0
        return (tab["load_n"] - tab["contact_compression_n"]) / tab["belt_compression_n"]

    assert share(LAP_BELT, "deflecting") == pytest.approx(fit["belt_share"], rel=1e-9)
    assert share(SECOND_CHEST_BELT, "deflecting") == pytest.approx(fit["double_belt_share"], rel=1e-9)
    given = sternum_for(body, belt_share=0.7)
    assert share(SECOND_CHEST_BELT, given) == pytest.approx(0.7, rel=1e-9)


def test_rigid_chest_keeps_the_sternum_at_zero(tmp_path):
    body = load_body()
    r = simulate(body, _plate_interior(tmp_path), None, None, duration_s=0.01, gravity=False,
                 chest="rigid")
    assert np.all(r.tables["sternum"].to_numpy()[:, 1:] == 0.0)
    assert r.sternal_deflection_m() is None
    assert np.all(r.raw_state[:, body.nq + body.nv:] == 0.0)


def test_hub_component_through_the_sternum_kernel_equals_the_standalone_hub_model():
    """With no sternal mass the sternum's law kernel in the hub test is the fitted hub model
    (occupant/thorax.py `hub_impact`) sample for sample; with the 0.45 kg sternum the largest
    deflection and peak force move by < 2 %."""
    law = fitted_law()
    for v0 in (4.3, 6.7):
        d0, f0 = hub_impact(law, v0, 23.4, 30.6)
        d1, f1 = hub_impact_sternum(law, v0, 23.4, 30.6, 0.0)
        assert d0.shape == d1.shape
        assert np.abs(d0 - d1).max() < 1e-12 and np.abs(f0 - f1).max() < 1e-9
        d2, f2 = hub_impact_sternum(law, v0, 23.4, 30.6, 0.45)
        assert d2[-1] == pytest.approx(d0[-1], rel=2e-2)
        assert f2.max() == pytest.approx(f0.max(), rel=2e-2)


@pytest.fixture(scope="module")
def belted_sled():
    from occupant.interior import restraint_for
    from occupant.posture import seated_posture_memo
    from pipeline.pulses import pulse_path

    body = load_body()
    interior = load_interior("sedan_driver")
    posture = seated_posture_memo(body, interior)
    path = pulse_path("square", 20.0, 0.08, 32.2)
    restraint = restraint_for(interior, "lap+torso")

    def run(**kw):
        return simulate(posture.body, interior, restraint, path, duration_s=0.12, q0=posture.q,
                        chest="deflecting", **kw)
    return run, posture.body


@pytest.mark.slow
def test_belted_sled_energy_ledger_of_the_sternum(belted_sled):
    """On the belted sled: the work of the belt and contacts on the sternum plus that of the
    torso's inertial field (m_s times the upper torso's specific force at the sternum, from the
    accelerometer and angular-velocity tables) equals the law's elastic energy + its dissipation
    + the sternum's kinetic energy (relative to the torso), within 2 % of the work done."""
    run, body = belted_sled
    r = run(method="rk4", dt_s=5e-5)
    st = sternum_for(body)
    tab = r.tables["sternum"]
    t = r.time_s
    d, u, load = (tab[c].to_numpy() for c in ("deflection_m", "rate_mps", "load_n"))
    acc = r.tables["accelerometer"]["upper_torso_ax"].to_numpy()
    w = r.tables["angular_velocity"]
    a_p = acc + (w["upper_torso_y"].to_numpy() ** 2 + w["upper_torso_z"].to_numpy() ** 2) * d
    work = np.trapezoid((load + st.mass_kg * a_p) * u, t)
    ramp = np.minimum(1.0, np.abs(d) / st.ramp_m)
    diss = np.trapezoid(ramp * (st.c_ns_per_m * u ** 2 + st.cq_ns2_per_m2 * np.abs(u) ** 3), t)
    elastic = 0.5 * st.k1_n_per_m * d[-1] ** 2 + 0.25 * st.k3_n_per_m3 * d[-1] ** 4
    kinetic = 0.5 * st.mass_kg * u[-1] ** 2
    loaded = np.trapezoid(np.abs(load * u), t)
    assert loaded > 50.0  # the belt did work on the chest
    assert work == pytest.approx(elastic + diss + kinetic, abs=0.02 * loaded)
    # and at the largest deflection (elastic energy largest)
    k = int(np.argmax(d))
    work_k = np.trapezoid(((load + st.mass_kg * a_p) * u)[:k + 1], t[:k + 1])
    diss_k = np.trapezoid((ramp * (st.c_ns_per_m * u ** 2 + st.cq_ns2_per_m2 * np.abs(u) ** 3))[:k + 1], t[:k + 1])
    el_k = 0.5 * st.k1_n_per_m * d[k] ** 2 + 0.25 * st.k3_n_per_m3 * d[k] ** 4
    assert work_k == pytest.approx(el_k + diss_k + 0.5 * st.mass_kg * u[k] ** 2, rel=0.02)


@pytest.mark.slow
def test_belted_sled_chest_deflection_converges_with_the_step(belted_sled):
    """RK4 at 1e-4 s and 5e-5 s and the adaptive run agree on the peak sternal deflection within
    2 %."""
    run, _ = belted_sled
    peaks = [float(run(method=m, **kw).tables["sternum"]["deflection_m"].max())
             for m, kw in (("rk4", {"dt_s": 1e-4}), ("rk4", {"dt_s": 5e-5}), ("adaptive", {}))]
    assert peaks[0] > 0.01
    assert peaks[0] == pytest.approx(peaks[1], rel=2e-2)
    assert peaks[2] == pytest.approx(peaks[1], rel=2e-2)


@pytest.mark.slow
def test_chest_figures_in_the_summary_and_criteria(belted_sled):
    """The summary's chest deflection is the CFC 180 peak of the sternum's deflection, VC the
    human VC of it, and the occupant criteria carry both (not n/a)."""
    from criteria.assessment import NOT_APPLICABLE
    from criteria.filters import cfc_filter
    from pipeline.criteria_inputs import occupant_model_criteria
    from pipeline.occupant_alone import occupant_summary

    run, body = belted_sled
    r = run(method="adaptive")
    s = occupant_summary(r, body)
    d = r.tables["sternum"]["deflection_m"].to_numpy()
    filtered = cfc_filter(d, 1.0 / (r.time_s[1] - r.time_s[0]), 180)
    assert s["chest_deflection_mm"] == pytest.approx(filtered.max() * 1e3, rel=1e-9)
    assert s["chest_deflection_mm"] == pytest.approx(d.max() * 1e3, rel=0.03)
    # VC = V C: bounded by the largest rate times the largest compression / 0.229 m
    u = np.gradient(filtered, r.time_s)
    assert 0.0 < s["chest_vc_mps"] <= 1.01 * u.max() * filtered.max() / 0.229
    crit = occupant_model_criteria({"time_s": r.time_s, "head_accel_mps2": None,
                                    "chest_accel_mps2": None, "sternum_deflection_m": -d})
    assert crit["chest_deflection_mm"] == pytest.approx(s["chest_deflection_mm"], rel=1e-12)
    assert crit["chest_vc_mps"] == pytest.approx(s["chest_vc_mps"], rel=1e-12)
    assert "chest_deflection_mm" not in crit[NOT_APPLICABLE]


@pytest.mark.slow
def test_sternum_table_splits_the_load_into_contact_and_belt_compression(belted_sled):
    """The sternum table's belt_compression_n is the compressive component, along the upper
    torso's x axis, of the belt forces on the chest sphere (the belt table and the orientation
    table, evaluated apart), and the load on the sternum is contact_compression_n + phi times
    it."""
    from occupant.result import matrix_from_euler_zyx

    run, body = belted_sled
    r = run(method="adaptive")
    tab = r.tables["sternum"]
    ori = r.tables["orientation"]
    R = matrix_from_euler_zyx(*(ori[f"upper_torso_{a}"].to_numpy() for a in ("roll", "pitch", "yaw")))
    bf = r.tables["belt_force"]
    f = bf[[f"torso_left_{a}" for a in ("fx", "fy", "fz")]].to_numpy()
    p_b = -np.einsum("ni,ni->n", f, R[:, :, 0])
    assert p_b.max() > 500.0  # the torso belt loads the chest
    np.testing.assert_allclose(tab["belt_compression_n"].to_numpy(), p_b, atol=1e-6 * p_b.max())
    phi = sternum_for(body).belt_share
    np.testing.assert_allclose(tab["load_n"].to_numpy(),
                               tab["contact_compression_n"].to_numpy() + phi * p_b,
                               atol=1e-6 * p_b.max())


def test_vc_depth_is_the_data_files():
    from criteria.head_chest import VC_CONSTANTS
    from occupant.calibration import load_calibration

    doc = load_calibration("thorax_hub_lebarbe2012")
    assert VC_CONSTANTS["human_50m"] == (1.0, doc["model"]["chest_depth_m"])


def test_free_tumble_leak_of_the_one_way_inertial_coupling():
    """The sliding sternum is coupled to the torso one way in its inertia (its mass also rides
    rigidly in the upper torso): in a free tumble (no gravity, springs, damping or stops; the law
    elastic) the energy and momentum the segments carry drift by < 2e-3 of their size over
    0.2 s (8.5e-4 and 8.0e-4 measured), where the rigid chest conserves them to 1e-14."""
    body = load_body()
    rng = np.random.default_rng(3)
    v0 = rng.normal(scale=2.0, size=body.nv)
    st = sternum_for(body, law=ThoraxLaw(21216.0, 1.94e6, 0.0, 0.0))
    r = simulate(body, None, None, None, duration_s=0.2, method="rk4", dt_s=2e-5, v0=v0, chest=st,
                 gravity=False, scale_springs=0.0, scale_damping=0.0, use_stops=False)
    E = r.energy["kinetic_j"].to_numpy()
    P = r.energy[["px", "py", "pz"]].to_numpy()
    assert np.abs(r.tables["sternum"]["deflection_m"]).max() > 1e-5  # the sternum moved
    assert np.abs(E - E[0]).max() / E[0] < 2e-3
    assert np.abs(P - P[0]).max() / np.linalg.norm(P[0]) < 2e-3
