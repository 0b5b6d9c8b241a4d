"""The thorax law: chest force against sternal deflection and its rate, and its hub-impact fit.

Law (per unit of the chest's deflection d >= 0, m, and its rate v, m/s):

    F(d, v) = k1 d + k3 d^3 + r(d) (c v + cq v |v|),   r(d) = min(1, d / d_ramp),   F >= 0

a cubic elastic part and a linear-plus-quadratic rate part, the rate part ramped in over the first
d_ramp of deflection (no force jump at first touch). The five parameters, d_ramp among them,
are fitted to the mean force-deflection targets of Lebarbe & Petit 2012 at 4.3 and 6.7 m/s
(occupant/data/calibration/thorax_hub_lebarbe2012.toml, which states the source). The ramp's
depth shapes the law's low-rate start: at the Kent table-top belt's 0.8 m/s the rate part is a
near-constant force once ramped in, so a short ramp makes a step where the subjects show a soft
toe (docs/occupant-model.md, Thorax).

Component model of a hub test (`hub_impact`): the hub (mass M, speed v0) strikes a massless
thorax element resting on the back mass m_b (the thoracic spine and what moves with it), both
free:  M x_h'' = -F,  m_b x_b'' = F,  d = x_h - x_b,  v = d'  (classical RK4, dt 2e-5 s), while
the hub is in contact (F > 0), up to the largest deflection (the loading branch; the law has no
unloading rule of its own yet). Closed form for a linear spring (k3 = c = cq = 0):
d_max = v0 sqrt(mu / k1), F_max = v0 sqrt(mu k1), mu = M m_b / (M + m_b).

`fit_hub()` fits (k1, k3, c, cq); `rate_hub(law)` rates the loading branches against the
targets with ISO/TS 18571 and Sprague-Geers (criteria/comparison), the force compared on a
uniform deflection grid from the first target point to the target's largest deflection (600
samples; both metrics are unchanged by the grid's spacing except through the sample count).

In the occupant model the law holds the sternum (occupant/sternum.py) to the upper torso;
`sternum_for(body)` builds it from the data files (law, sternal mass, belt share).
`hub_impact_sternum` runs the hub test through the sternum's law kernel with its mass (no mass:
`hub_impact` exactly). The belt case (`rate_belt`, `fit_belt_share`): the Kent et al. 2004
table-top diagonal belt tests, in which the belt's compressive load p_b deflects the sternum
through the belt share phi: phi p_b = F(d, rate) (thorax_belt_kent2004.toml). phi is per belt
arrangement (`BELT_ARRANGEMENTS`, `belt_share_for`): one belt on the chest takes the share fitted
to Kent's single diagonal belt, two belts the share fitted to Kent's double diagonal (X) belts,
the law fixed in both fits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from occupant.calibration import load_calibration
from occupant.kernel_options import PYTHON_ENTRY
from occupant.sternum import law_force
from plumbing.kernel_cache import njit

DATA = "thorax_hub_lebarbe2012"
CURVES = ("low_speed", "high_speed")
GRID_POINTS = 600


@dataclass(frozen=True)
class ThoraxLaw:
    k1_n_per_m: float
    k3_n_per_m3: float
    c_ns_per_m: float
    cq_ns2_per_m2: float
    ramp_m: float = 0.005

    def force(self, d_m, v_mps):
        d = np.asarray(d_m, float)
        v = np.asarray(v_mps, float)
        r = np.clip(d / self.ramp_m, 0.0, 1.0)
        f = self.k1_n_per_m * d + self.k3_n_per_m3 * d ** 3 \
            + r * (self.c_ns_per_m * v + self.cq_ns2_per_m2 * v * np.abs(v))
        return np.where(d > 0.0, np.maximum(f, 0.0), 0.0)

    def params(self) -> np.ndarray:
        return np.array([self.k1_n_per_m, self.k3_n_per_m3, self.c_ns_per_m, self.cq_ns2_per_m2])


def fitted_law(doc: dict | None = None) -> ThoraxLaw:
    """The law with the fitted parameters of the data file."""
    doc = doc or load_calibration(DATA)
    f = doc["fit"]
    return ThoraxLaw(f["k1_n_per_m"], f["k3_n_per_m3"], f["c_ns_per_m"], f["cq_ns2_per_m2"],
                     f["rate_ramp_m"])


@njit(cache=True, **PYTHON_ENTRY)
def _hub_loading(k1, k3, c, cq, ramp, v0, m_hub, m_back, dt, t_end, d_out, f_out):
    """RK4 of the two masses; fills the loading branch (d, F) and returns its length."""
    s = np.zeros(4)  # x_hub, v_hub, x_back, v_back
    s[1] = v0
    k = np.zeros((4, 4))
    tmp = np.zeros(4)
    d_out[0] = 0.0
    f_out[0] = 0.0
    n = 1
    t = 0.0
    while t < t_end and n < d_out.shape[0]:
        for st in range(4):
            h = 0.0 if st == 0 else (0.5 * dt if st < 3 else dt)
            for i in range(4):
                tmp[i] = s[i] + (h * k[st - 1, i] if st > 0 else 0.0)
            f = _force(k1, k3, c, cq, ramp, tmp[0] - tmp[2], tmp[1] - tmp[3])
            k[st, 0] = tmp[1]
            k[st, 1] = -f / m_hub
            k[st, 2] = tmp[3]
            k[st, 3] = f / m_back
        for i in range(4):
            s[i] += dt / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
        t += dt
        d = s[0] - s[2]
        f = _force(k1, k3, c, cq, ramp, d, s[1] - s[3])
        if d < d_out[n - 1] or (f <= 0.0 and d > 0.0):
            break
        d_out[n] = d
        f_out[n] = f
        n += 1
    return n


@njit(cache=True, **PYTHON_ENTRY)
def _force(k1, k3, c, cq, ramp, d, v):
    if d <= 0.0:
        return 0.0
    r = min(1.0, d / ramp)
    f = k1 * d + k3 * d * d * d + r * (c * v + cq * v * abs(v))
    return f if f > 0.0 else 0.0


def hub_impact(law: ThoraxLaw, v0_mps: float, hub_mass_kg: float, back_mass_kg: float,
               dt_s: float = 2e-5, t_end_s: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """(deflection m, force N) of the loading branch of a hub impact (see module doc)."""
    n_max = int(t_end_s / dt_s) + 2
    d = np.zeros(n_max)
    f = np.zeros(n_max)
    n = _hub_loading(*law.params(), law.ramp_m, float(v0_mps), float(hub_mass_kg),
                     float(back_mass_kg), float(dt_s), float(t_end_s), d, f)
    return d[:n], f[:n]


STERNUM_SEGMENT = "upper_torso"
STERNUM_SPHERE = "chest"
BELT_DATA = "thorax_belt_kent2004"

SINGLE_BELT = "subject"  # the data file's tables of the single diagonal belt's subjects
DOUBLE_BELT = "double_belt_subject"  # and of the double diagonal belts' subjects

# belts wrapping the chest sphere -> (the Kent et al. 2004 set-up whose fit gives the share, the
# data file's [fit] key of the share, its tables of that set-up's subjects);
# thorax_belt_kent2004.toml says which shipped restraint has which
BELT_ARRANGEMENTS = {1: ("single diagonal belt", "belt_share", SINGLE_BELT),
                     2: ("double diagonal (X) belts", "double_belt_share", DOUBLE_BELT)}


def belt_arrangement(n_chest_belts: int) -> tuple[str, str, str]:
    """The `BELT_ARRANGEMENTS` entry of `n_chest_belts` belts on the chest sphere: one belt the
    single diagonal belt's, two or more the double diagonal belts'; none the single belt's (no
    belt then loads the sternum, so its share acts on nothing)."""
    return BELT_ARRANGEMENTS[min(max(int(n_chest_belts), 1), 2)]


def belt_share_for(n_chest_belts: int, doc: dict | None = None) -> float:
    """phi for `n_chest_belts` belts wrapping the chest sphere (`belt_arrangement`)."""
    doc = doc or load_calibration(BELT_DATA)
    return float(doc["fit"][belt_arrangement(n_chest_belts)[1]])


def sternum_for(body, rigid: bool = False, law: ThoraxLaw | None = None,
                belt_share: float | None = None, n_chest_belts: int = 1):
    """The `Sternum` (occupant/kernel_data.py) of the deflecting chest on the body's upper torso
    and chest sphere: the fitted law, the sternal mass of the hub data file, the belt share of
    `n_chest_belts` belts on the chest (`belt_share_for`) unless `belt_share` is given; a rigid
    chest when asked or when the body has no such segment or sphere. Its frontal contact pairs
    are set by `simulate` from the interior (occupant/simulate.py `front_pairs`)."""
    from occupant.kernel_data import Sternum, rigid_sternum

    if rigid or STERNUM_SEGMENT not in body.segment_names or STERNUM_SPHERE not in body.sphere_names:
        return rigid_sternum()
    doc = load_calibration(DATA)
    law = law or fitted_law(doc)
    phi = belt_share_for(n_chest_belts) if belt_share is None else float(belt_share)
    return Sternum(int(body.segment_names.index(STERNUM_SEGMENT)),
                   int(body.sphere_names.index(STERNUM_SPHERE)),
                   float(doc["model"]["sternum_mass_kg"]), float(law.k1_n_per_m),
                   float(law.k3_n_per_m3), float(law.c_ns_per_m), float(law.cq_ns2_per_m2),
                   float(law.ramp_m), float(phi), np.zeros(0, dtype=np.int64))


def loading_branch(curve: dict) -> tuple[np.ndarray, np.ndarray]:
    """The target's points up to its largest deflection (mm, N)."""
    d = np.asarray(curve["deflection_mm"], float)
    k = int(np.argmax(d)) + 1
    return d[:k], np.asarray(curve["force_n"], float)[:k]


