"""The batch report (report.html in the batch folder, self-contained: figures embedded as PNG
data URIs): the ranked table with a verdict column per selected standard and the hardware's
response, the ranking rule and the score in words, each plotted quantity against each
parameter, and the traces of the best and the worst variant on the axis that matters for the
test.

What is plotted: the criteria the selected standards judge (the verdict rows of the variants'
results), the ranking value and the score's criteria, and the hardware response (dynamic
deflection, working width, cushion stroke, velocity change, the secondary impacts' impulse); a column whose values equal an earlier one's in every variant (`asi` and
`asi_butterworth13` when ASI uses the 13 Hz filter) is shown once.

Best / worst traces: the lateral acceleration ay for a redirective test (a barrier's length of
need: the vehicle is turned), the longitudinal ax for an end-on test (crash cushion, breakaway
support, sand barrels: the vehicle is slowed); for test data the axis of the larger velocity
change. Filtered at CFC 180 as the criteria filter vehicle channels (unless the base scenario
says criteria.cfc = "none"); the occupant's head resultant at CFC 1000.

The figures are drawn by pipeline.batch_figures, from jobs built here: in this process
(`draw_here`) or, for a batch that ran, on its Dask workers before the cluster closes
(pipeline.batch.draw_on); this module itself imports no matplotlib.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.batch_figures import (
    ParameterFigure,
    TracesFigure,
    axis_label,
    param_text,
    render_figure,
    traces_job,
)
from pipeline.labels import STANDARD_NAMES, label, number
from pipeline.ranking import FAILED, describe_tolerance
from pipeline.report import STYLE, VERDICT_CLASS, figure_html

SKIP = {"rank", "tie", "variant", "key", "status", "error", "wall_s", "run_folder", "score",
        "n_failed_criteria"}
# the hardware response shown in the table and plotted (last parts of hardware.<name>.<key>),
# then the vehicle's velocity change
HARDWARE_KEYS = ("dynamic_deflection_m", "working_width_m", "max_stroke_m", "rows_dispersed",
                 "secondary_impacts", "secondary_impulse_ns")
VELOCITY_KEYS = ("delta_v_x_mps", "delta_v_y_mps")


def unit_of(key: str) -> str:
    """The unit a key shows in (pipeline.labels), "" for a pure number."""
    return label(key).unit


def selected_standards(design: Any) -> list[str]:
    return list(((design.base or {}).get("criteria") or {}).get("standards") or [])


def hardware_class(design: Any) -> str:
    """The tolerance tables the batch's variants are judged by ("barrier" / "breakaway"), as the
    criteria stage decides it for the base scenario (pipeline.stages.hardware_class)."""
    from pipeline.scenario import scenario_from_dict
    from pipeline.stages import hardware_class as stage_class

    try:
        return stage_class(scenario_from_dict(design.base, design.base_dir, design.origin))
    except Exception:  # noqa: BLE001  (a base the stages cannot read: the barrier tables)
        return "barrier"


def standard_limits(design: Any, standards: list[str]) -> dict[str, tuple[Any, str]]:
    """criterion -> (limit, standard) over the selected standards in their order, the first that
    states a limit (the rule of pipeline.batch.weighted_score); every judged criterion is a key."""
    from criteria.tolerances import limits_for

    cls = hardware_class(design)
    out: dict[str, tuple[Any, str]] = {}
    for std in standards:
        for lim in limits_for(std, cls):
            if lim.criterion not in out or (not out[lim.criterion][0] and lim.limit):
                out[lim.criterion] = (lim.limit, std)
    return out


def hardware_columns(table: pd.DataFrame) -> list[str]:
    """The hardware response columns present (HARDWARE_KEYS order), then the velocity change."""
    cols = []
    for key in HARDWARE_KEYS:
        cols += [c for c in table.columns if c.startswith("hardware.") and c.endswith("." + key)
                 and c not in cols]
    return cols + [c for c in VELOCITY_KEYS if c in table.columns]


def _dedupe(table: pd.DataFrame, cols: list[str]) -> list[str]:
    """Drop a column equal to an earlier kept one in every ok variant (same figure twice)."""
    ok = table[table["status"] == "ok"]
    kept: list[str] = []
    for c in cols:
        y = pd.to_numeric(ok[c], errors="coerce").to_numpy(float)
        same = any(np.allclose(y, pd.to_numeric(ok[k], errors="coerce").to_numpy(float), rtol=1e-12,
                               atol=0.0, equal_nan=True) for k in kept)
        if not same:
            kept.append(c)
    return kept


def criteria_columns(table: pd.DataFrame, parameters: list[str], first: str = "", limit: int = 12,
                     judged: list[str] | None = None, extra: tuple[str, ...] = ()) -> list[str]:
    """The quantities worth plotting: numeric, varying across the ok variants, not times; the
    ranking value first, then `extra` (the score's criteria), then the criteria the selected
    standards judge (`judged`; any criterion when None), duplicates dropped; at most `limit`."""
    ok = table[table["status"] == "ok"]

    def usable(c: str) -> bool:
        return (c in table.columns and c not in SKIP and c not in parameters and not c.startswith("verdict_")
                and not c.endswith("_time_s") and pd.api.types.is_numeric_dtype(table[c])
                and not pd.api.types.is_bool_dtype(table[c]) and ok[c].notna().any() and ok[c].nunique() > 1)

    if judged is None:
        pool = [c for c in table.columns if not c.startswith(("hardware.", "occupant."))]
    else:
        pool = list(judged)
    order = [first, *extra, *pool]
    cols = list(dict.fromkeys(c for c in order if c and usable(c)))
    return _dedupe(table, cols)[:limit]


# verdict column headers (the table is wide; the full names are in the text above it)
SHORT_STANDARD_NAMES = {"mash": "MASH", "nchrp350": "NCHRP 350", "en1317": "EN 1317", "occupant": "occupant"}
BATCH_STYLE = """
table.batch td, table.batch th { font-size: 11px; padding: 2px 4px; }
.wide-table { overflow-x: auto; }
"""

def _verdict_cell(word: Any) -> str:
    word = "–" if word is None or (isinstance(word, float) and np.isnan(word)) else str(word)
    return f"<td class='{VERDICT_CLASS.get(word, '')}'>{html.escape(word)}</td>"


def _number_cell(key: str, value: Any) -> str:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "<td class='num'>–</td>"
    lab = label(key)
    if lab.kind == "count":
        return f"<td class='num'>{int(round(float(value)))}</td>"
    return f"<td class='num'>{number(float(value) * lab.scale, 4)}</td>"


def _parameter_cell(key: str, value: Any) -> str:
    """A parameter's value in the unit its column names (a number scaled as its label says)."""
    text = html.escape(param_text(key, value))
    numeric = isinstance(value, (int, float, np.number)) and not isinstance(value, bool)
    return f"<td class='num'>{text}</td>" if numeric else f"<td>{text}</td>"


def failures_in_words(text: Any) -> str:
    """"oiv_x_mps (mash); asi (en1317)" with the criteria and standards in words."""
    if not isinstance(text, str) or not text:
        return "–"
    parts = []
    for item in text.split("; "):
        key, _, stds = item.partition(" (")
        names = ", ".join(STANDARD_NAMES.get(s.strip(), s.strip()) for s in stds.rstrip(")").split(","))
        parts.append(f"{label(key).words} ({names})")
    return "; ".join(parts)


def table_html(table: pd.DataFrame, design: Any, main: list[str], hardware: list[str],
               standards: list[str]) -> str:
    """The ranked table: rank (= for a tie), variant, parameters, score, the main criteria, a
    verdict column per selected standard, the hardware response, failed criteria and, when a
    variant did not run, the status with its error."""
    names = {p: label(p).text() for p in design.parameters}
    head = ["rank", "variant", *names.values()]
    if design.score and "score" in table.columns:
        head.append("weighted score")
    head += [axis_label(c) for c in main]
    head += [SHORT_STANDARD_NAMES.get(s, s) for s in standards]
    head += [axis_label(c) for c in hardware]
    show_status = bool((table["status"] != "ok").any())  # all ok: the column would say nothing
    head += ["failed criteria"] + (["status"] if show_status else [])
    out = ["<div class='wide-table'><table class='batch'><thead><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head)
           + "</tr></thead><tbody>"]
    for _, row in table.iterrows():
        rank = "–" if pd.isna(row["rank"]) else f"{int(row['rank'])}{'=' if row.get('tie') else ''}"
        cells = [f"<td class='num'>{rank}</td>", f"<td>{html.escape(str(row['variant']))}</td>"]
        cells += [_parameter_cell(p, row[p]) for p in design.parameters]
        if design.score and "score" in table.columns:
            cells.append(_number_cell("score", row["score"]))
        cells += [_number_cell(c, row[c]) for c in main]
        cells += [_verdict_cell(row.get(f"verdict_{s}")) for s in standards]
        cells += [_number_cell(c, row[c]) for c in hardware]
        cells.append(f"<td>{html.escape(failures_in_words(row.get(FAILED)))}</td>")
        if show_status:
            status = row["status"] if row["status"] == "ok" else f"{row['status']}: {str(row['error'] or '')[:160]}"
            cells.append(f"<td>{html.escape(status)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table></div>")
    return "\n".join(out)


def score_in_words(design: Any, limits: dict[str, tuple[Any, str]]) -> str:
    """The weighted score as a sentence: each term, weight x criterion / its limit, with the
    limit and the standard it comes from (the first selected standard that states one)."""
    if not design.score:
        return ""
    terms = []
    for name, w in design.score.items():
        limit, std = limits.get(name, (None, None))
        lab = label(name)
        unit = f" {lab.unit}" if lab.unit else ""
        where = (f"{number(float(limit) * lab.scale, 4)}{unit}, {STANDARD_NAMES.get(std, std)}" if limit
                 else "no limit stated")
        terms.append(f"{w:g} × {html.escape(lab.words)} / its limit ({html.escape(where)})")
    better = "higher" if design.higher_is_better else "lower"
    return ("<p><b>Weighted score</b> = " + " + ".join(terms) + f". Each term is 1 × its weight for a criterion "
            f"at its limit; {better} is better. A variant missing one of the criteria has no score.</p>")


def draw_here(jobs: list[ParameterFigure | TracesFigure]) -> list[str | None]:
    """The figures drawn one after another in this process."""
    return [render_figure(job) for job in jobs]


def write_batch_report(outcome: Any, draw: Callable[[list[Any]], list[str | None]] = draw_here) -> Path:
    """report.html in the outcome's folder. `draw` turns the figures' jobs
    (pipeline.batch_figures) into their PNG data URIs, in their order: `draw_here`, or on a
    batch's Dask workers (pipeline.batch.draw_on)."""
    design, table, folder = outcome.design, outcome.table, Path(outcome.out_dir)
    standards = selected_standards(design) or [c.removeprefix("verdict_") for c in table.columns
                                               if c.startswith("verdict_")]
    limits = standard_limits(design, standards)
    judged = list(limits)
    extra = tuple(design.score)
    quantities = criteria_columns(table, design.parameters, first=design.rank_by, judged=judged, extra=extra)
    # the table: the ranking value and the score's criteria, then the first plotted criteria
    # (three at most unless the score needs more); the hardware response after the verdicts
    main = [c for c in (design.rank_by, *design.score) if c in table.columns and c != "score"]
    for c in quantities:
        if len(main) >= 3:
            break
        if c not in main:
            main.append(c)
    hardware = [c for c in hardware_columns(table) if table[c].notna().any() and c not in main]
    ok = table[table["status"] == "ok"]
    plotted = _dedupe(table, [c for c in dict.fromkeys(quantities + hardware) if ok[c].nunique() > 1])
    for old in folder.glob("param_*.png"):  # PNGs an earlier report left here: the figures are embedded in the HTML
        old.unlink()
    (folder / "best_worst.png").unlink(missing_ok=True)
    order = {v.name: i for i, v in enumerate(design.variants)}  # categories in design order
    in_design_order = table.sort_values("variant", key=lambda c: c.map(order))
    rank_words = label(design.rank_by).text() if design.rank_by != "score" else "the weighted score"
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>batch {html.escape(design.name)}"
        f"</title><style>{STYLE}{BATCH_STYLE}</style></head><body><h1>Batch: {html.escape(design.name)}</h1>",
        f"<p>{len(table)} variants of {html.escape(str(design.origin))}, ranked by <b>{html.escape(rank_words)}</b> "
        f"({'higher' if design.higher_is_better else 'lower'} is better): variants passing every selected "
        f"standard ({html.escape(', '.join(STANDARD_NAMES.get(s, s) for s in standards))}) first, then those "
        "failing a criterion (fewest failed criteria first), then variants that did not run. Ties: "
        f"{html.escape(describe_tolerance(design.rank_by))}; a tie is marked =.</p>",
        score_in_words(design, limits),
        table_html(table, design, main, hardware, standards),
        "<p class='note'>Every column (all criteria, verdicts per standard, hardware and occupant figures, energy, "
        "wall times) is in results.csv and results.parquet beside this file.</p>",
    ]
    jobs: list[ParameterFigure | TracesFigure] = [
        ParameterFigure(in_design_order, p, tuple(design.parameters), tuple(plotted)) for p in design.parameters]
    traces = traces_job(folder, table, design)
    if traces:
        jobs.append(traces[0])
    uris = draw(jobs)
    for param, uri in zip(design.parameters, uris, strict=False):
        if uri is not None:
            parts.append(f"<h2>Against {html.escape(label(param).text())}</h2>"
                         + figure_html(f"the criteria and the hardware response against {label(param).text()}", uri))
    if traces and uris[-1] is not None:
        parts.append("<h2>Best and worst variant</h2>" + figure_html(traces[1], uris[-1]))
    parts.append("</body></html>")
    path = folder / "report.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
