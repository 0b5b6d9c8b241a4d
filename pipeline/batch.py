"""Batches: one base scenario, many variants, run on Dask and ranked.

Designs file (TOML)::

    [batch]
    name = "restraints"             # default: the file's stem
    base = "scenario.toml"          # a base scenario file, or give it inline as [base]
    rank_by = "hic15"               # a key of summary.json "criteria" or "score" (pipeline.rank_keys)
    higher_is_better = false        # for rank_by (default: lower values rank first)
    keep = "timeseries"             # per-variant run folder: "none", "timeseries" or "full"

    [batch.score]                   # used when rank_by = "score": sum of w * value / limit
    hic15 = 1.0                     # the limit is that of the first standard in
    oiv_x_mps = 0.5                 # criteria.standards that states one for the criterion

    [base]                          # inline base scenario (same tables as a scenario file)
    source = { kind = "test_data", file = "data/pulse.csv" }

    [[variants]]                    # explicit variants: dotted keys into the scenario
    name = "no belt"
    "occupant.restraint" = "none"

    [grid]                          # every combination of these values
    "occupant.restraint" = ["none", "lap", "lap+torso"]
    "source.overrides.barrels.mass_kg" = [200, 400]

With only `variants` or only `grid`, those are the variants; with both, every explicit variant is
combined with every grid point. Relative paths resolve against the designs file.

Execution: a `dask.distributed.Client`, either on a `LocalCluster` of worker processes or on an
existing scheduler (`--scheduler tcp://host:port`); the same code path either way. The variants
are submitted dearest first by their estimated CPU time (pipeline.batch_estimate). A variant's
worker runs the pipeline into a local temporary folder and returns the files; the client writes
`variants/<hash>.json` (the variant's result, atomically) and `runs/<name>/` as each completes.
A variant that fails is recorded with its error; the others carry on. Started again, a batch
skips the variants whose result file says "ok" (by content hash of the resolved scenario and
of its test-data file), and
retries the failed ones (a failure may have been a lost worker).
Workers need the test-data files at the same paths (a shared file system) on a real cluster.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import itertools
import json
import os
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.rank_keys import check_rank_by
from pipeline.ranking import rerank
from pipeline.runfolder import atomic_folder
from pipeline.scenario import (
    Scenario,
    content_hash,
    flatten,
    read_toml,
    scenario_from_dict,
    set_dotted,
)
from plumbing.atomic import write_atomic
from plumbing.errors import InputError, SimulationError
from plumbing.jsonable import to_json

BATCH_KEYS = ("name", "base", "rank_by", "higher_is_better", "keep", "score")
TOP_KEYS = ("batch", "base", "variants", "grid")
KEEP = ("none", "timeseries", "full")


@dataclass(frozen=True)
class Variant:
    """One variant: its name, the dotted-key values that make it, the resolved scenario dict
    (or the error that made it invalid), its content hash and its run folder's name under runs/
    (unique within the design: names that differ only in punctuation, [-0.04,0,0] and
    [0.04,0,0], would otherwise share one)."""

    name: str
    params: dict[str, Any]
    raw: dict[str, Any]
    key: str
    error: str | None = None
    folder: str = ""


@dataclass
class Design:
    name: str
    origin: str
    base_dir: Path
    base: dict[str, Any]
    variants: list[Variant]
    parameters: list[str]
    rank_by: str = "hic15"
    higher_is_better: bool = False
    keep: str = "timeseries"
    score: dict[str, float] = field(default_factory=dict)


def load_design(path: str | Path) -> Design:
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: designs file not found")
    return design_from_dict(read_toml(path), base_dir=path.resolve().parent, origin=str(path))


def design_from_dict(raw: dict[str, Any], base_dir: Path, origin: str) -> Design:
    def fail(msg: str) -> InputError:
        return InputError(f"{origin}: {msg}")

    for key in raw:
        if key not in TOP_KEYS:
            raise fail(f"unknown key {key!r} (expected one of: {', '.join(TOP_KEYS)})")
    batch = raw.get("batch", {})
    if not isinstance(batch, dict):
        raise fail("batch must be a table [batch]")
    for key in batch:
        if key not in BATCH_KEYS:
            raise fail(f"unknown key batch.{key} (expected one of: {', '.join(BATCH_KEYS)})")
    if "base" in batch and "base" in raw:
        raise fail("give the base scenario either as batch.base (a file) or as [base], not both")
    if "base" in batch:
        if not isinstance(batch["base"], str):
            raise fail(f"batch.base = {batch['base']!r} expected a path to a scenario file")
        base_file = (base_dir / batch["base"]).resolve()
        if not base_file.is_file():
            raise fail(f"batch.base = {batch['base']!r} not found (looked for {base_file})")
        base = read_toml(base_file)
        base_dir_for_base = base_file.parent
    elif "base" in raw:
        base = raw["base"]
        base_dir_for_base = base_dir
    else:
        raise fail("missing base scenario (batch.base = \"file.toml\" or a [base] table)")
    # resolve the base's relative paths now, so variants (resolved against the designs file)
    # and the base agree whichever file they came from
    base = _derive_per_variant(base, scenario_from_dict(base, base_dir_for_base,
                                                         origin=f"{origin} [base]").resolved)

    keep = batch.get("keep", "timeseries")
    if keep not in KEEP:
        raise fail(f"batch.keep = {keep!r} is not one of: {', '.join(KEEP)}")
    rank_by = batch.get("rank_by", "hic15")
    if not isinstance(rank_by, str):
        raise fail(f"batch.rank_by = {rank_by!r} expected a criterion name or \"score\"")
    higher = batch.get("higher_is_better", False)
    if not isinstance(higher, bool):
        raise fail(f"batch.higher_is_better = {higher!r} expected true or false")
    score = batch.get("score", {})
    if not isinstance(score, dict) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in score.values()
    ):
        raise fail(f"batch.score = {score!r} expected a table of criterion = weight")
    if rank_by == "score" and not score:
        raise fail("batch.rank_by = \"score\" needs weights in [batch.score]")
    # a misspelt criterion would be found only after every variant ran: refused now
    check_rank_by(origin, rank_by, score, base["criteria"]["standards"])

    explicit = raw.get("variants", [])
    if not isinstance(explicit, list) or not all(isinstance(v, dict) for v in explicit):
        raise fail("variants must be an array of tables [[variants]]")
    grid = raw.get("grid", {})
    if not isinstance(grid, dict):
        raise fail("grid must be a table [grid] of dotted key = [values]")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise fail(f"grid.{key} = {values!r} expected a non-empty array of values")

    explicit_sets = [({k: v for k, v in e.items() if k != "name"}, e.get("name")) for e in explicit]
    grid_keys = list(grid)
    grid_sets = [dict(zip(grid_keys, combo, strict=True))
                 for combo in itertools.product(*grid.values())] if grid else []
    if explicit_sets and grid_sets:
        sets = [({**e, **g}, name) for e, name in explicit_sets for g in grid_sets]
    elif explicit_sets:
        sets = explicit_sets
    elif grid_sets:
        sets = [(g, None) for g in grid_sets]
    else:
        raise fail("no variants: give [[variants]] and/or a [grid]")
    parameters = list(dict.fromkeys([k for params, _ in sets for k in params]))

    short = short_names(parameters)
    variants, names, folders = [], set(), set()
    for i, (params, name) in enumerate(sets):
        if name is not None and not isinstance(name, str):
            raise fail(f"variants[{i}].name = {name!r} expected a string")
        label = name or ", ".join(f"{short[k]}={_show(v)}" for k, v in params.items()) or f"variant {i}"
        if name and len(sets) > len(explicit_sets):  # explicit x grid: say which grid point
            grid_part = ", ".join(f"{short[k]}={_show(params[k])}" for k in grid_keys)
            label = f"{name} [{grid_part}]"
        if label in names:
            raise fail(f"variant name {label!r} is given twice (variants[{i}]); each variant needs its own name")
        names.add(label)
        folder = stem = _slug(label)
        n = 1
        while folder in folders:
            n += 1
            folder = f"{stem}-{n}"
        folders.add(folder)
        variants.append(replace(make_variant(label, params, base, base_dir, origin), folder=folder))
    return Design(
        name=batch.get("name") or Path(origin).stem, origin=origin, base_dir=base_dir, base=base,
        variants=variants, parameters=parameters, rank_by=rank_by, higher_is_better=higher,
        keep=keep, score={k: float(v) for k, v in score.items()},
    )


def _derive_per_variant(raw: dict[str, Any], resolved: dict[str, Any]) -> dict[str, Any]:
    """The resolved base with the defaults that follow other keys left unresolved, so that
    each variant derives its own: the impact vehicle from the test preset (when the base names
    none) and `occupant.interior = "auto"` from the vehicle. A variant over `source.test` or
    `source.vehicle` would otherwise keep the base's pickup and seat its driver in the pickup's
    interior."""
    out = copy.deepcopy(resolved)
    src = raw.get("source") if isinstance(raw.get("source"), dict) else {}
    if out["source"].get("kind") == "impact" and not src.get("vehicle"):
        out["source"]["vehicle"] = ""
    occ = raw.get("occupant") if isinstance(raw.get("occupant"), dict) else {}
    if occ.get("interior", "auto") == "auto":
        out["occupant"]["interior"] = "auto"
    return out


def short_names(keys: list[str]) -> dict[str, str]:
    """Dotted keys shortened to their last part where that stays unambiguous (for labels)."""
    last = [k.rsplit(".", 1)[-1] for k in keys]
    return {k: (s if last.count(s) == 1 else k) for k, s in zip(keys, last, strict=True)}


def _show(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ",".join(_show(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


def make_variant(name: str, params: dict[str, Any], base: dict, base_dir: Path, origin: str) -> Variant:
    raw = copy.deepcopy(base)
    try:
        for key, value in params.items():
            set_dotted(raw, key, value)
        if "scenario" in raw:
            raw["scenario"]["name"] = _slug(name)
        scenario = scenario_from_dict(raw, base_dir, origin=f"{origin} variant {name!r}")
    except InputError as exc:
        return Variant(name, params, raw, content_hash({"invalid": raw}), error=str(exc))
    resolved = scenario.resolved
    # the key leaves out the [scenario] name/description: renaming a variant does not rerun it;
    # it holds the bytes of the files the stages read (test data; a vehicle, hardware, body or
    # interior .toml of the user's), so a file rewritten at the same path does, and the
    # stages' code fingerprint, so a restart after a code change does not keep stale results
    keyed = {k: v for k, v in resolved.items() if k != "scenario"}
    keyed["code"] = code_version()
    keyed["input_files_sha256"] = [_data_hash(p) for p in _input_files(scenario)]
    return Variant(name, params, resolved, content_hash(keyed))


def _input_files(scenario: Scenario) -> list[Path]:
    """The files whose bytes the stages' keys hold (pipeline.stages.STAGES' `files`)."""
    from pipeline import stages

    return [Path(p) for stage in stages.STAGES for p in stage.files(scenario)]


# what turns the stages' artifacts into the summary a variant's result is read from, and into
# the run-folder files it keeps (timeseries.parquet, scenario.toml)
RUN_CODE = ("pipeline/run.py", "pipeline/results.py", "pipeline/timeseries.py",
            "pipeline/toml_text.py")


def code_version() -> str:
    """The code fingerprint of every stage (pipeline.stages.code_fingerprint over the packages
    and engine modules each stage's cache key covers) and of RUN_CODE."""
    from pipeline import stages

    parts = sorted({c for stage in stages.STAGES for c in stage.code} | set(RUN_CODE))
    return content_hash({c: stages.code_fingerprint(c) for c in parts})


def _data_hash(path: Path) -> str:
    """Hash of a data file (or ISO-MME folder), once per version of it for all the variants."""
    stat = path.stat()
    return _version_hash(str(path), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=64)
def _version_hash(path: str, mtime_ns: int, size: int) -> str:
    from pipeline.stages import file_hash

    return file_hash(Path(path))


def _slug(name: str) -> str:
    keep = "".join(c if c.isalnum() or c in "-_." else "-" for c in name)
    return "-".join(part for part in keep.split("-") if part)[:80] or "variant"


# --------------------------------------------------------------------------------------------
# One variant on a worker


def run_variant(raw: dict[str, Any], keep: str, cache_dir: str | None) -> dict[str, Any]:
    """Run one resolved scenario; return its result and its run-folder files (bytes).

    Runs on a Dask worker. Never raises: a failure comes back as status "failed" with the error.
    """
    from pipeline.run import execute
    from pipeline.stages import StageCache

    t0 = time.perf_counter()
    timing = {"started_unix_s": time.time(), "cpu0": time.thread_time()}
    raw = copy.deepcopy(raw)
    if keep != "full":
        raw.setdefault("outputs", {}).update({"recording": False, "report": False})
    if keep == "none":
        raw["outputs"]["timeseries"] = False
    try:
        scenario = scenario_from_dict(raw, Path.cwd(), origin=f"variant {raw['scenario']['name']!r}")
        with tempfile.TemporaryDirectory(prefix="roadside-variant-") as tmp:
            folder = Path(tmp) / "run"
            outcome = execute(scenario, folder if keep != "none" else None,
                              StageCache(Path(cache_dir) if cache_dir else None))
            files = {}
            if keep != "none":
                files = {str(p.relative_to(folder)): p.read_bytes()
                         for p in sorted(folder.rglob("*")) if p.is_file()}
        summary = outcome.summary
        return {"status": "ok", "error": None, "criteria": summary["criteria"],
                "overall": summary["overall"], "table": summary["table"],
                "hardware": summary["hardware"], "occupant": summary["occupant"],
                **_timing(t0, timing), "files": files}
    except (InputError, SimulationError) as exc:
        return _failed(exc, t0, timing)
    except Exception as exc:  # a bug must not stop the batch; keep the traceback for the report
        return _failed(exc, t0, timing, traceback.format_exc(limit=8))


def _timing(t0: float, timing: dict[str, float]) -> dict[str, Any]:
    """A variant's wall time, the CPU time of the thread that ran it (wall - cpu is time spent
    waiting: for the GIL, for a core), when it started and which process ran it (what
    benchmarks/bench_pipeline.py reads to split a batch's time into start-up, work and tail)."""
    return {"wall_s": time.perf_counter() - t0, "cpu_s": time.thread_time() - timing["cpu0"],
            "started_unix_s": timing["started_unix_s"],
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _failed(exc: BaseException, t0: float, timing: dict[str, float],
            trace: str | None = None) -> dict[str, Any]:
    return {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "traceback": trace,
            **_timing(t0, timing), "files": {}}


# --------------------------------------------------------------------------------------------
# The batch on Dask


@dataclass
class BatchOutcome:
    design: Design
    table: pd.DataFrame
    out_dir: Path
    ran: list[str]
    skipped: list[str]
    wall_s: float
    # seconds from the start of run_batch: "client_ready" (cluster started or scheduler
    # reached), "last_result" (the last variant back), "report" (report.html written),
    # "closed" (cluster shut down)
    phases: dict[str, float] = field(default_factory=dict)
    report: Path | None = None  # report.html, when run_batch wrote it


def result_file(out_dir: Path, variant: Variant) -> Path:
    return out_dir / "variants" / f"{variant.key}.json"


def load_result(out_dir: Path, variant: Variant) -> dict[str, Any] | None:
    path = result_file(out_dir, variant)
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


# Dask settings for the LocalCluster's workers. A variant is one long task holding the GIL
# (pybullet's stepSimulation does not release it), and every wake-up of a worker's event-loop
# thread takes the GIL from it and a core from the other worker: the statistical profiler
# samples every 10 ms, the event-loop health tick runs every 20 ms, the memory monitor every
# 100 ms and the system monitor every 500 ms by default. Measured on this 2-core machine, an
# idle worker's event-loop thread used 36 ms of CPU per second with the defaults, 11 ms/s
# without the profiler and with a 1 s tick, 4 ms/s with the memory monitor at 1 s and the system
# monitor at 5 s as well (what remains: the 0.5 s heartbeat and the 1 s find-missing check);
# a sand-barrel variant's own thread time fell from 3.2-3.4 s to 2.9-3.0 s with the first two.
# A worker still notices within 1 s that it is over its memory limit (spill / pause) and the
# nanny restarts one over 95 % within 1 s; only the dashboard's plots get coarser.
LOCAL_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
}
# On Linux the nannies fork their workers from this process rather than spawn fresh
# interpreters: a forked worker starts with Python, Dask, numpy, pandas and the pipeline already
# imported (what a spawned one spends ~0.45 s on before its first variant) and stops in
# milliseconds (0.25 s for a spawned one), measured on 2 cores. Only when this process runs no
# Python thread but the main one: the CLI (its progress bar starts from run_batch's on_ready,
# after the fork); a notebook kernel or a threaded application gets spawned workers. Then the
# only threads at the fork are Dask's own (event loop, process watchers; Dask offers "fork" as
# a setting) and native pools with fork handlers (OpenBLAS). Variants run in the workers only,
# so no pybullet physics client is forked (reading an impact design
# imports the pybullet module, which then comes along unused). Not on macOS, where forking a
# threaded process is unsafe.


def _worker_start_method() -> str:
    return "fork" if sys.platform == "linux" and threading.active_count() == 1 else "spawn"


def make_client(workers: int, scheduler: str | None, timeout_s: float = 10.0):
    """A distributed Client: on an existing scheduler, or on a LocalCluster of processes."""
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        # a malformed address is bad input (exit 2); a well-formed one nobody answers at is a
        # failed run, not bad input (exit 1): the same command works once the scheduler is up
        try:
            return Client(scheduler, timeout=f"{timeout_s}s"), None
        except ValueError as exc:
            raise InputError(f"--scheduler {scheduler!r} is not a Dask address ({exc})") from None
        except OSError as exc:
            raise SimulationError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    settings = {**LOCAL_WORKER_CONFIG,
                "distributed.worker.multiprocessing-method": _worker_start_method()}
    with dask.config.set(settings), _workers_ignore_ctrl_c():  # the nanny passes the settings on
        # silence_logs=CRITICAL: after a Ctrl-C the scheduler closes while a worker is inside a
        # variant, and that worker's next heartbeat logged "Failed to communicate with scheduler"
        # with its traceback at ERROR; a variant's own error reaches the client as its result
        # (the batch records it), so the workers' logs hold nothing a user acts on
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=50)  # any free port
    return Client(cluster), cluster