def _model_on(law, doc, curve, grid_mm, sternum_mass_kg=None):
    if sternum_mass_kg is None:
        d, f = hub_impact(law, curve["speed_mps"], doc["hub"]["mass_kg"], doc["model"]["back_mass_kg"])
    else:
        d, f = hub_impact_sternum(law, curve["speed_mps"], doc["hub"]["mass_kg"],
                                  doc["model"]["back_mass_kg"], sternum_mass_kg)
    return np.interp(grid_mm, d * 1000.0, f, right=0.0), float(d[-1] * 1000.0), float(f.max())


def residuals(params, doc) -> np.ndarray:
    """The fit's residuals for params (k1, k3, c, cq, ramp): force at 25 deflection points per
    loading branch / the target's peak, and 3 x the relative error of the largest deflection."""
    law = ThoraxLaw(*params)
    out = []
    for name in CURVES:
        dx, fx = loading_branch(doc[name])
        grid = np.linspace(dx[0], dx[-1], 25)
        model, d_max, _ = _model_on(law, doc, doc[name], grid)
        out.append((model - np.interp(grid, dx, fx)) / fx.max())
        out.append([3.0 * (d_max - dx[-1]) / dx[-1]])
    return np.concatenate(out)


RAMP_START_M = 0.005  # the fit's starting rate ramp (the interior contacts' damping ramp)
RAMP_BOUNDS_M = (0.002, 0.03)


