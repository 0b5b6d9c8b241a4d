"""Batches: designs files, variants, ranking, and end to end on Dask (local, and a real `dask
scheduler` with `dask worker` processes on loopback: one module-scoped cluster that the tests
below grow from one worker to two)."""

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from benchmarks.loopback_dask import loopback_cluster
from pipeline.batch import (
    Design,
    design_from_dict,
    load_design,
    weighted_score,
)
from pipeline.cli import app
from pipeline.ranking import rerank
from plumbing.errors import InputError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def data_file(tmp_path):
    f = tmp_path / "pulse.csv"
    f.write_text("time_s,ax_g\n0,0\n0.001,1\n")
    return f


def base(data_file):
    return {"source": {"kind": "test_data", "file": str(data_file), "impact_speed_kmh": 50.0}}


def test_grid_and_list_make_variants(tmp_path, data_file):
    raw = {
        "batch": {"name": "b", "rank_by": "hic15"},
        "base": base(data_file),
        "variants": [{"name": "a", "criteria.cfc": 60}, {"name": "b", "criteria.cfc": 180}],
        "grid": {"occupant.restraint": ["none", "lap", "lap+torso"]},
    }
    d = design_from_dict(raw, tmp_path, "d.toml")
    assert len(d.variants) == 6  # 2 explicit x 3 grid points
    assert d.parameters == ["criteria.cfc", "occupant.restraint"]
    names = [v.name for v in d.variants]
    assert names[0] == "a [restraint=none]"
    assert len(set(v.key for v in d.variants)) == 6
    # run folders are unique even where names differ only in punctuation (a minus sign)
    seats = design_from_dict({"base": base(data_file), "grid": {"occupant.seat_offset_m": [
        [-0.04, 0.0, 0.0], [0.04, 0.0, 0.0]]}}, tmp_path, "s.toml")
    assert len({v.folder for v in seats.variants}) == 2
    only_grid = design_from_dict({"base": base(data_file), "grid": raw["grid"]}, tmp_path, "g.toml")
    assert [v.name for v in only_grid.variants] == [
        "restraint=none", "restraint=lap", "restraint=lap+torso"]


def test_variant_key_ignores_its_name_but_not_its_content(tmp_path, data_file):
    a = design_from_dict({"base": base(data_file), "variants": [{"name": "x", "criteria.cfc": 60}]},
                         tmp_path, "d")
    b = design_from_dict({"base": base(data_file), "variants": [{"name": "y", "criteria.cfc": 60}]},
                         tmp_path, "d")
    c = design_from_dict({"base": base(data_file), "variants": [{"name": "x", "criteria.cfc": 180}]},
                         tmp_path, "d")
    assert a.variants[0].key == b.variants[0].key != c.variants[0].key
    # the data file's bytes are part of the content: rewritten at the same path, the variant is new
    data_file.write_text("time_s,ax_g\n0,0\n0.001,3\n")
    d = design_from_dict({"base": base(data_file), "variants": [{"name": "x", "criteria.cfc": 60}]},
                         tmp_path, "d")
    assert d.variants[0].key != a.variants[0].key


def test_invalid_variant_is_kept_with_its_error(tmp_path, data_file):
    d = design_from_dict({"base": base(data_file),
                          "variants": [{"name": "bad", "occupant.restraint": "rope"},
                                       {"name": "good", "occupant.restraint": "lap"}]},
                         tmp_path, "d.toml")
    bad, good = d.variants
    assert good.error is None
    assert "occupant.restraint = 'rope' is not one of" in bad.error


@pytest.mark.parametrize(("raw", "with_base", "message"), [
    ({"grid": {"a": [1]}}, False, "missing base scenario"),
    ({"base": {}, "grid": {"a": [1]}}, False, "missing table [source]"),
    ({"bass": {}}, True, "unknown key 'bass'"),
    ({"batch": {"rank": "hic15"}, "grid": {"a": [1]}}, True, "unknown key batch.rank"),
    ({"batch": {"keep": "all"}, "grid": {"a": [1]}}, True, "batch.keep = 'all' is not one of"),
    ({"batch": {"rank_by": "score"}, "grid": {"a": [1]}}, True, "needs weights in [batch.score]"),
    ({"grid": {"occupant.restraint": "lap"}}, True, "grid.occupant.restraint = 'lap' expected a non-empty array"),
    ({}, True, "no variants"),
])
def test_bad_designs_are_one_line_errors(tmp_path, data_file, raw, with_base, message):
    if with_base:
        raw = {"base": base(data_file), **raw}
    with pytest.raises(InputError) as err:
        design_from_dict(raw, tmp_path, "d.toml")
    assert message in str(err.value) and "\n" not in str(err.value)


