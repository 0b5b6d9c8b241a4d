"""Compile every cached numba kernel of the engine once, split over processes.

The occupant model (occupant/), the impact's vehicle and guardrail laws (vehicle/impact/
vehicle_kernels.py, numpy_order.py, hardware/guardrail_kernels.py), the strapdown attitude step
(vehicle/strapdown.py) and the CFC filters' biquad pass (criteria/biquad.py) are numba functions
with `cache=True`: each is compiled on its first call and its machine code kept on disk, keyed by
the content of its sources (plumbing/kernel_cache.py: ~/.cache/roadside-kernels, shared by
every checkout of the same sources on the machine). Where these sources were never compiled
on the machine, that first call costs about 75 CPU-s in all on a 2-core machine at a load of 5
(docs/performance.md), most of it in the occupant's adaptive
integrator (occupant/integrate.py `integrate_dopri`, which takes in the whole right-hand side
occupant/rhs.py) and its outputs (occupant/outputs.py). `precompile()` runs the JOBS below in
fresh processes (two lanes, or one with one worker); every later process (a run, a test worker)
loads the machine code.

Each job calls its kernels through the code the engine runs, on inputs so small that the compile
is nearly all of the job's time, so the kernels are compiled for the argument types a run passes:

- occupant-adaptive: `occupant.simulate` (Dormand-Prince) over 1 ms, the standing body, no
  interior, the outputs kernel held out: the right-hand side (occupant/rhs.py, the contact,
  belt, joint and ABA kernels it calls), then the integrator loop: most of the compiling;
- guardrail: the first 5 ms of MASH 3-11 on a two-span guardrail (the car reaches the rail: every
  guardrail law and the vehicle's step kernels run), and the connections' law on its own (the
  impact calls it inside `connection_update`, the tests directly);
- strapdown: the attitude integration of a vehicle path (vehicle/strapdown.py) and the CFC
  filters' biquad pass (criteria/biquad.py);
- thorax: the thorax hub impact (occupant/thorax.py);
- occupant-dynamics: the O(n) dynamics kernels the tests call directly (ABA, CRBA, RNEA);
- occupant-outputs: the outputs kernel (occupant/outputs.py) through `occupant.simulate`, the
  integrator replaced by one that holds the initial state;
- occupant-rk4: `occupant.simulate` by RK4.

The dynamics, outputs and RK4 jobs call kernels that occupant-adaptive compiles (the spatial
algebra, ABA, the contact and belt forces, the right-hand side), so they start once it has cached
the right-hand side, then load those from the cache and compile only their own code. With two or
more workers the jobs run in two lanes, one process each (`Job.lane`): occupant-adaptive then
the RK4 loop; the guardrail, strapdown and thorax jobs, then the outputs and the dynamics
kernels. Cold, at a load of 5, lane 0 took 44-45 CPU-s, lane 1 28-29 CPU-s and its wait for the
right-hand side (docs/performance.md).

`BackgroundCompile` runs jobs in processes of their own while the caller goes on: a `roadside run`
on a cold cache compiles RUN_JOBS (the occupant's adaptive integrator and outputs) beside its
impact (pipeline/cli/compile_notice.py).

A job that fails is reported and skipped: the kernels it would have compiled are then compiled
on their first use, as without this module.

    python -m pipeline.precompile            # or: roadside compile
"""

from __future__ import annotations

import importlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context

# the modules outside occupant/ that hold cached kernels (occupant/jit_cache.py finds occupant's)
KERNEL_MODULES = ("criteria.biquad", "vehicle.impact.hardware.guardrail_kernels",
                  "vehicle.impact.numpy_order", "vehicle.impact.vehicle_kernels", "vehicle.strapdown")
RHS_WAIT_S = 900.0  # the jobs sharing occupant-adaptive's kernels wait at most this long for them


