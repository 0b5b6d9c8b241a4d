"""`roadside run` end to end: the default, test data (reference data), the run folder, caching,
and bad scenarios leaving no partial output."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from pipeline.cli import app
from pipeline.timeseries import frame_for

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "data" / "synthetic_2270p_guardrail_10khz.csv"
IIHS = "iihs-cep1705/CEP1705_2017HondaAccord_10VEHC_ACXD_extracted.csv"
IIHS_COLUMN = "accel_x_g (as stored in AccordFront.m, before acc=-acc)"
RUN_FILES = {"scenario.toml", "summary.json", "timeseries.parquet", "recording.rrd", "report.html"}

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture
def cache(tmp_path):
    return tmp_path / "cache"


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """The default scenario run once (occupant physics included) into a run folder, with a
    stage cache the other tests reuse so the physics is not repeated."""
    tmp = tmp_path_factory.mktemp("default")
    cache = tmp / "cache"
    out = tmp / "run"
    res = invoke("run", "-o", out, "--cache", cache, "--json")
    assert res.exit_code == 0, res.output
    return out, cache, json.loads(res.stdout)


@pytest.mark.slow
def test_default_run_writes_a_complete_run_folder(default_run):
    out, _, summary = default_run
    assert summary["stages_executed"] == ["source", "path", "occupant", "criteria"]
    files = {p.name for p in out.iterdir()}
    assert RUN_FILES <= files
    assert "report.pdf" in files and not [f for f in files if f.endswith(".png")]  # figures embedded
    assert json.loads((out / "summary.json").read_text()) == {
        k: v for k, v in summary.items() if k != "run_folder"}
    assert summary["software"]["roadside"] and summary["software"]["pybullet"]
    assert summary["scenario"] == "default"
    # MASH 3-11 on the guardrail: redirected (lateral OIV of a few m/s), the rail deflects
    assert summary["source"]["kind"] == "impact"
    assert summary["criteria"]["oiv_y_mps"] > 1.0
    assert 0.0 < summary["hardware"]["guardrail"]["dynamic_deflection_m"] < 3.0
    # every row judged, the post-impact ones (containment, exit box, exit angle) included
    for std in ("mash", "nchrp350"):
        assert set(summary["verdicts"][std].values()) <= {"pass", "above preferred", "fail"}
        assert summary["verdicts"][std]["not_contained"] in {"pass", "fail"}
    assert summary["verdicts"]["en1317"]["asi"] in {"pass", "above preferred", "fail"}
    # the belted driver: head and chest criteria come from the occupant model
    assert summary["occupant"]["restraint"] == "lap+torso_left"
    assert summary["criteria"]["hic15"] > 0 and summary["criteria"]["chest_3ms_g"] > 0
    assert summary["occupant"]["lap_belt_peak_n"] > 100.0
    assert summary["verdicts"]["occupant"]["hic15"] in {"pass", "above preferred", "fail"}
    # the rigid chest is the default: chest deflection / VC n/a, saying why; no chest warning
    assert summary["verdicts"]["occupant"]["chest_deflection_mm"] == "n/a"
    assert any("chest_deflection_mm: rigid chest" in n and "opt-in" in n
               for n in summary["notes"])
    assert summary["warnings"] == []
    assert set(summary["files"]) >= RUN_FILES
    ts = pd.read_parquet(out / "timeseries.parquet")
    vehicle = frame_for(ts, "vehicle")
    assert len(vehicle) == summary["source"]["samples"] and "vehicle_cg_ay_mps2" in vehicle.columns
    assert "path_x_m" in frame_for(ts, "path").columns
    occupant = frame_for(ts, "occupant")
    assert len(occupant) == 3001  # 0.3 s at 10 kHz
    assert {"occupant_head_accel_x_mps2", "occupant_belt_lap_tension_n"} <= set(occupant.columns)
    from pipeline.recording import read_back

    entities = read_back(out / "recording.rrd")
    for name in ("/world/vehicle", "/world/impact/guardrail/boxes", "/world/vehicle/occupant/segments",
                 "/world/vehicle/occupant/belts", "/plots/occupant_head_g/resultant",
                 "/plots/hardware_displacement_m/guardrail_rail_deflection_m", "/world/ground/exit_box"):
        assert name in entities, name
    assert entities["/world/vehicle/occupant/segments"]["t_max_s"] == pytest.approx(
        summary["occupant"]["t0_s"] + 0.3, abs=1.5e-3)
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "Verdicts" in html and "<img src='data:" in html
    # no temporary folders left beside the run
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".")] == []


@pytest.mark.slow
def test_run_folder_scenario_reruns_the_same_run(default_run, tmp_path):
    """scenario.toml in a run folder is the resolved input: read as `roadside run` reads it, it
    is the default scenario, and running it reproduces the run (same stage keys, so everything
    comes from the cache, and the same values). Run without a run folder: writing one from the
    cache is test_table_is_printed_and_cache_skips_every_stage's and the real subprocess's."""
    from pipeline.run import execute
    from pipeline.scenario import default_scenario, load_scenario
    from pipeline.stages import StageCache

    out, cache, first = default_run
    scenario = load_scenario(out / "scenario.toml")
    assert scenario.resolved == default_scenario().resolved
    again = execute(scenario, None, StageCache(cache)).summary
    assert again["stage_keys"] == first["stage_keys"] and again["stages_executed"] == []
    assert again["criteria"] == first["criteria"] and again["verdicts"] == first["verdicts"]


def default_scenario_file(folder: Path, recording: bool = False, **criteria) -> Path:
    """The default scenario resolved into `folder`/default.toml, `criteria` set in its
    [criteria], without the report and (unless `recording`) the recording (the stage keys do
    not hold [outputs]); for tests that read the summary only."""
    from pipeline.scenario import default_scenario
    from pipeline.toml_text import to_toml

    resolved = default_scenario().resolved
    resolved["criteria"].update(criteria)
    resolved["outputs"].update(recording=recording, report=False)
    path = folder / "default.toml"
    path.write_text(to_toml(resolved))
    return path


@pytest.mark.slow
def test_table_is_printed_and_cache_skips_every_stage(default_run, tmp_path):
    _, cache, first = default_run
    scenario = default_scenario_file(tmp_path)
    res = invoke("run", scenario, "-o", tmp_path / "again", "--cache", cache)
    assert res.exit_code == 0, res.output
    assert "criterion" in res.output and "thiv_kmh" in res.output and "overall" in res.output
    assert "stages from cache: source, path, occupant, criteria" in res.output
    second = json.loads((tmp_path / "again" / "summary.json").read_text())
    assert second["stages_executed"] == [] and second["criteria"] == first["criteria"]


@pytest.mark.slow
def test_changed_criterion_does_not_rerun_the_physics(default_run, tmp_path):
    """The default scenario with another filter class: only the criteria stage runs (the
    occupant simulation comes from the cache) and the vehicle-based values change."""
    _, cache, first = default_run
    scenario = default_scenario_file(tmp_path, cfc=60)
    res = invoke("run", scenario, "-o", tmp_path / "cfc60", "--cache", cache, "--json")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["stages_executed"] == ["criteria"]
    assert summary["stages_cached"] == ["source", "path", "occupant"]
    assert summary["criteria"]["ora_y_g"] != first["criteria"]["ora_y_g"]
    assert summary["criteria"]["hic15"] == first["criteria"]["hic15"]  # same occupant run


def _iihs_scenario(reference_dir: Path, name: str, tables: str) -> str:
    """Scenario text on the IIHS CEP1705 record: [scenario] `name`, the [source] table (its x
    column through a column map, the test speed 64.4 km/h of the IIHS small overlap), then
    `tables` (the rest of the scenario, TOML)."""
    return f"""
