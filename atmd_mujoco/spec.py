"""The structural description: one typed object, built from the building YAML, from which every part derives
(the MJCF, the state space, the bound, the metrics, the controllers' nominal models and sensors, the environment,
the recording), and the perturbation (dM, dK, dC) that turns the nominal design into the plant simulated.

A shear building on a shaking table: floors (mass), stories (stiffness, height) and the building's damping, given
as the ratio of two modes (Rayleigh: C = a0 M + a1 K; in the MJCF a dashpot per floor to the ground, the
mass-proportional part, and one across each story, the stiffness-proportional part). Dampers: the active one
(its actuator, force limit, stroke and end stops are "the device") and any passive TMDs, each on any floor, tuned by
a rule of the YAML; a damper with zero stiffness is an active mass driver. Degrees of freedom, in this order
everywhere: floor 1 .. floor n, then the dampers in the YAML's order.

Everything derived (damping, the dampers' springs and dashpots, the force limit) is computed once in
`BuildingSpec.from_dict` from the *nominal* building, because the designer sized them on the nominal model; a
plant's perturbation (`BuildingSpec.perturbed`) changes the building, never the dampers or the device.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from functools import cached_property
from pathlib import Path

import numpy as np

from . import UserError
from .outputs import OutputMap
from .structure import (mode_shapes, natural_frequencies, rayleigh_coefficients, story_stiffness_matrix as shear_matrix,
                        yield_drifts_base_shear)
from .validate import known, mapping, number, positive, positive_list
from .workspace import models_dir, user_buildings_dir

DEFAULT_BUILDING = "pourzeynali_11story"
TUNING_RULES = ("ratios", "den_hartog", "given")


@dataclass(frozen=True)
class DamperSpec:
    """A mass on a slide joint, tied to its floor by a spring and a dashpot (the stroke is x_damper - x_floor)."""
    name: str
    floor: int                  # 1 = floor 1; the roof is n
    mass_kg: float
    stiffness_N_per_m: float    # 0: an active mass driver
    damping_Ns_per_m: float
    active: bool                # carries the actuator (exactly one damper does)
    mass_ratio: float           # of the building's mass
    mode: int                   # the mode it is tuned to (0: not tuned, rule "given")
    frequency_ratio: float      # w_damper / w_mode (nan for an active mass driver)
    damping_ratio: float        # c / (2 m w_damper) (nan for an active mass driver)
    rule: str = "ratios"        # how k and c were set (TUNING_RULES)


@dataclass(frozen=True)
class HysteresisSpec:
    """Yielding stories (atmd_mujoco/hysteresis.py): Bouc-Wen with A = 1, per story yield drift x_y (kept by a
    perturbed plant: its dK scales the stiffness and so the yield force)."""
    yield_drift_m: tuple[float, ...]
    post_yield_ratio: float = 0.1   # alpha
    beta: float = 0.5
    gamma: float = 0.5
    n: float = 2.0
    rule: str = "given"             # or "base_shear": x_y from a design base-shear coefficient
    base_shear_coefficient: float | None = None


@dataclass(frozen=True)
class GuardSpec:
    """The stroke guard's design values (see atmd_mujoco/device.py)."""
    design_roof_acceleration_mps2: float = 20.0  # worst roof (absolute) acceleration the braking must overcome
    margin_m: float = 0.05                       # the guard stops the mass by s_max - margin
    zone_m: float = 0.3                          # braking ramps in over this much stopping capacity


