"""Shared fixtures: the read-only reference data in ../shared (skipped where absent); and, under
pytest-xdist, the engine's numba kernels compiled once before the workers start, and the test
files handed to the workers longest first."""

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
REFERENCE = SHARED / "reference-data"
# seconds each test file took in a whole-suite run (wall, setup + call + teardown of its tests):
# the order in which `make test` hands files to its workers; written by `make test-seconds`
FILE_SECONDS = Path(__file__).with_name("file_seconds.json")
SLOW_TEST_S = 2.0  # what a file's `slow` test is counted when the file is not in FILE_SECONDS


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--write-file-seconds", action="store_true", default=False,
                     help=f"after a whole-suite run, write each test file's seconds to {FILE_SECONDS.name}")


def pytest_configure(config: pytest.Config) -> None:
    """Keep the file order of pytest_collection_modifyitems under `--dist loadfile`: by default
    pytest-xdist reorders the files by how many tests each holds, which puts a file of one long
    test (a batch on a Dask cluster) last, alone on one worker while the other idles."""
    if hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False
    if config.getoption("--write-file-seconds") and not hasattr(config, "workerinput"):
        config.pluginmanager.register(FileSeconds(), "roadside-file-seconds")


def pytest_sessionstart(session: pytest.Session) -> None:
    """In the pytest-xdist controller (`-n 2`), before its own sessionstart (trylast) starts the
    workers: start compiling every numba kernel that is not cached, in two processes
    (pipeline/precompile.py), on a thread of this process, and let the workers start and collect
    the suite meanwhile; pytest_xdist_node_collection_finished holds the first test back until
    the compile has ended (nothing to compile where this machine compiled the same kernel sources
    before, in any checkout: plumbing/kernel_cache.py). Without this each worker compiles the
    same kernels on its first occupant test, both at once. A run without xdist compiles only what its tests call. Beside
    that compile, at the lowest CPU priority (nice 19), on the core its lanes leave idle (one
    waits for the other's kernels, one ends first): tests/warm_caches.py, the test modules'
    bytecode and the ISO/TS 18571 reference implementation's DTW kernels, otherwise compiled in
    the workers (as they are when the engine's kernels are cached: nothing to wait for)."""
    config = session.config
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    from pipeline.precompile import all_cached, precompile

    if all_cached():  # compiled before from the same sources (plumbing/kernel_cache.py)
        return
    terminal = config.pluginmanager.get_plugin("terminalreporter")
    say = terminal.write_line if terminal is not None else print
    from tests import warm_caches

    if warm_caches.pending():
        config.stash[WARM_CACHES] = subprocess.Popen(
            [sys.executable, "-m", "tests.warm_caches"], cwd=ROOT, stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=lambda: os.nice(19))
    lines: list[str] = []  # the compile's progress, said by the main thread when it has ended
    say("compiling the engine's numba kernels once, in 2 processes, while the workers collect")
    compiling = threading.Thread(target=precompile, name="roadside-precompile", daemon=True,
                                 kwargs={"workers": 2, "say": lines.append, "force": True})
    compiling.start()  # force: all_cached() was just asked
    config.stash[PRECOMPILE] = (compiling, lines, say)


# the thread running the engine's precompile (its progress lines, the terminal's write_line)
PRECOMPILE = pytest.StashKey[tuple[threading.Thread, list[str], object]]()


@pytest.hookimpl(optionalhook=True)  # a pytest-xdist hook
def pytest_xdist_node_collection_finished(node, ids) -> None:
    """In the controller, when a worker has collected: wait for the kernels' compile to end (the
    first time; no test is handed out before this returns)."""
    started = node.config.stash.get(PRECOMPILE, None)
    if started is None:
        return
    compiling, lines, say = started
    compiling.join()
    del node.config.stash[PRECOMPILE]
    for line in lines[1:]:  # the first repeats what was said when it started
        say(line)