def fit_hub(doc: dict | None = None) -> ThoraxLaw:
    """Least-squares fit of (k1, k3, c, cq, ramp) from 27 starting points (the best is kept)."""
    from scipy.optimize import least_squares

    doc = doc or load_calibration(DATA)
    best = None
    for k1 in (5e3, 2e4, 5e4):
        for c in (100.0, 300.0, 600.0):
            for cq in (0.0, 10.0, 40.0):
                r = least_squares(residuals, [k1, 1e6, c, cq, RAMP_START_M], args=(doc,),
                                  bounds=([0, 0, 0, 0, RAMP_BOUNDS_M[0]],
                                          [2e5, 1e9, 5000, 500, RAMP_BOUNDS_M[1]]),
                                  x_scale=[2e4, 1e6, 300, 20, 0.005])
                if best is None or r.cost < best.cost:
                    best = r
    return ThoraxLaw(*best.x)


def rate_hub(law: ThoraxLaw | None = None, doc: dict | None = None,
             sternum_mass_kg: float | None = None) -> dict:
    """Per speed: the model's and the target's largest deflection and peak force, and the ISO/TS
    18571 and Sprague-Geers ratings of the force on the loading branch (module doc); with
    sternum_mass_kg, of the hub test through the sternum (`hub_impact_sternum`)."""
    from criteria.comparison.iso18571 import rate_samples
    from criteria.comparison.sprague_geers import sprague_geers

    doc = doc or load_calibration(DATA)
    law = law or fitted_law(doc)
    out = {}
    for name in CURVES:
        dx, fx = loading_branch(doc[name])
        grid = np.linspace(dx[0], dx[-1], GRID_POINTS)
        ref = np.interp(grid, dx, fx)
        model, d_max, f_max = _model_on(law, doc, doc[name], grid, sternum_mass_kg)
        out[name] = {"speed_mps": doc[name]["speed_mps"],
                     "deflection_max_mm": {"model": d_max, "target": float(dx[-1])},
                     "force_peak_n": {"model": f_max, "target": float(fx.max())},
                     "iso18571": rate_samples(ref, model).to_dict(),
                     "sprague_geers": sprague_geers(ref, model).to_dict()}
    return out