@dataclass(frozen=True)
class BuildingSpec:
    """A shear building on a shaking table, floor 1 first, with its dampers and the active one's actuator."""

    name: str
    floor_mass_kg: tuple[float, ...]             # the nominal design's (a plant's: structure.plant_properties)
    story_stiffness_N_per_m: tuple[float, ...]
    story_height_m: tuple[float, ...]
    damping_ratio: float
    damping_modes: tuple[int, int]
    rayleigh_a0: float  # 1/s, mass-proportional, nominal building (the design values; a plant scales the dashpots)
    rayleigh_a1: float  # s, stiffness-proportional, nominal building
    dampers: tuple[DamperSpec, ...]
    force_limit_N: float
    stroke_limit_m: float
    gravity_mps2: float
    description: str = ""
    source: str = ""
    actuator_lag_s: float = 0.0                  # first-order lag time constant of the actuator as built
    actuator_rate_limit_N_per_s: float = math.inf  # |du/dt| of the actuator as built
    guard: GuardSpec = GuardSpec()
    record_time_scale: float = 1.0               # a laboratory model's similitude: records run at this time scale
    physics_dt_s: float = 1e-3                   # the default physics step and control period for this building
    control_dt_s: float = 1e-3
    plant: str = "nominal"                       # the perturbation this description carries (perturbed())
    plant_factors: tuple[float, float, float] = (0.0, 0.0, 0.0)  # its dM, dK, dC
    plant_story_dK: tuple[float, ...] = ()        # its stiffness factors story by story (empty: none)
    hysteresis: HysteresisSpec | None = None     # yielding stories; None: elastic
    p_delta: bool = False                        # gravity's geometric stiffness -P_i / h_i per story (structure.py)
    collapse_drift_ratio: float | None = None    # a run stops, collapsed, when a story's drift ratio passes this
    extends: str | None = None                   # the building this one's YAML extends (its other keys)

    @property
    def n_floors(self) -> int:
        return len(self.floor_mass_kg)

    @property
    def building_mass_kg(self) -> float:
        return float(sum(self.floor_mass_kg))

    @property
    def height_m(self) -> float:
        return float(sum(self.story_height_m))

    @property
    def floor_heights_m(self) -> np.ndarray:
        """Height of each floor above the table."""
        return np.cumsum(self.story_height_m)

    @property
    def weight_N(self) -> float:
        """Weight of the building alone (the W of the benchmark criteria)."""
        return self.building_mass_kg * self.gravity_mps2

    @property
    def active(self) -> DamperSpec:
        """The damper with the actuator."""
        return next(d for d in self.dampers if d.active)

    @property
    def tmd(self) -> DamperSpec:
        """The active damper (the name of the device's damper in the comparison)."""
        return self.active

    @cached_property
    def frequencies_rad_s(self) -> np.ndarray:
        """The bare building's undamped circular frequencies, ascending."""
        return natural_frequencies(np.diag(self.floor_mass_kg), shear_matrix(self.story_stiffness_N_per_m))

    def outputs(self, with_dampers: bool = True) -> OutputMap:
        """The named outputs (sensors) and their rows on the state z = [x; x']."""
        return OutputMap.of(self, with_dampers)

    def perturbed(self, plant: "Plant | None") -> "BuildingSpec":
        """The plant: M = (1 + dM) M, K = (1 + dK) K (each story's k_i also times 1 + story_dK_i when the plant gives
        them, one per story), C = (1 + dC) C of the building (C of the nominal M and K); dampers and device
        unchanged. The description keeps its nominal values and carries the factors, which
        structure.plant_properties and structure.structural_matrices (the one place) apply."""
        if plant is None or ((plant.dM, plant.dK, plant.dC) == (0.0, 0.0, 0.0) and not any(plant.story_dK)):
            return self
        if plant.story_dK and len(plant.story_dK) != self.n_floors:
            raise UserError(f"plant {plant.name}: story_dK has {len(plant.story_dK)} values, the building "
                            f"{self.name} has {self.n_floors} stories (give one per story, the first story first)")
        return replace(self, plant=plant.name, plant_factors=(plant.dM, plant.dK, plant.dC),
                       plant_story_dK=tuple(plant.story_dK) if any(plant.story_dK) else ())

    @classmethod
    def from_dict(cls, raw: object, source: str = "<dict>") -> "BuildingSpec":
        """Validate a parsed YAML mapping and derive the damping, the dampers and the device."""
        where = f"building spec {source}"
        raw = mapping(raw, where, empty_ok=False)
        known(raw, {"name", "description", "source", "floor_mass_kg", "story_stiffness_N_per_m", "story_height_m",
                    "damping", "tmd", "dampers", "actuator", "stroke_guard", "gravity_mps2", "record_time_scale",
                    "physics_dt_s", "control_dt_s", "yielding", "extends", "p_delta", "collapse_drift_ratio"},
              f"{where} (see models/{DEFAULT_BUILDING}.yaml for the keys)")
        masses = positive_list(raw, "floor_mass_kg", where)
        stiff = positive_list(raw, "story_stiffness_N_per_m", where)
        n = len(masses)
        if len(stiff) != n:
            raise UserError(f"{where}: floor_mass_kg has {n} entries but story_stiffness_N_per_m has "
                            f"{len(stiff)}; give one stiffness per story")
        h = raw.get("story_height_m", 3.0)
        heights = positive_list(raw, "story_height_m", where) if isinstance(h, list) else [positive(h, "story_height_m", where)] * n
        if len(heights) != n:
            raise UserError(f"{where}: story_height_m needs one value or {n} values, got {len(heights)}")
        damping = mapping(raw.get("damping"), f"{where}: damping")
        known(damping, {"ratio", "modes"}, f"{where}: damping")
        xi = positive(damping.get("ratio", 0.05), "damping.ratio", where)
        if xi >= 1:
            raise UserError(f"{where}: damping.ratio {xi} must be below 1 (a fraction of critical, e.g. 0.05)")
        modes = damping.get("modes", [1, 2])
        if (not isinstance(modes, list) or len(modes) != 2 or not all(_is_int(i) for i in modes)
                or not 1 <= modes[0] < modes[1] <= n):
            raise UserError(f"{where}: damping.modes must be two increasing mode numbers between 1 and {n}, got {modes!r}")
        m_b = np.array(masses)
        k_b = shear_matrix(stiff)
        with np.errstate(invalid="ignore"):
            w = natural_frequencies(np.diag(m_b), k_b)
        if not (np.all(np.isfinite(w)) and np.all(w > 0)):
            raise UserError(f"{where}: the building's modes cannot be computed (masses and stiffnesses too far apart "
                            f"in size); give values of realistic proportion")
        a0, a1 = rayleigh_coefficients(xi, w[modes[0] - 1], w[modes[1] - 1])
        dampers = _dampers(raw, where, m_b, k_b, w)
        act = mapping(raw.get("actuator"), f"{where}: actuator")
        known(act, {"force_limit_weight_fraction", "force_limit_N", "stroke_limit_m", "lag_s", "rate_limit_per_s"},
              f"{where}: actuator")
        if "force_limit_N" in act and "force_limit_weight_fraction" in act:
            raise UserError(f"{where}: actuator: give force_limit_N or force_limit_weight_fraction, not both")
        g = positive(raw.get("gravity_mps2", 9.81), "gravity_mps2", where)
        if "force_limit_N" in act:
            u_max = positive(act["force_limit_N"], "actuator.force_limit_N", where)
        else:
            frac = positive(act.get("force_limit_weight_fraction", 0.05), "actuator.force_limit_weight_fraction", where)
            u_max = float(frac * (m_b.sum() + sum(d.mass_kg for d in dampers)) * g)
        s_max = positive(act.get("stroke_limit_m", 1.5), "actuator.stroke_limit_m", where)
        lag = positive(act.get("lag_s", 0.02), "actuator.lag_s", where, allow_zero=True)
        rate = positive(act.get("rate_limit_per_s", 10.0), "actuator.rate_limit_per_s", where)
        g_raw = mapping(raw.get("stroke_guard"), f"{where}: stroke_guard")
        known(g_raw, {"design_roof_acceleration_mps2", "margin_m", "zone_m"}, f"{where}: stroke_guard")
        guard = GuardSpec(*(positive(g_raw.get(k, getattr(GuardSpec, k)), f"stroke_guard.{k}", where)
                            for k in ("design_roof_acceleration_mps2", "margin_m", "zone_m")))
        if guard.margin_m >= s_max:
            raise UserError(f"{where}: stroke_guard.margin_m {guard.margin_m} must be below actuator.stroke_limit_m {s_max}")
        time_scale = positive(raw.get("record_time_scale", 1.0), "record_time_scale", where)
        steps = [positive(raw.get(k, 1e-3), k, where) for k in ("physics_dt_s", "control_dt_s")]
        name = raw.get("name", Path(source).stem)
        if not isinstance(name, str) or not name:
            raise UserError(f"{where}: name must be a non-empty string")
        lumped = m_b.copy()  # the design's masses: each damper's at its floor
        for d in dampers:
            lumped[d.floor - 1] += d.mass_kg
        active_floor = next((d.floor for d in dampers if d.active), None)
        hysteresis = _hysteresis(raw.get("yielding"), where, lumped, np.array(stiff), np.cumsum(heights), g,
                                 u_max, active_floor)
        p_delta = raw.get("p_delta", False)
        if not isinstance(p_delta, bool):
            raise UserError(f"{where}: p_delta must be true or false, got {p_delta!r}")
        collapse = raw.get("collapse_drift_ratio")
        if collapse is not None:
            collapse = number(collapse, "collapse_drift_ratio", where, low=0.0)
            if not 0 < collapse < 1:
                raise UserError(f"{where}: collapse_drift_ratio {collapse} must be a ratio in (0, 1) (0.10 for 10 %)")
        return cls(name=name, floor_mass_kg=tuple(masses), story_stiffness_N_per_m=tuple(stiff),
                   story_height_m=tuple(heights), damping_ratio=xi, damping_modes=(modes[0], modes[1]),
                   rayleigh_a0=float(a0), rayleigh_a1=float(a1), dampers=dampers,
                   force_limit_N=u_max, stroke_limit_m=s_max, gravity_mps2=g,
                   description=str(raw.get("description", "")), source=source,
                   actuator_lag_s=lag, actuator_rate_limit_N_per_s=rate * u_max, guard=guard,
                   record_time_scale=time_scale, physics_dt_s=steps[0], control_dt_s=steps[1], hysteresis=hysteresis,
                   extends=raw.get("extends"), p_delta=p_delta,
                   collapse_drift_ratio=None if collapse is None else float(collapse))

    def to_dict(self) -> dict:
        return asdict(self)


