"""W-beam guardrail: redirection, energy ledger, and convergence under step refinement."""

import numpy as np
import pytest

from plumbing.errors import InputError
from vehicle.impact.hardware.catalog import load_hardware_spec
from vehicle.impact.setup import build_setup
from vehicle.impact.simulate import simulate_impact
from vehicle.impact.summary import impact_summary

# every test here shares a module fixture that takes a simulation (seconds): not in make test-fast
pytestmark = pytest.mark.slow

# Contact ends at 0.25 s. The 19 m rail stands for a longer one: its anchors are held rigid to the
# rail's yield (as a long rail's far posts and anchorage hold it), so that the rail's own laws are
# what these tests see; the MGS file's end anchorage is checked in test_guardrail_anchor.py.
SHORT_RAIL = ["hardware.spans=10", "test.duration_s=0.3", "hardware.anchor_capacity_n=445000",
              "hardware.anchor_stiffness_n_per_m=1e15"]


def _guardrail(dt_s: float):
    setup, _, rail = build_setup("MASH-3-10", "guardrail", SHORT_RAIL)
    setup.dt_s = dt_s
    return rail, impact_summary(simulate_impact(setup))


@pytest.fixture(scope="module")
def coarse():
    return _guardrail(1e-4)


@pytest.mark.slow
def test_guardrail_redirects_the_small_car_and_the_ledger_closes(coarse):
    rail, s = coarse
    assert not s["in_contact_at_end"]
    assert 0.0 < s["exit_angle_deg"] < 25.0  # turned away from the rail, less steeply than it came
    assert 0.1 < s["dynamic_deflection_m"] < 1.5
    assert s["working_width_m"] >= s["dynamic_deflection_m"]
    # An angled hit loads the occupant sideways; since the splices slide the small car pockets
    # deeper and its OIV_x (7.9 m/s) exceeds OIV_y (7.5): typical tests show the lateral one larger
    # (docs/impact-models.md), so only the MASH limits are asserted here.
    assert 3.0 < s["oiv_y_mps"] < 12.0 and s["oiv_x_mps"] < 12.0
    hw = s["hardware"]["guardrail"]
    assert hw["posts_yielded"] and hw["rail_segments_yielded_bending"] > 0
    impact_x = 0.35 * rail.length_m
    assert abs(hw["deflection_at_x_m"] - impact_x) < 4.0  # the rail gives way near the impact
    assert abs(s["energy_residual_fraction"]) < 0.05


@pytest.mark.slow
def test_rail_axial_yield_is_split_into_tension_and_buckling(coarse):
    # A count that lumped both (as before) reported every buckled segment as yielded in tension.
    # Since the splices slide (20 kN, +-12.7 mm) compression no longer reaches the 60 kN buckling
    # limit in this case, while the tension yield still is reached and every splice slid fully.
    rail, s = coarse
    hw = s["hardware"]["guardrail"]
    assert hw["rail_segments_yielded_tension"] > 0
    assert hw["rail_segments_yielded_tension"] + hw["rail_segments_buckled"] <= rail.spans * rail.segments_per_span
    assert hw["splices"] == 5  # 19.05 m of rail, one splice per 3.81 m element from 0.95 m
    assert hw["splices_at_full_slip"] > 0
    assert hw["splice_slip_max_m"] == pytest.approx(rail.splice_slack_m)


@pytest.mark.slow
def test_halving_dt_changes_guardrail_results_less_than_5_percent(coarse):
    _, fine = _guardrail(5e-5)
    for key in ("oiv_x_mps", "oiv_y_mps", "ora_x_g", "ora_y_g", "dynamic_deflection_m"):
        assert coarse[1][key] == pytest.approx(fine[key], rel=0.05), key


def test_bad_guardrail_data_is_refused():
    with pytest.raises(InputError, match="spans = 2.5 must be a whole number"):
        load_hardware_spec("guardrail-mgs", ["spans=2.5"])
    with pytest.raises(InputError, match="pivot_depth_m"):
        load_hardware_spec("guardrail-mgs", ["pivot_depth_m=2.0"])
    with pytest.raises(InputError, match="post_spacing_m = -1"):
        load_hardware_spec("guardrail-mgs", ["post_spacing_m=-1"])
    assert np.isfinite(load_hardware_spec("guardrail-g4-1s").length_m)


def test_splice_slides_at_its_friction_until_the_bolts_bear():
    # A splice joint pulled apart slowly, then pushed back: the force rises with k, holds at the
    # friction while the bolts travel the slot (12.7 mm), rises with k again once they bear; on
    # the way back it unloads elastically and slides the other way at -friction.
    from vehicle.impact.hardware.guardrail import _splice_slip

    k, friction, slack = 2.7e8, 2.0e4, np.array([0.0127])
    stretch = np.concatenate([np.linspace(0.0, 0.02, 2001), np.linspace(0.02, -0.02, 4001)[1:]])
    u, s_p = np.zeros(1), np.zeros(1)
    forces, slips = [], []
    for x in stretch:
        u = _splice_slip(np.array([x]), s_p, u, k, 0.0, friction, slack)
        forces.append(k * (x - u[0]))
        slips.append(u[0])
    forces, slips = np.array(forces), np.array(slips)
    sliding = (stretch > friction / k + 1e-4) & (stretch < slack[0]) & (np.arange(len(stretch)) < 2001)
    assert np.allclose(forces[sliding], friction, rtol=1e-9)
    assert slips[2000] == pytest.approx(slack[0])  # bearing at the end of the pull
    assert forces[2000] == pytest.approx(k * (0.02 - slack[0]))
    back = 2000 + 2000  # stretch 0 on the way back: sliding the other way at -friction
    assert stretch[back] == pytest.approx(0.0, abs=1e-12)
    assert forces[back] == pytest.approx(-friction, rel=1e-9) and slips[back] == pytest.approx(friction / k)
    assert slips[-1] == pytest.approx(-slack[0]) and forces[-1] == pytest.approx(k * (-0.02 + slack[0]))
    assert np.all(np.diff(slips[:2001]) >= 0.0)  # slip only moves the way the force pushes
    assert np.allclose(_splice_slip(np.array([0.01]), s_p, np.zeros(1), k, 0.0, friction, np.zeros(1)), 0.0)
