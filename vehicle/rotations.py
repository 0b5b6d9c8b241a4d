"""Unit-quaternion and rotation-vector algebra, vectorised over leading axes.

Conventions (docs/conventions.md): quaternions are scalar first `(w, x, y, z)` and rotate
vehicle-frame vectors into the inertial frame, `v_i = q ⊗ v_b ⊗ q*`. Attitude kinematics are
`q̇ = ½ q ⊗ (0, ω_b)` with ω_b the angular velocity in the vehicle (body) frame.

Right perturbations are used throughout: `q(t) = q0 ⊗ exp(θ(t))` with θ a body-frame rotation
vector. Then `ω_b = J_r(θ) θ̇`, with the right Jacobian of SO(3)

    J_r(θ) = I - (1 - cos s)/s² [θ]× + (s - sin s)/s³ [θ]×²,   s = |θ|,

and its inverse `J_r⁻¹(θ) = I + ½[θ]× + (1/s² - cot(s/2)/(2s)) [θ]×²`. Series expansions are used
below `_SMALL` rad where the closed forms lose digits to cancellation.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

_SMALL = 1e-2  # rad; series truncation error below this is < 1e-11 relative


def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product p ⊗ q, (..., 4) scalar first."""
    pw, px, py, pz = np.moveaxis(np.asarray(p, float), -1, 0)
    qw, qx, qy, qz = np.moveaxis(np.asarray(q, float), -1, 0)
    return np.stack(
        (
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ),
        axis=-1,
    )


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vehicle-frame vectors v (..., 3) into the inertial frame with q (..., 4)."""
    q = np.asarray(q, float)
    v = np.asarray(v, float)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate inertial vectors v into the vehicle frame (q* ⊗ v ⊗ q)."""
    return quat_rotate(quat_conjugate(q), v)


def quat_exp(theta: np.ndarray) -> np.ndarray:
    """Unit quaternion of the rotation vector theta (..., 3), rad."""
    theta = np.asarray(theta, float)
    s = np.linalg.norm(theta, axis=-1, keepdims=True)
    small = s < _SMALL
    s_safe = np.where(small, 1.0, s)
    half_sinc = np.where(small, 0.5 - s**2 / 48.0 + s**4 / 3840.0, np.sin(0.5 * s_safe) / s_safe)
    return np.concatenate((np.cos(0.5 * s), half_sinc * theta), axis=-1)


def quat_log(q: np.ndarray) -> np.ndarray:
    """Rotation vector (..., 3) of unit quaternions q, the shortest one (|θ| <= π)."""
    q = np.asarray(q, float)
    q = np.where(q[..., :1] < 0.0, -q, q)
    w = q[..., :1]
    u = q[..., 1:]
    n = np.linalg.norm(u, axis=-1, keepdims=True)
    small = n < _SMALL * 0.5
    n_safe = np.where(small, 1.0, n)
    w_safe = np.where(small, w, 1.0)
    # 2 atan2(n, w) / n, with its series for small n (w ~ 1 there)
    factor = np.where(
        small,
        2.0 / w_safe * (1.0 - n**2 / (3.0 * w_safe**2)),
        2.0 * np.arctan2(n_safe, w) / n_safe,
    )
    return factor * u


def make_continuous(q: np.ndarray) -> np.ndarray:
    """Flip signs along axis 0 so consecutive quaternions lie in the same hemisphere."""
    q = np.array(q, float, copy=True)
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate(([False], dots < 0.0))
    sign = np.where(np.logical_xor.accumulate(flips), -1.0, 1.0)
    return q * sign[:, None]


def _jacobian_coefficients(s: np.ndarray):
    """a(s) = (1-cos s)/s², b(s) = (s-sin s)/s³ and (da/ds)/s, (db/ds)/s, series for small s."""
    small = s < _SMALL
    x = np.where(small, 1.0, s)
    s2 = s * s
    a = np.where(small, 0.5 - s2 / 24.0 + s2 * s2 / 720.0, (1.0 - np.cos(x)) / x**2)
    b = np.where(small, 1.0 / 6.0 - s2 / 120.0 + s2 * s2 / 5040.0, (x - np.sin(x)) / x**3)
    da_s = np.where(
        small, -1.0 / 12.0 + s2 / 180.0, (x * np.sin(x) - 2.0 * (1.0 - np.cos(x))) / x**4
    )
    db_s = np.where(
        small, -1.0 / 60.0 + s2 / 1260.0, (1.0 - np.cos(x)) / x**4 - 3.0 * (x - np.sin(x)) / x**5
    )
    return a, b, da_s, db_s


