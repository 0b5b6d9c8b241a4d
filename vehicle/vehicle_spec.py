"""Test vehicles as data: `VehicleSpec` (static, SI) loaded from vehicle/data/vehicles/*.toml.

`load_vehicle("1100C")` or `load_vehicle(path, overrides=["mass_kg=1120"])`. Names match the
file's `name` field or file stem, case-insensitive (1100C, 2270P, 820C, 2000P). Each field is
checked: a negative mass, a wheelbase longer than the car or inertias that violate the
triangle inequality raise `InputError` naming the file and field.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from plumbing.errors import InputError
from plumbing.strict_keys import reject_unread, tracked
from vehicle.datafile import FieldReader, apply_overrides, read_toml

VEHICLE_DIR = Path(__file__).parent / "data" / "vehicles"


@dataclass(frozen=True)
class WheelSpec:
    radius_m: float
    mass_kg: float
    spin_inertia_kgm2: float
    tyre_friction: float
    rolling_resistance: float  # force / normal load
    steer_deg: float


@dataclass(frozen=True)
class SuspensionSpec:
    stiffness_n_per_m: float  # per corner
    damping_ns_per_m: float
    bump_travel_m: float
    rebound_travel_m: float
    bump_stop_n_per_m: float


@dataclass(frozen=True)
class SteeringSpec:
    """Steerable front wheels: each turns about a vertical kingpin axis `caster_trail_m` ahead of
    its centre (the tyre's contact trails it), the two tied by the steering linkage, the handwheel
    free (as in an unguided crash test). Torques about the kingpin, at the road wheel:
    centring -`centring_nm_per_rad` * delta on each wheel, tie-rod -`linkage_nm_per_rad` *
    (delta - delta_other), damping -`damping_nms_per_rad` * delta_rate, and past +-`lock_deg` a
    stop of `lock_stop_nm_per_rad`. The handwheel and gear add `handwheel_inertia_kgm2` *
    `steering_ratio`**2 about the kingpins, half to each wheel."""

    enabled: bool
    caster_trail_m: float
    centring_nm_per_rad: float
    linkage_nm_per_rad: float
    damping_nms_per_rad: float
    lock_deg: float
    lock_stop_nm_per_rad: float
    handwheel_inertia_kgm2: float
    steering_ratio: float

    @property
    def reflected_inertia_per_wheel_kgm2(self) -> float:
        return 0.5 * self.handwheel_inertia_kgm2 * self.steering_ratio ** 2


class _PlasticLaw:
    """Piecewise-linear plastic force-crush law: `force_n` (N) at `crush_m` (m)."""

    crush_m: tuple[float, ...]
    force_n: tuple[float, ...]

    def force_at(self, crush_m: float) -> float:
        return float(np.interp(crush_m, self.crush_m, self.force_n))

    def energy_to(self, crush_m: float) -> float:
        """Work (J) absorbed by crushing monotonically from 0 to `crush_m`."""
        x = np.append([c for c in self.crush_m if c < crush_m], crush_m)
        f = np.interp(x, self.crush_m, self.force_n)
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))


@dataclass(frozen=True)
class CrushSpec(_PlasticLaw):
    """Plastic force-crush law of the front structure: force (N) at crush (m), piecewise linear."""

    crush_m: tuple[float, ...]
    force_n: tuple[float, ...]
    max_crush_m: float
    bumper_mass_kg: float
    bumper_bottom_m: float
    bumper_top_m: float


@dataclass(frozen=True)
class SideCrushSpec(_PlasticLaw):
    """Plastic lateral crush of each front corner (fender, wheel well, door pillar region): a
    block `length_m` long behind the front crush zone on either side that crushes inward."""

    crush_m: tuple[float, ...]
    force_n: tuple[float, ...]
    max_crush_m: float
    length_m: float
    mass_kg: float  # per side


@dataclass(frozen=True)
class RoofSpec:
    """The roof's stiffness against a struck object, from a roof-crush platen test (FMVSS 216 /
    IIHS roof strength: a rigid plate pressed on the roof over the front seat while its force and
    travel are measured): the secant stiffness `crush_force_n` / `crush_travel_m` (N/m), the
    force the roof carries within that travel. `damping_ratio` is the viscous part of the
    contact, as a fraction of critical for the striking body's mass (c = 2 zeta sqrt(k m)):
    roof denting is mostly plastic, so a struck roof gives back little of the energy."""

    crush_force_n: float
    crush_travel_m: float
    damping_ratio: float

    @property
    def stiffness_n_per_m(self) -> float:
        return self.crush_force_n / self.crush_travel_m

    def damping_ns_per_m(self, striker_mass_kg: float) -> float:
        """The contact's damping coefficient (N s/m) for a striking body of that mass (kg)."""
        return 2.0 * self.damping_ratio * (self.stiffness_n_per_m * striker_mass_kg) ** 0.5