[scenario]
name = "{name}"
[source]
kind = "test_data"
file = "{reference_dir / IIHS}"
column_map = {{ ax_g = "{IIHS_COLUMN}" }}
impact_speed_kmh = 64.4
""" + tables


@pytest.mark.slow
def test_run_from_reference_test_data_with_a_column_map(tmp_path, reference_dir, cache):
    """The IIHS CEP1705 pulse (x only, deceleration negative as stored): a column map and the
    test speed (IIHS small overlap, 64.4 km/h) given in the scenario."""
    scenario = tmp_path / "iihs.toml"
    scenario.write_text(_iihs_scenario(reference_dir, "iihs-cep1705", """\
[occupant]
enabled = false
[criteria]
standards = ["mash", "nchrp350"]
[outputs]
report = false
"""))
    out = tmp_path / "iihs"
    res = invoke("run", scenario, "-o", out, "--cache", cache, "--json")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    # a frontal pulse: large longitudinal OIV, no lateral data
    assert summary["criteria"]["oiv_x_mps"] > 5.0
    assert summary["path"]["speed_start_mps"] == pytest.approx(64.4 / 3.6)
    assert (out / "recording.rrd").is_file()


def test_reference_test_data_with_the_occupant_gives_head_criteria(tmp_path, reference_dir, cache):
    """The IIHS CEP1705 record (0.1 s of pre-trigger data) with the belted occupant on, 0.05 s of
    occupant motion: head and chest criteria reach summary.json, and the occupant runs from the
    impact (t = 0), not from the record's start."""
    scenario = tmp_path / "iihs_occupant.toml"
    scenario.write_text(_iihs_scenario(reference_dir, "iihs-occupant", """\
[occupant]
duration_s = 0.05
[criteria]
standards = ["occupant"]
[outputs]
recording = false
report = false
"""))
    out = tmp_path / "run"
    res = invoke("run", scenario, "-o", out, "--cache", cache, "--quiet")
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    crit = summary["criteria"]
    for name in ("hic15", "hic36", "head_3ms_g", "chest_3ms_g"):
        assert isinstance(crit.get(name), float) and crit[name] > 0.0, (name, crit.get(name))
    verdicts = {row["criterion"]: row["verdict"] for row in summary["table"]
                if row["standard"] == "occupant"}
    assert verdicts["hic15"] in ("pass", "fail") and verdicts["head_3ms_g"] in ("pass", "fail")
    occ = frame_for(pd.read_parquet(out / "timeseries.parquet"), "occupant")
    assert occ["time_s"].iloc[0] == pytest.approx(0.0, abs=1e-9)
    assert occ["time_s"].iloc[-1] == pytest.approx(0.05, abs=1e-9)