NAME = "thorax-hub-lebarbe2012"


@dataclass
class ThoraxHubResult:
    """The `roadside validate` component case: the fitted law against the hub targets."""

    name: str
    source: str
    notes: str
    parameters: dict
    speeds: dict  # rate_hub()
    kent_2004_hub: dict  # kent_hub_check(): predicted, not fitted
    with_sternum: dict  # rate_hub() through the occupant model's sternum (its mass included)

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def run_thorax_hub() -> ThoraxHubResult:
    doc = load_calibration(DATA)
    law = fitted_law(doc)
    return ThoraxHubResult(
        name=NAME,
        source="Lebarbe & Petit 2012 (IRCOBI IRC-12-28) mean hub force-deflection targets, 23.4 kg "
               "hub at 4.3 and 6.7 m/s (occupant/data/calibration/thorax_hub_lebarbe2012.toml)",
        notes="component model: the thorax law between the hub and a 30.6 kg back mass; its five "
              "parameters (the rate ramp among them) FITTED to both speeds; loading branch only; in the occupant model the "
              "law holds the 0.45 kg sternum (with_sternum: the same test with that mass)",
        parameters={"k1_n_per_m": law.k1_n_per_m, "k3_n_per_m3": law.k3_n_per_m3,
                    "c_ns_per_m": law.c_ns_per_m, "cq_ns2_per_m2": law.cq_ns2_per_m2,
                    "ramp_m": law.ramp_m, "back_mass_kg": doc["model"]["back_mass_kg"],
                    "sternum_mass_kg": doc["model"]["sternum_mass_kg"]},
        speeds=rate_hub(law, doc), kent_2004_hub=kent_hub_check(law, doc),
        with_sternum=rate_hub(law, doc, float(doc["model"]["sternum_mass_kg"])))


def describe_thorax_hub(r: ThoraxHubResult) -> str:
    lines = [f"{r.name:26s} thorax law FITTED to the hub targets (component; the body's sternum law)"]
    for s in r.speeds.values():
        iso, sg = s["iso18571"], s["sprague_geers"]
        d, f = s["deflection_max_mm"], s["force_peak_n"]
        lines.append(f"  {s['speed_mps']:.1f} m/s: largest deflection {d['model']:.1f} mm (target "
                     f"{d['target']:.1f}), peak force {f['model']:.0f} N (target {f['target']:.0f}); "
                     f"ISO/TS 18571 {iso['overall']:.3f} {iso['grade']}, Sprague-Geers M "
                     f"{sg['m']:+.2f} P {sg['p']:.2f}")
    for s in r.with_sternum.values():
        lines.append(f"  {s['speed_mps']:.1f} m/s with the {r.parameters['sternum_mass_kg']:.2f} kg "
                     f"sternum: largest deflection {s['deflection_max_mm']['model']:.1f} mm, peak "
                     f"force {s['force_peak_n']['model']:.0f} N; ISO/TS 18571 "
                     f"{s['iso18571']['overall']:.3f} {s['iso18571']['grade']}")
    k = r.kent_2004_hub
    lines.append(f"  predicted, not fitted: Kent et al. 2004 table-top hub, 7 male subjects, force at "
                 f"each one's largest deflection ({min(k['deflection_max_mm']):.0f}-"
                 f"{max(k['deflection_max_mm']):.0f} mm, 1 m/s): model / measured "
                 f"{k['ratio_mean']:.2f} mean ({k['ratio_min']:.2f}-{k['ratio_max']:.2f})")
    return "\n".join(lines)


