"""Error bounds of the strapdown path for sensor bias and white noise (derivations in docs/vehicle-path.md, "Error bounds").

Notation: T = time since the error source starts acting (bias onset, or the first sample for
noise), dt the sample interval, N the number of pre-trigger samples averaged for the offsets.

- Accelerometer bias b (vehicle frame, constant from its onset, so not removed by the
  pre-trigger offsets): R(q) b has the magnitude |b| in every attitude, so
  |δv| <= |b| T and |δp| <= |b| T²/2 (equality for a vehicle that does not rotate).
- Gyro bias β from its onset: the attitude error angle obeys dδθ/dt <= |β|, so δθ <= |β| T.
  It misdirects the specific force: |δa(t)| <= |f_cg(t)| δθ(t) (2 sin(δθ/2) <= δθ), so
  |δp(T)| <= ∫∫ |f_cg| |β| (u - t_b) du ds (a double integral taken over the actual |f_cg|;
  for a level vehicle at rest on the road, g0 |β| T³/6). Through the sensor-to-CG correction
  of a triad at r it adds at most |β||r| T + (2 ω_max + |β|)|β||r| T²/2.
- Accelerometer white noise, standard deviation σ per axis and sample: the position error of
  each axis is Σ_k w_k ε_k with w_k = dt (T - s_k) (integration weights), so without offset
  removal std = σ sqrt(Σ w_k²) ≈ σ sqrt(dt) T^{3/2} / sqrt(3). Removing the pre-trigger mean
  turns the mean of N noise samples into a bias; then the weights become w_k - (Σ w)/N on the
  pre-trigger samples, std = σ sqrt(Σ (w_k - W/N 1_pre)²) ≈ σ sqrt(dt T³/3 + T⁴/(4N) - ...).
- Gyro white noise σ_g: angle random walk σ_g sqrt(dt T) per axis, plus σ_g T / sqrt(N) from the
  offset mean (T after the trigger). Accelerometer and gyro offset residuals are body-fixed, so
  rotation of the vehicle can only reduce their effect: exact for a non-rotating vehicle, an
  upper bound (in the rms sense) otherwise.

These are first-order (small-error) results, valid while the errors are small angles.
"""

from __future__ import annotations

import numpy as np


def accel_bias_position_bound(elapsed_s, bias_mps2) -> np.ndarray:
    """|δp| <= |b| T²/2 for an accelerometer bias vector b acting for T = elapsed_s."""
    T = np.clip(np.asarray(elapsed_s, float), 0.0, None)
    return 0.5 * float(np.linalg.norm(bias_mps2)) * T**2


def gyro_bias_attitude_bound_rad(elapsed_s, bias_radps) -> np.ndarray:
    """δθ <= |β| T."""
    T = np.clip(np.asarray(elapsed_s, float), 0.0, None)
    return float(np.linalg.norm(bias_radps)) * T


def gyro_bias_position_bound(time_s, specific_force_mps2, bias_radps, onset_s: float) -> np.ndarray:
    """|δp(t)| <= ∫∫ |f_cg(u)| |β| (u - onset) du ds on the grid (trapezoid), (n,)."""
    t = np.asarray(time_s, float)
    f_norm = np.linalg.norm(np.asarray(specific_force_mps2, float), axis=1)
    rate = f_norm * gyro_bias_attitude_bound_rad(t - onset_s, bias_radps)
    dv = _cumtrapz(rate, t)
    return _cumtrapz(dv, t)


def gyro_bias_lever_position_bound(elapsed_s, bias_radps, offset_m, omega_max_radps: float) -> np.ndarray:
    """Extra |δp| of a gyro bias step through the sensor-to-CG correction of a triad at offset r.

    The differentiated gyro sees the step as an angular-acceleration impulse of area β, so
    α × r adds a velocity error |β × r| <= |β||r| at once; the centripetal term adds
    |δ(ω × (ω × r))| <= (2|ω| + |β|)|β||r|. Together |β||r| T + (2 ω_max + |β|)|β||r| T²/2.
    """
    T = np.clip(np.asarray(elapsed_s, float), 0.0, None)
    b = float(np.linalg.norm(bias_radps))
    r = float(np.linalg.norm(offset_m))
    return b * r * T + (2.0 * omega_max_radps + b) * b * r * 0.5 * T**2


def accel_noise_position_std(time_s, at_s, sigma_mps2: float, pre_mask=None) -> np.ndarray:
    """Standard deviation of one axis of the position error at times at_s from accelerometer
    white noise of std sigma per sample on the grid time_s, integrating from time_s[0]; with
    pre_mask, the mean over those samples is subtracted first (offset removal). Exact for
    trapezoid-like integration weights w_k = dt (T - s_k)."""
    t = np.asarray(time_s, float)
    dt = t[1] - t[0]
    pre = None if pre_mask is None else np.asarray(pre_mask, bool)
    n_pre = 0 if pre is None else int(pre.sum())
    out = []
    for T in np.atleast_1d(np.asarray(at_s, float)):
        w = np.clip(T - t, 0.0, None) * dt
        if n_pre:
            w = w - pre * (w.sum() / n_pre)
        out.append(sigma_mps2 * np.sqrt(np.sum(w * w)))
    return np.array(out)


def accel_noise_position_std_simple(elapsed_s, sigma_mps2: float, dt_s: float) -> np.ndarray:
    """σ sqrt(dt) T^{3/2} / sqrt(3): white accelerometer noise, no offset removal."""
    T = np.clip(np.asarray(elapsed_s, float), 0.0, None)
    return sigma_mps2 * np.sqrt(dt_s) * T**1.5 / np.sqrt(3.0)


def gyro_noise_angle_std_rad(elapsed_s, sigma_radps: float, dt_s: float, n_pre: int = 0) -> np.ndarray:
    """Per-axis attitude error std at T = elapsed_s after the trigger (end of the pre-trigger
    window), for a vehicle that does not rotate: the angle random walk σ² dt T plus the residual
    of the N-sample offset mean, (σ T)²/N (the pre-trigger part of the walk cancels against the
    mean exactly). Rotation of the vehicle only lowers the offset part (a body-fixed error
    integrates to less than |ε̄| T when the body turns), so for rotating vehicles it is a bound."""
    T = np.clip(np.asarray(elapsed_s, float), 0.0, None)
    var = sigma_radps**2 * dt_s * T
    if n_pre:
        var = var + (sigma_radps * T) ** 2 / n_pre
    return np.sqrt(var)


def _cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out
