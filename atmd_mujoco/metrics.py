"""Response metrics of one run and reductions against the uncontrolled building. Pure numpy.

Definitions: drift of story i  d_i = x_i - x_{i-1} (x_0 = 0, the ground); absolute acceleration of a floor = its
acceleration relative to the ground plus the ground's; base shear  V_b(t) = sum over all masses (floors, and the
dampers when present) of mass x absolute acceleration; RMS = sqrt(mean over time of s^2).
"""
from __future__ import annotations

import numpy as np

from .results import METRICS, Criteria, Damage, Reductions, ResponseMetrics, RunSummary
from .histories import Histories


def drifts(disp_floors: np.ndarray) -> np.ndarray:
    """(N, n) story drifts from (N, n) floor displacements."""
    return np.diff(disp_floors, axis=1, prepend=0.0)


def base_shear(hist: Histories, masses: np.ndarray) -> np.ndarray:
    """V_b(t) = sum_j m_j a_abs_j(t), masses in DOF order (floors, then the TMD if present)."""
    return hist.abs_acc @ masses


def rms(s: np.ndarray, axis=0):
    return np.sqrt(np.mean(np.square(s), axis=axis))


def response_metrics(hist: Histories, masses: np.ndarray, spec, with_dampers: bool = True) -> ResponseMetrics:
    """The summary's response keys; `peak_tmd_stroke_m` is the active damper's, `peak_damper_strokes_m` lists
    every damper's {name: peak |stroke|} (None without the dampers)."""
    n_floors, story_height_m, stroke_limit_m = spec.n_floors, spec.story_height_m, spec.stroke_limit_m
    x = hist.disp[:, :n_floors]
    d = drifts(x)
    a = hist.abs_acc[:, :n_floors]
    vb = base_shear(hist, masses)
    peak_stroke = None if hist.stroke is None else float(np.max(np.abs(hist.stroke)))
    power = np.abs(hist.force * hist.stroke_rate) if hist.stroke_rate is not None else np.zeros(len(hist.force))
    return ResponseMetrics(**{
        "peak_displacement_m": np.max(np.abs(x), axis=0).tolist(),
        "peak_drift_m": np.max(np.abs(d), axis=0).tolist(),
        "peak_drift_ratio": (np.max(np.abs(d), axis=0) / np.asarray(story_height_m)).tolist(),
        "peak_abs_acceleration_mps2": np.max(np.abs(a), axis=0).tolist(),
        "peak_base_shear_N": float(np.max(np.abs(vb))),
        "rms_roof_displacement_m": float(rms(x[:, -1])),
        "peak_roof_velocity_mps": float(np.max(np.abs(hist.vel[:, n_floors - 1]))),
        "peak_control_force_N": float(np.max(np.abs(hist.force))),
        "peak_tmd_stroke_m": peak_stroke,
        "peak_damper_strokes_m": ({d.name: float(np.max(np.abs(hist.disp[:, n_floors + j] - hist.disp[:, d.floor - 1])))
                                   for j, d in enumerate(spec.dampers)} if with_dampers else None),
        "stroke_exceeded": None if peak_stroke is None else bool(peak_stroke > stroke_limit_m),
        # for the benchmark criteria: RMS over time of each story's drift and floor's acceleration, of the base
        # shear, and the actuator's mechanical power |f v| (v the stroke rate)
        "rms_drift_m": rms(d).tolist(),
        "rms_abs_acceleration_mps2": rms(a).tolist(),
        "rms_base_shear_N": float(rms(vb)),
        "peak_power_W": float(np.max(power)),
        "mean_power_W": float(np.mean(power)),
    })


def damage_metrics(hist: Histories, spec) -> Damage | None:
    """The Damage of results.py for a yielding building (None for an elastic one)."""
    if spec.hysteresis is None or hist.hysteretic_force is None:
        return None
    d = drifts(hist.disp[:, :spec.n_floors])
    x_y = np.asarray(spec.hysteresis.yield_drift_m)
    mu = np.max(np.abs(d), axis=0) / x_y
    dt = float(hist.t[1] - hist.t[0]) if len(hist.t) > 1 else 1.0
    tail = d[-max(1, int(round(1.0 / dt))):]
    energy = np.sum(0.5 * (hist.hysteretic_force[1:] + hist.hysteretic_force[:-1]) * np.diff(d, axis=0), axis=0)
    return Damage(mu.tolist(), tail.mean(axis=0).tolist(), energy.tolist(), int(np.count_nonzero(mu > 1.0)))


def reductions(run: RunSummary, uncontrolled: RunSummary) -> Reductions:
    """Reduction (%) = 100 (1 - controlled / uncontrolled) of every metric declared `reduced_as` (results.METRICS),
    per floor/story for the profiles, with their mean."""
    out = {}
    for m in METRICS:
        if m.reduced_as is None:
            continue
        c = np.asarray(getattr(run.response, m.name), dtype=float)
        u = np.asarray(getattr(uncontrolled.response, m.name), dtype=float)
        r = 100.0 * (1.0 - c / u)
        if r.ndim:
            out[m.reduced_as] = r.tolist()
            out[f"{m.reduced_as}_mean"] = float(r.mean())
        else:
            out[m.reduced_as] = float(r)
    return Reductions(**out)


def benchmark_criteria(run: RunSummary, uncontrolled: RunSummary, story_height_m, weight_N: float) -> Criteria:
    """Evaluation criteria of the structural-control benchmarks (Ohtori et al. 2004) that apply to a linear
    building, each normalised by the uncontrolled building's response to the same record:
    J1 = max_i peak|d_i|/h_i / (uncontrolled)    J2 = max_i peak|a_i| / (unc.)     J3 = peak|V_b| / (unc.)
    J4 = max_i ||d_i||/h_i / (unc.)              J5 = max_i ||a_i|| / (unc.)       J6 = ||V_b|| / (unc.)
    J11 = peak|f| / W     J12 = peak|y| / (uncontrolled peak roof displacement)
    J13 = peak|f v| / (v_max W)    J14 = mean|f v| / (v_max W),   v_max the uncontrolled peak roof velocity.
    ||s|| = sqrt(mean over time of s^2); W the building's weight; y the stroke, v its rate.
    """
    h = np.asarray(story_height_m, dtype=float)
    c, u = run.response, uncontrolled.response

    def ratio(name, scale=None):
        a, b = np.asarray(getattr(c, name), dtype=float), np.asarray(getattr(u, name), dtype=float)
        if scale is not None:
            a, b = a / scale, b / scale
        return float(np.max(a) / np.max(b))
    v_max = u.peak_roof_velocity_mps
    stroke = c.peak_tmd_stroke_m
    return Criteria(
        J1=ratio("peak_drift_m", h), J2=ratio("peak_abs_acceleration_mps2"), J3=ratio("peak_base_shear_N"),
        J4=ratio("rms_drift_m", h), J5=ratio("rms_abs_acceleration_mps2"), J6=ratio("rms_base_shear_N"),
        J11=c.peak_control_force_N / weight_N,
        J12=None if stroke is None else stroke / u.peak_displacement_m[-1],
        J13=c.peak_power_W / (v_max * weight_N),
        J14=c.mean_power_W / (v_max * weight_N))