def kernel_dispatchers() -> dict[str, object]:
    """"module.function" -> numba dispatcher of every `cache=True` kernel of the engine."""
    from numba.core.registry import CPUDispatcher

    from occupant import jit_cache

    out = {f"occupant.{name}": k for name, k in jit_cache._kernels().items()}
    for module_name in KERNEL_MODULES:
        module = importlib.import_module(module_name)
        for name, value in vars(module).items():
            if (isinstance(value, CPUDispatcher) and value.__module__ == module_name
                    and getattr(getattr(value, "_cache", None), "_cache_file", None) is not None):
                out[f"{module_name}.{name}"] = value
    return out


def cached_kernels() -> tuple[list[str], list[str]]:
    """(names of the kernels with machine code cached for their current source, of the rest)."""
    from occupant.jit_cache import is_cached

    done, missing = [], []
    for name, k in sorted(kernel_dispatchers().items()):
        (done if is_cached(k) else missing).append(name)
    return done, missing


def all_cached() -> bool:
    """Whether every kernel a job compiles is cached (nothing for `precompile` to do)."""
    return not cached_kernels()[1]


# ------------------------------------------------------------------------------------- the jobs
def _body():
    from occupant.body import load_body

    return load_body()


def _occupant_adaptive() -> None:
    """The adaptive run with the outputs kernel held out (occupant-outputs compiles it in the
    other lane; held out here, the two lanes never both compile it, whichever gets there first)."""
    from occupant import simulate as sim

    def no_outputs(rec, model, cuts, W, out):
        for table in out:
            table.fill(0)

    real = sim.evaluate_outputs
    sim.evaluate_outputs = no_outputs
    try:
        sim.simulate(_body(), None, None, None, duration_s=0.001, method="adaptive")
    finally:
        sim.evaluate_outputs = real


def _wait_for_rhs() -> None:
    """Until occupant-adaptive has cached the right-hand side (at most RHS_WAIT_S)."""
    from occupant.jit_cache import _kernels, is_cached

    derivative = _kernels()["rhs.derivative"]  # callee-only: looked up, never called here
    t_end = time.monotonic() + RHS_WAIT_S
    while not is_cached(derivative) and time.monotonic() < t_end:
        time.sleep(0.5)


def _occupant_outputs() -> None:
    import numpy as np

    from occupant import integrate
    from occupant.simulate import simulate

    _wait_for_rhs()

    def hold_initial_state(y0, t0, t_end, out_dt, control, model, history, limits, W, rec, stats):
        rec.t[:] = t0 + out_dt * np.arange(rec.t.shape[0])
        rec.y[:] = y0
        return integrate.STATUS_OK, -1, t0, rec.t.shape[0]

    real = integrate.integrate_dopri
    integrate.integrate_dopri = hold_initial_state
    try:
        simulate(_body(), None, None, None, duration_s=0.001, method="adaptive")
    finally:
        integrate.integrate_dopri = real


def _occupant_dynamics() -> None:
    import numpy as np

    from occupant.aba import aba
    from occupant.crba import mass_matrix
    from occupant.kinematics import segment_kinematics
    from occupant.rnea import rnea

    _wait_for_rhs()
    body = _body()
    B, ns, n = body.arrays(), body.n_segments, body.nv
    q, v = body.neutral_q(), np.zeros(n)
    base_v, base_a, f_ext = np.zeros(6), np.zeros(6), np.zeros((ns, 6))
    aba(B, q, v, np.zeros(n), base_v, base_a, f_ext, np.zeros(n), np.zeros((ns, 6)))
    rnea(B, q, v, np.zeros(n), base_v, base_a, f_ext, np.zeros(n), np.zeros((ns, 6)), np.zeros((ns, 6)))
    mass_matrix(B, q, np.zeros((n, n)))
    segment_kinematics(B, q, v, base_v)


def _thorax() -> None:
    from occupant import thorax

    thorax.hub_impact(thorax.fitted_law(), 4.3, 23.4, 40.0, t_end_s=0.001)
    thorax.hub_impact_sternum(thorax.fitted_law(), 4.3, 23.4, 40.0, 0.45, t_end_s=0.001)


