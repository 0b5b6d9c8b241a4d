"""NCHRP Web-Only 179's acceptance of a time-history comparison (Sprague-Geers and ANOVA).

Thresholds (fractions): |M| <= 0.40 and |P| <= 0.40 (Sprague-Geers, 40 in RSVVP's percent),
|mean residual| <= 0.05 and standard deviation of the residuals <= 0.35, both of the test's
peak (ANOVA). Source: Ray, Mongiardini, Plaxico, Anghileri 2010,
NCHRP Web-Only 179, chapter 5 and its validation report forms, as RSVVP applies them (RSVVP
reports M and P in percent); these are the figures quoted in the Web-Only 179 literature and
in this project's issue 12; the report's text itself is not among the sources available to check them against.
A channel passes when all four hold. Web-Only 179's weighted multi-channel option is not
implemented: each channel is judged alone.
"""

from __future__ import annotations

from criteria.comparison.anova import Anova
from criteria.comparison.sprague_geers import SpragueGeers

MAX_MAGNITUDE = 0.40  # |M|, Sprague-Geers
MAX_PHASE = 0.40  # P, Sprague-Geers
MAX_MEAN_RESIDUAL = 0.05  # |mean| of the residuals / peak of the test
MAX_STD_RESIDUAL = 0.35  # standard deviation of the residuals / peak of the test


def checks(sg: SpragueGeers, an: Anova) -> dict[str, bool]:
    """Each Web-Only 179 test by name -> passed."""
    return {
        "sprague_geers_m": abs(sg.m) <= MAX_MAGNITUDE,
        "sprague_geers_p": abs(sg.p) <= MAX_PHASE,
        "anova_mean": abs(an.mean) <= MAX_MEAN_RESIDUAL,
        "anova_std": an.std <= MAX_STD_RESIDUAL,
    }


def passes(sg: SpragueGeers, an: Anova) -> bool:
    """True when the channel meets all four Web-Only 179 thresholds."""
    return all(checks(sg, an).values())