def _hysteresis(raw, where: str, m_b, k_b, heights, g: float, force_limit_N: float = 0.0,
                active_floor: int | None = None) -> HysteresisSpec | None:
    """The `yielding` section: yield_drift_m (one per story) or rule base_shear with base_shear_coefficient C_y
    (x_y,i = C_y W sum_{j>=i} m_j h_j / sum_j m_j h_j / k_i, the dampers' masses lumped at their floors, W of
    building and dampers; with `damper_reaction: true` the device's force limit added to the design shear of
    every story at and below the active damper's floor, whose reaction they carry), post_yield_ratio, beta,
    gamma, n >= 2."""
    if raw is None:
        return None
    at = f"{where}: yielding"
    r = mapping(raw, at, empty_ok=False)
    known(r, {"rule", "yield_drift_m", "base_shear_coefficient", "post_yield_ratio", "beta", "gamma", "n",
              "damper_reaction"}, at)
    reaction = r.get("damper_reaction", False)
    if not isinstance(reaction, bool):
        raise UserError(f"{at}: damper_reaction must be true or false, got {reaction!r}")
    rule = r.get("rule", "given" if "yield_drift_m" in r else "base_shear")
    if rule == "given":
        x_y = positive_list(r, "yield_drift_m", at)
        if len(x_y) != len(m_b):
            raise UserError(f"{at}: yield_drift_m needs {len(m_b)} values (one per story), got {len(x_y)}")
        c_y = None
    elif rule == "base_shear":
        c_y = positive(r.get("base_shear_coefficient"), "base_shear_coefficient", at)
        x_y = yield_drifts_base_shear(m_b, k_b, heights, float(m_b.sum()) * g, c_y)
        if reaction and active_floor is not None:  # V_y,i += F_max for the stories i <= the damper's floor
            x_y = x_y + np.where(np.arange(len(k_b)) < active_floor, force_limit_N, 0.0) / np.asarray(k_b)
        x_y = x_y.tolist()
    else:
        raise UserError(f"{at}: rule must be given (yield_drift_m) or base_shear (base_shear_coefficient), got {rule!r}")
    alpha = number(r.get("post_yield_ratio", 0.1), "post_yield_ratio", at, low=0.0)
    if alpha >= 1:
        raise UserError(f"{at}: post_yield_ratio {alpha} must be below 1 (the post-yield stiffness over the initial)")
    beta, gamma = (number(r.get(k, 0.5), k, at) for k in ("beta", "gamma"))
    if beta + gamma <= 0 or beta - gamma < 0:
        raise UserError(f"{at}: beta + gamma must be positive and beta >= gamma (a softening, stable loop), got "
                        f"beta {beta}, gamma {gamma}")
    n = number(r.get("n", 2.0), "n", at, low=2.0)
    return HysteresisSpec(tuple(float(v) for v in x_y), float(alpha), float(beta), float(gamma), float(n), rule,
                          c_y)


