"""Loading tables with hysteresis: the force law shared by interior contacts and belt webbing.

A loading table gives force against deflection (contacts, m) or strain (webbing, -): piecewise
linear through its points, starting at (0, 0), extrapolated beyond the last point with the last
segment's slope, zero for deflection <= 0.

Unloading (the path back from the largest deflection reached so far, `x_max`) is one of:

- `UNLOAD_ELASTIC` (0): back down the loading table (no energy lost).
- `UNLOAD_SLOPE` (1): a straight line of slope `param` (force per unit deflection) from
  (x_max, F(x_max)); it reaches zero force at the permanent set x_max - F(x_max)/param.
- `UNLOAD_SET_FRACTION` (2): a straight line from (x_max, F(x_max)) to zero force at the permanent
  set `param * x_max` (0 <= param < 1).
- `UNLOAD_SLOPE_FACTOR` (3): a straight line from (x_max, F(x_max)) of slope `param` (>= 1) times
  the steepest loading segment up to x_max (for a stiffening table, the slope at x_max): the
  loop keeps its shape as the deflection grows, as foam's does, and never lies above the table.
- `UNLOAD_CURVE` (4, webbing only: `webbing_force`): an unloading curve U (force against strain
  from (0, 0), its own table ux, uf) shifted along the strain axis until it passes through
  (x_max, F(x_max)): F_u(x) = U(x - x_max + U^-1(F(x_max))), zero force at the permanent set
  x_max - U^-1(F(x_max)). This is LS-DYNA's *MAT_SEATBELT (*MAT_B01) rule for its unloading
  curve ULCID (elastic below the loading curve's first non-zero force, which is taken as the
  yield force: `param` holds that force here).

Reloading runs back up the same line until x_max, then follows the loading table (the usual
ATB / MADYMO hysteresis rule). The force is never above the loading table and never negative, so
the area between the loading table and the unloading line is the energy one loop dissipates.

Where the unloading line lies above the loading table (a line softer than the table's segment
just below x_max), the force is the table's: the contact unloads elastically down the table
there and dissipates nothing on that stretch. `elastic_unloading_onset` gives the smallest x_max
from which that happens (exact for piecewise-linear tables): a slope-factor line never does with
a factor >= 1; a slope line never does if it is at least the steepest loading segment (the last
one continues past the table, so every segment can be reached); a permanent-set line does from
the start of a segment i (slope k_i, from (x_{i-1}, f_{i-1})) when
(1 - param) * k_i * x_{i-1} > f_{i-1}. The loader (occupant/interior.py) refuses such tables.
`x_max` is history state: callers propose `max(x_max, x)` and commit it on accepted steps only.
"""

from __future__ import annotations

import numpy as np

from occupant.kernel_options import PYTHON_ENTRY
from plumbing.kernel_cache import njit

UNLOAD_ELASTIC = 0
UNLOAD_SLOPE = 1
UNLOAD_SET_FRACTION = 2
UNLOAD_SLOPE_FACTOR = 3
UNLOAD_CURVE = 4
UNLOAD_MODES = {"elastic": UNLOAD_ELASTIC, "slope": UNLOAD_SLOPE, "set_fraction": UNLOAD_SET_FRACTION,
                "slope_factor": UNLOAD_SLOPE_FACTOR}
# the webbing's modes: the contacts' and the shifted unloading curve
WEBBING_UNLOAD_MODES = {**UNLOAD_MODES, "curve": UNLOAD_CURVE}


@njit(cache=True, fastmath=False, **PYTHON_ENTRY)
def table_force(x, tx, tf, n):
    """Loading-table force at deflection `x` (tables tx, tf of which the first n points count)."""
    if x <= 0.0:
        return 0.0
    for i in range(1, n):
        if x <= tx[i]:
            w = (x - tx[i - 1]) / (tx[i] - tx[i - 1])
            return tf[i - 1] + w * (tf[i] - tf[i - 1])
    slope = (tf[n - 1] - tf[n - 2]) / (tx[n - 1] - tx[n - 2])
    return tf[n - 1] + slope * (x - tx[n - 1])


@njit(cache=True, **PYTHON_ENTRY)
def table_inverse(f, tx, tf, n):
    """Deflection at which the (non-decreasing) loading table reaches force `f` (smallest such)."""
    if f <= 0.0:
        return 0.0
    for i in range(1, n):
        if f <= tf[i] and tf[i] > tf[i - 1]:
            return tx[i - 1] + (f - tf[i - 1]) / (tf[i] - tf[i - 1]) * (tx[i] - tx[i - 1])
    slope = (tf[n - 1] - tf[n - 2]) / (tx[n - 1] - tx[n - 2])
    if slope <= 0.0:
        return tx[n - 1]
    return tx[n - 1] + (f - tf[n - 1]) / slope


@njit(cache=True, **PYTHON_ENTRY)
def steepest_slope_to(x_max, tx, tf, n):
    """Steepest loading-table segment (force per unit deflection) with deflections below x_max
    (the first segment at least; the last one continues past the table)."""
    steepest = (tf[1] - tf[0]) / (tx[1] - tx[0])
    for i in range(2, n):
        if tx[i - 1] >= x_max:
            break
        k = (tf[i] - tf[i - 1]) / (tx[i] - tx[i - 1])
        if k > steepest:
            steepest = k
    return steepest