BAD_SCENARIOS = {
    "unknown key": ('[source]\nkind = "test_data"\nfile = "{data}"\ncolour = "red"\n',
                    "unknown key source.colour"),
    "wrong type": ('[source]\nkind = "test_data"\nfile = "{data}"\n[occupant]\nduration_s = "0.2"\n',
                   "occupant.duration_s = '0.2' has type string, expected a number"),
    "missing data file": ('[source]\nkind = "test_data"\nfile = "nowhere.csv"\n',
                          "source.file = 'nowhere.csv' not found"),
    "out of range": ('[source]\nkind = "test_data"\nfile = "{data}"\n[outputs]\ndisplay_rate_hz = 1\n',
                     "outputs.display_rate_hz = 1 is out of range"),
    # found unknown by the impact package's loader, reported with the scenario file and table
    "unknown hardware": ('[source]\nkind = "impact"\ntest = "MASH-3-11"\nhardware = "wall"\n',
                         "bad.toml: [source] hardware 'wall' is unknown"),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENARIOS))
def test_bad_scenario_is_one_line_exit_2_and_no_output(tmp_path, case):
    text, message = BAD_SCENARIOS[case]
    scenario = tmp_path / "bad.toml"
    scenario.write_text(text.format(data=EXAMPLE))
    out = tmp_path / "out"
    res = runner.invoke(app, ["run", str(scenario), "-o", str(out), "--no-cache"])
    assert res.exit_code == 2
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], res.stderr
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_failed_stage_leaves_no_run_folder(tmp_path):
    """Stage errors (here: the test data has no impact speed) also leave nothing behind."""
    csv = tmp_path / "pulse.csv"
    csv.write_text("time_s,ax_g\n" + "\n".join(f"{i / 1000},{-10 if i < 50 else 0}" for i in range(200)))
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'[source]\nkind = "test_data"\nfile = "{csv}"\n[occupant]\nenabled = false\n')
    res = runner.invoke(app, ["run", str(scenario), "-o", str(tmp_path / "out"), "--no-cache"])
    assert res.exit_code == 2 and "impact_speed_kmh" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pulse.csv", "s.toml"]