@dataclass(frozen=True)
class VehicleSpec:
    """A test vehicle. Lengths in m from the ground / front of the vehicle as named."""

    name: str
    standard: str
    source: str
    mass_kg: float  # total test inertial mass (sprung + unsprung + bumper)
    cg_height_m: float
    front_axle_load_fraction: float
    wheelbase_m: float
    track_m: float
    overall_length_m: float
    overall_width_m: float
    front_overhang_m: float
    body_bottom_m: float
    body_top_m: float
    roll_inertia_kgm2: float
    pitch_inertia_kgm2: float
    yaw_inertia_kgm2: float
    wheels: WheelSpec
    suspension: SuspensionSpec
    crush: CrushSpec
    side_crush: SideCrushSpec
    # the shipped occupant interior (occupant/data/interior_*.toml) a scenario seats the occupant
    # in when its interior is "auto"
    occupant_interior: str = "sedan_driver"
    steering: SteeringSpec | None = None  # None: front wheels fixed straight ahead
    roof: RoofSpec | None = None  # None: the roof is as rigid as the rest of the body

    @property
    def cg_to_front_axle_m(self) -> float:
        return (1.0 - self.front_axle_load_fraction) * self.wheelbase_m

    @property
    def cg_to_front_m(self) -> float:
        """Distance from the CG to the front bumper face (undeformed)."""
        return self.cg_to_front_axle_m + self.front_overhang_m

    @property
    def sprung_mass_kg(self) -> float:
        return self.mass_kg - 4.0 * self.wheels.mass_kg - self.crush.bumper_mass_kg - 2.0 * self.side_crush.mass_kg


def known_vehicles() -> dict[str, Path]:
    """Vehicle name (upper case) -> file, for every file in vehicle/data/vehicles."""
    out: dict[str, Path] = {}
    for path in sorted(VEHICLE_DIR.glob("*.toml")):
        name = read_toml(path).get("name", path.stem)
        out[str(name).upper()] = path
        out[path.stem.upper()] = path
    return out


def vehicle_path(name_or_path: str | Path) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix == ".toml":
        if not candidate.is_file():
            raise InputError(f"{candidate}: vehicle file not found")
        return candidate
    known = known_vehicles()
    key = str(name_or_path).upper()
    if key not in known:
        names = sorted({str(read_toml(p).get("name", p.stem)) for p in known.values()})
        raise InputError(f"vehicle {name_or_path!r} is unknown (known: {', '.join(names)})")
    return known[key]


def load_vehicle(name_or_path: str | Path, overrides: Iterable[str] = ()) -> VehicleSpec:
    path = vehicle_path(name_or_path)
    doc = tracked(apply_overrides(read_toml(path), overrides, f"{path} (override)"))
    spec = vehicle_from_dict(doc, str(path))
    reject_unread(doc, str(path))
    return spec


