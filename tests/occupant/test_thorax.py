"""The thorax law and its hub-impact fit (occupant/thorax.py) against closed forms and the
Lebarbe & Petit 2012 targets it is fitted to."""

from __future__ import annotations

import math

import numpy as np
import pytest

from occupant.calibration import load_calibration
from occupant.thorax import ThoraxLaw, fit_hub, fitted_law, hub_impact, rate_hub


def test_linear_spring_hub_impact_matches_the_closed_form():
    """Two free masses on a linear spring: d_max = v0 sqrt(mu / k), F_max = v0 sqrt(mu k)."""
    k, m_hub, m_back, v0 = 30000.0, 23.4, 30.6, 4.3
    d, f = hub_impact(ThoraxLaw(k, 0.0, 0.0, 0.0), v0, m_hub, m_back)
    mu = m_hub * m_back / (m_hub + m_back)
    assert d.max() == pytest.approx(v0 * math.sqrt(mu / k), rel=1e-6)
    assert f.max() == pytest.approx(v0 * math.sqrt(mu * k), rel=1e-6)


def test_force_law():
    law = ThoraxLaw(2e4, 1e6, 200.0, 50.0, ramp_m=0.005)
    assert law.force(-0.01, 5.0) == 0.0 and law.force(0.0, 5.0) == 0.0
    # half-way up the ramp the rate part counts half
    d, v = 0.0025, 4.0
    assert law.force(d, v) == pytest.approx(2e4 * d + 1e6 * d ** 3 + 0.5 * (200 * v + 50 * v * v))
    assert law.force(0.03, -50.0) == 0.0  # never pulling


@pytest.mark.slow
def test_the_stored_fit_is_what_the_fit_gives():
    refit = fit_hub()
    np.testing.assert_allclose(fitted_law().params(), refit.params(), rtol=1e-3)
    assert fitted_law().ramp_m == pytest.approx(refit.ramp_m, rel=1e-3)


def test_fit_quality_against_the_targets():
    """Both speeds rated good (ISO/TS 18571 > 0.80), with and without the 0.45 kg sternum; the
    largest deflection at 4.3 m/s within 1 mm, at 6.7 m/s overshooting by under 10 % (the
    high-speed early inertial peak, 4.2 kN at 13 mm, is under-predicted)."""
    doc = load_calibration("thorax_hub_lebarbe2012")
    r = rate_hub(doc=doc)
    low, high = r["low_speed"], r["high_speed"]
    assert low["iso18571"]["overall"] > 0.80 and low["iso18571"]["grade"] == "good"
    assert high["iso18571"]["overall"] > 0.80
    assert abs(low["deflection_max_mm"]["model"] - 68.1) < 1.0
    assert 0.0 < high["deflection_max_mm"]["model"] / 84.7 - 1.0 < 0.10
    assert abs(low["force_peak_n"]["model"] / 2070.0 - 1.0) < 0.05
    with_sternum = rate_hub(doc=doc, sternum_mass_kg=doc["model"]["sternum_mass_kg"])
    assert all(s["iso18571"]["overall"] > 0.80 for s in with_sternum.values())


def test_the_rate_ramp_fitted_to_the_hub_is_what_rates_the_belt_case_fair():
    """The Kent et al. 2004 table-top belt case with the hub-fitted law (phi refitted, nothing
    else fitted to the belt): rated fair or better (ISO/TS 18571 > 0.58). The same law with its
    rate part ramped in over the interior contacts' 5 mm, the other four parameters refitted
    to the hubs and phi to the belt, rates poor: the ramp is what moves the rating."""
    import dataclasses

    from occupant.thorax import fit_belt_share, rate_belt

    law = fitted_law()
    assert law.ramp_m > 0.008
    belt = rate_belt(law)
    assert belt["iso18571"]["overall"] > 0.58 and belt["iso18571"]["grade"] in ("fair", "good")
    # the 5 mm ramp: the least-squares hub fit of the four other parameters with the ramp held
    # at 5 mm (fit_hub's residuals and starting points, the ramp not free)
    short = dataclasses.replace(law, **FIVE_MM_RAMP_FIT)
    poor = rate_belt(short, fit_belt_share(short))
    assert poor["iso18571"]["overall"] < 0.58


FIVE_MM_RAMP_FIT = {"k1_n_per_m": 21215.5, "k3_n_per_m3": 1940786.5, "c_ns_per_m": 138.70,
                    "cq_ns2_per_m2": 57.70, "ramp_m": 0.005}  # N/m, N/m^3, N s/m, N s^2/m^2, m


