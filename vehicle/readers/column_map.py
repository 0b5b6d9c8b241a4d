"""`--map`: which file column (or ISO-MME channel code) feeds which canonical channel, in which unit.

Three spellings, all turned into one `ColumnMap`:

- entries `CANONICAL=[-]SOURCE[:UNIT]`, repeated or comma-separated, e.g.
  `ax_g=ACCEL_X:m/s2,yaw_rate_dps=-YAW:rad/s`. A leading `-` on SOURCE flips the sign (for files
  whose axes differ from SAE J211); UNIT defaults to the canonical name's unit (or, for ISO-MME,
  to the unit in the channel header).
- a TOML file (`--map mapping.toml`):

      [columns]
      time_s = { column = "Time", unit = "ms" }
      ax_g = { column = "ACCEL_X", unit = "m/s2", scale = -1.0 }
      yaw_rate_dps = "YAW:rad/s"
      [header]            # same keys as the CSV '# key: value' header comments
      impact_speed_kmh = 100

- from Python, a dict {canonical: "SOURCE[:UNIT]" or ColumnSpec}.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from plumbing.errors import InputError
from plumbing.toml_files import read_toml
from vehicle.readers import canonical


@dataclass(frozen=True)
class ColumnSpec:
    """One mapped channel: the file's column name or ISO code, its unit, and a factor (-1 flips)."""

    source: str
    unit: str | None = None
    scale: float = 1.0

    def __post_init__(self) -> None:
        if not math.isfinite(self.scale) or self.scale == 0.0:
            raise InputError(
                f"column {self.source!r}: scale must be a finite non-zero factor, got {self.scale!r} "
                "(0 would zero the channel; -1 flips its sign)"
            )


@dataclass(frozen=True)
class ColumnMap:
    columns: dict[str, ColumnSpec] = field(default_factory=dict)
    header: dict[str, str] = field(default_factory=dict)
    origin: str = "--map"


def _check_target(target: str, where: str) -> str:
    target = target.strip()
    if target in canonical.TIME_ALTERNATIVES or canonical.parse(target) is not None:
        return target
    raise InputError(
        f"{where}: {target!r} is not a canonical channel name "
        "(e.g. time_s, ax_g, yaw_rate_dps, head_ax_g; see docs/formats.md)"
    )


def _check_one_time(columns: Mapping[str, ColumnSpec], where: str) -> None:
    times = [name for name in columns if name in canonical.TIME_ALTERNATIVES]
    if len(times) > 1:
        raise InputError(f"{where}: maps both {' and '.join(times)}; map one time column")


def _spec_from_text(text: str, where: str) -> ColumnSpec:
    text = text.strip()
    scale = 1.0
    if text.startswith("-"):
        scale, text = -1.0, text[1:].strip()
    source, unit = (text.rsplit(":", 1) + [None])[:2] if ":" in text else (text, None)
    if not source:
        raise InputError(f"{where}: empty source column")
    return ColumnSpec(source=source.strip(), unit=unit.strip() if unit else None, scale=scale)


def _from_entries(entries: Sequence[str], origin: str) -> ColumnMap:
    columns: dict[str, ColumnSpec] = {}
    for entry in entries:
        for part in entry.split(","):
            if not part.strip():
                continue
            if "=" not in part:
                raise InputError(f"{origin} {part.strip()!r}: expected CANONICAL=SOURCE[:UNIT]")
            target, text = part.split("=", 1)
            where = f"{origin} {part.strip()!r}"
            columns[_check_target(target, where)] = _spec_from_text(text, where)
    _check_one_time(columns, origin)
    return ColumnMap(columns=columns, origin=origin)


def _from_toml(path: Path) -> ColumnMap:
    where = str(path)
    data = read_toml(path)
    unknown = set(data) - {"columns", "header"}
    if unknown:
        raise InputError(f"{where}: unknown table(s) {sorted(unknown)} (expected [columns], [header])")
    columns: dict[str, ColumnSpec] = {}
    for target, value in data.get("columns", {}).items():
        field_where = f"{where}: columns.{target}"
        target = _check_target(target, field_where)
        if isinstance(value, str):
            columns[target] = _spec_from_text(value, field_where)
        elif isinstance(value, dict) and isinstance(value.get("column"), str):
            extra = set(value) - {"column", "unit", "scale"}
            if extra:
                raise InputError(f"{field_where}: unknown key(s) {sorted(extra)}")
            try:
                scale = float(value.get("scale", 1.0))
            except (TypeError, ValueError):
                raise InputError(f"{field_where}.scale: not a number ({value['scale']!r})") from None
            if not math.isfinite(scale) or scale == 0.0:
                raise InputError(
                    f"{field_where}.scale: must be a finite non-zero factor, got {value['scale']!r} "
                    "(0 would zero the channel; -1 flips its sign)"
                )
            columns[target] = ColumnSpec(value["column"], value.get("unit"), scale)
        else:
            raise InputError(f"{field_where}: expected \"SOURCE[:UNIT]\" or {{ column = ..., unit = ... }}")
    header = {str(k): str(v) for k, v in data.get("header", {}).items()}
    _check_one_time(columns, where)
    return ColumnMap(columns=columns, header=header, origin=where)


def parse_column_map(spec: ColumnMap | Mapping | str | Sequence[str] | None) -> ColumnMap:
    """Any accepted spelling of a column map (see module docstring) as a ColumnMap."""
    if spec is None:
        return ColumnMap()
    if isinstance(spec, ColumnMap):
        return spec
    if isinstance(spec, Mapping):
        columns = {}
        for target, value in spec.items():
            where = f"column_map[{target!r}]"
            target = _check_target(target, where)
            columns[target] = value if isinstance(value, ColumnSpec) else _spec_from_text(str(value), where)
        return ColumnMap(columns=columns, origin="column_map")
    entries = [spec] if isinstance(spec, str) else list(spec)
    tomls = [e for e in entries if e.strip().lower().endswith(".toml")]
    if tomls:
        if len(entries) != 1:
            raise InputError(f"--map {tomls[0]!r}: a TOML mapping file cannot be combined with other --map entries")
        path = Path(tomls[0].strip())
        if not path.is_file():
            raise InputError(f"--map {tomls[0]!r}: mapping file not found")
        return _from_toml(path)
    return _from_entries(entries, "--map")