def vehicle_from_dict(data: dict, source: str) -> VehicleSpec:
    r = FieldReader(data, source)
    w, s, c = r.table("wheels"), r.table("suspension"), r.table("crush")
    wheels = WheelSpec(
        radius_m=w.positive("radius_m", high=1.0),
        mass_kg=w.positive("mass_kg"),
        spin_inertia_kgm2=w.positive("spin_inertia_kgm2"),
        tyre_friction=w.number("tyre_friction", low=0.0, high=2.0),
        rolling_resistance=w.number("rolling_resistance", low=0.0, high=0.5),
        steer_deg=w.number("steer_deg", low=-45.0, high=45.0),
    )
    suspension = SuspensionSpec(
        stiffness_n_per_m=s.positive("stiffness_n_per_m"),
        damping_ns_per_m=s.number("damping_ns_per_m", low=0.0),
        bump_travel_m=s.positive("bump_travel_m"),
        rebound_travel_m=s.positive("rebound_travel_m"),
        bump_stop_n_per_m=s.positive("bump_stop_n_per_m"),
    )
    crush_m, force_n = _law(c)
    sc = r.table("side_crush")
    side_m, side_f = _law(sc)
    side = SideCrushSpec(crush_m=side_m, force_n=side_f, max_crush_m=sc.positive("max_crush_m"),
                         length_m=sc.positive("length_m"), mass_kg=sc.positive("mass_kg"))
    crush = CrushSpec(
        crush_m=crush_m,
        force_n=force_n,
        max_crush_m=c.positive("max_crush_m"),
        bumper_mass_kg=c.positive("bumper_mass_kg"),
        bumper_bottom_m=c.number("bumper_bottom_m", low=0.0),
        bumper_top_m=c.positive("bumper_top_m"),
    )
    spec = VehicleSpec(
        name=r.text("name"),
        standard=r.text("standard", ""),
        source=source,
        mass_kg=r.positive("mass_kg"),
        cg_height_m=r.positive("cg_height_m"),
        front_axle_load_fraction=r.number("front_axle_load_fraction", low=0.05, high=0.95),
        wheelbase_m=r.positive("wheelbase_m"),
        track_m=r.positive("track_m"),
        overall_length_m=r.positive("overall_length_m"),
        overall_width_m=r.positive("overall_width_m"),
        front_overhang_m=r.positive("front_overhang_m"),
        body_bottom_m=r.number("body_bottom_m", low=0.0),
        body_top_m=r.positive("body_top_m"),
        roll_inertia_kgm2=r.positive("roll_inertia_kgm2"),
        pitch_inertia_kgm2=r.positive("pitch_inertia_kgm2"),
        yaw_inertia_kgm2=r.positive("yaw_inertia_kgm2"),
        wheels=wheels,
        suspension=suspension,
        crush=crush,
        side_crush=side,
        occupant_interior=r.text("occupant_interior", "sedan_driver"),
        steering=_steering(r),
        roof=_roof(r),
    )
    _check_geometry(spec, r)
    return spec


def _steering(r: FieldReader) -> SteeringSpec | None:
    """The `[steering]` table, or None where the file has none."""
    if "steering" not in r.data:
        return None
    t = r.table("steering")
    return SteeringSpec(
        enabled=_flag(t, "enabled"),
        caster_trail_m=t.number("caster_trail_m", low=0.0, high=0.2),
        centring_nm_per_rad=t.number("centring_nm_per_rad", low=0.0),
        linkage_nm_per_rad=t.positive("linkage_nm_per_rad"),
        damping_nms_per_rad=t.number("damping_nms_per_rad", low=0.0),
        lock_deg=t.number("lock_deg", low=1.0, high=60.0),
        lock_stop_nm_per_rad=t.positive("lock_stop_nm_per_rad"),
        handwheel_inertia_kgm2=t.number("handwheel_inertia_kgm2", low=0.0, high=1.0),
        steering_ratio=t.number("steering_ratio", low=1.0, high=50.0),
    )


def _roof(r: FieldReader) -> RoofSpec | None:
    """The `[roof]` table, or None where the file has none."""
    if "roof" not in r.data:
        return None
    t = r.table("roof")
    return RoofSpec(crush_force_n=t.positive("crush_force_n", high=1e6),
                    crush_travel_m=t.positive("crush_travel_m", high=0.5),
                    damping_ratio=t.number("damping_ratio", low=0.0, high=1.0))