MAX_MASS_RATIO = 0.2  # a damper's mass over the building's: 0.5-10 % in practice; beyond 0.2 it is a typo (3.0)


DAMPER_KEYS = {"name", "floor", "active", "mass_ratio", "mass_kg", "mode", "rule", "frequency_ratio", "damping_ratio",
               "stiffness_N_per_m", "damping_Ns_per_m"}


def _dampers(raw: dict, where: str, m_b: np.ndarray, k_b: np.ndarray, w: np.ndarray) -> tuple[DamperSpec, ...]:
    """The `dampers` list (or the `tmd` shorthand: one active damper on the roof), each tuned by its rule:

    - ratios (default): w_d = frequency_ratio w_mode, c = 2 damping_ratio m_d w_d;
    - den_hartog: the optimum for the mode's effective mass at the damper's floor, mu = m_d phi_f^2 / (phi' M phi):
      frequency_ratio = 1 / (1 + mu), damping_ratio = sqrt(3 mu / (8 (1 + mu)^3));
    - given: stiffness_N_per_m and damping_Ns_per_m as written (stiffness 0: an active mass driver).
    """
    if "tmd" in raw and "dampers" in raw:
        raise UserError(f"{where}: give dampers (a list) or tmd (one active damper on the roof), not both")
    if "dampers" in raw:
        items = raw["dampers"]
        if not isinstance(items, list) or not items:
            raise UserError(f"{where}: dampers must be a non-empty list of mappings (name, floor, active, ...)")
    else:
        t = mapping(raw.get("tmd"), f"{where}: tmd")
        known(t, {"mass_ratio", "frequency_ratio", "damping_ratio"}, f"{where}: tmd")
        items = [{"name": "tmd", "active": True, **t}]
    n = len(m_b)
    modes = None
    out = []
    for i, item in enumerate(items):
        at = f"{where}: dampers[{i}]"
        d = mapping(item, at, empty_ok=False)
        known(d, DAMPER_KEYS, at)
        name = d.get("name", "tmd" if d.get("active") else f"tmd{i + 1}")
        if not isinstance(name, str) or not name.isidentifier() or name.startswith("floor"):
            raise UserError(f"{at}: name must be a word (letters, digits, _) not starting with 'floor', got {name!r}")
        floor = d.get("floor", n)
        if not _is_int(floor) or not 1 <= floor <= n:
            raise UserError(f"{at}: floor must be a floor number from 1 to {n} (the roof), got {floor!r}")
        active = d.get("active", False)
        if not isinstance(active, bool):
            raise UserError(f"{at}: active must be true or false, got {active!r}")
        if "mass_kg" in d and "mass_ratio" in d:
            raise UserError(f"{at}: give mass_kg or mass_ratio, not both")
        m_d = positive(d["mass_kg"], "mass_kg", at) if "mass_kg" in d else \
            positive(d.get("mass_ratio", 0.03), "mass_ratio", at) * float(m_b.sum())
        if not m_d / m_b.sum() <= MAX_MASS_RATIO:
            given = f"mass_kg {d['mass_kg']} is a mass ratio of {m_d / m_b.sum():.3g}" if "mass_kg" in d else \
                f"mass_ratio {d['mass_ratio']}"
            raise UserError(f"{at}: {given}, outside (0, {MAX_MASS_RATIO:g}] of the building's mass: tuned mass "
                            f"dampers weigh 0.5-10 % of their building in practice (a ratio is a fraction: 3 % is "
                            f"0.03)")
        rule = d.get("rule", "given" if "stiffness_N_per_m" in d else "ratios")
        if rule not in TUNING_RULES:
            raise UserError(f"{at}: rule must be one of {', '.join(TUNING_RULES)}, got {rule!r}")
        mode = d.get("mode", 0 if rule == "given" else 1)
        if not _is_int(mode) or not (0 if rule == "given" else 1) <= mode <= n:
            raise UserError(f"{at}: mode must be a mode number from 1 to {n}, got {mode!r}")
        wanted = {"given": {"stiffness_N_per_m", "damping_Ns_per_m"}, "ratios": {"frequency_ratio", "damping_ratio"},
                  "den_hartog": set()}[rule]
        stray = (set(d) & {"stiffness_N_per_m", "damping_Ns_per_m", "frequency_ratio", "damping_ratio"}) - wanted
        if stray:
            raise UserError(f"{at}: {', '.join(sorted(stray))} not used by rule {rule}; remove them or change the rule")
        if rule == "given":
            k = positive(d.get("stiffness_N_per_m", 0.0), "stiffness_N_per_m", at, allow_zero=True)
            c = positive(d.get("damping_Ns_per_m", 0.0), "damping_Ns_per_m", at, allow_zero=True)
            w_d = math.sqrt(k / m_d)
            f_ratio = w_d / w[mode - 1] if mode else math.nan
            z_ratio = c / (2 * m_d * w_d) if k > 0 else math.nan
        else:
            if rule == "ratios":
                f_ratio = positive(d.get("frequency_ratio", 1.0), "frequency_ratio", at)
                z_ratio = positive(d.get("damping_ratio", 0.07), "damping_ratio", at, allow_zero=True)
            else:
                if modes is None:
                    modes = mode_shapes(np.diag(m_b), k_b)[1]
                phi = modes[:, mode - 1]  # mass-normalised: phi' M phi = 1
                mu = m_d * phi[floor - 1] ** 2
                f_ratio, z_ratio = 1.0 / (1.0 + mu), math.sqrt(3 * mu / (8 * (1 + mu) ** 3))
            w_d = f_ratio * w[mode - 1]
            k, c = m_d * w_d**2, 2 * z_ratio * m_d * w_d
        out.append(DamperSpec(name=name, floor=int(floor), mass_kg=float(m_d), stiffness_N_per_m=float(k),
                              damping_Ns_per_m=float(c), active=active, mass_ratio=float(m_d / m_b.sum()) if "mass_kg" in d else float(positive(d.get("mass_ratio", 0.03), "mass_ratio", at)),
                              mode=int(mode), frequency_ratio=float(f_ratio), damping_ratio=float(z_ratio), rule=rule))
    if sum(d.active for d in out) != 1:
        raise UserError(f"{where}: exactly one damper must be active (it carries the actuator), got "
                        f"{sum(d.active for d in out)}")
    if len({d.name for d in out}) != len(out):
        raise UserError(f"{where}: damper names must differ, got {[d.name for d in out]}")
    return tuple(out)


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def building_dirs() -> list[Path]:
    """Where building names are looked up: $ATMD_BUILDINGS_DIR (a user's folder of YAMLs), then the shipped models/."""
    user = user_buildings_dir()
    return ([user] if user else []) + [models_dir()]


