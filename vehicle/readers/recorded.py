"""`RecordedSignals`: what a file holds, by canonical name, before the frame change.

Both readers fill one of these (SI values, SAE J211 axes, as the file states them) and
`to_vehicle_channels` turns it into the `VehicleChannels` contract (vehicle frame x forward,
y left, z up). The writers go the other way with `from_vehicle_channels`. Keeping the frame change
in this one place means CSV and ISO-MME cannot disagree about signs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from criteria.series import check_finite
from plumbing.errors import InputError
from vehicle.channels import Accelerometer, VehicleChannels
from vehicle.readers import canonical
from vehicle.readers.record_limits import check_sample_count
from vehicle.readers.timegrid import uniform_time

# SAE J211 (x fwd, y right, z down) <-> vehicle frame (x fwd, y left, z up): a half turn about x,
# so positions, accelerations and angular rates all flip y and z. It is its own inverse.
J211_TO_VEHICLE = np.array([1.0, -1.0, -1.0])

SOURCE_CONVENTION = "SAE J211 / ISO 6487 (x forward, y right, z down)"


@dataclass
class RecordedSignals:
    """A test as read: time, SI channel values keyed by canonical name, SAE J211 axes.

    labels: canonical name -> how the file names it (column, ISO code), for error messages.
    cfc: canonical name -> filter class already applied (None = raw or unknown).
    sensor_positions_m: accelerometer group -> (3,) position relative to the CG, J211 axes.
    """

    source: str
    time_s: np.ndarray
    values: dict[str, np.ndarray] = field(default_factory=dict)
    labels: dict[str, str] = field(default_factory=dict)
    cfc: dict[str, int | None] = field(default_factory=dict)
    sensor_positions_m: dict[str, np.ndarray] = field(default_factory=dict)
    impact_speed_mps: float | None = None
    metadata: dict[str, object] = field(default_factory=dict)


def _triad(rec: RecordedSignals, group: str, n: int) -> tuple[np.ndarray, tuple[bool, bool, bool]] | None:
    """(n, 3) J211 values of a triad and its axis mask, or None if no axis is present."""
    names = [canonical.name_of(group, axis) for axis in range(3)]
    present = tuple(name in rec.values for name in names)
    if not any(present):
        return None
    stacked = np.zeros((n, 3))
    for axis, name in enumerate(names):
        if present[axis]:
            stacked[:, axis] = rec.values[name]
    return stacked, present  # type: ignore[return-value]


def to_vehicle_channels(rec: RecordedSignals) -> VehicleChannels:
    """Validate and convert to the VehicleChannels contract (vehicle frame, SI)."""
    check_sample_count(rec.source, "the record", np.size(rec.time_s))  # every format (LS-DYNA too)
    time_s = uniform_time(rec.time_s, rec.source, rec.labels.get(canonical.TIME, canonical.TIME))
    n = time_s.size
    if not rec.values:
        raise InputError(f"{rec.source}: no recognised channels (see docs/formats.md)")
    for name, values in rec.values.items():
        if values.shape != (n,):
            raise InputError(
                f"{rec.source}: {rec.labels.get(name, name)} has {values.shape[0]} samples, "
                f"time has {n}"
            )
        check_finite(values, rec.labels.get(name, name), source=rec.source, time_s=time_s)

    groups = list(dict.fromkeys(canonical.parse(name).group for name in rec.values))
    accelerometers = []
    for group in [canonical.CG] + [g for g in groups if canonical.is_extra_sensor(g)]:
        triad = _triad(rec, group, n)
        if triad is None:
            continue
        if group in rec.sensor_positions_m:
            position = np.asarray(rec.sensor_positions_m[group], dtype=float)
        elif group == canonical.CG:
            position = np.zeros(3)
        else:
            raise InputError(
                f"{rec.source}: accelerometer {group!r} has no position "
                f"(give '{group}_position_m: x, y, z' in metres, SAE J211 axes)"
            )
        accelerometers.append(
            Accelerometer(
                name=group,
                position_m=position * J211_TO_VEHICLE,
                specific_force_mps2=triad[0] * J211_TO_VEHICLE + 0.0,  # + 0.0: no -0.0
                axes=triad[1],
            )
        )

    rates = _triad(rec, canonical.RATE, n)
    dummy: dict[str, np.ndarray] = {}
    dummy_axes: dict[str, tuple[bool, bool, bool]] = {}
    for group in canonical.DUMMY_TRIADS:
        triad = _triad(rec, group, n)
        if triad is not None:
            dummy[canonical.DUMMY_KEYS[group]] = triad[0] * J211_TO_VEHICLE + 0.0
            dummy_axes[canonical.DUMMY_KEYS[group]] = triad[1]
    for name, scalar in canonical.SCALAR_DUMMY.items():
        if name in rec.values:
            # femur axial force, neck load cell and chest deflection keep their J211 signs
            # (femur / neck tension positive, neck flexion positive, chest compression
            # negative): load-cell conventions, not vectors of the vehicle frame
            dummy[scalar.key] = rec.values[name].astype(float)

    metadata = {
        "source": rec.source,
        "source_convention": SOURCE_CONVENTION,
        "channels": dict(rec.labels),
        "dummy_axes": dummy_axes,
        **rec.metadata,
    }
    return VehicleChannels(
        time_s=time_s,
        accelerometers=tuple(accelerometers),
        angular_rate_radps=None if rates is None else rates[0] * J211_TO_VEHICLE + 0.0,
        rate_axes=(False, False, False) if rates is None else rates[1],
        dummy=dummy,
        impact_speed_mps=rec.impact_speed_mps,
        cfc=dict(rec.cfc),
        metadata=metadata,
    )


def from_vehicle_channels(channels: VehicleChannels, where: str) -> RecordedSignals:
    """The inverse of `to_vehicle_channels`, for the writers (recorded axes only)."""
    rec = RecordedSignals(
        source=where,
        time_s=np.asarray(channels.time_s, dtype=float),
        impact_speed_mps=channels.impact_speed_mps,
    )

    def put_triad(group: str, values: np.ndarray, axes) -> None:
        j211 = np.asarray(values, dtype=float) * J211_TO_VEHICLE
        for axis in range(3):
            if axes[axis]:
                name = canonical.name_of(group, axis)
                rec.values[name] = j211[:, axis]
                rec.cfc[name] = _cfc_for(channels, name, group)

    used: set[str] = set()
    for index, acc in enumerate(channels.accelerometers):
        group = canonical.CG if index == 0 else _sensor_group(acc.name, index, used)
        used.add(group)
        put_triad(group, acc.specific_force_mps2, acc.axes)
        if group != canonical.CG or np.any(acc.position_m != 0):
            rec.sensor_positions_m[group] = np.asarray(acc.position_m, dtype=float) * J211_TO_VEHICLE
    if channels.angular_rate_radps is not None:
        put_triad(canonical.RATE, channels.angular_rate_radps, channels.rate_axes)
    dummy_axes = channels.metadata.get("dummy_axes", {}) or {}
    known = set(canonical.DUMMY_KEYS.values()) | {c.key for c in canonical.SCALAR_DUMMY.values()}
    for key in channels.dummy:
        if key not in known:
            raise InputError(f"{where}: dummy channel {key!r} has no file name (known: {sorted(known)})")
    for group in canonical.DUMMY_TRIADS:
        key = canonical.DUMMY_KEYS[group]
        if key in channels.dummy:
            put_triad(group, channels.dummy[key], tuple(dummy_axes.get(key, (True, True, True))))
    for name, scalar in canonical.SCALAR_DUMMY.items():
        if scalar.key in channels.dummy:
            rec.values[name] = np.asarray(channels.dummy[scalar.key], dtype=float)
            rec.cfc[name] = _cfc_for(channels, name, scalar.group)
    rec.metadata = {k: v for k, v in channels.metadata.items() if isinstance(v, (str, int, float))}
    return rec


def _cfc_for(channels: VehicleChannels, name: str, group: str) -> int | None:
    """The filter class of a channel: by canonical name, else by group, else None."""
    if name in channels.cfc:
        return channels.cfc[name]
    return channels.cfc.get(group)


def _sensor_group(name: str, index: int, used: set[str]) -> str:
    """A file-safe, unused group name for an extra accelerometer (lowercase letters, digits)."""
    cleaned = "".join(ch for ch in name.lower() if ch.isascii() and ch.isalnum())
    if canonical.valid_sensor_name(cleaned) and cleaned not in used:
        return cleaned
    return f"acc{index}"
