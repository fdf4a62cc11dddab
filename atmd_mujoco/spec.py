"""Building specs and plants: the YAML description of a shear building with its TMD, and the perturbation
(dM, dK, dC) that turns the nominal design into the plant actually simulated.

A spec is data: floor masses, story stiffnesses, damping ratios and the device. Everything derived (Rayleigh
coefficients, the TMD's spring and dashpot, the force limit) is computed once in `BuildingSpec.from_dict`, from
the *nominal* building, because the designer sized the device on the nominal model; plant perturbations change
the building, never the device.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from . import UserError

DEFAULT_BUILDING = "pourzeynali_11story"


def models_dir() -> Path:
    """The shipped `models/` folder (package data `atmd_mujoco.models`; the source tree's `models/` in a checkout)."""
    return Path(str(resources.files("atmd_mujoco.models")))


@dataclass(frozen=True)
class TMDSpec:
    mass_kg: float
    stiffness_N_per_m: float
    damping_Ns_per_m: float
    mass_ratio: float
    frequency_ratio: float
    damping_ratio: float


@dataclass(frozen=True)
class GuardSpec:
    """The stroke guard's design values (see atmd_mujoco/device.py)."""
    design_roof_acceleration_mps2: float = 20.0  # worst roof (absolute) acceleration the braking must overcome
    margin_m: float = 0.05                       # the guard stops the mass by s_max - margin
    zone_m: float = 0.3                          # braking ramps in over this much stopping capacity


@dataclass(frozen=True)
class BuildingSpec:
    """A shear building on a shaking table, floor 1 first, with an optional roof TMD and its actuator."""

    name: str
    floor_mass_kg: tuple[float, ...]
    story_stiffness_N_per_m: tuple[float, ...]
    story_height_m: tuple[float, ...]
    damping_ratio: float
    damping_modes: tuple[int, int]
    rayleigh_a0: float  # 1/s, mass-proportional, nominal building
    rayleigh_a1: float  # s, stiffness-proportional, nominal building
    tmd: TMDSpec
    force_limit_N: float
    stroke_limit_m: float
    gravity_mps2: float
    description: str = ""
    source: str = ""
    actuator_lag_s: float = 0.0                  # first-order lag time constant of the actuator as built
    actuator_rate_limit_N_per_s: float = math.inf  # |du/dt| of the actuator as built
    guard: GuardSpec = GuardSpec()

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
    def weight_N(self) -> float:
        """Weight of the building alone (the W of the benchmark criteria)."""
        return self.building_mass_kg * self.gravity_mps2

    @classmethod
    def from_dict(cls, raw: object, source: str = "<dict>") -> "BuildingSpec":
        """Validate a parsed YAML mapping and derive the damping and device properties."""
        from .structure import natural_frequencies, rayleigh_coefficients, story_stiffness_matrix

        where = f"building spec {source}"
        if not isinstance(raw, dict):
            raise UserError(f"{where}: expected a mapping of keys (name, floor_mass_kg, ...), got {type(raw).__name__}")
        masses = _positive_list(raw, "floor_mass_kg", where)
        stiff = _positive_list(raw, "story_stiffness_N_per_m", where)
        if len(masses) != len(stiff):
            raise UserError(f"{where}: floor_mass_kg has {len(masses)} entries but story_stiffness_N_per_m has "
                            f"{len(stiff)}; give one stiffness per story")
        h = raw.get("story_height_m", 3.0)
        heights = _positive_list(raw, "story_height_m", where) if isinstance(h, list) else [_positive(h, "story_height_m", where)] * len(masses)
        if len(heights) != len(masses):
            raise UserError(f"{where}: story_height_m needs one value or {len(masses)} values, got {len(heights)}")
        damping = _mapping(raw, "damping", where)
        xi = _positive(damping.get("ratio", 0.05), "damping.ratio", where)
        if xi >= 1:
            raise UserError(f"{where}: damping.ratio {xi} must be below 1 (a fraction of critical, e.g. 0.05)")
        modes = damping.get("modes", [1, 2])
        if (not isinstance(modes, list) or len(modes) != 2 or not all(isinstance(i, int) and not isinstance(i, bool) for i in modes)
                or not 1 <= modes[0] < modes[1] <= len(masses)):
            raise UserError(f"{where}: damping.modes must be two increasing mode numbers between 1 and {len(masses)}, got {modes!r}")
        tmd_raw = _mapping(raw, "tmd", where)
        mu = _positive(tmd_raw.get("mass_ratio", 0.03), "tmd.mass_ratio", where)
        f_ratio = _positive(tmd_raw.get("frequency_ratio", 1.0), "tmd.frequency_ratio", where)
        zeta_t = _positive(tmd_raw.get("damping_ratio", 0.07), "tmd.damping_ratio", where, allow_zero=True)
        act = _mapping(raw, "actuator", where)
        frac = _positive(act.get("force_limit_weight_fraction", 0.05), "actuator.force_limit_weight_fraction", where)
        s_max = _positive(act.get("stroke_limit_m", 1.5), "actuator.stroke_limit_m", where)
        lag = _positive(act.get("lag_s", 0.02), "actuator.lag_s", where, allow_zero=True)
        rate = _positive(act.get("rate_limit_per_s", 10.0), "actuator.rate_limit_per_s", where)
        _known(act, {"force_limit_weight_fraction", "stroke_limit_m", "lag_s", "rate_limit_per_s"}, "actuator", where)
        g_raw = _mapping(raw, "stroke_guard", where)
        _known(g_raw, {"design_roof_acceleration_mps2", "margin_m", "zone_m"}, "stroke_guard", where)
        guard = GuardSpec(*(_positive(g_raw.get(k, getattr(GuardSpec, k)), f"stroke_guard.{k}", where)
                            for k in ("design_roof_acceleration_mps2", "margin_m", "zone_m")))
        if guard.margin_m >= s_max:
            raise UserError(f"{where}: stroke_guard.margin_m {guard.margin_m} must be below actuator.stroke_limit_m {s_max}")
        g = _positive(raw.get("gravity_mps2", 9.81), "gravity_mps2", where)
        unknown = set(raw) - {"name", "description", "floor_mass_kg", "story_stiffness_N_per_m", "story_height_m",
                              "damping", "tmd", "actuator", "stroke_guard", "gravity_mps2"}
        if unknown:
            raise UserError(f"{where}: unknown key(s) {sorted(unknown)}; see models/{DEFAULT_BUILDING}.yaml for the keys")

        m_b = np.array(masses)
        k_b = story_stiffness_matrix(np.array(stiff))
        w = natural_frequencies(np.diag(m_b), k_b)
        w_i, w_j = w[modes[0] - 1], w[modes[1] - 1]
        a0, a1 = rayleigh_coefficients(xi, w_i, w_j)
        m_t = mu * m_b.sum()
        w_t = f_ratio * w[0]
        tmd = TMDSpec(mass_kg=float(m_t), stiffness_N_per_m=float(m_t * w_t**2), damping_Ns_per_m=float(2 * zeta_t * m_t * w_t),
                      mass_ratio=mu, frequency_ratio=f_ratio, damping_ratio=zeta_t)
        name = raw.get("name", Path(source).stem)
        if not isinstance(name, str) or not name:
            raise UserError(f"{where}: name must be a non-empty string")
        u_max = float(frac * (m_b.sum() + m_t) * g)
        return cls(name=name, floor_mass_kg=tuple(masses), story_stiffness_N_per_m=tuple(stiff),
                   story_height_m=tuple(heights), damping_ratio=xi, damping_modes=(modes[0], modes[1]),
                   rayleigh_a0=float(a0), rayleigh_a1=float(a1), tmd=tmd,
                   force_limit_N=u_max, stroke_limit_m=s_max, gravity_mps2=g,
                   description=str(raw.get("description", "")), source=source,
                   actuator_lag_s=lag, actuator_rate_limit_N_per_s=rate * u_max, guard=guard)

    def to_dict(self) -> dict:
        return asdict(self)


def load_spec(path_or_name: str | Path | None = None) -> BuildingSpec:
    """Load a building spec from a YAML path, or a shipped spec by name (default: the 11-story building)."""
    if path_or_name is None:
        path_or_name = DEFAULT_BUILDING
    path = Path(path_or_name)
    if not path.suffix and not path.exists():
        path = models_dir() / f"{path_or_name}.yaml"
    if not path.is_file():
        raise UserError(f"building spec {path_or_name}: no such file; give a YAML path or a shipped name "
                        f"({', '.join(p.stem for p in sorted(models_dir().glob('*.yaml')))})")
    from .io import read_yaml
    return BuildingSpec.from_dict(read_yaml(path, "building spec"), source=str(path))


# --- plants -------------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Plant:
    """The building as it really is: M = (1 + dM) M_nominal, K = (1 + dK) K_nominal, C = (1 + dC) C_nominal.

    Applied to the building only; the TMD and its actuator keep their own properties.
    """

    name: str = "nominal"
    dM: float = 0.0
    dK: float = 0.0
    dC: float = 0.0

    def params(self) -> dict:
        return {"dM": self.dM, "dK": self.dK, "dC": self.dC}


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


def make_plant(name: str | None = None, dM: float | None = None, dK: float | None = None,
               dC: float | None = None) -> Plant:
    """A named plant, optionally overridden by explicit dM, dK, dC (then named after its values)."""
    base = NAMED_PLANTS["nominal"] if name is None else NAMED_PLANTS.get(name)
    if base is None:
        raise UserError(f"unknown plant {name!r}; choose one of {', '.join(NAMED_PLANTS)} or give --dM/--dK/--dC")
    values = {"dM": base.dM, "dK": base.dK, "dC": base.dC}
    for key, val in (("dM", dM), ("dK", dK), ("dC", dC)):
        if val is None:
            continue
        if not math.isfinite(val) or val <= -1.0:
            raise UserError(f"plant {key}={val} must be a finite number above -1 (a relative change, e.g. 0.15)")
        values[key] = float(val)
    if all(v is None for v in (dM, dK, dC)):
        return base
    label = name or ("custom" if any(values.values()) else "nominal")
    if name is not None and values != {"dM": base.dM, "dK": base.dK, "dC": base.dC}:
        label = f"{name}+custom"
    return Plant(label, **values)


# --- validation helpers -------------------------------------------------------------------------------------------

def as_number(value: object, key: str, where: str) -> float:
    """A YAML value as a float (not yet checked for finiteness), or a one-line UserError."""
    if isinstance(value, str):  # YAML 1.1 reads 1.0e6 (no exponent sign) as a string
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"{where}: {key} must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:
        raise UserError(f"{where}: {key} is too large, got {value!r}") from None


def _positive(value: object, key: str, where: str, allow_zero: bool = False) -> float:
    v = as_number(value, key, where)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise UserError(f"{where}: {key} must be a finite {'non-negative' if allow_zero else 'positive'} number, got {value!r}")
    return v


def _positive_list(raw: dict, key: str, where: str) -> list[float]:
    value = raw.get(key)
    if not isinstance(value, list) or not value:
        raise UserError(f"{where}: {key} must be a non-empty list of numbers (floor 1 first), got {value!r}")
    return [_positive(v, f"{key}[{i}]", where) for i, v in enumerate(value)]


def _known(raw: dict, allowed: set, section: str, where: str) -> None:
    unknown = set(raw) - allowed
    if unknown:
        raise UserError(f"{where}: unknown key(s) {sorted(unknown)} in {section}; allowed: {', '.join(sorted(allowed))}")


def _mapping(raw: dict, key: str, where: str) -> dict:
    value = raw.get(key, {})
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise UserError(f"{where}: {key} must be a mapping, got {value!r}")
    return value
