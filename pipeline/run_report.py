"""The run report of one run folder: `report.html` (self-contained, pipeline.report's layout)
and `report.pdf` (a summary page, then the same figures).

    files = write_run_report(folder, outcome)      # ["report.html", "report.pdf"]
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np

from pipeline import report, report_figures  # the figures on Agg canvases, without pyplot
from pipeline.labels import STANDARD_NAMES, label, show_with_unit
from pipeline.plot_signals import run_signals
from vehicle.impact.severity import impact_severity_kj

GENERIC_OUTLINE = {"length_m": 4.8, "width_m": 1.8, "height_m": 1.45, "cg_height_m": 0.55}
# hardware response rows shown on the sheet (the rest of each hardware's figures follow in
# the hardware section); lists of many entries are summarised by their count
SHEET_HARDWARE = ("dynamic_deflection_m", "working_width_m", "deflection_at_x_m", "max_post_rotation_deg",
                  "posts_yielded", "posts_released", "max_stroke_m", "bottomed_out", "released",
                  "base_peak_force_n", "secondary_impacts", "barrels_struck", "rows_dispersed")
SKIP_HARDWARE = {"type", "profile_u_z_m", "footprint_m", "segments", "barrels", "rows", "release",
                 "first_secondary_impact", "base_impulse_ns", "post_momentum_ns", "grid_nodes", "name"}


def header(outcome: Any) -> dict[str, Any]:
    """The summary sheet's fields: (general, article, vehicle, conditions, occupant, software)
    as lists of (key, value) and their n/a reasons."""
    scenario, art, summary = outcome.scenario, outcome.stage_run.artifacts, outcome.summary
    source = art["source"]
    meta = source.channels.metadata
    record = getattr(source, "test_record", None)
    reasons: dict[str, str] = {}
    cond = dict(record["conditions"]) if record else {}
    reasons.update(cond.pop("reasons", {}) if record else {})
    if record is None:
        file = Path(str(meta.get("source", ""))).name or None
        designation = meta.get("test_id") or meta.get("test_number") or scenario.name
        cond = {"test_designation": designation, "test_description": meta.get("description") or scenario.description,
                "vehicle": meta.get("vehicle") or meta.get("vehicle_type"), "test_inertial_mass_kg": None,
                "impact_speed_kmh": None if source.channels.impact_speed_mps is None
                else source.channels.impact_speed_mps * 3.6}
        angle = meta.get("impact_angle_deg")
        cond["impact_angle_deg"] = float(angle) if angle not in (None, "") else None
        mass = meta.get("test_inertial_mass_kg") or meta.get("vehicle_mass_kg")
        cond["test_inertial_mass_kg"] = float(mass) if mass not in (None, "") else None
        if cond["test_inertial_mass_kg"] and cond["impact_speed_kmh"] and cond["impact_angle_deg"]:
            cond["impact_severity_kj"] = impact_severity_kj(cond["test_inertial_mass_kg"],
                                                            cond["impact_speed_kmh"] / 3.6, cond["impact_angle_deg"])
        else:
            cond["impact_severity_kj"] = None
            reasons["impact_severity_kj"] = "needs the test inertial mass, speed and angle; the test data do not state all three"
        reasons.setdefault("test_inertial_mass_kg", f"not stated in the test data file {file}")
        reasons.setdefault("vehicle", f"not stated in the test data file {file}")
        reasons.setdefault("impact_angle_deg", f"not stated in the test data file {file}")
        reasons.setdefault("impact_speed_kmh", "not stated in the file or the scenario")
        reasons.setdefault("test_standard", f"not stated in the test data file {file}")
    general = [("test_designation", cond.get("test_designation")), ("test_standard", cond.get("test_standard")),
               ("test_description", cond.get("test_description")), ("scenario", scenario.name),
               ("description", scenario.description or None),
               ("source_kind", "simulated impact (pybullet)" if record else
                f"test data: {Path(str(meta.get('source', ''))).name}")]
    if meta.get("synthetic"):
        general.append(("synthetic", str(meta["synthetic"])))
    vehicle = [(k, cond.get(k)) for k in ("vehicle", "vehicle_class", "test_inertial_mass_kg", "vehicle_length_m",
                                          "vehicle_width_m", "wheelbase_m", "track_width_m", "cg_height_m") if k in cond]
    conditions = [(k, cond.get(k)) for k in ("impact_speed_kmh", "impact_angle_deg", "impact_severity_kj",
                                             "kinetic_energy_kj", "impact_type") if k in cond]
    article: list[tuple[str, Any]] = []
    if record:
        article.append(("hardware_requested", record["hardware"]["requested"]))
        for name, dims in record["hardware"]["items"].items():
            article.append(("hardware_type", f"{name.replace('_', ' ')} ({dims.get('type')})"))
            article += [(k, v) for k, v in dims.items() if k not in ("type", "name", "source") and v is not None]
    else:
        article.append(("hardware_requested", None))
        reasons["hardware_requested"] = "test data: the record does not describe the hardware"
    occupant = art.get("occupant")
    occ = summary.get("occupant") or {}
    if occupant is not None:
        people = [("body", occ.get("body")), ("occupant_mass_kg", float(occupant.body.total_mass_kg)),
                  ("interior", occ.get("interior")), ("restraint", occ.get("restraint")),
                  ("seat_offset_m", list(scenario.occupant.seat_offset_m)),
                  ("t0_s", occ.get("t0_s")), ("duration_s", occ.get("duration_s"))]
    else:
        people = [("body", None)]
        reasons["body"] = ("the occupant model is disabled in the scenario" if not source.channels.dummy
                           else "occupant model disabled: the test dummy's channels are assessed")
    sw = summary.get("software") or {}
    software = [("roadside_version", sw.get("roadside")), ("git_commit", sw.get("git_commit")),
                ("numba_version", sw.get("numba")), ("pybullet_version", sw.get("pybullet")),
                ("rerun_version", sw.get("rerun-sdk"))]
    reasons.setdefault("git_commit", "not a git checkout (installed package)")
    return {"general": general, "article": article, "vehicle": vehicle, "conditions": conditions,
            "occupant": people, "software": software, "reasons": reasons}


def hardware_rows(summary: dict[str, Any], record: dict[str, Any] | None) -> tuple[list, dict[str, str]]:
    """The hardware-response box: exit conditions, the exit box, each hardware's figures."""
    rows: list[tuple[str, Any]] = []
    reasons: dict[str, str] = {}
    if record is None:
        rows.append(("dynamic_deflection_m", None))
        reasons["dynamic_deflection_m"] = "test data: no hardware response in the record"
        return rows, reasons
    exit_ = record["exit"]
    rows += [("contact_end_s", exit_.get("contact_end_s")), ("exit_speed_kmh", exit_.get("exit_speed_kmh")),
             ("exit_angle_deg", exit_.get("exit_angle_deg")), ("exit_heading_deg", exit_.get("exit_heading_deg"))]
    if record["reasons"].get("exit"):
        rows.append(("in_contact_at_end", True))
    box = record.get("exit_box")
    rows.append(("exit_box_offset_m", None if not box else box.get("offset_m")))
    if box:
        rows += [("exit_box_a_m", box["a_m"]), ("exit_box_b_m", box["b_m"])]
    else:
        reasons["exit_box_offset_m"] = record["reasons"].get("exit_box", "")
    for name, values in (summary.get("hardware") or {}).items():
        if name == "energy_j" or not isinstance(values, dict):
            continue
        for key in SHEET_HARDWARE:
            if key in values:
                v = values[key]
                rows.append((key, _count(v) if isinstance(v, list) else v))
    hits = record.get("secondary_impacts") or []
    if hits:
        # the strike by its impulse, and by its peak force where the roof is compliant (a rigid
        # strike's one-step force, impulse / dt, is no physical peak and stays in the hardware section)
        devices = [v for v in (summary.get("hardware") or {}).values() if isinstance(v, dict)]
        impulse = sum(float(v.get("secondary_impulse_ns") or 0.0) for v in devices)
        rows += [("secondary_impact_first_s", hits[0]["time_s"]),
                 ("secondary_impact_impulse_ns", impulse),
                 ("secondary_impact_height_m", hits[0]["height_m"])]
        struck = [v for v in devices if v.get("secondary_peak_force_n")]
        if struck and all(v.get("secondary_contact_stiffness_n_per_m") is not None for v in struck):
            rows.append(("secondary_impact_peak_force_n", max(float(v["secondary_peak_force_n"]) for v in struck)))
    return rows, reasons


