"""Static model data as TOML: loading, `key=value` overrides, and field checks.

Vehicles, hardware and test presets are data files. Every one is read the same way: parse the
TOML, apply overrides (`wheels.tyre_friction=0.6`, `mass_kg=1150`, `barrel_mass_kg=[90, 180]`),
then the typed spec checks each field and raises `InputError` naming the file and field.
"""

from __future__ import annotations

import copy
import functools
import math
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from plumbing.errors import InputError
from plumbing.toml_files import read_toml as read_plain_toml


def read_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML file; a syntax error becomes an `InputError` naming the file.

    Parsed once per version of the file (path, modification time, size) and handed out as a
    copy: a batch design resolves every variant's vehicle, and finding one by name reads all
    the vehicle files (33 x 5 parses, 0.15 s, for a 32-variant design)."""
    path = Path(path)
    stat = path.stat()  # FileNotFoundError passes to the caller
    return copy.deepcopy(_parsed(str(path), stat.st_mtime_ns, stat.st_size))


@functools.lru_cache(maxsize=256)
def _parsed(path: str, mtime_ns: int, size: int) -> dict[str, Any]:
    return read_plain_toml(Path(path))


def parse_override(text: str, source: str = "--set") -> tuple[list[str], Any]:
    """`a.b=value` -> (["a", "b"], value); the value is read as a TOML value, else a string."""
    if "=" not in text:
        raise InputError(f"{source}: override {text!r} is not of the form key=value")
    key, raw = (s.strip() for s in text.split("=", 1))
    if not key or any(not part for part in key.split(".")):
        raise InputError(f"{source}: override {text!r} has an empty key")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key.split("."), value


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str], source: str) -> dict[str, Any]:
    """A copy of `data` with each `key=value` applied; the key must already exist (typo guard)
    and a number stays a number, a list a list."""
    out = copy.deepcopy(dict(data))
    for text in overrides:
        keys, value = parse_override(text, source)
        node: Any = out
        for depth, part in enumerate(keys):
            if not isinstance(node, dict) or part not in node:
                where = ".".join(keys[: depth + 1])
                known = ", ".join(sorted(node)) if isinstance(node, dict) else "(not a table)"
                raise InputError(f"{source}: override key {where!r} does not exist (known: {known})")
            if depth < len(keys) - 1:
                node = node[part]
        old = node[keys[-1]]
        node[keys[-1]] = _coerce_like(old, value, source, ".".join(keys))
    return out


def _coerce_like(old: Any, new: Any, source: str, key: str) -> Any:
    if isinstance(old, bool):
        if not isinstance(new, bool):
            raise InputError(f"{source}: override {key}={new!r} must be true or false")
        return new
    if isinstance(old, (int, float)):
        if isinstance(new, bool) or not isinstance(new, (int, float)):
            raise InputError(f"{source}: override {key}={new!r} must be a number")
        return float(new) if isinstance(old, float) else new
    if isinstance(old, list):
        if not isinstance(new, list):
            raise InputError(f"{source}: override {key}={new!r} must be a list like [1.0, 2.0]")
        return new
    if isinstance(old, dict):
        raise InputError(f"{source}: override {key} names a table, not a field")
    return str(new)


class FieldReader:
    """Typed access to one table of a data file, with errors naming file and field."""

    def __init__(self, data: Mapping[str, Any], source: str, prefix: str = "") -> None:
        self.data = data
        self.source = source
        self.prefix = prefix

    def _name(self, key: str) -> str:
        return f"{self.prefix}{key}"

    def table(self, key: str) -> FieldReader:
        value = self.data.get(key)
        if not isinstance(value, Mapping):
            raise InputError(f"{self.source}: table [{self._name(key)}] is missing")
        return FieldReader(value, self.source, f"{self._name(key)}.")

    def number(self, key: str, *, low: float | None = None, high: float | None = None,
               low_open: bool = False, default: float | None = None) -> float:
        """A finite number inside [low, high] (or (low, high] with low_open)."""
        if key not in self.data:
            if default is not None:
                return float(default)
            raise InputError(f"{self.source}: field {self._name(key)} is missing")
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"{self.source}: field {self._name(key)} = {value!r} is not a finite number")
        value = float(value)
        if low is not None and (value < low or (low_open and value == low)):
            bound = f"> {low:g}" if low_open else f">= {low:g}"
            raise InputError(f"{self.source}: field {self._name(key)} = {value:g} must be {bound}")
        if high is not None and value > high:
            raise InputError(f"{self.source}: field {self._name(key)} = {value:g} must be <= {high:g}")
        return value

    def positive(self, key: str, **kw: Any) -> float:
        return self.number(key, low=0.0, low_open=True, **kw)

    def numbers(self, key: str, *, low: float | None = None, min_len: int = 1) -> tuple[float, ...]:
        value = self.data.get(key)
        if not isinstance(value, list) or len(value) < min_len:
            raise InputError(f"{self.source}: field {self._name(key)} must be a list of at least {min_len} numbers")
        out = []
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
                raise InputError(f"{self.source}: field {self._name(key)}[{i}] = {item!r} is not a finite number")
            if low is not None and item < low:
                raise InputError(f"{self.source}: field {self._name(key)}[{i}] = {item:g} must be >= {low:g}")
            out.append(float(item))
        return tuple(out)

    def text(self, key: str, default: str | None = None) -> str:
        value = self.data.get(key, default)
        if not isinstance(value, str):
            raise InputError(f"{self.source}: field {self._name(key)} must be a string")
        return value

    def fail(self, key: str, message: str) -> InputError:
        return InputError(f"{self.source}: field {self._name(key)} {message}")