def kent_hub_check(law: ThoraxLaw | None = None, doc: dict | None = None) -> dict:
    """The law's force at each Kent et al. 2004 male subject's largest hub deflection, at the
    table-top's loading rate (the back on the table: d is the hub's travel into the chest),
    beside the subject's measured force: a check, not fitted (see the data file)."""
    doc = doc or load_calibration(DATA)
    law = law or fitted_law(doc)
    k = doc["kent_2004_hub"]
    d = np.asarray(k["deflection_max_mm"], float) / 1000.0
    model = law.force(d, np.full(d.shape, float(k["rate_mps"])))
    measured = np.asarray(k["force_at_max_n"], float)
    return {"subjects": list(k["subjects"]), "deflection_max_mm": (d * 1000.0).tolist(),
            "model_n": model.tolist(), "measured_n": measured.tolist(),
            "ratio_mean": float(np.mean(model / measured)),
            "ratio_min": float(np.min(model / measured)),
            "ratio_max": float(np.max(model / measured))}


# ---------------------------------------------------------------- the belt case (Kent et al. 2004)
BELT_NAME = "thorax-belt-kent2004"
BELT_GRID_POINTS = 25


def belt_subjects(doc: dict | None = None,
                  key: str = SINGLE_BELT) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, deflection mm, force N) of each male subject's loading branch (key: which belt
    set-up's subjects)."""
    doc = doc or load_calibration(BELT_DATA)
    return [(s["name"], np.asarray(s["deflection_mm"], float), np.asarray(s["force_n"], float))
            for s in doc[key]]


def table_top_belt_force(law: ThoraxLaw, belt_share: float, deflection_mm, rate_mps: float,
                         sternum_mass_kg: float = 0.0) -> np.ndarray:
    """The table-top force (N) of the deflecting chest under a belt at sternal deflections d
    (mm), loaded at the constant deflection rate `rate_mps`, the back held by the table: the
    sternum's equation (occupant/sternum.py) with the segment at rest and du/dt = 0, so the
    belt's load is phi p_b = F(d, u): p_b = F(d, rate) / phi (the sternal mass has no term at a
    constant rate; it is an argument only to say so)."""
    d = np.asarray(deflection_mm, float) / 1000.0
    return law.force(d, np.full(d.shape, float(rate_mps))) / float(belt_share)


def _belt_grids(doc, key=SINGLE_BELT):
    out = []
    for name, d, f in belt_subjects(doc, key):
        lo = max(float(d[0]), 0.0)
        grid = np.linspace(lo, float(d[-1]), BELT_GRID_POINTS)
        out.append((name, grid, np.interp(grid, d, f)))
    return out


def fit_belt_share(law: ThoraxLaw | None = None, doc: dict | None = None,
                   key: str = SINGLE_BELT) -> float:
    """phi by linear least squares: the force F(d, rate) / phi against every male subject's
    loading branch on its own 25-point deflection grid (closed form in 1 / phi)."""
    doc = doc or load_calibration(BELT_DATA)
    law = law or fitted_law()
    num = den = 0.0
    for _, grid, f in _belt_grids(doc, key):
        model = table_top_belt_force(law, 1.0, grid, doc["model"]["rate_mps"])
        num += float(np.dot(model, f))
        den += float(np.dot(model, model))
    return den / num  # 1/phi = sum(model f) / sum(model^2)


def belt_mean_curve(doc: dict | None = None,
                    key: str = SINGLE_BELT) -> tuple[np.ndarray, np.ndarray]:
    """The male subjects' mean force (N) on a deflection grid (mm) from 0 to the smallest of
    their largest deflections (GRID_POINTS samples)."""
    subs = belt_subjects(doc, key)
    top = min(float(d[-1]) for _, d, _ in subs)
    grid = np.linspace(0.0, top, GRID_POINTS)
    return grid, np.mean([np.interp(grid, d, f, left=0.0) for _, d, f in subs], axis=0)