def _count(items: list) -> str:
    """A list on the sheet: its length and the first and last entries (all in the section)."""
    if not items:
        return "none"
    if len(items) <= 3:
        return f"{len(items)}: {', '.join(map(str, items))}"
    return f"{len(items)}: {items[0]} ... {items[-1]}"


def risk_rows(summary: dict[str, Any]) -> list[tuple[str, Any]]:
    """The sheet's occupant-risk values; past a breakaway support, when the flail-space occupant
    strikes after the record (the vehicle coasting), how long after it."""
    crit = summary.get("criteria") or {}
    keys = ("oiv_x_mps", "oiv_y_mps", "flail_coasted_s", "ora_x_g", "ora_y_g", "thiv_kmh", "phd_g", "asi", "hic15",
            "head_3ms_g", "chest_3ms_g", "max_roll_deg", "max_pitch_deg")
    return [(k, crit.get(k)) for k in keys if k in crit and (k != "flail_coasted_s" or (crit[k] or 0.0) > 0.0)]


def overall_html(overall: dict[str, str]) -> str:
    cells = "".join(f"<tr><td>{html.escape(STANDARD_NAMES.get(s, s))}</td>"
                    f"<td class='{report.VERDICT_CLASS.get(v, '')}' data-verdict='{html.escape(s)}'>{html.escape(v)}</td></tr>"
                    for s, v in overall.items())
    return f"<table>{cells}</table>"


