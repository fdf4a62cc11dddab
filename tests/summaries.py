"""Typed runs for the writers' tests: a RunSummary from the few flat summary.json keys a test sets."""
from __future__ import annotations

from atmd_mujoco.results import METRICS, Reductions, RunSummary


def run_of(**flat) -> RunSummary:
    """A RunSummary from flat summary keys (to_dict's layout); every key not given zero, empty or None (a profile
    as long as the given peak_displacement_m, or one floor). `reduction`, `bound` and `scaling` may give some of their keys only."""
    n = len(flat.get("peak_displacement_m", [0.0]))
    zero = {"floor": [0.0] * n, "story": [0.0] * n, "damper": None, "run": 0.0}
    base = {m.name: zero[m.per] for m in METRICS} | {
        "stroke_exceeded": False, "peak_tmd_stroke_m": None,
        "quake": "elcentro", "controller": "lqr", "plant": "nominal", "plant_params": {}, "record": {},
        "stroke_limit_m": 1.5, "force_limit_N": 1e6, "crossval_max_abs_error_m": 0.0, "crossval_max_rel_error": 0.0,
        "analytic_peak_roof_displacement_m": 0.0, "fallback": None, "settings": {}, "sim_wall_s": 0.0,
        "device": None, "stroke_guard": None, "stroke_guard_active_s": 0.0, "imperfections": None}
    d = base | flat
    if d.pop("partial", False) and d.get("partial_reason") is None:
        d["partial_reason"] = "unstable"
    if "reduction" in d:
        d["reduction"] = {f: 0.0 for f in Reductions.__dataclass_fields__} | {
            f: [0.0] * n for f in ("displacement", "drift", "abs_acceleration")} | d["reduction"]
    if d.get("bound") is not None:  # a bound's row: the numbers a test leaves out, zero or the ideal device's
        certified = d["bound"].get("certified_peak_roof_displacement_m", 0.0)
        d["bound"] = {"grid_s": 0.02, "device": "ideal device", "stroke_limited": False, "gap": 0.0, "solve_s": 0.0,
                      "cached": False, "lp_peak_roof_displacement_m": certified,
                      "certified_peak_roof_displacement_m": certified} | d["bound"]
    if d.get("scaling") is not None:  # a record's scaling: the keys a test leaves out, those of the record as recorded
        d["scaling"] = {"set": None, "record": d["quake"], "rule": "as-recorded", "scale_factor": 1.0, "t1_s": 1.0,
                        "sa_t1_before_g": 0.0, "sa_t1_after_g": 0.0} | d["scaling"]
    return RunSummary.from_dict(d)