# the process running tests/warm_caches.py beside the engine's precompile; its output is
# discarded: whatever it has not done when a worker needs it, the worker does
WARM_CACHES = pytest.StashKey[subprocess.Popen]()


def pytest_unconfigure(config: pytest.Config) -> None:
    """The background warm-up, if still running when the session ends, stopped at once rather
    than waited for (Python, pytest and numba write each cache file to a temporary name and
    rename it: a file is cached whole or not at all)."""
    background = config.stash.get(WARM_CACHES, None)
    if background is None:
        return
    if background.poll() is None:
        background.kill()
    background.wait()


def file_seconds() -> dict[str, dict[str, float]]:
    """tests/file_seconds.json: test file (relative to the repository) -> {"slow": seconds of its
    `slow` tests, "other": of the rest}; {} without the file."""
    if not FILE_SECONDS.is_file():
        return {}
    return json.loads(FILE_SECONDS.read_text())["seconds"]


def _relative(path: Path) -> str:
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else str(path)


@pytest.hookimpl(trylast=True)  # after `-m` / `-k` deselection: the estimate is of what runs
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Test files longest first, each file's tests in their order (a stable sort). `make test`
    hands whole files to its two workers (`--dist loadfile`: a file's module fixtures, the
    simulations, run once), each taking the next file when it is free: starting the long files
    first leaves the short ones to even out the workers at the end. A file's length is what
    tests/file_seconds.json gives for the kinds of test selected (its `slow` tests, the others),
    or for a file not there SLOW_TEST_S per `slow` test."""
    measured = file_seconds()
    kinds: dict[Path, set[str]] = {}
    for item in items:
        kinds.setdefault(item.path, set()).add("slow" if item.get_closest_marker("slow") else "other")
    estimate = {}
    for path, present in kinds.items():
        known = measured.get(_relative(path))
        if known is not None:
            estimate[path] = sum(known.get(kind, 0.0) for kind in present)
        else:
            estimate[path] = SLOW_TEST_S * sum(
                1 for item in items if item.path == path and item.get_closest_marker("slow"))
    items.sort(key=lambda item: -estimate[item.path])


class FileSeconds:
    """With --write-file-seconds: each test's setup, call and teardown seconds added up by file
    and kind (`slow` or other; in the xdist controller, from the workers' reports), written to
    tests/file_seconds.json when the session ends."""

    def __init__(self) -> None:
        self.seconds: dict[str, dict[str, float]] = {}

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        kind = "slow" if "slow" in report.keywords else "other"
        by_kind = self.seconds.setdefault(report.nodeid.split("::", 1)[0], {})
        by_kind[kind] = by_kind.get(kind, 0.0) + report.duration

    def pytest_sessionfinish(self, session: pytest.Session) -> None:
        if not self.seconds:
            return
        # a run of some files updates theirs; files no longer in the tree are dropped
        seconds = {k: v for k, v in (file_seconds() | self.seconds).items() if (ROOT / k).is_file()}
        FILE_SECONDS.write_text(json.dumps({
            "about": "seconds (wall, setup + call + teardown) of each test file's `slow` tests "
                     "and of its other tests in one run of the suite: tests/conftest.py hands the "
                     "files to the xdist workers longest first. Written by `make test-seconds`.",
            "seconds": {k: {kind: round(t, 2) for kind, t in sorted(v.items())}
                        for k, v in sorted(seconds.items(), key=lambda kv: -sum(kv[1].values()))},
        }, indent=1) + "\n")


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """../shared/reference-data, or skip the test with the reason."""
    if not REFERENCE.is_dir():
        pytest.skip(f"reference data not found at {REFERENCE} (../shared is absent in this clone)")
    return REFERENCE


@pytest.fixture(scope="session")
def session_cache(tmp_path_factory):
    """Results shared by the session's test processes, keyed by their inputs' content
    (tests/session_cache.py), for set-up a test does not test."""
    from tests.session_cache import SessionCache, session_root

    return SessionCache(session_root(tmp_path_factory.getbasetemp()) / "roadside-session-cache")