def rate_belt(law: ThoraxLaw | None = None, belt_share: float | None = None,
              doc: dict | None = None) -> dict:
    """The belt case: the model's table-top force against the male subjects' mean curve (ISO/TS
    18571 and Sprague-Geers on the common deflection range), and per subject the model / measured
    force at the subject's largest deflection."""
    from criteria.comparison.iso18571 import rate_samples
    from criteria.comparison.sprague_geers import sprague_geers

    doc = doc or load_calibration(BELT_DATA)
    law = law or fitted_law()
    phi = float(doc["fit"]["belt_share"]) if belt_share is None else float(belt_share)
    rate = float(doc["model"]["rate_mps"])
    grid, ref = belt_mean_curve(doc)
    model = table_top_belt_force(law, phi, grid, rate)
    per = []
    for name, d, f in belt_subjects(doc):
        m = float(table_top_belt_force(law, phi, d[-1:], rate)[0])
        per.append({"subject": name, "deflection_max_mm": float(d[-1]), "measured_n": float(f[-1]),
                    "model_n": m, "ratio": m / float(f[-1])})
    ratios = np.array([p["ratio"] for p in per])
    return {"belt_share": phi, "rate_mps": rate, "deflection_range_mm": float(grid[-1]),
            "mean_force_at_range_n": {"model": float(model[-1]), "target": float(ref[-1])},
            "iso18571": rate_samples(ref, model).to_dict(),
            "sprague_geers": sprague_geers(ref, model).to_dict(),
            "hub_law_alone": rate_samples(ref, table_top_belt_force(law, 1.0, grid, rate)).to_dict(),
            "subjects": per, "ratio_mean": float(ratios.mean()), "ratio_min": float(ratios.min()),
            "ratio_max": float(ratios.max())}


def double_belt_check(law: ThoraxLaw | None = None, belt_share: float | None = None,
                      doc: dict | None = None) -> dict:
    """Kent et al. 2004's double diagonal belts: the model's table-top force F(d, rate) / phi
    against the double-belt subjects' mean curve (ISO/TS 18571), at the single belt's phi
    (`belt_share`, the data file's unless given), at the two-belt share the data file stores and
    at the phi the closed-form fit to them gives with the law fixed (`fit_belt_share`)."""
    from criteria.comparison.iso18571 import rate_samples

    doc = doc or load_calibration(BELT_DATA)
    law = law or fitted_law()
    phi = float(doc["fit"]["belt_share"]) if belt_share is None else float(belt_share)
    stored = float(doc["fit"]["double_belt_share"])
    own = fit_belt_share(law, doc, DOUBLE_BELT)
    rate = float(doc["model"]["rate_mps"])
    grid, ref = belt_mean_curve(doc, DOUBLE_BELT)
    return {"subjects": [name for name, _, _ in belt_subjects(doc, DOUBLE_BELT)],
            "deflection_range_mm": float(grid[-1]), "belt_share": phi,
            "double_belt_share": stored, "own_belt_share": own,
            "iso18571": rate_samples(ref, table_top_belt_force(law, phi, grid, rate)).to_dict(),
            "iso18571_double_share": rate_samples(
                ref, table_top_belt_force(law, stored, grid, rate)).to_dict(),
            "iso18571_own_share": rate_samples(
                ref, table_top_belt_force(law, own, grid, rate)).to_dict()}


@dataclass
class ThoraxBeltResult:
    """The `roadside validate` component case: the deflecting chest under a diagonal belt."""

    name: str
    source: str
    notes: str
    parameters: dict
    rating: dict  # rate_belt()
    double_belt: dict  # double_belt_check(): the two-belt share's fit and rating

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def run_thorax_belt() -> ThoraxBeltResult:
    doc = load_calibration(BELT_DATA)
    law = fitted_law()
    r = rate_belt(law, None, doc)
    return ThoraxBeltResult(
        name=BELT_NAME,
        source="Kent, Lessley & Sherwood 2004 (Stapp Car Crash J 48) table-top diagonal belt, 7 "
               "male PMHS (occupant/data/calibration/thorax_belt_kent2004.toml)",
        notes="component model: the sternum of the occupant model (hub-fitted law, unchanged) "
              "under a belt at 0.8 m/s, the back on the table; the belt share phi FITTED to the "
              "seven subjects' loading branches (one belt on the chest), the two-belt share to "
              "the six males of the double diagonal belts (two belts on the chest)",
        parameters={"belt_share": r["belt_share"],
                    "double_belt_share": float(doc["fit"]["double_belt_share"]),
                    "rate_mps": r["rate_mps"],
                    "k1_n_per_m": law.k1_n_per_m, "k3_n_per_m3": law.k3_n_per_m3,
                    "c_ns_per_m": law.c_ns_per_m, "cq_ns2_per_m2": law.cq_ns2_per_m2,
                    "ramp_m": law.ramp_m},
        rating=r, double_belt=double_belt_check(law, r["belt_share"], doc))