def test_validate_prints_the_thorax_case(tmp_path):
    import json

    from typer.testing import CliRunner

    from pipeline.cli import app

    out = CliRunner().invoke(app, ["validate", "--json", "--case", "thorax-hub-lebarbe2012"])
    assert out.exit_code == 0, out.output
    (case,) = json.loads(out.stdout)["cases"]
    assert case["name"] == "thorax-hub-lebarbe2012"
    assert case["speeds"]["low_speed"]["iso18571"]["grade"] == "good"
    text = CliRunner().invoke(app, ["validate", "--case", "thorax-hub-lebarbe2012",
                                    "--html", str(tmp_path)])
    assert text.exit_code == 0, text.output
    assert "4.3 m/s: largest deflection 68.1 mm (target 68.1)" in text.output
    assert "thorax-hub-lebarbe2012" in (tmp_path / "validate.html").read_text()


def test_kent_table_top_hub_is_predicted_within_a_factor_of_two():
    """Not fitted: the law's force at each Kent 2004 male subject's largest hub deflection is
    0.9-1.65 times the measured one, 1.22 on average (the law comes from impacts on
    50th-male-scaled subjects; the table-top subjects are unscaled): a check that it is of the
    right order, stated as is."""
    from occupant.thorax import kent_hub_check

    k = kent_hub_check()
    assert len(k["model_n"]) == 7
    assert 0.5 < k["ratio_min"] and k["ratio_max"] < 2.0 and 1.0 < k["ratio_mean"] < 1.5


def test_belt_share_refits_to_the_stored_value_and_the_belt_case_is_rated():
    """The Kent et al. 2004 belt case: refitting phi (the hub law fixed) gives the data file's
    value to 1e-3; the table-top force at phi is F(d, rate) / phi; the rating and the per-subject
    ratios are finite and the fit is no worse in force level than the hub law alone."""
    from occupant.calibration import load_calibration
    from occupant.thorax import fit_belt_share, rate_belt, table_top_belt_force

    doc = load_calibration("thorax_belt_kent2004")
    law = fitted_law()
    assert fit_belt_share(law, doc) == pytest.approx(doc["fit"]["belt_share"], rel=1e-3)
    d = np.array([10.0, 30.0])
    phi = doc["fit"]["belt_share"]
    assert np.allclose(table_top_belt_force(law, phi, d, 0.8), law.force(d / 1e3, 0.8) / phi)
    r = rate_belt(law, None, doc)
    assert len(r["subjects"]) == 7 and 0.0 < r["iso18571"]["overall"] <= 1.0
    mean_level = abs(r["sprague_geers"]["m"])
    from criteria.comparison.sprague_geers import sprague_geers
    from occupant.thorax import belt_mean_curve

    grid, ref = belt_mean_curve(doc)
    alone = sprague_geers(ref, table_top_belt_force(law, 1.0, grid, 0.8)).m
    assert mean_level < abs(alone)


def test_validate_prints_the_belt_case():
    from typer.testing import CliRunner

    from pipeline.cli import app

    out = CliRunner().invoke(app, ["validate", "--case", "thorax-belt-kent2004"])
    assert out.exit_code == 0, out.output
    assert "thorax-belt-kent2004" in out.output and "FITTED" in out.output


def test_double_diagonal_belts_fit_their_own_share_rated_fair_and_poor_at_the_single_one():
    """Kent et al. 2004's double diagonal belts (six males), the share of two belts on the
    chest: the data file's double_belt_share is the closed-form fit to them with the law fixed
    (to 1e-3), below 0.8 of the single belt's; at it the model's force against their mean
    curve rates fair (ISO/TS 18571 0.58-0.80), at the single belt's share poor (< 0.58)."""
    from occupant.thorax import double_belt_check

    x = double_belt_check()
    doc = load_calibration("thorax_belt_kent2004")
    assert len(x["subjects"]) == 6
    assert x["own_belt_share"] == pytest.approx(doc["fit"]["double_belt_share"], rel=1e-3)
    assert x["double_belt_share"] < 0.8 * x["belt_share"]
    at_own, at_single = x["iso18571_double_share"], x["iso18571"]
    assert 0.58 <= at_own["overall"] < 0.80 and at_own["grade"] == "fair"
    assert at_single["overall"] < 0.58 and at_single["grade"] == "poor"


def test_shipped_restraints_wear_the_arrangements_the_data_file_names():
    """thorax_belt_kent2004.toml's arrangements: every interior's lap + torso belt (either
    shoulder) puts one belt on the chest sphere, the NBDL harness two."""
    from occupant.interior import load_interior, restraint_for
    from occupant.nbdl import INTERIOR, harness

    def on_chest(restraint):
        return sum(b.sphere == "chest" for b in restraint.belts)

    for name in ("sedan_driver", "pickup_driver", "sled_rigid_seat", "validation_cart"):
        interior = load_interior(name)
        for shoulder in ("left", "right"):
            assert on_chest(restraint_for(interior, "lap+torso", shoulder)) == 1, (name, shoulder)
    assert on_chest(harness(load_interior(INTERIOR))) == 2