def _deflection_time(record: dict[str, Any] | None) -> float | None:
    for history in (record or {}).get("histories", {}).values():
        for key in ("rail_deflection_m", "stroke_m"):
            if key in history and np.any(history[key]):
                return float(history["time_s"][int(np.argmax(history[key]))])
    return None


def write_run_report(folder: Path, outcome: Any) -> list[str]:
    """report.html and report.pdf in `folder`; returns the files written."""
    folder = Path(folder)
    scenario, art, summary = outcome.scenario, outcome.stage_run.artifacts, outcome.summary
    panels, _ = run_signals(scenario, art)
    source = art["source"]
    record = getattr(source, "test_record", None)
    scene = getattr(source, "scene", None)
    shapes = getattr(scene, "shapes", None)
    outline = dict(GENERIC_OUTLINE)
    if scene is not None and getattr(scene, "vehicle", None):
        outline.update(scene.vehicle)
    head = header(outcome)
    reasons = head["reasons"]
    hw_rows, hw_reasons = hardware_rows(summary, record)
    verdict_reasons = report.verdict_reasons(outcome.rows, summary["notes"])
    parts: list[str] = []
    pages: list = []
    pages.append(_summary_page(head, summary, hw_rows))
    sheet = [
        report.box_html("General information", report.fields_html(head["general"], reasons, True)),
        report.box_html("Test article", report.fields_html(head["article"], reasons, True)),
        report.box_html("Test vehicle", report.fields_html(head["vehicle"], reasons, True)),
        report.box_html("Impact conditions", report.fields_html(head["conditions"], reasons, True)),
        report.box_html("Occupant", report.fields_html(head["occupant"], reasons, True)),
        report.box_html("Software", report.fields_html(head["software"], reasons, True)),
        report.box_html("Verdict per standard", overall_html(summary["overall"])),
        report.box_html("Hardware response and exit", report.fields_html(hw_rows, hw_reasons, True)),
        report.box_html("Occupant risk", report.fields_html(
            risk_rows(summary), {k: why for (std, k), why in verdict_reasons.items() if std == ""}, True)),
    ]
    parts.append("<div class='sheet'>" + "".join(sheet) + "</div>")
    path = art.get("path")
    if path is not None:
        contact_end = (record or {}).get("exit", {}).get("contact_end_s") if record else None
        parts.append(report.figure_html("Trajectory in plan: CG path, wheel tracks, exit box and hardware",
                                        report.embed(report_figures.plan_view(record, path, shapes, outline,
                                                                              _deflection_time(record)), pages)))
        times = report_figures.overhead_times(path, contact_end)
        parts.append(report.figure_html("Sequential overhead views", report.embed(
            report_figures.overhead_frames(times, path, shapes, outline), pages)))
    parts += hardware_section(summary, panels, record, pages)
    parts += vehicle_section(summary, panels, pages)
    parts += occupant_section(summary, panels, art.get("occupant"), reasons, pages)
    # verdicts and notes
    parts.append("<h2>Verdicts</h2>" + report.verdict_table_html(outcome.rows, summary["overall"], verdict_reasons))
    notes = report.notes_in_words(summary["notes"])
    parts.append("<h2>Notes</h2><ul>" + "".join(f"<li class='note'>{html.escape(n)}</li>" for n in notes) + "</ul>")
    designation = next((v for k, v in head["general"] if k == "test_designation"), scenario.name)
    subtitle = " · ".join(str(v) for v in (scenario.description, f"run {scenario.name}") if v)
    text = report.document(f"Test summary: {designation}", subtitle, parts)
    (folder / "report.html").write_text(text, encoding="utf-8")
    report.write_pdf(folder / "report.pdf", pages)
    return ["report.html", "report.pdf"]