def building_names() -> list[str]:
    """Every building a name can load (each YAML of building_dirs() with a floor_mass_kg key)."""
    names = []
    for d in building_dirs():
        for p in sorted(d.glob("*.yaml")):
            text = p.read_text(encoding="utf-8", errors="replace")
            if ("floor_mass_kg:" in text or "extends:" in text) and p.stem not in names:
                names.append(p.stem)
    return names


def load_spec(path_or_name: str | Path | None = None) -> BuildingSpec:
    """Load a building spec from a YAML path, or a shipped spec by name (default: the 11-story building)."""
    if path_or_name is None:
        path_or_name = DEFAULT_BUILDING
    path = Path(path_or_name)
    if not path.suffix and not path.exists():
        path = next((d / f"{path_or_name}.yaml" for d in building_dirs() if (d / f"{path_or_name}.yaml").is_file()),
                    path)
    if not path.is_file():
        raise UserError(f"building spec {path_or_name}: no such file; give a YAML path or a building name "
                        f"({', '.join(building_names())}; more from the folder $ATMD_BUILDINGS_DIR)")
    return BuildingSpec.from_dict(_read_building(path), source=str(path))


def _read_building(path: Path, seen: tuple = ()) -> dict:
    """The YAML's mapping; `extends: NAME` first reads that building's and lets this one's keys replace its."""
    from .io import read_yaml
    raw = read_yaml(path, "building spec")
    if not isinstance(raw, dict) or "extends" not in raw:
        return raw
    base = raw["extends"]
    if not isinstance(base, str) or base in seen:
        raise UserError(f"building spec {path}: extends must name another building (no cycle), got {base!r}")
    base_path = Path(base) if Path(base).suffix else next(
        (d / f"{base}.yaml" for d in building_dirs() if (d / f"{base}.yaml").is_file()), None)
    if base_path is None or not base_path.is_file():
        raise UserError(f"building spec {path}: extends {base!r}, which is not a building ({', '.join(building_names())})")
    parent = _read_building(base_path, seen + (base,))
    return {**parent, **raw, "extends": parent.get("extends") or base}  # the root of the family