@pytest.mark.slow
def test_interrupted_run_leaves_no_complete_looking_folder(default_run, tmp_path, monkeypatch):
    """A crash while writing (here: in the report) removes the partial folder; an existing
    complete run at the target is kept."""
    from pipeline import run as run_module

    first, cache, _ = default_run
    out = tmp_path / "run"
    shutil.copytree(first, out)  # a complete run folder at the target
    before = (out / "summary.json").read_text()

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(run_module, "write_run_report", boom)
    res = runner.invoke(app, ["run", "-o", str(out), "--cache", str(cache), "--quiet"])
    assert res.exit_code != 0  # click turns the interrupt into an abort
    assert (out / "summary.json").read_text() == before
    # into a new target: nothing named like it appears (a writer working in place would leave
    # a folder of scenario.toml, timeseries.parquet and recording.rrd here)
    res = runner.invoke(app, ["run", "-o", str(tmp_path / "fresh"), "--cache", str(cache), "--quiet"])
    assert res.exit_code != 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.slow
def test_default_run_as_a_real_subprocess(default_run, tmp_path):
    """The console script in a process of its own: stdout is the one JSON object (a library's
    C-level print would land there), the stages come from the fixture's cache. The default
    scenario as a file, with its recording and without the report (the fixture checks it)."""
    _, cache, first = default_run
    out = tmp_path / "run"
    scenario = default_scenario_file(tmp_path, recording=True)
    proc = subprocess.run(
        [str(Path(sys.executable).parent / "roadside"), "run", str(scenario), "-o", str(out),
         "--cache", str(cache), "--json"],
        capture_output=True, text=True, cwd=ROOT, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["run_folder"] == str(out)
    assert (out / "summary.json").is_file() and (out / "recording.rrd").is_file()
    # same code and input: same keys, everything from the cache, same figures (in the shared
    # checkout another engineer's edit between the two runs changes a code fingerprint, and
    # then the stage is recomputed, correctly, with the new code)
    if summary["stage_keys"] == first["stage_keys"]:
        assert summary["stages_executed"] == [] and summary["criteria"] == first["criteria"]
    else:
        assert summary["stages_executed"]


@pytest.mark.slow
def test_run_and_criteria_commands_agree_on_test_data(tmp_path):
    """`roadside run` (occupant off) and `roadside criteria` condition and score the same
    channels the same way."""
    scenario = tmp_path / "s.toml"
    scenario.write_text(f'[source]\nkind = "test_data"\nfile = "{EXAMPLE}"\n[occupant]\nenabled = false\n'
                        '[outputs]\nrecording = false\nreport = false\n')  # the criteria are compared
    run = json.loads(invoke("run", scenario, "-o", tmp_path / "r", "--no-cache", "--json").stdout)
    crit = json.loads(invoke("criteria", EXAMPLE, "--json").stdout)
    for key in ("oiv_x_mps", "oiv_y_mps", "ora_x_g", "ora_y_g", "thiv_kmh", "asi"):
        assert run["criteria"][key] == pytest.approx(crit[key], rel=1e-12), key
    assert run["overall"]["mash"] == {"pass_above_preferred": "above preferred"}.get(
        crit["overall"]["mash"], crit["overall"]["mash"])