@njit(cache=True, **PYTHON_ENTRY)
def hysteresis_force(x, x_max, tx, tf, n, mode, param):
    """Force at deflection `x` given the largest deflection reached so far `x_max` (see module doc)."""
    if x <= 0.0:
        return 0.0
    f_load = table_force(x, tx, tf, n)
    if mode == UNLOAD_ELASTIC or x >= x_max:
        return f_load
    f_max = table_force(x_max, tx, tf, n)
    if mode == UNLOAD_SLOPE:
        slope = param
    elif mode == UNLOAD_SLOPE_FACTOR:
        slope = param * steepest_slope_to(x_max, tx, tf, n)
    else:
        slope = f_max / (x_max * (1.0 - param))
    f = f_max - slope * (x_max - x)
    if f < 0.0:
        return 0.0
    if f > f_load:
        return f_load
    return f


@njit(cache=True, **PYTHON_ENTRY)
def webbing_force(x, x_max, tx, tf, n, mode, param, ux, uf, un):
    """Webbing force at strain x given the largest strain reached so far x_max: the contacts'
    law (`hysteresis_force`), or with `UNLOAD_CURVE` the unloading curve (ux, uf, un points)
    shifted to pass through (x_max, F(x_max)), never above the loading table nor negative
    (module doc); `param` the yield force below which it unloads down the loading table."""
    if mode != UNLOAD_CURVE:
        return hysteresis_force(x, x_max, tx, tf, n, mode, param)
    if x <= 0.0:
        return 0.0
    f_load = table_force(x, tx, tf, n)
    if x >= x_max:
        return f_load
    f_max = table_force(x_max, tx, tf, n)
    if f_max <= param:
        return f_load
    shift = x_max - table_inverse(f_max, ux, uf, un)
    f = table_force(x - shift, ux, uf, un)
    if f > f_load:
        return f_load
    return f


def curve_permanent_set(x_max: float, tx, tf, ux, uf) -> float:
    """The strain at which the shifted unloading curve from x_max reaches zero force
    (`UNLOAD_CURVE`): x_max - U^-1(F(x_max)); negative when the curve is softer than the
    loading table there (it then meets the table on its way down and follows it)."""
    f_max = table_force(x_max, np.asarray(tx, float), np.asarray(tf, float), len(tx))
    return float(x_max - table_inverse(f_max, np.asarray(ux, float), np.asarray(uf, float),
                                       len(ux)))


def segment_slopes(tx: np.ndarray, tf: np.ndarray) -> np.ndarray:
    """Slope of each loading-table segment (force per unit deflection); the last one also holds
    beyond the table."""
    return np.diff(np.asarray(tf, float)) / np.diff(np.asarray(tx, float))


def elastic_unloading_onset(tx: np.ndarray, tf: np.ndarray, mode: int, param: float) -> float:
    """Smallest largest-deflection x_max from which unloading runs down the loading table (the
    unloading line lies above the table just below x_max), `inf` if it never does (module doc);
    0 for `UNLOAD_ELASTIC`, which always does.

    Exact for piecewise-linear tables: on segment i (slope k_i from (x_{i-1}, f_{i-1})) the line
    from x_max lies above the table just below x_max when its slope is less than k_i; a slope
    line has a fixed slope, a permanent-set line the slope F(x_max) / ((1 - param) x_max), which
    falls furthest short of k_i at the segment's start (F(x_max) - (1 - param) k_i x_max grows
    along the segment at param k_i). If the line stays below the table just below every x_max it
    stays below it down to zero force (it would otherwise cross the table from below at some
    deflection x' and be softer than the table just above x', a smaller x_max that fails)."""
    tx = np.asarray(tx, float)
    tf = np.asarray(tf, float)
    if mode == UNLOAD_ELASTIC:
        return 0.0
    if mode == UNLOAD_SLOPE_FACTOR:
        return float("inf") if param >= 1.0 else 0.0
    for i, k in enumerate(segment_slopes(tx, tf)):
        if mode == UNLOAD_SLOPE:
            soft = param < k
        else:
            soft = (1.0 - param) * k * tx[i] > tf[i] * (1.0 + 1e-12)
        if soft:
            return float(tx[i])
    return float("inf")


def loop_energy(x_max: float, tx: np.ndarray, tf: np.ndarray, mode: int, param: float,
                ux=None, uf=None) -> float:
    """Energy (J for contacts, J per metre of free length for webbing strain) dissipated by one
    load to `x_max` and full unload (numeric, exact for piecewise-linear tables up to the
    quadrature grid); ux, uf the unloading curve of `UNLOAD_CURVE`. For tests and reports."""
    xs = np.linspace(0.0, x_max, 20001)
    n = len(tx)
    ux = np.zeros(2) if ux is None else np.asarray(ux, float)
    uf = np.zeros(2) if uf is None else np.asarray(uf, float)
    load = np.array([table_force(x, tx, tf, n) for x in xs])
    unload = np.array([webbing_force(x, x_max, tx, tf, n, mode, param, ux, uf, len(ux))
                       for x in xs])
    return float(np.trapezoid(load - unload, xs))