def hardware_section(summary: dict[str, Any], panels: dict[str, Any], record: dict[str, Any] | None,
                     pages: list) -> list[str]:
    """Every figure of each hardware in words, the energy ledger, the response over time."""
    parts: list[str] = []
    parts.append("<h2>Hardware response</h2>")
    for name, values in (summary.get("hardware") or {}).items():
        if name == "energy_j" or not isinstance(values, dict):
            continue
        items = [(k, (f"{len(v)}: {', '.join(map(str, v))}" if isinstance(v, list) and v and isinstance(v[0], str)
                      else v)) for k, v in _impulse_first(values).items() if k not in SKIP_HARDWARE]
        parts.append(f"<h3>{html.escape(name.replace('_', ' '))}</h3>" + report.fields_html(items))
    energy = (summary.get("hardware") or {}).get("energy_j")
    if energy:
        parts.append("<h3>energy ledger</h3>" + report.fields_html(
            [(f"hardware.energy_j.{k}", v) for k, v in energy.items()]))
    hw_panels = [p for k, p in panels.items() if k.startswith("hardware_")]
    if hw_panels:
        parts.append(report.figure_html("Hardware response over time", report.embed(
            report_figures.series_figure(hw_panels), pages)))
    elif record is None:
        parts.append("<p class='note'>n/a: test data carry no hardware response.</p>")
    return parts


def _impulse_first(values: dict[str, Any]) -> dict[str, Any]:
    """A hardware's figures with the secondary impacts' impulse (N s) before their peak force."""
    if "secondary_impulse_ns" not in values or "secondary_peak_force_n" not in values:
        return values
    out: dict[str, Any] = {}
    for k, v in values.items():
        if k == "secondary_peak_force_n":
            out["secondary_impulse_ns"] = values["secondary_impulse_ns"]
        if k != "secondary_impulse_ns":
            out[k] = v
    return out


def vehicle_section(summary: dict[str, Any], panels: dict[str, Any], pages: list) -> list[str]:
    """Accelerations as the criteria filtered them, their 10 / 50 ms averages, velocities,
    rates, angles and the path's figures."""
    parts: list[str] = []
    parts.append("<h2>Vehicle</h2>")
    vehicle_main = [panels[k] for k in ("vehicle_accel_g",) if k in panels]
    if vehicle_main:
        parts.append(report.figure_html(
            "Vehicle CG accelerations as the criteria filtered them, with the ORA and PHD windows",
            report.embed(report_figures.series_figure(vehicle_main, height_in=3.0), pages)))
    if "vehicle_accel_average_g" in panels:
        parts.append(report.figure_html("10 ms and 50 ms averages of the vehicle accelerations", report.embed(
            report_figures.series_figure([panels["vehicle_accel_average_g"]], height_in=3.0), pages)))
        parts.append(report.average_table(panels["vehicle_accel_average_g"]))
    motion = [panels[k] for k in ("vehicle_velocity_mps", "vehicle_rate_dps", "vehicle_angle_deg") if k in panels]
    if motion:
        parts.append(report.figure_html("Velocities (vehicle frame), angular rates and attitude angles",
                                        report.embed(report_figures.series_figure(motion), pages)))
    parts.append("<h3>vehicle path</h3>" + report.fields_html(
        [(k, v) for k, v in (summary.get("path") or {}).items() if not isinstance(v, list)]))
    return parts