def body_rates_from_rotvec(theta, theta_dot, theta_ddot):
    """Body angular velocity and acceleration of q0 ⊗ exp(θ(t)) from θ, θ̇, θ̈ (..., 3).

    ω = J_r(θ) θ̇ and α = dω/dt (the body-frame derivative of the body-frame ω, which equals the
    body-frame components of the inertial angular acceleration because ω × ω = 0).
    """
    theta = np.asarray(theta, float)
    theta_dot = np.asarray(theta_dot, float)
    theta_ddot = np.asarray(theta_ddot, float)
    s = np.linalg.norm(theta, axis=-1, keepdims=True)
    a, b, da_s, db_s = _jacobian_coefficients(s)
    t_x_td = np.cross(theta, theta_dot)
    t_x_t_x_td = np.cross(theta, t_x_td)
    omega = theta_dot - a * t_x_td + b * t_x_t_x_td
    t_x_tdd = np.cross(theta, theta_ddot)
    s_sdot = np.sum(theta * theta_dot, axis=-1, keepdims=True)  # s * ds/dt
    alpha = (
        theta_ddot
        - a * t_x_tdd
        + b * np.cross(theta, t_x_tdd)
        - da_s * s_sdot * t_x_td
        + db_s * s_sdot * t_x_t_x_td
        + b * np.cross(theta_dot, t_x_td)
    )
    return omega, alpha


def right_jacobian_inverse_apply(theta: np.ndarray, v: np.ndarray) -> np.ndarray:
    """J_r⁻¹(θ) v, (..., 3); valid for |θ| < 2π."""
    theta = np.asarray(theta, float)
    v = np.asarray(v, float)
    s = np.linalg.norm(theta, axis=-1, keepdims=True)
    small = s < _SMALL
    x = np.where(small, 1.0, s)
    c = np.where(
        small,
        1.0 / 12.0 + s * s / 720.0,
        1.0 / x**2 - np.cos(0.5 * x) / (2.0 * x * np.sin(0.5 * x)),
    )
    t_x_v = np.cross(theta, v)
    return v + 0.5 * t_x_v + c * np.cross(theta, t_x_v)


def rotvec_rates_from_body(theta, omega, alpha):
    """Inverse of `body_rates_from_rotvec`: θ̇ and θ̈ at θ that give body ω and α."""
    theta_dot = right_jacobian_inverse_apply(theta, omega)
    _, alpha_from_rate = body_rates_from_rotvec(theta, theta_dot, np.zeros_like(theta_dot))
    theta_ddot = right_jacobian_inverse_apply(theta, np.asarray(alpha, float) - alpha_from_rate)
    return theta_dot, theta_ddot


def quat_to_scipy(q: np.ndarray) -> Rotation:
    """scipy Rotation (scalar last inside scipy) from our scalar-first quaternions."""
    q = np.asarray(q, float)
    return Rotation.from_quat(q[..., [1, 2, 3, 0]])


def quat_from_scipy(rotation: Rotation) -> np.ndarray:
    return rotation.as_quat()[..., [3, 0, 1, 2]]


def euler_zyx_rad(q: np.ndarray, unwrap: bool = True) -> np.ndarray:
    """(..., 3) roll, pitch, yaw (rad) of the intrinsic z-y'-x'' (yaw-pitch-roll) sequence.

    With unwrap, roll and yaw are unwrapped along axis 0 so a full 360° roll reads as 2π, not as
    a jump back to 0 (meaningless near pitch ±90°, where the sequence is singular).
    """
    yaw_pitch_roll = quat_to_scipy(q).as_euler("ZYX")
    rpy = yaw_pitch_roll[..., ::-1]
    if unwrap and rpy.ndim == 2 and rpy.shape[0] > 1:
        rpy = rpy.copy()
        rpy[:, 0] = np.unwrap(rpy[:, 0])
        rpy[:, 2] = np.unwrap(rpy[:, 2])
    return rpy


def quat_from_euler_zyx(roll, pitch, yaw) -> np.ndarray:
    """Scalar-first quaternion of the intrinsic z-y'-x'' sequence (yaw, then pitch, then roll)."""
    angles = np.stack(np.broadcast_arrays(yaw, pitch, roll), axis=-1)
    return quat_from_scipy(Rotation.from_euler("ZYX", angles))


def angle_between_deg(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Angle (deg) of the rotation taking attitude p to attitude q."""
    relative = quat_multiply(quat_conjugate(p), q)
    return np.degrees(np.linalg.norm(quat_log(quat_normalize(relative)), axis=-1))
