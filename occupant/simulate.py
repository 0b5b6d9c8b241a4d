"""`simulate`: the occupant in a vehicle moving along a prescribed path, to an `OccupantResult`.

    result = simulate(body, interior, restraint, path, duration_s=0.2, q0=seated.q)

- body: `occupant.body.Body` (static); interior: `occupant.interior.Interior` or None (no
  surfaces); restraint: `occupant.belts.Restraint` or None (no belts); path: a
  `vehicle.path.VehiclePath` (anything with `sample(t)`, `t_start_s`, `t_end_s`) or None (a vehicle
  at rest).
- Initial state: q0 / v0 (generalised positions and velocities relative to the vehicle); by
  default the body's neutral (standing) posture at rest. The seated equilibrium posture comes
  from the environment side's helper and is passed in as q0.
- method "rk4": classical Runge-Kutta (the seed's) with step dt_s (default 5e-5 s), which must
  divide the output interval;
  "adaptive": Dormand-Prince 5(4) with tolerances rtol / atol_q (positions, m and rad) / atol_v
  (velocities), step at most h_max_s, outputs by dense interpolation (the default: error
  controlled, and on the belted sled case about 2.5x fewer evaluations than RK4 at 5e-5 s).
- Output on the uniform grid t0 + k / output_rate_hz (default 10 kHz). Every argument after
  path is keyword-only.
- chest: "rigid" (the default: the seed's rigid thorax), "deflecting" (opt-in: the sternum of
  occupant/sternum.py, calibrated in occupant/thorax.py, on the body's "upper_torso" and its
  "chest" sphere; the sternum starts undeflected and at rest; its belt share is that of the
  number of the restraint's belts wrapping the chest sphere, occupant/thorax.py
  `belt_share_for`; belted deflections overestimate, docs/occupant-model.md) or a `Sternum`
  (kernel_data.py) with other parameters (its belt share kept).
- applied_forces: [(segment name, point in the segment frame from its CG (m), force(t) ->
  (n, 3) N in vehicle coordinates), ...] and joint_torques: force(t) -> (n, nv) generalised
  joint forces (the v layout of occupant/body.py), both sampled on the base-motion grid: loads
  besides the interior and belts (an airbag, a hand pushing, muscle torques).

Instability (NaN, a sphere centre through a surface's backing, a joint far beyond its range of
motion, a runaway segment speed, kinetic energy growth, a step-size collapse) raises `SimulationError` naming the time and the
joint, segment or contact involved.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from occupant import integrate as itg
from occupant.base_motion import base_table
from occupant.belts import NO_RESTRAINT, initial_belt_state, shoulder_points, with_shoulder_sides
from occupant.body import Body
from occupant.contact import ContactModel
from occupant.femur import femur_cuts
from occupant.kernel_data import (
    BASE_COLUMNS,
    BaseMotion,
    DopriControl,
    History,
    Limits,
    Model,
    make_options,
    make_outputs,
    make_record,
    make_work,
)
from occupant.kinematics import segment_kinematics
from occupant.outputs import evaluate_outputs
from occupant.result import OccupantResult, build_tables
from occupant.sternum import N_STATE
from plumbing.errors import InputError, SimulationError
from plumbing.progress import ProgressThrottle


def _rows_done_s(rec_t: np.ndarray, out_dt: float, duration_s: float) -> Callable[[], float]:
    """Simulated time done while the integrator runs: it fills rec_t (initialised to NaN) in
    order, so the count of finite entries is the number of output rows reached."""
    return lambda: min(duration_s, max(0.0, (np.count_nonzero(np.isfinite(rec_t)) - 1) * out_dt))


@dataclass(frozen=True)
class _Sample:
    time_s: np.ndarray
    position_m: np.ndarray
    quat_wxyz: np.ndarray
    velocity_mps: np.ndarray
    accel_mps2: np.ndarray
    omega_radps: np.ndarray
    alpha_radps2: np.ndarray


class StationaryPath:
    """A vehicle at rest at the origin, level (the default path; also for checks)."""

    t_start_s = 0.0
    t_end_s = float("inf")

    def sample(self, t) -> _Sample:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n = len(t)
        z = np.zeros((n, 3))
        q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        return _Sample(t, z, q, z.copy(), z.copy(), z.copy(), z.copy())


def empty_contact_model() -> ContactModel:
    """A contact model with no surfaces and no pairs (no interior)."""
    f, i = np.float64, np.int64
    z = np.zeros
    return ContactModel(
        origin=z((0, 3), f), normal=z((0, 3), f), axis_u=z((0, 3), f), axis_v=z((0, 3), f),
        poly_uv=z((0, 3, 2), f), poly_n=z(0, i), edge_out=z((0, 3, 2), f), thickness_m=z(0, f),
        load_x_m=z((0, 2), f), load_f_n=z((0, 2), f), load_n=z(0, i), unload_mode=z(0, i),
        unload_param=z(0, f), damping_nspm=z(0, f), damping_ramp_m=z(0, f), friction=z(0, f),
        slip_speed_mps=z(0, f), pair_sphere=z(0, i), pair_surface=z(0, i),
    )


def front_pairs(contact: ContactModel, sphere: int) -> np.ndarray:
    """The contact pairs of `sphere` that load the sternum: surfaces facing rearward (inward
    normal within 60 deg of the vehicle's -x: steering-wheel rim, panel, a hub), int64."""
    if sphere < 0:
        return np.zeros(0, dtype=np.int64)
    mine = contact.pair_sphere == sphere
    facing = contact.normal[contact.pair_surface, 0] < -0.5 if len(mine) else mine
    return np.nonzero(mine & facing)[0].astype(np.int64)


def sphere_positions(body: Body, q: np.ndarray) -> np.ndarray:
    """(nsph, 3) contact sphere centres in vehicle coordinates at posture q."""
    kin = segment_kinematics(body.arrays(), np.asarray(q, float), np.zeros(body.nv), np.zeros(6))
    s = body.sphere_segment
    return kin.p_veh[s] + np.einsum("nij,nj->ni", kin.R_veh[s], body.sphere_center)


def belt_shoulder_points(body: Body, belts, q: np.ndarray):
    """The belt model with its shoulder belts' wrap sides set at posture q
    (`occupant.belts.with_shoulder_sides`), and (nb, 3) the shoulder points and those sides in
    vehicle coordinates at q (zero rows for belts without a shoulder)."""
    kin = segment_kinematics(body.arrays(), np.asarray(q, float), np.zeros(body.nv), np.zeros(6))
    s = body.sphere_segment
    pos = kin.p_veh[s] + np.einsum("nij,nj->ni", kin.R_veh[s], body.sphere_center)
    nb = belts.sphere.shape[0]
    out, vel, side = np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros((nb, 3))
    zero = np.zeros_like(pos)
    R = np.ascontiguousarray(kin.R_veh)
    shoulder_points(belts, pos, zero, zero, R, s, out, vel, side)
    ks = np.maximum(belts.shoulder_sphere, 0)
    belts = with_shoulder_sides(belts, pos[belts.sphere], out, R[s[ks]])
    shoulder_points(belts, pos, zero, zero, R, s, out, vel, side)
    return belts, out, side


def state_component(body: Body, k: int) -> str:
    """The joint (and its segment) that state component k of y = [q, v, d, u] belongs to, in
    words."""
    nq = body.nq
    if k >= nq + body.nv:
        return "the sternum's " + ("deflection" if k == nq + body.nv else "deflection rate")
    index, kind, kk = (body.q_index, "position", k) if k < nq else (body.v_index, "velocity", k - nq)
    i = int(np.searchsorted(index, kk, side="right") - 1)
    seg = body.segment_names[i]
    if i == 0:
        return f"the free reference of segment {seg!r} ({kind} component {kk - index[i]})"
    return f"joint {body.joint_names[i]!r} of segment {seg!r} ({kind} component {kk - index[i]})"


def _describe_failure(body, contact_surface_names, pair_sphere, pair_surface, belt_names, status,
                      index, t_fail, method, h_min_s) -> str:
    at = f"t = {t_fail:.6f} s"
    nonfinite = f"occupant simulation ({method}) produced non-finite values at {at}"
    if status == itg.STATUS_NAN:
        return f"{nonfinite} in the state: {state_component(body, index)}"
    if status == itg.STATUS_NAN_CONTACT:
        sph = body.sphere_names[pair_sphere[index]]
        surf = contact_surface_names[pair_surface[index]] if contact_surface_names else "?"
        return f"{nonfinite}: the contact force of sphere {sph!r} on surface {surf!r}"
    if status == itg.STATUS_NAN_BELT:
        return f"{nonfinite}: the force of belt {belt_names[index]!r}"
    if status == itg.STATUS_NAN_SEGMENT:
        return (f"{nonfinite}: the external load on segment {body.segment_names[index]!r} "
                f"(contacts, belts and applied forces; non-finite or, if the accelerations "
                f"overflowed, the largest)")
    if status == itg.STATUS_NAN_JOINT:
        name = body.joint_names[index] if index > 0 else "free reference"
        return (f"{nonfinite}: the generalised force at joint {name!r} of segment "
                f"{body.segment_names[index]!r} (spring, damping, stop and applied torque; "
                f"non-finite or, if the accelerations overflowed, the largest)")
    if status == itg.STATUS_PENETRATION:
        sph = body.sphere_names[pair_sphere[index]]
        surf = contact_surface_names[pair_surface[index]] if contact_surface_names else "?"
        return (f"occupant simulation ({method}) unstable at {at}: contact sphere {sph!r} went "
                f"through the backing of surface {surf!r} (runaway penetration); stiffen the surface or reduce the step")
    if status == itg.STATUS_JOINT:
        return (f"occupant simulation ({method}) unstable at {at}: joint {body.joint_names[index]!r} "
                f"blew past its range of motion")
    if status == itg.STATUS_RUNAWAY:
        return (f"occupant simulation ({method}) unstable at {at}: segment "
                f"{body.segment_names[index]!r} reached a runaway speed (energy growth)")
    if status == itg.STATUS_ENERGY:
        return (f"occupant simulation ({method}) unstable at {at}: the kinetic energy relative to "
                f"the vehicle grew past what the vehicle's velocity change can supply (energy growth)")
    if status == itg.STATUS_STEP_UNDERFLOW:
        where = state_component(body, index) if index >= 0 else "an unknown component"
        return (f"occupant simulation ({method}) failed at {at}: the adaptive step fell below "
                f"h_min = {h_min_s:g} s, the largest error in {where} (too stiff for the explicit "
                f"method; loosen rtol or use rk4)")
    if status == itg.STATUS_MAX_STEPS:
        return f"occupant simulation ({method}) stopped at {at}: max_steps reached"
    return f"occupant simulation ({method}) failed at {at} (status {status})"


def _energy_bound(body: Body, tab: np.ndarray, q0: np.ndarray, v0: np.ndarray, margin: float) -> float:
    """Largest credible kinetic energy relative to the vehicle, J (the energy-growth check).

    The crash can give the body about its mass times the square of the vehicle's largest
    velocity change; `margin` * 1/2 M (dv_max + 10 m/s)^2 (10 m/s for free fall, flailing limbs)
    plus twice the initial relative kinetic energy is the bound: a run past it is creating energy.
    """
    speed = np.linalg.norm(tab[:, 3:6], axis=1)  # vehicle CG speed
    dv = float(np.max(np.abs(speed - speed[0])))
    vel = segment_kinematics(body.arrays(), q0, v0, np.zeros(6)).vel
    e0 = 0.5 * float(np.sum(body.inertia * vel[:, :3] ** 2) + np.sum(body.mass[:, None] * vel[:, 3:] ** 2))
    return margin * 0.5 * body.total_mass_kg * (dv + 10.0) ** 2 + 2.0 * e0


def _applied_loads(body: Body, applied_forces):
    """(segments, points, force functions) from [(segment name, point_m, f(t) -> (n, 3)), ...]."""
    segs, pts, fns = [], [], []
    for k, item in enumerate(applied_forces):
        try:
            seg, point, fn = item
        except (TypeError, ValueError):
            raise InputError(f"simulate: applied_forces[{k}] must be (segment, point_m, force_fn)") from None
        pt = np.asarray(point, dtype=float)
        if pt.shape != (3,) or not callable(fn):
            raise InputError(f"simulate: applied_forces[{k}] needs a 3-vector point and a callable force(t)")
        segs.append(body.segment(seg))
        pts.append(pt)
        fns.append(fn)
    return np.asarray(segs, dtype=np.int64), np.asarray(pts, dtype=float).reshape(-1, 3), fns


def simulate(
    body: Body,
    interior=None,
    restraint=None,
    path=None,
    *,
    duration_s: float = 0.2,
    method: str = "adaptive",
    dt_s: float = 5e-5,
    output_rate_hz: float = 10000.0,
    q0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    t0_s: float | None = None,
    rtol: float = 1e-6,
    atol_q: float = 1e-7,
    atol_v: float = 1e-5,
    h_max_s: float = 1e-3,
    h_min_s: float = 1e-9,
    max_steps: int = 10_000_000,
    gravity: bool = True,
    scale_springs: float = 1.0,
    scale_damping: float = 1.0,
    use_stops: bool = True,
    max_relative_speed_mps: float = 60.0,
    max_relative_omega_radps: float = 600.0,
    max_rom_excess_rad: float = 0.6,
    energy_margin: float = 4.0,
    base_dt_s: float = 5e-5,
    applied_forces=(),
    joint_torques=None,
    chest="rigid",
    progress: Callable[[float, float], None] | None = None,
) -> OccupantResult:
    """Integrate the occupant over `duration_s`; see the module doc for the arguments.

    progress(done_s, total_s), optional: simulated time integrated (from t0) and duration_s,
    called from a watcher thread every plumbing.progress.PROGRESS_EVERY_S of wall time at most
    while the integrator runs, and once at the end with done_s == total_s."""
    wall0 = time.perf_counter()
    if method not in ("rk4", "adaptive"):
        raise InputError(f"simulate: method {method!r} must be 'rk4' or 'adaptive'")
    if not (duration_s > 0 and np.isfinite(duration_s)):
        raise InputError(f"simulate: duration_s = {duration_s!r} must be a positive number")
    if not (output_rate_hz > 0 and np.isfinite(output_rate_hz)):
        raise InputError(f"simulate: output_rate_hz = {output_rate_hz!r} must be positive")
    path = StationaryPath() if path is None else path
    t0 = float(path.t_start_s if t0_s is None else t0_s)
    if t0 < path.t_start_s - 1e-12 or t0 + duration_s > path.t_end_s + 1e-9:
        raise InputError(
            f"simulate: the run [{t0}, {t0 + duration_s}] s is outside the vehicle path span "
            f"[{path.t_start_s}, {path.t_end_s}] s"
        )
    out_dt = 1.0 / output_rate_hz
    n_out = int(np.floor(duration_s / out_dt + 1e-9)) + 1

    q = body.neutral_q() if q0 is None else np.array(q0, dtype=float)
    v = np.zeros(body.nv) if v0 is None else np.array(v0, dtype=float)
    if q.shape != (body.nq,) or v.shape != (body.nv,):
        raise InputError(f"simulate: q0 must have {body.nq} and v0 {body.nv} entries, got {q.shape} and {v.shape}")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise InputError("simulate: q0 / v0 contain non-finite values")
    from occupant.kernel_data import Sternum
    from occupant.thorax import belt_share_for, sternum_for

    chest_from_data = not isinstance(chest, Sternum)  # a given Sternum keeps its belt share
    if isinstance(chest, Sternum):
        sternum, chest = chest, "deflecting"
    elif chest in ("deflecting", "rigid"):
        sternum = sternum_for(body, rigid=chest == "rigid")
    else:
        raise InputError(f"simulate: chest {chest!r} must be 'deflecting' or 'rigid'")
    y0 = np.concatenate([q, v, np.zeros(N_STATE)])  # the sternum starts undeflected, at rest
    B = body.arrays()
    itg.normalize_quaternions(B, y0)

    contact = empty_contact_model() if interior is None else interior.contact_model(body.sphere_names)
    sternum = sternum._replace(front_pairs=front_pairs(contact, sternum.sphere))
    surface_names = [] if interior is None else interior.surface_names()
    restraint = NO_RESTRAINT if restraint is None else restraint
    belts = restraint.belt_model(body.sphere_names, body.sphere_radius)
    belt_names = [b.name for b in restraint.belts]
    if chest_from_data and sternum.segment >= 0:
        # the belt share of the arrangement on the chest: the belts wrapping its sphere
        # (occupant/thorax.py BELT_ARRANGEMENTS)
        sternum = sternum._replace(belt_share=belt_share_for(
            int(np.count_nonzero(belts.sphere == sternum.sphere))))
    pair_dmax = np.zeros(contact.pair_sphere.shape[0])
    belts, sh_pos, sh_side = belt_shoulder_points(body, belts, y0[: body.nq])
    belt_state = initial_belt_state(belts, sphere_positions(body, y0[: body.nq]), body.sphere_radius,
                                    sh_pos, sh_side)
    applied_seg, applied_pt, applied_fn = _applied_loads(body, applied_forces)
    if joint_torques is not None and not callable(joint_torques):
        raise InputError("simulate: joint_torques must be a function of time t (n,) -> (n, nv)")
    options = make_options(scale_springs, scale_damping, use_stops, applied_seg, applied_pt,
                           body.nv if joint_torques is not None else 0)
    n_cols = BASE_COLUMNS + 3 * len(applied_seg) + options.n_torque
    W = make_work(body.n_segments, body.nv, len(body.sphere_names), len(pair_dmax),
                  len(belt_names), n_cols)

    def table(t0_, dt_, n_):
        tab_ = base_table(path, t0_, dt_, n_, gravity)
        if n_cols == BASE_COLUMNS:
            return tab_
        t_ = t0_ + dt_ * np.arange(n_)
        extra = [np.asarray(fn(t_), dtype=float).reshape(n_, 3) for fn in applied_fn]
        if joint_torques is not None:
            tq = np.asarray(joint_torques(t_), dtype=float)
            if tq.shape != (n_, body.nv):
                raise InputError(f"simulate: joint_torques(t) returned shape {tq.shape}, expected ({n_}, {body.nv})")
            extra.append(tq)
        out_ = np.hstack([tab_, *extra])
        if not np.all(np.isfinite(out_)):
            raise InputError("simulate: applied forces or joint torques are not finite")
        return out_

    history = History(pair_dmax, belt_state)
    # t NaN until reached, so a progress watcher can count the rows done
    rec = make_record(n_out, len(y0), len(pair_dmax), len(belt_names),
                      0.0 if progress is None else np.nan)
    throttle = ProgressThrottle(progress, duration_s)

    def limits_for(tab_) -> Limits:
        return Limits(float(max_relative_speed_mps), float(max_relative_omega_radps),
                      float(max_rom_excess_rad),
                      _energy_bound(body, tab_, y0[: body.nq], v, energy_margin))
    stats = {}
    if method == "rk4":
        if not (dt_s > 0):
            raise InputError(f"simulate: dt_s = {dt_s!r} must be positive")
        every = int(round(out_dt / dt_s))
        if every < 1 or abs(every * dt_s - out_dt) > 1e-9 * out_dt:
            raise InputError(
                f"simulate: dt_s = {dt_s} s must divide the output interval {out_dt} s "
                f"(output_rate_hz = {output_rate_hz})"
            )
        n_steps = (n_out - 1) * every
        base_dt = dt_s / 2.0  # the RK4 stages land on the table's nodes: no interpolation error
        tab = table(t0, base_dt, 2 * n_steps + 2)
        limits = limits_for(tab)
        model = Model(B, BaseMotion(t0, base_dt, tab), contact, belts, options, sternum)
        t_run = time.perf_counter()
        with throttle.watching(_rows_done_s(rec.t, out_dt, duration_s), "occupant-progress"):
            status, index, t_fail, n_rec, n_eval = itg.integrate_rk4(
                y0, t0, dt_s, n_steps, every, model, history, limits, W, rec)
        stats = {"steps": int(n_steps), "evaluations": int(n_eval), "dt_s": dt_s}
    else:
        base_dt = min(base_dt_s, out_dt / 2)
        n_tab = int(np.ceil(duration_s / base_dt)) + 2
        tab = table(t0, base_dt, n_tab)
        limits = limits_for(tab)
        model = Model(B, BaseMotion(t0, base_dt, tab), contact, belts, options, sternum)
        # a rigid chest holds the sternum's two states at 0: out of the error norm (inf)
        held = sternum.segment < 0
        atol = np.concatenate([np.full(body.nq, atol_q), np.full(body.nv, atol_v),
                               [np.inf, np.inf] if held else [atol_q, atol_v]])
        control = DopriControl(float(min(1e-5, h_max_s)), float(h_min_s), float(h_max_s),
                               float(rtol), atol, int(max_steps))
        st = np.zeros(4)
        t_run = time.perf_counter()
        with throttle.watching(_rows_done_s(rec.t, out_dt, duration_s), "occupant-progress"):
            status, index, t_fail, n_rec = itg.integrate_dopri(
                y0, t0, t0 + (n_out - 1) * out_dt, out_dt, control, model, history, limits, W,
                rec, st)
        stats = {"accepted": int(st[0]), "rejected": int(st[1]), "evaluations": int(st[2]),
                 "min_step_s": float(st[3]), "rtol": rtol, "atol_q": atol_q, "atol_v": atol_v}
    t_integrated = time.perf_counter()
    if status != itg.STATUS_OK:
        raise SimulationError(_describe_failure(body, surface_names, contact.pair_sphere,
                                                contact.pair_surface, belt_names, status, index,
                                                t_fail, method, h_min_s))
    if n_rec != n_out:
        raise SimulationError(f"occupant simulation ({method}) recorded {n_rec} of {n_out} output rows")

    cuts = femur_cuts(body)
    out = make_outputs(n_out, body.n_segments, body.nv, len(body.sphere_names), len(belt_names),
                       len(cuts.names))
    evaluate_outputs(rec, model, cuts.arrays(), W, out)
    raw = out._asdict()
    for key in ("cg_acc", "spec_force", "joint_load", "femur", "sph_contact", "belt_tension"):
        if not np.all(np.isfinite(raw[key])):
            raise SimulationError(f"occupant simulation ({method}): non-finite {key} in the outputs")
    tables = build_tables(body, rec.t, raw, contact.pair_surface, belt_names, cuts.names)
    wall = time.perf_counter()
    meta = {
        "body": body.name, "interior": None if interior is None else interior.name,
        "restraint": restraint.option, "method": method, "t0_s": t0, "duration_s": duration_s,
        "output_rate_hz": output_rate_hz, "surface_names": surface_names, "belt_names": belt_names,
        # anchors A, B per belt (vehicle coordinates, m): span A of the belt_force table runs
        # from the body to A, span B to B
        "belt_anchors_m": {b.name: [np.asarray(b.anchor_a_m, float).tolist(),
                                    np.asarray(b.anchor_b_m, float).tolist()]
                           for b in restraint.belts},
        "sphere_names": list(body.sphere_names), "stats": stats,
        "chest": chest if sternum.segment >= 0 else "rigid",
        "wall_s": {"setup": t_run - wall0, "integrate": t_integrated - t_run,
                   "outputs": wall - t_integrated, "total": wall - wall0},
    }
    result = OccupantResult(tables, meta)
    result.raw_state = rec.y  # (n_out, nq + nv + 2) the recorded states [q, v, d, u] (not written to Parquet)
    throttle.finish()
    return result


__all__ = ["simulate", "StationaryPath", "empty_contact_model", "sphere_positions", "state_component"]
