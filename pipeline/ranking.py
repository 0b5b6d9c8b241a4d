"""Ranking a batch's variants with their verdicts first, then the ranking value.

The rule (docs/batch.md, "Ranking"):

1. variants that ran (status ok) and fail no criterion of the selected standards
   (`criteria.standards` of the scenario), ordered by the ranking value (`rank_by`: a criterion
   or the weighted score; lower first unless higher_is_better);
2. variants that ran but fail one or more criteria (a "fail" verdict in any selected standard:
   OIV above its limit, rollover, ...), ordered by the number of distinct failed criteria
   (rollover failing MASH, NCHRP 350 and EN 1317 counts once), then by the ranking value;
3. variants that did not run (status failed / missing: errors), unranked, by name.

"above preferred", "missing" and "n/a" verdicts are not failures. Within groups 1 and 2 a
variant without a ranking value (a criterion the run did not produce, an unscorable weighted
score) comes after those with one, unranked.

Ties: within a group and failure count, a variant whose ranking value is within the tie
tolerance of the best value of the tie group before it shares that group's rank (flagged in the
`tie` column). The tolerance (`tie_tolerance`) is half the resolution a full-scale test's
summary sheet prints the criterion to (velocities such as OIV and velocity changes 0.1 m/s,
accelerations 0.1 g, THIV 0.1 km/h, angles 0.1 deg, HIC 1, ASI 0.01, deflections and widths
0.01 m): values closer than that print the same and no test would tell them apart. A key
without a stated resolution (the weighted score, a dimensionless ratio) ties within a relative
1e-3 of the value.

`failed_criteria(rows)` reads a run's verdict rows (summary.json "table"); `verdict_columns`
builds the `failed_criteria` / `n_failed_criteria` columns of the results table;
`rank_with_verdicts` orders and numbers it.
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np
import pandas as pd

from pipeline.verdict_words import FAIL_WORD

FAILED = "failed_criteria"  # "rollover (mash, nchrp350, en1317); oiv_y_mps (mash)"
N_FAILED = "n_failed_criteria"


def failed_criteria(rows: list[dict[str, Any]], standards: list[str] | None = None) -> dict[str, list[str]]:
    """criterion -> the standards (in row order) whose verdict on it is "fail", from a run's
    verdict rows; only the given standards when a list is given."""
    out: dict[str, list[str]] = {}
    for row in rows or []:
        if row.get("verdict") != FAIL_WORD:
            continue
        if standards is not None and row.get("standard") not in standards:
            continue
        out.setdefault(str(row["criterion"]), []).append(str(row["standard"]))
    return out


def describe_failures(failures: dict[str, list[str]]) -> str:
    """"rollover (mash, nchrp350, en1317); oiv_y_mps (mash)", or "" when none fail."""
    return "; ".join(f"{name} ({', '.join(stds)})" for name, stds in failures.items())


def verdict_columns(table: pd.DataFrame, records: dict[str, dict[str, Any] | None],
                    standards: list[str]) -> pd.DataFrame:
    """The table with `failed_criteria` (text) and `n_failed_criteria` (int; NA for a variant
    that did not run) from each variant's result record (by variant name; its "table" rows)."""
    table = table.copy()
    texts, counts = [], []
    for name, status in zip(table["variant"], table["status"], strict=True):
        record = records.get(name) or {}
        if status != "ok":
            texts.append(None)
            counts.append(pd.NA)
            continue
        failures = failed_criteria(record.get("table") or [], standards)
        texts.append(describe_failures(failures))
        counts.append(len(failures))
    table[FAILED] = texts
    table[N_FAILED] = pd.array(counts, dtype="Int64")
    return table


# the resolution a test summary sheet prints a value to, by the unit its key ends with (and a
# few dimensionless criteria by name); tie tolerance = half of it (module doc)
RESOLUTION_BY_SUFFIX = (("_mps", 0.1), ("_kmh", 0.1), ("_g", 0.1), ("_deg", 0.1), ("_mm", 1.0),
                        ("_m", 0.01), ("_kn", 0.1), ("_n", 100.0))