@contextlib.contextmanager
def _workers_ignore_ctrl_c():
    """SIGINT ignored while the cluster starts its workers, so they inherit that (fork and
    spawn alike; Python and asyncio leave an inherited SIG_IGN alone): Ctrl-C in a terminal
    reaches the whole process group, and each worker's event loop printed a KeyboardInterrupt
    traceback. The client alone handles it (exit 130) and shuts the workers down. Only from the
    main thread, where signal handlers can be set."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_batch(
    design: Design,
    out_dir: Path,
    workers: int = 2,
    scheduler: str | None = None,
    cache_dir: Path | None = None,
    on_result: Callable[[Variant, dict[str, Any]], None] | None = None,
    connect_timeout_s: float = 10.0,
    fresh: bool = False,
    on_ready: Callable[[], None] | None = None,
    longest_first: bool = True,
    report: bool = False,
) -> BatchOutcome:
    """Run the design's variants not already done in out_dir (all of them with `fresh`, which
    first discards the folder's earlier results). With `scheduler`, the client connects before
    anything is created or discarded, so an unreachable scheduler leaves the folder as it was.
    `on_ready()` is called once the client is up (a progress bar started there, not before, is
    no thread of this process yet when the local workers are forked). The variants are submitted
    dearest first by their estimated CPU time (pipeline.batch_estimate.longest_first), which
    Dask starts in submission order; `longest_first=False` keeps the design's order (to measure
    what the ordering gains). With `report`, report.html is written (pipeline.batch_report) before
    the cluster closes, its figures drawn on the workers (`draw_on`), and the outcome's `report`
    names it."""
    from dask.distributed import as_completed

    t0 = time.perf_counter()
    phases: dict[str, float] = {}
    out_dir = Path(out_dir)
    client = cluster = None
    if scheduler:
        client, cluster = make_client(workers, scheduler, connect_timeout_s)
        phases["client_ready"] = time.perf_counter() - t0
        if on_ready:
            on_ready()
    try:
        if fresh:
            clear_batch(out_dir)
        (out_dir / "variants").mkdir(parents=True, exist_ok=True)
        done, pending = [], []
        for v in design.variants:
            previous = load_result(out_dir, v)
            if v.error is None and previous is not None and previous.get("status") == "ok":
                done.append(v)
            else:
                pending.append(v)
        ran = []
        invalid = [v for v in pending if v.error is not None]
        runnable = [v for v in pending if v.error is None]
        for v in invalid:
            # worded as a worker's failure is ("InputError: ..."), which is what tells a batch
            # that failed on its input (exit 2) from one whose computation failed (exit 1)
            record = {"status": "failed", "error": f"InputError: {v.error}", "wall_s": 0.0,
                      "files": {}}
            _store(out_dir, design, v, record)
            ran.append(v.name)
            if on_result:
                on_result(v, record)
        if runnable:
            if client is None:
                client, cluster = make_client(max(1, min(workers, len(runnable))), None)
                phases["client_ready"] = time.perf_counter() - t0
                if on_ready:
                    on_ready()
            futures = {}
            if longest_first:
                from pipeline.batch_estimate import longest_first as by_cost

                runnable = by_cost(runnable)
            for v in runnable:
                fut = client.submit(run_variant, v.raw, design.keep,
                                    str(cache_dir) if cache_dir else None,
                                    key=f"roadside-variant-{v.key}", pure=False)
                futures[fut] = v
            for fut in as_completed(futures):
                v = futures[fut]
                try:
                    record = fut.result()
                except Exception as exc:  # the worker died, or the task could not run at all
                    record = {"status": "failed", "error": f"{type(exc).__name__}: {exc}",
                              "wall_s": None, "files": {}}
                _store(out_dir, design, v, record)
                ran.append(v.name)
                if on_result:
                    on_result(v, record)
            phases["last_result"] = time.perf_counter() - t0
        table = gather(design, out_dir)
        write_atomic(out_dir / "results.csv", table.to_csv(index=False))
        _write_parquet(out_dir / "results.parquet", table)
        outcome = BatchOutcome(design, table, out_dir, ran, [v.name for v in done], 0.0, phases)
        if report:
            from pipeline.batch_report import draw_here, write_batch_report

            outcome.report = write_batch_report(outcome, draw_on(client) if client is not None else draw_here)
            phases["report"] = time.perf_counter() - t0
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        phases["closed"] = time.perf_counter() - t0
    outcome.wall_s = time.perf_counter() - t0
    return outcome


def draw_on(client) -> Callable[[list[Any]], list[str | None]]:
    """A `draw` for pipeline.batch_report.write_batch_report: the figures' jobs drawn on the
    client's workers, in parallel (a worker has loaded for its variants all the figures need
    but matplotlib, and the jobs carry their data: no file is read there). One job a worker
    at a time, the next to the first that is free (Dask would otherwise send a worker two at
    once, and one worker could idle while another draws two). Drawn in this process
    instead when the cluster cannot (a worker lost, the scheduler gone)."""

    def draw(jobs: list[Any]) -> list[str | None]:
        from dask.distributed import as_completed

        from pipeline.batch_figures import render_figure

        uris: list[str | None] = [None] * len(jobs)
        try:
            workers = max(1, len(client.scheduler_info()["workers"]))
            index = {}

            def submit(i: int):
                fut = client.submit(render_figure, jobs[i], pure=False)
                index[fut] = i
                return fut

            running = as_completed([submit(i) for i in range(min(workers, len(jobs)))])
            following = iter(range(min(workers, len(jobs)), len(jobs)))
            for fut in running:
                uris[index[fut]] = fut.result()
                for i in itertools.islice(following, 1):
                    running.add(submit(i))
            return uris
        except Exception:  # noqa: BLE001  (a figure that fails here fails again below, and raises)
            return [render_figure(job) for job in jobs]

    return draw


def _store(out_dir: Path, design: Design, v: Variant, record: dict[str, Any]) -> None:
    """Write a variant's run folder (if any) and then its result file, each atomically."""
    files = record.pop("files", {}) or {}
    if files:
        folder = v.folder or _slug(v.name)
        with atomic_folder(out_dir / "runs" / folder) as tmp:
            for rel, data in files.items():
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                (tmp / rel).write_bytes(data)
        record["run_folder"] = f"runs/{folder}"
    record.update({"name": v.name, "key": v.key, "params": v.params})
    write_atomic(result_file(out_dir, v), to_json(record))