def test_base_from_file_resolves_its_paths_against_itself(tmp_path, data_file):
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "pulse.csv").write_text(data_file.read_text())
    (sub / "base.toml").write_text('[source]\nkind = "test_data"\nfile = "pulse.csv"\nimpact_speed_kmh = 50\n')
    (tmp_path / "d.toml").write_text('[batch]\nbase = "sub/base.toml"\n[grid]\n"criteria.cfc" = [60, 180]\n')
    d = load_design(tmp_path / "d.toml")
    assert d.base["source"]["file"] == str((sub / "pulse.csv").resolve())


def test_rank_ties_failures_and_score():
    design = Design(name="x", origin="x", base_dir=Path("."), base={"criteria": {"standards": ["mash"]}},
                    variants=[], parameters=[], rank_by="hic15")
    table = pd.DataFrame({
        "variant": ["a", "b", "c", "d", "e"],
        "status": ["ok", "ok", "failed", "ok", "ok"],
        "hic15": [300.0, 200.0, None, 300.0, 100.0],
    })
    ranked = rerank(table, design, {})
    assert list(ranked["variant"]) == ["e", "b", "a", "d", "c"]
    assert list(ranked["rank"].astype("object").where(ranked["rank"].notna(), None)) == [1, 2, 3, 3, None]
    assert list(ranked["tie"]) == [False, False, True, True, False]
    design.higher_is_better = True
    assert list(rerank(table, design, {})["variant"]) == ["a", "d", "b", "e", "c"]
    rows = [{"criterion": "hic15", "value": 350.0, "limit": 700.0},
            {"criterion": "oiv_x_mps", "value": 6.1, "limit": 12.2},
            {"criterion": "oiv_x_mps", "value": 6.1, "limit": 12.0}]  # a second standard's limit
    assert weighted_score(rows, {"hic15": 1.0, "oiv_x_mps": 2.0}) == pytest.approx(1.5)
    assert weighted_score(rows, {"asi": 1.0}) is None


# ---------------------------------------------------------------------------------------------
# End to end through the CLI, on Dask

EXAMPLE = ROOT / "examples" / "data" / "synthetic_2270p_guardrail_10khz.csv"
runner = CliRunner()


def test_variant_key_changes_with_the_stage_code(tmp_path, data_file, monkeypatch):
    """A restart after a code change must not keep stale results: the variant key holds the
    stage cache's code fingerprint (an edited stage module or package gives a new key)."""
    from pipeline import stages

    raw = {"base": base(data_file), "grid": {"occupant.restraint": ["none", "lap"]}}
    before = [v.key for v in design_from_dict(raw, tmp_path, "d.toml").variants]
    assert before == [v.key for v in design_from_dict(raw, tmp_path, "d.toml").variants]
    real = stages.code_fingerprint
    monkeypatch.setattr(stages, "code_fingerprint",
                        lambda rel: "edited" if rel == "occupant" else real(rel))
    after = [v.key for v in design_from_dict(raw, tmp_path, "d.toml").variants]
    assert len(set(before) | set(after)) == 4


def designs_file(tmp_path: Path, rank_by: str = "asi", broken: bool = True,
                 name: str = "designs.toml") -> Path:
    """Four variants of the synthetic record, one of which fails inside its worker (its data
    file has no usable columns); without `broken`, the three others."""
    (tmp_path / "broken.csv").write_text("time_s,nothing\n0,1\n0.001,2\n")
    path = tmp_path / name
    path.write_text(f"""
[batch]
name = "e2e"
rank_by = "{rank_by}"

[base.source]
kind = "test_data"
file = "{EXAMPLE}"

[base.occupant]
enabled = false

[base.criteria]
standards = ["mash", "en1317"]

[[variants]]
name = "cfc60 butterworth"
"criteria.cfc" = 60

[[variants]]
name = "cfc180 average"
"criteria.cfc" = 180
"criteria.asi_filter" = "average50"

[[variants]]
name = "cfc180 butterworth"
"criteria.cfc" = 180
""" + ("""
[[variants]]
name = "broken data"
"source.file" = "broken.csv"
""" if broken else ""))
    return path


