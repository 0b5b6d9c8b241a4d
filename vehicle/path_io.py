"""`VehiclePath` to and from CSV and Parquet (schema `roadside-vehicle-path/1`, docs/vehicle-path.md "File schema").

One row per station, SI units, columns in this order:

| column | meaning | frame |
|---|---|---|
| `time_s` | time, strictly increasing (uniform for strapdown paths) | |
| `x_m, y_m, z_m` | CG position | inertial (X initial heading, Y left, Z up) |
| `qw, qx, qy, qz` | unit quaternion, scalar first, vehicle -> inertial | |
| `vx_mps, vy_mps, vz_mps` | CG velocity | inertial |
| `ax_mps2, ay_mps2, az_mps2` | CG acceleration (gravity not included) | inertial |
| `omega_x_radps, omega_y_radps, omega_z_radps` | angular velocity | vehicle (x fwd, y left, z up) |
| `alpha_x_radps2, alpha_y_radps2, alpha_z_radps2` | angular acceleration | vehicle |
| `roll_deg, pitch_deg, yaw_deg` | z-y'-x'' Euler angles, roll and yaw unwrapped | output only, ignored on read |

CSV: lines starting with `#` before the header carry the schema id and the path metadata as JSON
(`# roadside-vehicle-path/1` and `# metadata: {...}`); numbers are written with 17 significant
digits so a CSV round trip is exact. Parquet: the same columns (float64), the schema id and
metadata JSON in the file's key-value metadata (`roadside.schema`, `roadside.metadata`).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from plumbing.atomic import write_atomic
from plumbing.errors import InputError
from plumbing.jsonable import jsonable
from vehicle.path import VehiclePath

SCHEMA = "roadside-vehicle-path/1"
POSITION = ("x_m", "y_m", "z_m")
QUATERNION = ("qw", "qx", "qy", "qz")
VELOCITY = ("vx_mps", "vy_mps", "vz_mps")
ACCELERATION = ("ax_mps2", "ay_mps2", "az_mps2")
OMEGA = ("omega_x_radps", "omega_y_radps", "omega_z_radps")
ALPHA = ("alpha_x_radps2", "alpha_y_radps2", "alpha_z_radps2")
EULER = ("roll_deg", "pitch_deg", "yaw_deg")
COLUMNS = ("time_s", *POSITION, *QUATERNION, *VELOCITY, *ACCELERATION, *OMEGA, *ALPHA)


def path_table(path: VehiclePath) -> pd.DataFrame:
    """The stations as a table with the schema's columns (Euler angles appended)."""
    blocks = [
        path.time_s[:, None], path.position_m, path.quat_wxyz, path.velocity_mps,
        path.accel_mps2, path.omega_radps, path.alpha_radps2, np.degrees(path.euler_rpy_rad()),
    ]
    return pd.DataFrame(np.hstack(blocks), columns=[*COLUMNS, *EULER])


def write_path(path: VehiclePath, file: str | Path) -> Path:
    """Write CSV (`.csv`) or Parquet (`.parquet`, `.pq`) by the file's suffix, atomically."""
    file = Path(file)
    table = path_table(path)
    meta = json.dumps(jsonable(path.metadata), sort_keys=True, default=str)
    suffix = file.suffix.lower()
    if suffix == ".csv":
        text = io.StringIO()
        text.write(f"# {SCHEMA}\n# metadata: {meta}\n")
        table.to_csv(text, index=False, float_format="%.17g", lineterminator="\n")
        write_atomic(file, text.getvalue())
    elif suffix in (".parquet", ".pq"):
        arrow = pa.Table.from_pandas(table, preserve_index=False)
        arrow = arrow.replace_schema_metadata(
            {**(arrow.schema.metadata or {}), b"roadside.schema": SCHEMA.encode(), b"roadside.metadata": meta.encode()}
        )
        sink = pa.BufferOutputStream()
        pq.write_table(arrow, sink)
        write_atomic(file, sink.getvalue().to_pybytes())
    else:
        raise InputError(f"{file}: unknown path file type {file.suffix!r} (use .csv or .parquet)")
    return file


def read_path(file: str | Path) -> VehiclePath:
    """Read a path written by `write_path` (or any table with the schema's columns)."""
    file = Path(file)
    if not file.is_file():
        raise InputError(f"{file}: file not found")
    suffix = file.suffix.lower()
    meta: dict = {}
    try:
        if suffix == ".csv":
            with file.open(encoding="utf-8") as fh:
                for line in fh:
                    if not line.startswith("#"):
                        break
                    if line.startswith("# metadata:"):
                        meta = json.loads(line.split(":", 1)[1])
            table = pd.read_csv(file, comment="#", float_precision="round_trip")  # exact 17-digit values
        elif suffix in (".parquet", ".pq"):
            arrow = pq.read_table(file)
            raw = (arrow.schema.metadata or {}).get(b"roadside.metadata")
            meta = json.loads(raw) if raw else {}
            table = arrow.to_pandas()
        else:
            raise InputError(f"{file}: unknown path file type {file.suffix!r} (use .csv or .parquet)")
    except (ValueError, OSError, pa.ArrowException) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{file}: cannot be read as a vehicle path ({type(exc).__name__}: {exc})") from None
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        raise InputError(f"{file}: column {missing[0]!r} missing (a vehicle path needs {', '.join(COLUMNS)})")
    values = {}
    for c in COLUMNS:
        col = pd.to_numeric(table[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(col))
        if bad.size:
            raise InputError(f"{file}: column {c!r} has a missing or non-numeric value at row {int(bad[0])}")
        values[c] = col

    def block(names):
        return np.stack([values[c] for c in names], axis=1)

    meta.setdefault("source_file", str(file))
    try:
        return VehiclePath.from_arrays(
            values["time_s"], block(POSITION), block(QUATERNION), velocity_mps=block(VELOCITY),
            omega_radps=block(OMEGA), accel_mps2=block(ACCELERATION), alpha_radps2=block(ALPHA), metadata=meta,
        )
    except InputError as exc:
        raise InputError(f"{file}: {exc}") from None