def _write_parquet(path: Path, table: pd.DataFrame) -> None:
    import io

    buf = io.BytesIO()
    # parameter columns can mix types across variants (e.g. a grid of strings and numbers)
    safe = table.copy()
    for col in safe.columns:
        if safe[col].dtype == object:
            safe[col] = safe[col].map(lambda x: None if x is None else str(x))
    safe.to_parquet(buf, index=False)
    write_atomic(path, buf.getvalue())


# --------------------------------------------------------------------------------------------
# Results table and ranking


def gather(design: Design, out_dir: Path) -> pd.DataFrame:
    """One row per variant from the result files, ranked with verdicts first
    (`pipeline.ranking.rerank`: passing variants, then failing ones, then errors)."""
    rows = []
    records: dict[str, dict[str, Any] | None] = {}
    for v in design.variants:
        records[v.name] = load_result(out_dir, v)
        rec = records[v.name] or {"status": "missing", "error": "not run"}
        row: dict[str, Any] = {"variant": v.name, "key": v.key, "status": rec["status"],
                               "error": rec.get("error")}
        for p in design.parameters:
            row[p] = v.params.get(p, _lookup(design.base, p))
        crit = rec.get("criteria") or {}
        for name, value in crit.items():
            if isinstance(value, bool):  # a flag criterion (rollover): kept as True / False
                row[name] = value
            elif isinstance(value, (int, float)):
                row[name] = float(value)
        # hardware response and occupant peaks as extra columns (hardware.guardrail.dynamic_deflection_m)
        for group in ("hardware", "occupant"):
            for name, value in flatten(rec.get(group) or {}, prefix=f"{group}.").items():
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    row[name] = float(value)
        for standard, word in (rec.get("overall") or {}).items():
            row[f"verdict_{standard}"] = word
        row["score"] = weighted_score(rec.get("table") or [], design.score) if design.score else None
        row["wall_s"] = rec.get("wall_s")
        row["run_folder"] = rec.get("run_folder")
        rows.append(row)
    return rerank(pd.DataFrame(rows), design, records)