def describe_thorax_belt(r: ThoraxBeltResult) -> str:
    g, x = r.rating, r.double_belt
    iso, sg, hub = g["iso18571"], g["sprague_geers"], g["hub_law_alone"]
    f = g["mean_force_at_range_n"]
    return "\n".join([
        f"{r.name:26s} one belt on the chest: phi = {g['belt_share']:.3f} FITTED (hub law unchanged), "
        f"{g['rate_mps']:.1f} m/s",
        f"  mean of 7 males to {g['deflection_range_mm']:.1f} mm: force there {f['model']:.0f} N "
        f"(target {f['target']:.0f}); ISO/TS 18571 {iso['overall']:.3f} {iso['grade']}, "
        f"Sprague-Geers M {sg['m']:+.2f} P {sg['p']:.2f} (hub law alone, phi = 1: ISO "
        f"{hub['overall']:.3f} {hub['grade']})",
        f"  force at each subject's largest deflection (29-58 mm): model / measured "
        f"{g['ratio_mean']:.2f} mean ({g['ratio_min']:.2f}-{g['ratio_max']:.2f})",
        f"  two belts on the chest: phi = {x['double_belt_share']:.3f} FITTED to the double "
        f"diagonal belts, {len(x['subjects'])} males to {x['deflection_range_mm']:.1f} mm: ISO/TS "
        f"18571 {x['iso18571_double_share']['overall']:.3f} "
        f"{x['iso18571_double_share']['grade']} (at the single belt's phi: "
        f"{x['iso18571']['overall']:.3f} {x['iso18571']['grade']})"])


@njit(cache=True, **PYTHON_ENTRY)
def _hub_sternum_loading(st, v0, m_hub, m_back, dt, t_end, d_out, f_out):
    """The hub test with the occupant model's sternum: the hub rides on the sternum while it
    pushes (one mass m_hub + m_s), the thorax law of occupant/sternum.py between it and the back
    mass; RK4 as `_hub_loading`, the same loading-branch record (force = the law's)."""
    s = np.zeros(4)  # x of hub + sternum, its speed, x_back, v_back
    s[1] = v0
    k = np.zeros((4, 4))
    tmp = np.zeros(4)
    m_front = m_hub + st.mass_kg
    d_out[0] = 0.0
    f_out[0] = 0.0
    n = 1
    t = 0.0
    while t < t_end and n < d_out.shape[0]:
        for stage in range(4):
            h = 0.0 if stage == 0 else (0.5 * dt if stage < 3 else dt)
            for i in range(4):
                tmp[i] = s[i] + (h * k[stage - 1, i] if stage > 0 else 0.0)
            f = law_force(st, tmp[0] - tmp[2], tmp[1] - tmp[3])
            k[stage, 0] = tmp[1]
            k[stage, 1] = -f / m_front
            k[stage, 2] = tmp[3]
            k[stage, 3] = f / m_back
        for i in range(4):
            s[i] += dt / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
        t += dt
        d = s[0] - s[2]
        f = law_force(st, d, s[1] - s[3])
        if d < d_out[n - 1] or (f <= 0.0 and d > 0.0):
            break
        d_out[n] = d
        f_out[n] = f
        n += 1
    return n


def hub_impact_sternum(law: ThoraxLaw, v0_mps: float, hub_mass_kg: float, back_mass_kg: float,
                       sternum_mass_kg: float, dt_s: float = 2e-5,
                       t_end_s: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """(deflection m, law force N) of the hub test's loading branch with the sternum's law kernel
    and its mass (occupant/sternum.py); with sternum_mass_kg = 0 it is `hub_impact`."""
    from occupant.kernel_data import Sternum

    st = Sternum(0, 0, float(sternum_mass_kg), *map(float, law.params()), float(law.ramp_m), 1.0,
                 np.zeros(0, dtype=np.int64))
    n_max = int(t_end_s / dt_s) + 2
    d = np.zeros(n_max)
    f = np.zeros(n_max)
    n = _hub_sternum_loading(st, float(v0_mps), float(hub_mass_kg), float(back_mass_kg),
                             float(dt_s), float(t_end_s), d, f)
    return d[:n], f[:n]