def _guardrail() -> None:
    from vehicle.impact.setup import build_setup
    from vehicle.impact.simulate import simulate_impact

    setup, _, _ = build_setup("MASH-3-11", "guardrail", ["hardware.spans=2", "sim.duration_s=0.005"])
    simulate_impact(setup)
    # The impact calls the connections' law inside connection_update; the tests call it directly.
    import numpy as np

    from vehicle.impact.hardware.guardrail_kernels import LS_QUAT, LS_WIDTH, connection_forces

    rows = np.zeros((1, LS_WIDTH))
    rows[:, LS_QUAT + 3] = 1.0
    connection_forces(rows, np.zeros(3), rows, np.zeros((1, 3)), np.zeros((1, 3)), 5.0e6, 6.0e4, 300.0)


def _strapdown() -> None:
    """The attitude integration of a vehicle path, and the CFC filters' biquad pass (the
    criteria filter every channel with it)."""
    import numpy as np

    from criteria.biquad import phaseless_biquad
    from vehicle.strapdown import integrate_attitude

    t = np.linspace(0.0, 0.01, 11)
    integrate_attitude(t, np.zeros((t.size, 3)), np.array([1.0, 0.0, 0.0, 0.0]))
    phaseless_biquad(np.array([0.2, 0.4, 0.2]), np.array([1.0, -0.4, 0.2]), np.zeros((t.size, 3)))


def _occupant_rk4() -> None:
    from occupant.simulate import simulate

    _wait_for_rhs()
    simulate(_body(), None, None, None, duration_s=0.001, method="rk4", dt_s=1e-4)
    _statics_contacts()


def _statics_contacts() -> None:
    """The allocating contact evaluation the seated posture and the seating checks use."""
    import numpy as np

    from occupant.contact import evaluate_contacts
    from occupant.interior import load_interior
    from occupant.simulate import sphere_positions

    body = _body()
    model = load_interior("sedan_driver").contact_model(body.sphere_names)
    pos = sphere_positions(body, body.neutral_q())
    n = len(pos)
    evaluate_contacts(model, pos, np.zeros((n, 3)), np.zeros((n, 3)), body.sphere_radius,
                      np.zeros(len(model.pair_sphere)))


@dataclass(frozen=True)
class Job:
    name: str
    run: Callable[[], None]
    lane: int  # with two or more workers: the process that runs it (0: occupant-adaptive's)


# Lane 0 runs the longest job, then the RK4 loop (which loads the right-hand side that lane just
# cached); lane 1 the jobs that need none of its kernels, then the outputs and the dynamics
# kernels, which wait for its right-hand side. Fixed lanes rather than one shared queue: a pool
# hands jobs out ahead of time, so a job could queue behind occupant-adaptive in its process.
JOBS = (Job("occupant-adaptive", _occupant_adaptive, 0), Job("guardrail", _guardrail, 1),
        Job("strapdown", _strapdown, 1), Job("thorax", _thorax, 1),
        Job("occupant-outputs", _occupant_outputs, 1), Job("occupant-rk4", _occupant_rk4, 0),
        Job("occupant-dynamics", _occupant_dynamics, 1))


def _run_job(name: str) -> tuple[str, float, float, str]:
    """In a worker process: (job name, wall s, CPU s, "" or the error in one line)."""
    t0, c0 = time.perf_counter(), time.process_time()
    job = next(j for j in JOBS if j.name == name)
    try:
        job.run()
        error = ""
    except Exception as exc:  # noqa: BLE001  (reported; its kernels compile on first use)
        error = f"{type(exc).__name__}: {exc}".splitlines()[0]
    return name, time.perf_counter() - t0, time.process_time() - c0, error


@dataclass(frozen=True)
class PrecompileReport:
    wall_s: float
    jobs: dict[str, float]  # job name -> wall s
    cpu_s: dict[str, float]  # job name -> CPU s of its process while it ran
    errors: dict[str, str]  # job name -> error
    missing: list[str]  # kernels still not cached afterwards (a run or test compiles them on use)