def _lookup(raw: dict[str, Any], dotted: str) -> Any:
    node: Any = raw
    parts = dotted.split(".")
    if len(parts) > 2 and parts[:2] == ["source", "overrides"]:
        parts = parts[:2] + [".".join(parts[2:])]
    for part in parts:
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def weighted_score(table_rows: list[dict[str, Any]], weights: dict[str, float]) -> float | None:
    """Σ w·value/limit over the weighted criteria (limit: first standard that states one).
    None when a weighted criterion has no value or no limit (the variant cannot be scored)."""
    by_name: dict[str, dict[str, Any]] = {}
    for r in table_rows:  # rows come in the scenario's standards order: keep the first limit
        if r.get("limit") and r["criterion"] not in by_name:
            by_name[r["criterion"]] = r
    total = 0.0
    for name, w in weights.items():
        row = by_name.get(name)
        if row is None or row.get("value") is None or not row.get("limit"):
            return None
        total += w * float(row["value"]) / float(row["limit"])
    return total


def clear_batch(out_dir: Path) -> None:
    """Remove a batch's outputs (results and variant folders), for a fresh start."""
    for name in ("variants", "runs"):
        shutil.rmtree(Path(out_dir) / name, ignore_errors=True)
    for name in ("results.csv", "results.parquet", "report.html"):
        (Path(out_dir) / name).unlink(missing_ok=True)