# --- plants -------------------------------------------------------------------------------------------------------

def is_relative_change(v) -> bool:
    """A plant factor (1 + v scales a mass, a stiffness or a damping): a finite number above -1, not a bool."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > -1.0


@dataclass(frozen=True)
class Plant:
    """The building as it really is: M = (1 + dM) M_nominal, K = (1 + dK) K_nominal, C = (1 + dC) C_nominal, and
    story by story (story_dK, one per story, the first story first) k_i = (1 + dK)(1 + story_dK_i) k_i,nominal: a
    building that departs from its model story by story (the damping stays the nominal Rayleigh C times 1 + dC).

    Applied to the building only; the TMD and its actuator keep their own properties.
    """

    name: str = "nominal"
    dM: float = 0.0
    dK: float = 0.0
    dC: float = 0.0
    story_dK: tuple[float, ...] = ()

    def __post_init__(self):
        for key in ("dM", "dK", "dC"):
            v = getattr(self, key)
            if not is_relative_change(v):
                raise UserError(f"plant {self.name}: {key}={v!r} must be a finite number above -1 (a relative change, "
                                f"e.g. 0.15)")
            object.__setattr__(self, key, float(v))
        for v in self.story_dK:
            if not is_relative_change(v):
                raise UserError(f"plant {self.name}: story_dK value {v!r} must be a finite number above -1 (a "
                                f"relative change of that story's stiffness, e.g. -0.3)")
        object.__setattr__(self, "story_dK", tuple(float(v) for v in self.story_dK))

    def params(self) -> dict:
        out = {"dM": self.dM, "dK": self.dK, "dC": self.dC}
        if any(self.story_dK):  # only then: the other plants' summaries and cache keys stay as they were
            out["story_dK"] = list(self.story_dK)
        return out


NAMED_PLANTS: dict[str, Plant] = {
    p.name: p for p in [
        Plant("nominal", 0.0, 0.0),
        Plant("model1", +0.15, +0.25),
        Plant("model2", +0.15, -0.25),
        Plant("model3", -0.15, +0.25),
        Plant("model4", -0.15, -0.25),
        Plant("stiffness-20", 0.0, -0.20),
    ]
}


PLANT_RANGE_KEYS = ("dM", "dK", "dC", "story_dK")


def plant_ranges(raw: dict, where: str, extra: tuple[str, ...] = ()) -> dict[str, tuple[float, float]]:
    """The ranges random plants are drawn from (a study's Monte Carlo, the environment's plants): any of dM, dK,
    dC and story_dK (one factor per story, each story drawn on its own), each [low, high] of finite numbers above
    -1; keys in `extra` (the Monte Carlo's n and seed) are left to the caller. Only the keys given are returned."""
    unknown = set(raw) - set(PLANT_RANGE_KEYS) - set(extra)
    if unknown:
        raise UserError(f"{where}: unknown key(s) {sorted(map(str, unknown))}; its keys are "
                        f"{', '.join(extra + PLANT_RANGE_KEYS)}")
    out = {}
    for key in PLANT_RANGE_KEYS:
        if key not in raw:
            continue
        r = raw[key]
        if not (isinstance(r, (list, tuple)) and len(r) == 2 and all(is_relative_change(v) for v in r)):
            raise UserError(f"{where}: {key} must be a range [low, high] of finite numbers above -1 (relative "
                            f"changes), got {r!r}")
        out[key] = (float(r[0]), float(r[1]))
    return out


def story_factors(value, n_stories: int, where: str) -> tuple:
    """story_dK as given, one factor per story (a list, the first story first), or only some stories as a mapping
    {story number (1 = the first story): factor}, the others 0: the factors of every story, in order. The factors
    themselves are checked by Plant, their count by BuildingSpec.perturbed."""
    if isinstance(value, (list, tuple)):
        return tuple(value)
    if not isinstance(value, dict):
        raise UserError(f"{where}: story_dK must be a list (one factor per story) or a mapping {{story: factor}}, "
                        f"got {value!r}")
    out = [0.0] * n_stories
    for story, factor in value.items():
        if isinstance(story, bool) or not isinstance(story, int) or not 1 <= story <= n_stories:
            raise UserError(f"{where}: story_dK story {story!r} must be a story number from 1 (the first story) to "
                            f"{n_stories}")
        out[story - 1] = factor
    return tuple(out)


def make_plant(name: str | None = None, dM: float | None = None, dK: float | None = None,
               dC: float | None = None, story_dK: tuple[float, ...] = ()) -> Plant:
    """A named plant, optionally overridden by explicit dM, dK, dC and given story factors story_dK (then named
    after its values)."""
    base = NAMED_PLANTS["nominal"] if name is None else NAMED_PLANTS.get(name)
    if base is None:
        raise UserError(f"unknown plant {name!r}; choose one of {', '.join(NAMED_PLANTS)} or give --dM/--dK/--dC")
    values = {"dM": base.dM, "dK": base.dK, "dC": base.dC}
    values.update({k: v for k, v in (("dM", dM), ("dK", dK), ("dC", dC)) if v is not None})
    if all(v is None for v in (dM, dK, dC)) and not any(story_dK):
        return base
    label = name or ("custom" if any(values.values()) or any(story_dK) else "nominal")
    if name is not None and (values != {"dM": base.dM, "dK": base.dK, "dC": base.dC} or any(story_dK)):
        label = f"{name}+custom"
    return Plant(label, **values, story_dK=tuple(story_dK))