def occupant_section(summary: dict[str, Any], panels: dict[str, Any], occupant: Any, reasons: dict[str, str],
                     pages: list) -> list[str]:
    """Kinematics, head and chest with the verdicts' windows, belt and contact forces, peaks."""
    parts: list[str] = []
    parts.append("<h2>Occupant</h2>")
    if occupant is not None:
        from pipeline import results

        frames = results.kinematic_frames(occupant)
        parts.append(report.figure_html("Occupant kinematics: side, front and top views", report.embed(
            report_figures.kinematics_figure(frames, results.interior_polygons(occupant)), pages)))
    body_panels = [panels[k] for k in ("occupant_head_g", "occupant_chest_g") if k in panels]
    if body_panels:
        t_end = max(float(s.time_s[-1]) for p in body_panels for s in p.series)
        t_start = min(float(s.time_s[0]) for p in body_panels for s in p.series)
        parts.append(report.figure_html(
            "Head and chest accelerations as the criteria filtered them: HIC windows and the cumulative "
            "3 ms clip (shaded: the samples above the clip level, 3 ms in total)",
            report.embed(report_figures.series_figure(body_panels, height_in=3.0, t_range=(t_start, t_end)), pages)))
    if "occupant_force_kn" in panels:
        parts.append(report.figure_html("Belt and contact forces", report.embed(
            report_figures.series_figure([panels["occupant_force_kn"]], height_in=3.2), pages)))
    if occupant is None and not body_panels:
        parts.append(f"<p class='note'>n/a: {html.escape(reasons.get('body', 'no occupant'))}.</p>")
    if summary.get("occupant"):
        occ = {k: v for k, v in summary["occupant"].items() if not isinstance(v, dict)}
        parts.append(report.fields_html(list(occ.items())))
        contacts = summary["occupant"].get("max_contact_force_n") or {}
        if contacts:
            parts.append("<h3>largest contact force per body part</h3>" + report.fields_html(
                [(f"{k}_contact_n", v) for k, v in contacts.items()]))
    return parts


SUMMARY_PAGE_IN = (8.27, 11.69)  # A4 portrait
SUMMARY_PAGE_DPI = 100  # the pixel density of every page of the PDF (report.write_pdf)
SUMMARY_FONT_PT = 7.0


def _summary_page(head: dict[str, Any], summary: dict[str, Any], hw_rows: list) -> Any:
    """The PDF's first page: the sheet's fields as text (a Pillow image, A4 at 100 dpi; lines
    in the monospace font matplotlib uses, 7 pt, 1.2 line spacing)."""
    from matplotlib.font_manager import FontProperties, findfont
    from PIL import Image, ImageDraw, ImageFont

    lines = []
    for title, key in (("GENERAL", "general"), ("TEST ARTICLE", "article"), ("TEST VEHICLE", "vehicle"),
                       ("IMPACT CONDITIONS", "conditions"), ("OCCUPANT", "occupant"), ("SOFTWARE", "software")):
        lines.append(title)
        for k, v in head[key]:
            shown = show_with_unit(k, v) if v is not None else "n/a " + head["reasons"].get(k, "")
            lines.append(f"  {label(k).words}: {shown}"[:110])
    lines.append("HARDWARE RESPONSE AND EXIT")
    for k, v in hw_rows:
        lines.append(f"  {label(k).words}: {show_with_unit(k, v) if v is not None else 'n/a'}"[:110])
    lines.append("VERDICTS")
    for std, word in summary["overall"].items():
        lines.append(f"  {STANDARD_NAMES.get(std, std)}: {word}")
    width, height = (round(x * SUMMARY_PAGE_DPI) for x in SUMMARY_PAGE_IN)
    size_px = SUMMARY_FONT_PT * SUMMARY_PAGE_DPI / 72.0
    font = ImageFont.truetype(findfont(FontProperties(family="monospace")), size_px)
    page = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(page)
    for i, line in enumerate(lines):  # from 3 % below the top, 5 % in from the left
        draw.text((0.05 * width, 0.03 * height + 1.2 * size_px * i), line, fill="black", font=font)
    return page