@pytest.fixture(scope="module")
def local_batch(tmp_path_factory):
    """One local batch run (2 worker processes), shared by the tests below."""
    tmp = tmp_path_factory.mktemp("batch")
    designs = designs_file(tmp)
    out = tmp / "out"
    res = runner.invoke(app, ["batch", str(designs), "-o", str(out), "--workers", "2", "--no-cache"])
    assert res.exit_code == 0, res.output
    return designs, out, res.output


@pytest.mark.slow
def test_local_batch_records_the_failing_variant_and_ranks_the_rest(local_batch):
    designs, out, output = local_batch
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 4 and set(table["status"]) == {"ok", "failed"}
    failed = table[table["status"] == "failed"].iloc[0]
    assert failed["variant"] == "broken data" and "broken.csv" in failed["error"]
    ok = table[table["status"] == "ok"]
    assert ok["asi"].is_monotonic_increasing
    # CFC 60 and CFC 180 before ASI's own 13 Hz filter give ASIs within 0.005 of each other:
    # the same to the 0.01 a summary sheet prints, so they tie (pipeline.ranking)
    asi = ok["asi"].to_list()
    assert asi[2] - asi[1] <= 0.005 < asi[1] - asi[0]
    assert list(ok["rank"]) == [1, 2, 2] and list(ok["tie"]) == [False, True, True]
    assert "failed: " in output and "broken data" in output
    assert pd.read_parquet(out / "results.parquet")["variant"].tolist() == table["variant"].tolist()
    # self-contained, every figure drawn (on the workers): one against each of the two
    # parameters, the best and the worst variant's traces
    report = (out / "report.html").read_text()
    assert report.count("<img src='data:image/png;base64,") == 3
    assert re.findall("<h2>([^<]*)</h2>", report) == ["Against cfc", "Against asi filter",
                                                      "Best and worst variant"]
    assert not list(out.glob("*.png"))
    assert len(list((out / "runs").iterdir())) == 3  # one run folder per successful variant
    for run in (out / "runs").iterdir():
        assert {"summary.json", "timeseries.parquet", "scenario.toml"} <= {p.name for p in run.iterdir()}
    # every variant that reached a worker (the failing one too) records where and how long it
    # ran: the thread's CPU time cannot exceed its wall time (what bench_pipeline reads)
    records = [json.loads(p.read_text()) for p in (out / "variants").glob("*.json")]
    assert len(records) == 4
    for rec in records:
        pid = rec["worker"].rsplit(":", 1)[1]
        assert pid.isdigit() and int(pid) != os.getpid()  # a worker process, not this one
        assert 0 < rec["cpu_s"] <= rec["wall_s"] + 0.02
        assert abs(rec["started_unix_s"] - time.time()) < 3600