def _flag(t: FieldReader, key: str) -> bool:
    value = t.data.get(key)
    if not isinstance(value, bool):
        raise t.fail(key, f"= {value!r} must be true or false")
    return value


def _law(t: FieldReader) -> tuple[tuple[float, ...], tuple[float, ...]]:
    crush_m = t.numbers("crush_m", low=0.0, min_len=2)
    force_n = t.numbers("force_n", low=0.0, min_len=2)
    if len(crush_m) != len(force_n):
        raise t.fail("force_n", f"has {len(force_n)} entries but crush_m has {len(crush_m)}")
    if crush_m[0] != 0.0 or np.any(np.diff(crush_m) <= 0.0):
        raise t.fail("crush_m", f"= {list(crush_m)} must start at 0 and increase strictly")
    return crush_m, force_n


def _check_geometry(v: VehicleSpec, r: FieldReader) -> None:
    """Relations between fields that no physical vehicle violates."""
    if v.wheelbase_m + v.front_overhang_m >= v.overall_length_m:
        raise r.fail("wheelbase_m", f"= {v.wheelbase_m:g} plus front_overhang_m = {v.front_overhang_m:g} "
                     f"is not shorter than overall_length_m = {v.overall_length_m:g}")
    if v.track_m >= v.overall_width_m:
        raise r.fail("track_m", f"= {v.track_m:g} does not fit inside overall_width_m = {v.overall_width_m:g}")
    if v.body_bottom_m >= v.body_top_m:
        raise r.fail("body_bottom_m", f"= {v.body_bottom_m:g} is not below body_top_m = {v.body_top_m:g}")
    if not (v.body_bottom_m < v.cg_height_m < v.body_top_m):
        raise r.fail("cg_height_m", f"= {v.cg_height_m:g} is not inside the body "
                     f"({v.body_bottom_m:g} .. {v.body_top_m:g} m above ground)")
    if v.wheels.radius_m >= v.cg_height_m:
        raise r.fail("wheels.radius_m", f"= {v.wheels.radius_m:g} is not below cg_height_m = {v.cg_height_m:g}")
    if v.crush.max_crush_m > v.front_overhang_m:
        raise r.fail("crush.max_crush_m", f"= {v.crush.max_crush_m:g} exceeds front_overhang_m = {v.front_overhang_m:g}")
    if v.crush.bumper_bottom_m >= v.crush.bumper_top_m:
        raise r.fail("crush.bumper_bottom_m", f"= {v.crush.bumper_bottom_m:g} is not below "
                     f"crush.bumper_top_m = {v.crush.bumper_top_m:g}")
    sc = v.side_crush
    if sc.length_m > v.overall_length_m - v.crush.max_crush_m - 0.1 - 1.0:
        raise r.fail("side_crush.length_m", f"= {sc.length_m:g} leaves less than 1 m of full-width body")
    if 2 * (sc.max_crush_m + 0.1) >= v.overall_width_m - 0.2:
        raise r.fail("side_crush.max_crush_m", f"= {sc.max_crush_m:g} leaves no body between the crushed sides")
    if v.sprung_mass_kg <= 0.2 * v.mass_kg:
        raise r.fail("wheels.mass_kg", f"= {v.wheels.mass_kg:g} leaves a sprung mass of {v.sprung_mass_kg:g} kg, "
                     f"less than 20 % of mass_kg = {v.mass_kg:g}")
    ix, iy, iz = v.roll_inertia_kgm2, v.pitch_inertia_kgm2, v.yaw_inertia_kgm2
    for name, a, b, c in (("roll", ix, iy, iz), ("pitch", iy, iz, ix), ("yaw", iz, ix, iy)):
        if a > b + c:
            raise r.fail(f"{name}_inertia_kgm2", f"= {a:g} exceeds the sum of the other two principal "
                         "inertias (no rigid body has that)")
