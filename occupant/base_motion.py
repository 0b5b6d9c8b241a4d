"""The vehicle's prescribed motion as the kernels read it: a table on a uniform time grid.

`base_table(path, t0, dt, n)` samples a `VehiclePath` (or anything with `sample(t)` and
`t_end_s`) at t0 + k dt into rows of BASE_COLUMNS (occupant/kernel_data.py); `simulate` appends
the applied loads' columns and wraps the table in a `BaseMotion`. `interpolate_base` (numba)
reads it at any t inside a derivative evaluation.
"""

from __future__ import annotations

import numpy as np

from occupant.array_copy import copy_1d
from occupant.kernel_data import BASE_COLUMNS
from occupant.kernel_options import CALLEE_ONLY
from plumbing.constants import G0
from plumbing.kernel_cache import njit


def base_table(path, t0: float, dt: float, n: int, gravity: bool = True) -> np.ndarray:
    """(n, 15) vehicle motion rows at t0 + k dt from a `VehiclePath` (or anything with sample()).

    Columns: omega (vehicle frame), v (CG velocity in vehicle coordinates), alpha, the linear
    part of the spatial acceleration minus gravity (a - omega x v - g, vehicle coordinates),
    gravity g in vehicle coordinates.
    """
    t = t0 + dt * np.arange(n)
    t = np.minimum(t, path.t_end_s)
    s = path.sample(t)
    q = s.quat_wxyz
    # R^T x for R(q) vehicle -> inertial, vectorised
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((len(t), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    to_vehicle = lambda vec: np.einsum("nji,nj->ni", R, vec)  # noqa: E731
    v = to_vehicle(s.velocity_mps)
    a = to_vehicle(s.accel_mps2)
    g = to_vehicle(np.tile([0.0, 0.0, -G0 if gravity else 0.0], (len(t), 1)))
    omega = s.omega_radps
    tab = np.empty((len(t), BASE_COLUMNS))
    tab[:, 0:3] = omega
    tab[:, 3:6] = v
    tab[:, 6:9] = s.alpha_radps2
    tab[:, 9:12] = a - np.cross(omega, v) - g
    tab[:, 12:15] = g
    return tab


@njit(cache=True, **CALLEE_ONLY)
def interpolate_base(base, t, out):
    """The `BaseMotion` base linearly interpolated at t (clamped to its ends) into out."""
    tab = base.table
    x = (t - base.t0_s) / base.dt_s
    n = tab.shape[0]
    if x <= 0.0:
        copy_1d(tab[0], out)
        return
    k = int(x)
    if k >= n - 1:
        copy_1d(tab[n - 1], out)
        return
    w = x - k
    for c in range(tab.shape[1]):
        out[c] = (1.0 - w) * tab[k, c] + w * tab[k + 1, c]