@pytest.mark.slow
def test_restarted_batch_skips_what_is_done_and_loses_nothing(local_batch, tmp_path):
    """Interrupted: one result lost (as if its worker was killed). A restart runs only that one
    (and retries the failed one), keeping every other result as it was."""
    designs, out0, _ = local_batch
    out = tmp_path / "out"
    shutil.copytree(out0, out)
    table = pd.read_csv(out / "results.csv")
    lost = table[table["status"] == "ok"].iloc[1]
    (out / "variants" / f"{lost['key']}.json").unlink()
    kept = {p.name: p.stat().st_mtime_ns for p in (out / "variants").glob("*.json")}
    # as a user runs it: a real subprocess of the console script
    proc = subprocess.run(
        [str(Path(sys.executable).parent / "roadside"), "batch", str(designs), "-o", str(out),
         "--workers", "1", "--no-cache", "--json"],
        capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    # the done variants' result files were not rewritten (nothing re-ran them), the failed one was
    failed_file = f"{table.loc[table['status'] == 'failed', 'key'].iloc[0]}.json"
    after = {p.name: p.stat().st_mtime_ns for p in (out / "variants").glob("*.json")}
    assert {k: v for k, v in after.items() if k in kept and k != failed_file} == {
        k: v for k, v in kept.items() if k != failed_file}
    assert after[failed_file] != kept[failed_file] and f"{lost['key']}.json" in after
    assert sorted(summary["ran"]) == sorted([lost["variant"], "broken data"])
    assert sorted(summary["skipped"]) == sorted(set(table.loc[table["status"] == "ok", "variant"])
                                                - {lost["variant"]})
    again = pd.read_csv(out / "results.csv")
    pd.testing.assert_frame_equal(again.drop(columns=["wall_s"]), table.drop(columns=["wall_s"]))


@pytest.fixture(scope="module")
def loopback(tmp_path_factory):
    """A real `dask scheduler` and one `dask worker` process on loopback
    (benchmarks/loopback_dask.py), shared by the cluster tests of this module (each process
    paying Python, Dask and engine start-up once); stopped when the module ends."""
    with loopback_cluster(tmp_path_factory.mktemp("dask"), ROOT, workers=1) as cluster:
        yield cluster


def cluster_workers(cluster) -> int:
    return len(cluster.procs) - 1  # the scheduler is the first process


def batch_json(designs: Path, out: Path, *options: str) -> dict:
    """`roadside batch ... --no-cache --json` in this process (the variants run in worker
    processes: the local batch's or the cluster's; the console script as a real subprocess is
    test_restarted_batch_skips_what_is_done_and_loses_nothing)."""
    res = runner.invoke(app, ["batch", str(designs), "-o", str(out), "--no-cache", "--json",
                              *options], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def cluster_table(out: Path) -> pd.DataFrame:
    """results.csv without what depends on where and how fast a variant ran."""
    return pd.read_csv(out / "results.csv").drop(columns=["wall_s", "run_folder"])


def worker_pids(out: Path) -> set[int]:
    return {int(json.loads(p.read_text())["worker"].rsplit(":", 1)[1])
            for p in (out / "variants").glob("*.json")}


def cluster_pids(address: str) -> set[int]:
    from dask.distributed import Client

    with Client(address, timeout="5s") as client:
        return set(client.run(os.getpid).values())


@pytest.mark.slow
def test_batch_on_one_then_two_loopback_workers_gives_the_local_results(local_batch, tmp_path,
                                                                        loopback):
    """`roadside batch --scheduler` with one worker, then with two, on the local batch's design
    (the synthetic record, one variant failing inside its worker): the results are those of
    the local batch and of the variants run one after another in this process, to 1e-12. How
    much faster two workers are is a benchmark's figure (benchmarks/bench_batch_scaling.py, on
    pybullet impacts), not asserted here."""
    assert cluster_workers(loopback) == 1, "this test runs first on the module's cluster"
    from pipeline.batch import run_variant

    designs, local_out, _ = local_batch
    expected = cluster_table(local_out)
    assert list(expected["status"]).count("ok") == 3

    # the variants one after another in this process: the same status and criteria to 1e-12
    design = load_design(designs)
    by_name = expected.set_index("variant")
    compared = 0
    for v in design.variants:
        record = run_variant(v.raw, design.keep, None)
        assert record["status"] == by_name.loc[v.name, "status"], record["error"]
        for name, value in record.get("criteria", {}).items():
            if isinstance(value, float) and name in by_name.columns:
                assert by_name.loc[v.name, name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
                compared += 1
    assert compared >= 3 * 6  # the OIVs, ORAs, THIV and ASI of each finished variant at least

    one = batch_json(designs, tmp_path / "one", "--scheduler", loopback.address)
    one_pids = cluster_pids(loopback.address)
    loopback.add_worker()
    two = batch_json(designs, tmp_path / "two", "--scheduler", loopback.address)
    two_pids = cluster_pids(loopback.address)
    for run, out, pids in ((one, "one", one_pids), (two, "two", two_pids)):
        assert run["failed"] == 1 and sorted(run["ran"]) == sorted(expected["variant"])
        # run by that cluster's worker processes, not by a stand-in local cluster
        assert worker_pids(tmp_path / out) <= pids
        pd.testing.assert_frame_equal(cluster_table(tmp_path / out), expected, check_exact=False,
                                      rtol=1e-12, atol=0.0)
    assert len(one_pids) == 1 and len(two_pids) == 2 and one_pids < two_pids


def _finished_variant_tasks(address: str) -> int:
    """How many `roadside-variant` tasks the scheduler has put in memory since it started (a
    TaskPrefix's state_counts accumulate)."""
    from dask.distributed import Client

    with Client(address, timeout="5s") as client:
        return client.run_on_scheduler(lambda dask_scheduler: dict(
            dask_scheduler.task_prefixes["roadside-variant"].state_counts).get("memory", 0)
            if "roadside-variant" in dask_scheduler.task_prefixes else 0)


@pytest.mark.slow
def test_batch_on_a_real_dask_scheduler_gives_the_local_table(local_batch, tmp_path, loopback):
    designs, local_out, local_output = local_batch
    while cluster_workers(loopback) < 2:
        loopback.add_worker()
    before = _finished_variant_tasks(loopback.address)
    remote = runner.invoke(app, ["batch", str(designs), "-o", str(tmp_path / "remote"),
                                 "--scheduler", loopback.address, "--no-cache"])
    assert remote.exit_code == 0, remote.output
    # the variants ran on that scheduler's workers (not on a stand-in local cluster): its task
    # prefix counts every variant task that finished there
    finished = _finished_variant_tasks(loopback.address) - before
    assert finished == 4, finished  # 3 ok + the one that fails inside its worker
    ranked = [line for line in local_output.splitlines() if line.strip()][:-1]
    assert [line for line in remote.output.splitlines() if line.strip()][:-1] == ranked
    a = pd.read_csv(local_out / "results.csv").drop(columns=["wall_s"])
    b = pd.read_csv(tmp_path / "remote" / "results.csv").drop(columns=["wall_s"])
    pd.testing.assert_frame_equal(a, b)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_unreachable_scheduler_is_a_clear_error_and_creates_nothing(tmp_path):
    """Nobody at the address: one line, exit 1 (a failed run, not bad input), no batch folder;
    with --fresh an existing folder's results survive. A malformed address is bad input, exit 2."""
    designs = designs_file(tmp_path)
    port = free_port()
    res = runner.invoke(app, ["batch", str(designs), "-o", str(tmp_path / "x"), "--no-cache",
                              "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout", "1"])
    assert res.exit_code == 1
    assert "cannot connect" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()
    kept = tmp_path / "kept" / "variants" / "abc.json"
    kept.parent.mkdir(parents=True)
    kept.write_text("{}")
    res = runner.invoke(app, ["batch", str(designs), "-o", str(tmp_path / "kept"), "--fresh",
                              "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout", "1"])
    assert res.exit_code == 1 and kept.exists()
    res = runner.invoke(app, ["batch", str(designs), "-o", str(tmp_path / "y"),
                              "--scheduler", "localhost-no-port"])
    assert res.exit_code == 2 and "is not a Dask address" in res.stderr
    assert not (tmp_path / "y").exists()


def test_bad_designs_file_is_one_line_and_writes_nothing(tmp_path, data_file):
    designs = tmp_path / "d.toml"
    designs.write_text(f'[base.source]\nkind = "test_data"\nfile = "{data_file}"\n[grid]\n"criteria.cfc" = 60\n')
    res = runner.invoke(app, ["batch", str(designs), "-o", str(tmp_path / "out")])
    assert res.exit_code == 2
    assert res.stderr.strip().count("\n") == 0 and "grid.criteria.cfc = 60" in res.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_batch_interrupted_mid_way_keeps_what_finished_and_resumes(tmp_path, loopback):
    """Ctrl-C in the client after the first result: that result is on disk (written before
    anything else happens), nothing else claims to be done, and the restart runs the rest.
    On the module's loopback cluster."""
    from pipeline.batch import run_batch

    design = load_design(designs_file(tmp_path))
    out = tmp_path / "out"
    finished = []

    def interrupt_after_first(variant, record):
        finished.append((variant.name, record["status"]))
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_batch(design, out, scheduler=loopback.address, cache_dir=None,
                  on_result=interrupt_after_first)
    stored = [json.loads(p.read_text()) for p in (out / "variants").glob("*.json")]
    assert [(r["name"], r["status"]) for r in stored] == finished
    assert not (out / "results.csv").exists()
    again = run_batch(design, out, scheduler=loopback.address, cache_dir=None)
    done_before = [name for name, status in finished if status == "ok"]
    assert again.skipped == done_before
    assert sorted(again.ran + again.skipped) == sorted(v.name for v in design.variants)
    assert (again.table["status"] == "ok").sum() == 3
    # the Python API ranks as the CLI does: verdict columns, errors last and unranked
    assert "n_failed_criteria" in again.table.columns
    assert again.table["variant"].iloc[-1] == "broken data" and again.table["rank"].isna().iloc[-1]
    assert list(pd.read_csv(out / "results.csv")["variant"]) == list(again.table["variant"])


@pytest.mark.slow
def test_unknown_rank_by_is_named_and_the_variants_left_unranked(local_batch, tmp_path):
    """A hardware.* / occupant.* rank_by column is checked against what the variants produced
    (those depend on the hardware and restraints; a criterion name is checked before the batch,
    tests/pipeline/test_bad_input_cli.py): one line naming the design file, and the finished
    variants are not rerun. The design is the local batch's without its failing variant, so
    every variant is finished and none runs."""
    _, out0, _ = local_batch
    out = tmp_path / "out"
    shutil.copytree(out0, out)
    typo = designs_file(tmp_path, rank_by="occupant.head_peak_gee", broken=False, name="typo.toml")
    kept = {p.name: p.read_bytes() for p in (out / "variants").glob("*.json")}
    res = runner.invoke(app, ["batch", str(typo), "-o", str(out), "--workers", "1", "--no-cache",
                              "--json"])
    assert res.exit_code == 0, res.output
    assert (f"{typo}: batch.rank_by = 'occupant.head_peak_gee' is not a value any variant "
            "produced") in res.stderr
    summary = json.loads(res.stdout)
    assert summary["ran"] == [] and len(summary["skipped"]) == 3
    assert {p.name: p.read_bytes() for p in (out / "variants").glob("*.json")} == kept
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 3 and table["rank"].isna().all() and (table["status"] == "ok").all()


@pytest.mark.slow
def test_batch_report_plots_by_the_other_parameter_and_shows_the_key_columns(tmp_path, data_file):
    """Plots against each parameter: x labelled with the parameter in words and its unit, one
    colour and marker per value of the other grid parameter; the HTML table holds the key
    columns in words (a verdict column per selected standard) and the figures are embedded."""
    from pipeline.batch import BatchOutcome
    from pipeline.batch_figures import plot_against_parameters
    from pipeline.batch_report import write_batch_report

    raw = {"batch": {"name": "r", "rank_by": "score", "score": {"asi": 1.0}},
           "base": base(data_file),
           "grid": {"source.impact_speed_kmh": [60.0, 80.0, 100.0],
                    "occupant.restraint": ["none", "lap"]}}
    design = design_from_dict(raw, tmp_path, "d.toml")
    rows = []
    for i, v in enumerate(design.variants):
        speed, restraint = v.params["source.impact_speed_kmh"], v.params["occupant.restraint"]
        failed = i == 5
        rows.append({"rank": None if failed else i + 1, "tie": False, "variant": v.name,
                     "key": v.key, "status": "failed" if failed else "ok",
                     "error": "SimulationError: unstable" if failed else None,
                     "source.impact_speed_kmh": speed, "occupant.restraint": restraint,
                     "asi": speed / 100 + (0.2 if restraint == "lap" else 0.0),
                     "asi_butterworth13": speed / 100 + (0.2 if restraint == "lap" else 0.0),
                     "hic15": speed * (2.0 if restraint == "lap" else 1.0), "ora_x_g": speed / 10,
                     "verdict_mash": "pass", "verdict_nchrp350": "pass", "verdict_en1317": "pass",
                     "verdict_occupant": "pass", "score": speed / 100, "wall_s": 1.0,
                     "run_folder": None})
    table = pd.DataFrame(rows)
    figures = dict(plot_against_parameters(table, design.parameters, ["asi", "hic15", "ora_x_g"]))
    speed_panels = [ax for ax in figures["source.impact_speed_kmh"].axes if ax.get_visible()]
    assert {ax.get_xlabel() for ax in speed_panels} == {"impact speed (km/h)"}
    for ax in speed_panels:  # one series per restraint, each its own colour and marker
        assert [ln.get_label() for ln in ax.lines] == ["none", "lap"]
        assert len({ln.get_color() for ln in ax.lines}) == 2 and len({ln.get_marker() for ln in ax.lines}) == 2
    # titles wrap to their panel's width
    assert {" ".join(ax.get_title().split()) for ax in speed_panels} == {"acceleration severity index (ASI)",
                                                        "head injury criterion HIC15",
                                                        "longitudinal ridedown acceleration (ORA x, 10 ms average) (g)"}
    restraint_panels = [ax for ax in figures["occupant.restraint"].axes if ax.get_visible()]
    assert {ax.get_xlabel() for ax in restraint_panels} == {"restraint"}
    assert all([ln.get_label() for ln in ax.lines] == ["60", "80", "100"] for ax in restraint_panels)
    report = write_batch_report(BatchOutcome(design, table, tmp_path, [], [], 0.0))
    text = report.read_text()
    header = text[text.index("<thead>"):text.index("</thead>")]
    columns = [h.split("</th>")[0] for h in header.split("<th>")[1:]]
    assert columns[:5] == ["rank", "variant", "impact speed (km/h)", "restraint", "weighted score"]
    assert columns[-6:] == ["MASH", "NCHRP 350", "EN 1317", "occupant",
                            "failed criteria", "status"]
    assert "acceleration severity index (ASI)" in columns
    assert "wall_s" not in text and "verdict_mash" not in text and "asi_butterworth13" not in text
    assert text.count("<img src='data:image/png;base64,") == 2  # one figure per parameter
    assert "failed: SimulationError: unstable" in text
    assert "Weighted score</b> = 1 × acceleration severity index (ASI)" in text
    assert "results.csv" in text


def test_a_design_with_the_deflecting_chest_warns_naming_its_variants(tmp_path):
    """`roadside batch` warns once per warning, naming the variants with the opt-in deflecting
    chest; a design on the default rigid chest (or with the occupant off) has no warning."""
    from pipeline.batch import load_design
    from pipeline.chest_words import DEFLECTING_CHEST_WARNING
    from pipeline.cli.batch import design_warnings

    data = Path(__file__).resolve().parents[2] / "examples" / "data" / "synthetic_2270p_guardrail_10khz.csv"

    def design(occupant: str, grid: str):
        path = tmp_path / "d.toml"
        path.write_text(f'[batch]\nname = "d"\n[base.source]\nkind = "test_data"\nfile = "{data}"\n'
                        f'[base.occupant]\n{occupant}\n[grid]\n{grid}\n')
        return load_design(path)

    mixed = design("", '"occupant.chest" = ["rigid", "deflecting"]')
    warnings = design_warnings(mixed)
    assert len(warnings) == 1 and warnings[0].startswith(DEFLECTING_CHEST_WARNING)
    deflecting = [v.name for v in mixed.variants if "deflecting" in v.name]
    assert deflecting and warnings[0].endswith(f"(variants: {', '.join(deflecting)})")
    assert design_warnings(design("", '"occupant.restraint" = ["none", "lap"]')) == []
    assert design_warnings(design('enabled = false\nchest = "deflecting"',
                                  '"occupant.restraint" = ["none", "lap"]')) == []


@pytest.mark.slow
def test_the_report_drawn_on_the_workers_is_the_one_drawn_here(local_batch, tmp_path):
    """pipeline.batch.draw_on: every figure of the report is a task on the cluster (none drawn
    in the client), and the report is the same bytes as the one drawn in this process."""
    from dask.distributed import Client, LocalCluster, get_task_stream

    from pipeline.batch import BatchOutcome, draw_on, gather
    from pipeline.batch_report import draw_here, write_batch_report

    designs, out0, _ = local_batch
    design = load_design(designs)
    outcome = BatchOutcome(design, gather(design, out0), tmp_path, [], [], 0.0)
    shutil.copytree(out0 / "runs", tmp_path / "runs")  # the traces' run folders
    here = write_batch_report(outcome, draw_here).read_bytes()
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0",
                      silence_logs=40) as cluster, Client(cluster) as client:
        with get_task_stream(client) as stream:
            there = write_batch_report(outcome, draw_on(client)).read_bytes()
    assert there == here
    # a task a job: one a parameter (the failing variant's source.file too, one value in the
    # variants that ran: no figure) and the traces
    assert len(design.parameters) == 3
    assert len([t for t in stream.data if t["key"].startswith("render_figure-")]) == 4