RESOLUTION_BY_KEY = {"hic15": 1.0, "hic36": 1.0, "asi": 0.01, "asi_butterworth13": 0.01,
                     "asi_average50": 0.01, "nij": 0.01}
RELATIVE_TIE = 1e-3  # a key without a stated resolution


def reporting_resolution(key: str) -> float | None:
    """What a summary sheet prints `key` to (module doc), None when no resolution is stated."""
    last = key.rsplit(".", 1)[-1]
    if last in RESOLUTION_BY_KEY:
        return RESOLUTION_BY_KEY[last]
    return next((r for suffix, r in RESOLUTION_BY_SUFFIX if last.endswith(suffix)), None)


def tie_tolerance(key: str, value: float) -> float:
    """Largest difference from a tie group's best value that still ties (module doc)."""
    resolution = reporting_resolution(key)
    if resolution is not None:
        return 0.5 * resolution
    return RELATIVE_TIE * abs(float(value))


def describe_tolerance(key: str) -> str:
    """The tie rule for `key` in words, for the reports."""
    resolution = reporting_resolution(key)
    if resolution is not None:
        return (f"values within {0.5 * resolution:g} of a tie group's best value share its rank (half the "
                f"{resolution:g} a test summary sheet prints it to)")
    return f"values within a relative {RELATIVE_TIE:g} of a tie group's best value share its rank"


def rank_with_verdicts(table: pd.DataFrame, rank_by: str, higher_is_better: bool = False) -> pd.DataFrame:
    """Order and number the variants by the rule of the module doc. Needs columns `variant`,
    `status`, `n_failed_criteria` (verdict_columns) and the ranking column; replaces any
    earlier `rank` / `tie` columns."""
    table = table.drop(columns=[c for c in ("rank", "tie") if c in table.columns]).copy()
    values = pd.to_numeric(table[rank_by], errors="coerce") if rank_by in table.columns \
        else pd.Series(np.nan, index=table.index)
    ran = table["status"] == "ok"
    n_failed = pd.to_numeric(table[N_FAILED], errors="coerce").fillna(0)
    group = np.where(~ran, 2, np.where(n_failed > 0, 1, 0))
    signed = -values if higher_is_better else values
    has_value = ran & values.notna()
    keys = pd.DataFrame({
        "group": group,
        "n_failed": np.where(group == 1, n_failed, 0),
        "no_value": (~has_value).astype(int),
        "value": signed.where(has_value, math.inf),
        "variant": table["variant"].astype(str),
    }, index=table.index)
    order = keys.sort_values(["group", "n_failed", "no_value", "value", "variant"], kind="stable").index
    table, keys = table.loc[order].reset_index(drop=True), keys.loc[order].reset_index(drop=True)
    has_value = has_value.loc[order].reset_index(drop=True)
    # sorted, so a tie group is a run of adjacent rows: same group and failure count, values
    # within the tolerance of the run's first (best) value; it takes that row's rank
    ranks: list[Any] = []
    tie_group: list[int | None] = []
    position, rank, leader = 0, 0, None
    for g, nf, value, valued in zip(keys["group"], keys["n_failed"], keys["value"], has_value, strict=True):
        if not valued:
            ranks.append(pd.NA)
            tie_group.append(None)
            continue
        position += 1
        if leader is None or (g, nf) != leader[:2] or abs(value - leader[2]) > tie_tolerance(rank_by, leader[2]):
            rank, leader = position, (g, nf, value)
        ranks.append(rank)
        tie_group.append(rank)
    counts = Counter(r for r in tie_group if r is not None)
    ties = [r is not None and counts[r] > 1 for r in tie_group]
    table.insert(0, "rank", pd.array(ranks, dtype="Int64"))
    table.insert(1, "tie", ties)
    return table


def rerank(table: pd.DataFrame, design: Any, records: dict[str, dict[str, Any] | None]) -> pd.DataFrame:
    """The batch results table with the verdict columns and ranked by the rule above."""
    standards = list(design.base["criteria"]["standards"])
    with_verdicts = verdict_columns(table, records, standards)
    return rank_with_verdicts(with_verdicts, design.rank_by, design.higher_is_better)
