"""Strapdown integration: `VehicleChannels` (accelerometers + rate gyros) -> `VehiclePath`.

The steps, each a choice documented in docs/vehicle-path.md, "Strapdown":

1. Checks (`vehicle.channel_checks`): uniform increasing time, finite values, saturated
   (flat-topped) channels, channels held at a lower rate; which rate axes exist decides the mode:
   all three -> 3-D path; yaw only -> planar path (warning); none -> straight-line planar path
   (warning); roll/pitch without yaw -> InputError.
2. Pre-impact offsets: over the pre-trigger window (t < `pre_trigger_end_s`, default 0) the vehicle
   is taken to run straight at constant speed, so the gyros should read 0 and the accelerometers
   R0ᵀ(0, 0, g0). Gyro means are subtracted; accelerometer means are replaced by that expected
   reading (so channels zeroed before the test, which read 0 at rest, and un-zeroed channels,
   which read +1 g on z, give the same path). With `initial_attitude="gravity"` roll and pitch
   come from the pre-trigger accelerometer mean instead, and accelerometer offsets are not removed
   (a bias and a tilt cannot be told apart).
3. Sensor to CG: each triad at offset r (vehicle frame) is moved to the CG with the rigid-body
   relation f_cg = f_s - α × r - ω × (ω × r); α from the gyros by the 5-point stencil
   (`alpha_source="gyro"`), or, with three or more non-collinear triads, f_cg and α are solved
   together by least squares from the triads (`alpha_source="accelerometers"`, no differentiated
   gyro). Several triads are combined axis by axis by least squares (equal weights).
4. Attitude: q̇ = ½ q ⊗ (0, ω) by classical RK4 per sample interval, with the rate at the
   interval midpoint from the cubic through the four nearest samples; renormalised each step.
   Local error O(h⁵), global O(h⁴) for smooth rates.
5. Translation: a = R(q) f_cg + g (inertial, g = (0, 0, -g0)); velocity and position are the
   exact first and second integrals of the not-a-knot cubic spline through a (O(h⁴)).
   Planar modes take a = Rz(ψ) (f_x, f_y, 0): the ground carries gravity and z stays 0.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.interpolate import CubicSpline

from plumbing.constants import G0
from plumbing.errors import InputError
from plumbing.kernel_cache import njit
from vehicle.channel_checks import check_channels, require_pre_trigger, warn_uncertain_offsets
from vehicle.channels import VehicleChannels
from vehicle.path import PathWarning, VehiclePath
from vehicle.rotations import quat_from_euler_zyx, quat_rotate, quat_rotate_inverse
from vehicle.stencils import stencil_derivatives

GRAVITY_MPS2 = np.array([0.0, 0.0, -G0])

Mode = Literal["3d", "planar-yaw", "planar-straight"]
__all__ = ["PathWarning", "StrapdownOptions", "integrate_attitude", "integrate_channels", "integrate_translation"]


@dataclass(frozen=True)
class StrapdownOptions:
    """Initial conditions and choices for `integrate_channels` (SI, radians).

    impact_speed_mps: speed along the initial vehicle x axis at the first sample (overrides the
        channels' metadata). initial_velocity_mps: full inertial velocity instead (overrides both).
    initial_attitude: "level" (roll = pitch = 0), "gravity" (roll, pitch from the mean
        pre-trigger accelerometer reading) or a quaternion (w, x, y, z) vehicle->inertial.
    heading_rad: initial yaw for "level" and "gravity".
    pre_trigger_end_s: samples with t < this form the pre-trigger (offset) window.
    remove_offsets: subtract pre-trigger gyro and accelerometer offsets; None (default) does so
        for measured data and not for simulated channels (metadata "simulated": True), which
        have no offsets and whose short pre-trigger is contact chatter, not a steady run.
    alpha_source: "gyro" (differentiated rates) or "accelerometers" (>= 3 non-collinear triads).
    check_saturation: reject flat-topped channels (InputError); False turns it into a warning.
    """

    impact_speed_mps: float | None = None
    initial_velocity_mps: tuple[float, float, float] | None = None
    initial_position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_attitude: str | tuple[float, float, float, float] = "level"
    heading_rad: float = 0.0
    pre_trigger_end_s: float = 0.0
    remove_offsets: bool | None = None
    alpha_source: Literal["gyro", "accelerometers"] = "gyro"
    check_saturation: bool = True


def integrate_channels(channels: VehicleChannels, options: StrapdownOptions | None = None, **kw) -> VehiclePath:
    """The vehicle path from recorded (or simulated) channels; see the module docstring.

    Options may be given as a StrapdownOptions or as keywords of it. Warnings (PathWarning) say
    which assumptions the path rests on; they are also listed in `path.metadata["warnings"]`.
    """
    opts = options or StrapdownOptions(**kw)
    if options is not None and kw:
        raise TypeError("give either a StrapdownOptions or keywords, not both")
    source = str(channels.metadata.get("source", "<channels>"))
    notes: list[str] = []

    def warn(message: str) -> None:
        notes.append(message)
        warnings.warn(message, PathWarning, stacklevel=3)

    t = check_channels(channels, check_saturation=opts.check_saturation, warn=warn)
    mode = _mode(channels, source, warn)
    omega = np.zeros((t.size, 3)) if channels.angular_rate_radps is None else np.array(channels.angular_rate_radps, float)
    if mode == "planar-yaw":
        omega[:, :2] = 0.0
    elif mode == "planar-straight":
        omega[:] = 0.0

    gravity_attitude = isinstance(opts.initial_attitude, str) and opts.initial_attitude == "gravity"
    remove_offsets = opts.remove_offsets
    if remove_offsets is None:
        remove_offsets = not bool(channels.metadata.get("simulated", False))
    pre = t < opts.pre_trigger_end_s
    if remove_offsets or gravity_attitude:
        require_pre_trigger(t, pre, source, remove_offsets, warn)
    has_pre = bool(np.count_nonzero(pre) >= 10)
    if remove_offsets and has_pre:
        warn_uncertain_offsets(channels, t, pre, source, warn)

    if remove_offsets and has_pre and mode != "planar-straight":
        gyro_offset = omega[pre].mean(axis=0)
        omega -= gyro_offset
    else:
        gyro_offset = np.zeros(3)

    if gravity_attitude and mode != "3d":
        warn(f"{source}: initial_attitude 'gravity' ignored: a planar path starts level")
    q0 = _initial_attitude(channels, opts, pre if has_pre else None, mode, source)
    expected_at_rest = quat_rotate_inverse(q0, -GRAVITY_MPS2)  # what a triad reads pre-impact
    forces = []
    for acc in channels.accelerometers:
        f = np.array(acc.specific_force_mps2, float)
        if remove_offsets and has_pre and not gravity_attitude:
            f -= f[pre].mean(axis=0) - expected_at_rest
        f[:, ~np.asarray(acc.axes, bool)] = 0.0
        forces.append(f)

    if mode == "3d" and not (remove_offsets and has_pre) and not gravity_attitude:
        _warn_if_zeroed(channels, forces, source, warn)
    alpha = stencil_derivatives(t, omega)[0]
    f_cg, alpha, axes_present = _specific_force_at_cg(channels, forces, omega, alpha, opts.alpha_source, source)
    if mode == "3d" and not all(axes_present):
        missing = ", ".join(a for a, ok in zip("xyz", axes_present, strict=True) if not ok)
        raise InputError(
            f"{source}: a 3-D path needs specific force on x, y and z, but axis {missing} was not "
            "recorded by any accelerometer"
        )
    if mode != "3d" and not axes_present[1]:
        warn(f"{source}: lateral (y) acceleration not recorded: the planar path assumes it is zero")

    quat = integrate_attitude(t, omega, q0)
    if mode == "3d":
        accel = quat_rotate(quat, f_cg) + GRAVITY_MPS2
    else:
        f_plane = f_cg.copy()
        f_plane[:, 2] = 0.0
        accel = quat_rotate(quat, f_plane)

    v0 = _initial_velocity(channels, opts, q0, source)
    position, velocity = integrate_translation(t, accel, v0, np.asarray(opts.initial_position_m, float))
    if mode != "3d":
        position[:, 2] = opts.initial_position_m[2]
        velocity[:, 2] = 0.0

    metadata = {
        "method": f"strapdown ({mode})",
        "source": source,
        "mode": mode,
        "warnings": notes,
        "offsets_removed": bool(remove_offsets and has_pre),
        "gyro_offset_radps": gyro_offset.tolist(),
        "initial_quat_wxyz": q0.tolist(),
        "initial_velocity_mps": v0.tolist(),
        "alpha_source": opts.alpha_source,
        "accelerometers": [a.name for a in channels.accelerometers],
    }
    return VehiclePath.from_arrays(t, position, quat, velocity, omega, accel, alpha, metadata=metadata)


# --------------------------------------------------------------------------- integration steps
def integrate_attitude(time_s: np.ndarray, omega_radps: np.ndarray, q0_wxyz: np.ndarray) -> np.ndarray:
    """(n, 4) attitudes from body rates by RK4 on q̇ = ½ q ⊗ (0, ω); midpoint rates from the cubic
    through the four nearest samples (one-sided in the first and last interval)."""
    w = np.asarray(omega_radps, float)
    n = w.shape[0]
    if n >= 4:
        mid = np.empty((n - 1, 3))
        mid[1:-1] = (-w[:-3] + 9.0 * w[1:-2] + 9.0 * w[2:-1] - w[3:]) / 16.0
        mid[0] = (5.0 * w[0] + 15.0 * w[1] - 5.0 * w[2] + w[3]) / 16.0
        mid[-1] = (w[-4] - 5.0 * w[-3] + 15.0 * w[-2] + 5.0 * w[-1]) / 16.0
    else:
        mid = 0.5 * (w[:-1] + w[1:])
    q0 = np.asarray(q0_wxyz, float)
    return _rk4_quaternion(np.asarray(time_s, float), w, mid, q0 / np.linalg.norm(q0))


@njit(cache=True)
def _qdot(q, w):
    return 0.5 * np.array(
        (
            -q[1] * w[0] - q[2] * w[1] - q[3] * w[2],
            q[0] * w[0] + q[2] * w[2] - q[3] * w[1],
            q[0] * w[1] - q[1] * w[2] + q[3] * w[0],
            q[0] * w[2] + q[1] * w[1] - q[2] * w[0],
        )
    )


@njit(cache=True)
def _rk4_quaternion(t, w, mid, q0):
    n = t.shape[0]
    out = np.empty((n, 4))
    q = q0.copy()
    out[0] = q
    for k in range(n - 1):
        h = t[k + 1] - t[k]
        k1 = _qdot(q, w[k])
        k2 = _qdot(q + 0.5 * h * k1, mid[k])
        k3 = _qdot(q + 0.5 * h * k2, mid[k])
        k4 = _qdot(q + h * k3, w[k + 1])
        q = q + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        q = q / np.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
        out[k + 1] = q
    return out


def integrate_translation(time_s, accel_mps2, v0_mps, p0_m) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity (n, 3): exact integrals of the not-a-knot cubic spline through the
    acceleration samples, starting from p0, v0 at time_s[0]."""
    t = np.asarray(time_s, float)
    spline = CubicSpline(t, accel_mps2)
    v_spline = spline.antiderivative(1)
    p_spline = spline.antiderivative(2)
    dt = (t - t[0])[:, None]
    velocity = v0_mps + v_spline(t) - v_spline(t[0])
    position = p0_m + v0_mps * dt + p_spline(t) - p_spline(t[0]) - v_spline(t[0]) * dt
    return position, velocity


# --------------------------------------------------------------------------- helpers
def _mode(channels: VehicleChannels, source: str, warn) -> Mode:
    roll, pitch, yaw = (bool(a) for a in channels.rate_axes)
    if channels.angular_rate_radps is None:
        roll = pitch = yaw = False
    if roll and pitch and yaw:
        return "3d"
    if yaw:
        missing = " and ".join(n for n, ok in (("roll", roll), ("pitch", pitch)) if not ok)
        warn(
            f"{source}: {missing} rate not recorded: building a planar path (level attitude, "
            "heading from the yaw rate, no vertical motion); any roll or pitch is ignored"
        )
        return "planar-yaw"
    if roll or pitch:
        raise InputError(
            f"{source}: yaw rate is missing while roll/pitch rates are recorded; a path needs all "
            "three rates (3-D) or the yaw rate (planar)"
        )
    warn(
        f"{source}: no angular-rate channels: building a straight-line planar path (no rotation, "
        "no vertical motion) from the x and y accelerations only"
    )
    return "planar-straight"


def _initial_attitude(channels, opts: StrapdownOptions, pre, mode: Mode, source: str) -> np.ndarray:
    choice = opts.initial_attitude
    if not isinstance(choice, str):
        q = np.asarray(choice, float)
        if q.shape != (4,) or not np.all(np.isfinite(q)) or np.linalg.norm(q) < 1e-6:
            raise InputError(f"{source}: initial_attitude must be a unit quaternion (w, x, y, z), got {choice!r}")
        q = q / np.linalg.norm(q)
        tilt = np.linalg.norm(quat_rotate(q, np.array([0.0, 0.0, 1.0]))[:2])
        if mode != "3d" and tilt > 1e-6:
            raise InputError(f"{source}: a planar path needs a level initial attitude, got a tilt of {np.degrees(np.arcsin(min(tilt, 1.0))):.3g} deg")
        return q
    if choice == "level" or mode != "3d":
        if choice not in ("level", "gravity"):
            raise InputError(f"{source}: initial_attitude must be 'level', 'gravity' or a quaternion, got {choice!r}")
        return quat_from_euler_zyx(0.0, 0.0, opts.heading_rad)
    if choice != "gravity":
        raise InputError(f"{source}: initial_attitude must be 'level', 'gravity' or a quaternion, got {choice!r}")
    if pre is None:
        raise InputError(f"{source}: initial_attitude 'gravity' needs pre-trigger samples (t < {opts.pre_trigger_end_s} s)")
    acc = channels.cg
    if not all(acc.axes):
        raise InputError(f"{source}: initial_attitude 'gravity' needs all three axes of accelerometer {acc.name!r}")
    f = np.asarray(acc.specific_force_mps2, float)[pre].mean(axis=0)
    norm = float(np.linalg.norm(f))
    if abs(norm - G0) > 0.1 * G0:
        raise InputError(
            f"{source}: initial_attitude 'gravity' needs un-zeroed accelerometers, but the pre-trigger "
            f"mean of {acc.name!r} is {norm / G0:.3f} g, not about 1 g (use 'level')"
        )
    roll = np.arctan2(f[1], f[2])
    pitch = np.arctan2(-f[0], np.hypot(f[1], f[2]))
    return quat_from_euler_zyx(roll, pitch, opts.heading_rad)


def _warn_if_zeroed(channels, forces, source: str, warn) -> None:
    """Without offset removal a 3-D path needs true specific force (about 1 g at rest): channels
    zeroed before the test would put a 1 g vertical error into the path."""
    n = min(10, forces[0].shape[0])
    magnitude = float(np.linalg.norm(forces[0][:n].mean(axis=0)))
    if magnitude < 0.5 * G0:
        warn(
            f"{source}: accelerometer {channels.accelerometers[0].name!r} reads {magnitude / G0:.3g} g at the "
            "start, not about 1 g: if the channels were zeroed before the test, the path is wrong by 1 g "
            "vertically; give a pre-trigger window (t < 0) so the offsets can be removed"
        )


def _initial_velocity(channels, opts: StrapdownOptions, q0, source: str) -> np.ndarray:
    if opts.initial_velocity_mps is not None:
        v0 = np.asarray(opts.initial_velocity_mps, float)
        if v0.shape != (3,) or not np.all(np.isfinite(v0)):
            raise InputError(f"{source}: initial_velocity_mps must be 3 finite numbers, got {opts.initial_velocity_mps!r}")
        return v0
    speed = opts.impact_speed_mps if opts.impact_speed_mps is not None else channels.impact_speed_mps
    if speed is None:
        raise InputError(
            f"{source}: impact speed unknown (not in the test metadata); give it "
            "(--speed-kmh on the command line, impact_speed_mps in Python)"
        )
    if not np.isfinite(speed) or speed < 0:
        raise InputError(f"{source}: impact speed must be a finite non-negative number, got {speed!r}")
    return quat_rotate(q0, np.array([float(speed), 0.0, 0.0]))


def _specific_force_at_cg(channels, forces, omega, alpha_gyro, alpha_source, source):
    """Combine the triads into the CG specific force (n, 3); returns (f_cg, alpha, axes_present)."""
    accels = channels.accelerometers
    if not accels:
        raise InputError(f"{source}: no vehicle accelerometer channels")
    masks = np.array([np.asarray(a.axes, bool) for a in accels])  # (m, 3)
    positions = np.array([np.asarray(a.position_m, float) for a in accels])  # (m, 3)
    present = tuple(bool(x) for x in masks.any(axis=0))
    if alpha_source == "gyro":
        total = np.zeros_like(omega)
        for f, r, mask in zip(forces, positions, masks, strict=True):
            lever = np.cross(alpha_gyro, r) + np.cross(omega, np.cross(omega, r))
            total += (f - lever) * mask
        count = masks.sum(axis=0)
        return total / np.maximum(count, 1), alpha_gyro, present
    if alpha_source != "accelerometers":
        raise InputError(f"{source}: alpha_source must be 'gyro' or 'accelerometers', got {alpha_source!r}")
    # rows: f_i,j - (ω × (ω × r_i))_j = f_cg,j - ([r_i]× α)_j for each recorded axis j of unit i
    rows, rhs = [], []
    for f, r, mask in zip(forces, positions, masks, strict=True):
        skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        centripetal = np.cross(omega, np.cross(omega, r))
        for j in np.flatnonzero(mask):
            rows.append(np.concatenate((np.eye(3)[j], -skew[j])))
            rhs.append(f[:, j] - centripetal[:, j])
    design = np.array(rows)
    if np.linalg.matrix_rank(design) < 6:
        raise InputError(
            f"{source}: alpha_source 'accelerometers' needs at least three non-collinear triaxial "
            f"accelerometers to resolve angular acceleration; got {len(accels)}"
        )
    solution = np.linalg.pinv(design) @ np.array(rhs)  # (6, n)
    return solution[:3].T.copy(), solution[3:].T.copy(), present
