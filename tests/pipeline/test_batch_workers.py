"""How the local cluster starts its workers (pipeline.batch._worker_start_method)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.batch import _worker_start_method

ROOT = Path(__file__).resolve().parents[2]


# in a fresh interpreter with one Python thread, as the CLI is (in-process the check depends on
# the runner: a pytest-xdist worker runs two threads)
_IN_A_FRESH_PROCESS = """
import threading
from pipeline.batch import _worker_start_method
assert threading.active_count() == 1, threading.enumerate()
first = _worker_start_method()
stop = threading.Event()
other = threading.Thread(target=stop.wait, daemon=True)
other.start()
with_thread = _worker_start_method()
stop.set()
other.join()
print(first, with_thread, _worker_start_method())
"""


@pytest.mark.skipif(sys.platform != "linux", reason="workers are forked on Linux only")
def test_forked_only_while_no_other_python_thread_runs():
    out = subprocess.run([sys.executable, "-c", _IN_A_FRESH_PROCESS], cwd=ROOT, text=True,
                         capture_output=True, timeout=120, check=True)
    assert out.stdout.split() == ["fork", "spawn", "fork"]


def test_spawned_elsewhere(monkeypatch):
    monkeypatch.setattr(sys, "platform", "darwin")
    assert _worker_start_method() == "spawn"


# four 0.4 s sand-barrel impacts, about 1.2 CPU-s each: the Ctrl-C below reaches both workers
# inside their first one, which each finishes before the cluster closes; the others never start
DESIGN = """
[batch]
name = "ctrl-c"
keep = "none"
[base.source]
kind = "impact"
test = "MASH-3-31"
hardware = "sand-barrels"
[base.source.overrides]
"sim.duration_s" = 0.4
[base.occupant]
enabled = false
[grid]
"source.overrides.test.speed_kmh" = [90.0, 95.0, 100.0, 105.0]
"""


@pytest.mark.slow
@pytest.mark.skipif(sys.platform != "linux", reason="a pseudo-terminal and fork: Linux")
def test_ctrl_c_in_a_terminal_stops_the_batch_without_worker_tracebacks(tmp_path):
    """Ctrl-C typed in a terminal reaches the whole foreground process group: the client and
    its worker processes. Only the client answers it (exit 130); the workers, which inherit
    SIGINT ignored, printed a KeyboardInterrupt traceback each before."""
    import os
    import pty
    import re
    import select
    import signal
    import time
    from pathlib import Path

    pytest.importorskip("vehicle.impact.setup")
    design = tmp_path / "d.toml"
    design.write_text(DESIGN)
    roadside = str(Path(sys.executable).parent / "roadside")
    pid, fd = pty.fork()
    if pid == 0:  # the child: a terminal's foreground job, SIGINT at its default
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        os.execv(roadside, [roadside, "batch", str(design), "-o", str(tmp_path / "out"),
                            "--workers", "2", "--no-cache"])
    out, at_bar, sent = b"", None, False
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if at_bar is None and b"variants" in out:
            at_bar = _children_cpu_s(pid)  # the progress bar: the cluster is up, its workers idle
        # Ctrl-C once each worker has spent 0.5 CPU-s more than when the bar started: an idle
        # Dask worker spends about 0.01 CPU-s a second, so each is inside a variant's impact
        if not sent and at_bar is not None and len(at_bar) == 2 and all(
                cpu - at_bar.get(kid, cpu) >= 0.5 for kid, cpu in _children_cpu_s(pid).items()):
            workers = _children_cmdlines(pid)
            os.write(fd, b"\x03")  # what the terminal turns into SIGINT for the whole group
            sent = True
        ready, _, _ = select.select([fd], [], [], 0.1)
        if ready:
            try:
                chunk = os.read(fd, 65536)
            except OSError:  # the child closed the terminal: it has exited
                break
            if not chunk:
                break
            out += chunk
    _, status = os.waitpid(pid, 0)
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", out.decode(errors="replace"))
    assert sent, f"the batch ended before it could be interrupted: {text[-500:]}"
    assert os.waitstatus_to_exitcode(status) == 130, text[-2000:]
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text[-3000:]
    # with the progress bar on a terminal the workers are still forked (the bar starts after)
    assert len(workers) == 2 and not any("spawn_main" in c for c in workers), workers


def _children(pid: int) -> list[str]:
    """The process ids of a process's children (Linux /proc)."""
    import glob

    kids = []
    for path in glob.glob(f"/proc/{pid}/task/*/children"):
        with open(path) as f:
            kids += f.read().split()
    return kids


def _children_cpu_s(pid: int) -> dict[str, float]:
    """Each child's own CPU seconds so far, user + system (Linux /proc/<pid>/stat: utime and
    stime, fields 14 and 15, in clock ticks)."""
    import os

    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for kid in _children(pid):
        try:
            with open(f"/proc/{kid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()  # after the command's name
        except (FileNotFoundError, ProcessLookupError):
            continue
        out[kid] = (int(fields[11]) + int(fields[12])) / tick
    return out


def _children_cmdlines(pid: int) -> list[str]:
    """The command lines of a process's children (Linux /proc): a forked worker's is its
    parent's, a spawned one's runs multiprocessing.spawn.spawn_main."""
    out = []
    for kid in _children(pid):
        try:
            with open(f"/proc/{kid}/cmdline", "rb") as f:
                out.append(f.read().replace(b"\0", b" ").decode())
        except FileNotFoundError:
            pass
    return out