def precompile(workers: int = 2, say: Callable[[str], None] | None = None,
               force: bool = False) -> PrecompileReport | None:
    """Run the JOBS in `workers` fresh processes when a kernel is not cached (or `force`);
    None when there was nothing to do. say(text): progress lines (one per job)."""
    say = say or (lambda _text: None)
    if not force and all_cached():
        return None
    t0 = time.perf_counter()
    say(f"compiling the engine's numba kernels once, in {workers} processes (about 30-60 s on 2 "
        "cores; cached afterwards)")
    times, cpu_s, errors = {}, {}, {}
    # fresh interpreters (spawn): no numba or LLVM state copied from this process; one process a
    # lane, each running its jobs in order (one lane for one worker)
    n_lanes = 1 if workers <= 1 else 2
    pools = [ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn")) for _ in range(n_lanes)]
    try:
        futures = [pools[job.lane % n_lanes].submit(_run_job, job.name) for job in JOBS]
        for future in as_completed(futures):
            name, wall, cpu, error = future.result()
            times[name] = wall
            cpu_s[name] = cpu
            if error:
                errors[name] = error
            say(f"  {name}: {wall:.1f} s ({cpu:.1f} s CPU)" + (f" (failed: {error})" if error else ""))
    finally:
        for pool in pools:
            pool.shutdown()
    _, missing = cached_kernels()
    report = PrecompileReport(time.perf_counter() - t0, times, cpu_s, errors, missing)
    say(f"  kernels compiled and cached in {report.wall_s:.0f} s"
        + (f"; {len(missing)} not reached: {', '.join(missing)}" if missing else ""))
    return report


# the jobs a run with an occupant needs (the adaptive integrator, its right-hand side and the
# outputs kernel), compiled by `roadside run` beside its impact on a cold cache
RUN_JOBS = ("occupant-adaptive", "occupant-outputs")


def usable_cores() -> int:
    """The CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity call on this OS
        return os.cpu_count() or 1


def job_command(name: str) -> list[str]:
    """The command that runs one job in a process of its own."""
    return [sys.executable, "-m", "pipeline.precompile", "--job", name]


class BackgroundCompile:
    """Jobs run in processes of their own, one a job (`python -m pipeline.precompile --job NAME`),
    while the caller goes on: a cold `roadside run` compiles the occupant's kernels while its
    impact steps. Each process is the leader of its own process group, so `stop` ends it with
    whatever it started; numba writes each cache file to a temporary name and renames it, so a
    stopped job leaves its kernels cached whole or not at all."""

    def __init__(self, jobs: tuple[str, ...] = RUN_JOBS,
                 command: Callable[[str], list[str]] = job_command) -> None:
        self.jobs = tuple(jobs)
        self.t0 = time.perf_counter()
        self._procs = [subprocess.Popen(command(name), stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True) for name in self.jobs]

    def running(self) -> bool:
        return any(p.poll() is None for p in self._procs)

    def wait(self) -> dict[str, int]:
        """Until every job's process has ended: job name -> its exit code (0: compiled)."""
        return {name: p.wait() for name, p in zip(self.jobs, self._procs, strict=True)}

    def stop(self) -> None:
        """End the jobs still running (their process groups), at once."""
        for p in self._procs:
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            p.wait()


def main(argv: list[str] | None = None) -> int:
    """`python -m pipeline.precompile [--force]`, ROADSIDE_COMPILE_WORKERS processes (2);
    `python -m pipeline.precompile --job NAME`: that job alone, in this process."""
    argv = sys.argv[1:] if argv is None else argv
    if "--job" in argv:
        name, wall, cpu, error = _run_job(argv[argv.index("--job") + 1])
        print(f"{name}: {wall:.1f} s ({cpu:.1f} s CPU)" + (f" (failed: {error})" if error else ""),
              file=sys.stderr)
        return 1 if error else 0
    workers = int(os.environ.get("ROADSIDE_COMPILE_WORKERS", "2"))
    report = precompile(workers, say=lambda text: print(text, file=sys.stderr, flush=True),
                        force="--force" in argv)
    if report is None:
        print("numba kernels already compiled and cached", file=sys.stderr)
    return 1 if report is not None and report.errors else 0


if __name__ == "__main__":
    sys.exit(main())
