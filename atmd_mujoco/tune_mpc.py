"""`python -m atmd_mujoco.tune_mpc`: how controllers/params/mpc.yaml's weights were chosen.

Differential evolution (scipy, worker processes) over mpc's parameters: the force weight (log), the roof velocity
weight, the soft stroke limit, the horizon, the Kalman filter's process noise (log) and the autoregressive
forecast's order, forgetting factor and fading (eight in all). The blocks of the plan (10 ms) fixed, the solve
period too (`--solve-every`, 10 ms unless given). Objective, nominal plant, the device as built, the four records
(`--near`: a narrower box around the wide search's best, a second search; `--guard`: around the configuration it
found, with the stroke guard's rows in the QP and their blocks, a ninth parameter; `--from-yaml`: that box searched
from mpc.yaml's configuration instead; `--terminal`: that box and the terminal cost's factor, a tenth parameter,
from mpc.yaml's configuration; `--stroke`: that box and the stroke's weight, an eleventh, from mpc.yaml's
configuration;
`--grid KEY=V1,V2 ...`: no search, every combination of those values of mpc.yaml's parameters, the others as
there; `--box KEY=LO:HI ...`: the search over those of mpc.yaml's parameters only, in those ranges, from mpc.yaml's
configuration, the others as there):

    J = max over records of  peak roof (mpc) / peak roof (the best other causal controller of the comparison)

(+ 0.05 for an end-stop impact, + 0.01 per second of stroke-guard action beyond 1.5 s): the worst record decides,
so the weights do not buy one record with another. Writes every evaluation to mpc_search.csv in --out (the shipped
logs are in docs/research/tuning/) and prints the best; the YAML is edited by hand from it (the rounding is stated
there).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml
from scipy.optimize import differential_evolution

from . import UserError

# --guard's box: --near's around mpc.yaml's configuration before the stroke guard's rows (the stroke limit up to
# 1.45 m: the rows keep the plan clear of the guard) and one more parameter, the rows' blocks
GUARD_BOX = [(-1.2, 0.2), (2.5, 4.5), (1.12, 1.45), (3.5, 9.49), (0.97, 0.999), (0.3, 1.0), (0.75, 1.15),
             (-1.3, -0.5), (0, 40.49)]
# the search boxes: [(low, high)] and the first point (the configuration searched from; None: mpc.yaml's)
BOXES = {
    # the autoregressive model fitted online (its order, forgetting factor and the fading of its forecast)
    # (searched from the best of a first search over a narrower box: 66 evaluations)
    "wide": (
        [(-2.5, 1.5), (0, 4), (1.15, 1.42), (1.5, 8.49), (0.9, 0.999), (0.05, 3.0), (0.6, 1.5), (-1, 1)],
        [-1.377, 2.758, 1.221, 7, 0.986, 0.862, 1.06, -0.6]),
    # --near: a box around the wide search's best (controllers/params/mpc.yaml before this search), searched from it
    "near": (
        [(-1.2, 0.2), (2.5, 4.5), (1.12, 1.30), (3.5, 9.49), (0.97, 0.999), (0.3, 1.0), (0.75, 1.15), (-1.3, -0.5)],
        [-0.523, 3.6, 1.18, 7, 0.995, 0.56, 0.92, -0.921]),
    # --guard: searched from that configuration with the rows over 20 blocks
    "guard": (GUARD_BOX, [-0.8286, 3.266, 1.259, 7, 0.9843, 0.3387, 0.8236, -0.940, 20]),
    # --terminal: the --guard box and the terminal cost's factor (log10)
    "terminal": (GUARD_BOX + [(-0.5, 0.8)], None),
    # --stroke: the --terminal box and the stroke's weight (log10; below 0.1: none)
    "stroke": (GUARD_BOX + [(-0.5, 0.8), (-1.5, 1.5)], None),
}
RECORDS = ("elcentro", "kobe", "hachinohe", "northridge")


NEAR_PEAK_EVERY = 5  # mpc.yaml's near-peak solve period since search 9 (a test checks that the YAML still has it)


def near_peak_off(solve_every: int, near_peak_every: int = NEAR_PEAK_EVERY) -> dict:
    """A search point whose fixed solve period is already at or below the near-peak period runs without the
    near-peak re-solve (which must be faster still; search 6 ran without it): {"near_peak_solve_every": 0} then."""
    return {"near_peak_solve_every": 0} if solve_every <= near_peak_every else {}


def decode(x, guard: bool = False, solve_every: int = 10) -> dict:
    """The search point x as mpc.yaml's parameters (weights and process noise searched in log10); without `guard`
    no stroke-guard rows (as the searches before them); a fast solve period without the near-peak re-solve
    (near_peak_off)."""
    return {"force_weight": float(10 ** x[0]), "velocity_weight": float(x[1]), "stroke_limit_m": float(x[2]),
            "disturbance": "autoregressive", "solve_every": solve_every, "block_periods": 10, "guard_blocks": 0,
            "ar_order": int(round(x[3])), "ar_forgetting": float(x[4]), "persistence_s": float(x[5]),
            "horizon_s": float(x[6]), "sigma_process": float(10 ** x[7])} \
        | near_peak_off(solve_every) \
        | ({"guard_blocks": int(round(x[8]))} if guard else {}) \
        | ({"terminal_weight": float(10 ** x[9])} if len(x) > 9 else {}) \
        | ({"stroke_weight": float(10 ** x[10]) if x[10] > -1 else 0.0} if len(x) > 10 else {})


def encode(p: dict) -> list[float]:
    """mpc.yaml's parameters as a point of the --stroke box (decode's inverse there; a stroke weight 0 as -1.5);
    its first 10 the --terminal box's, its first 9 the --guard box's."""
    return [math.log10(p["force_weight"]), p["velocity_weight"], p["stroke_limit_m"], p["ar_order"],
            p["ar_forgetting"], p["persistence_s"], p["horizon_s"], math.log10(p["sigma_process"]),
            p["guard_blocks"], math.log10(p["terminal_weight"]),
            math.log10(p["stroke_weight"]) if p["stroke_weight"] > 0 else -1.5]


def _roof(record: str, controller: str, records_dir, params: dict | None = None) -> tuple[float, int, float]:
    from controllers.mpc import MPC, PARAMS
    from controllers.params import load_params
    from .case import run_case
    from .records import load_record
    from .sim import SimSettings
    from .spec import Plant, load_spec
    ctl = None
    if params is not None:
        ctl = MPC(load_params("mpc", PARAMS) | params)
    s = run_case(load_spec(), load_record(record, records_dir), controller, Plant(), SimSettings(),
                 controller_object=ctl).run
    return s.roof_m, s.end_stops.stroke_impacts if s.end_stops else 0, s.stroke_guard_active_s or 0.0


def best_others(records_dir) -> dict[str, float]:
    from controllers.base import default_comparison, lookup
    causal = [c for c in default_comparison()
              if c != "mpc" and not lookup(c).is_reference]
    return {q: min(_roof(q, c, records_dir)[0] for c in causal) for q in RECORDS}


def objective(x, best: dict, records_dir, log: str, guard: bool = False, solve_every: int = 10) -> float:
    return evaluate(decode(x, guard, solve_every), best, records_dir, log)


def evaluate(p: dict, best: dict, records_dir, log: str) -> float:
    """J of mpc with mpc.yaml's parameters changed by p, appended to the log with its four ratios and guard times."""
    ratios, guard_s = {}, {}
    for q in RECORDS:
        roof, impacts, guard_s[q] = _roof(q, "mpc", records_dir, p)
        ratios[q] = roof / best[q] + (0.05 if impacts else 0.0) + 0.01 * max(0.0, guard_s[q] - 1.5)
    value = max(ratios.values())
    with open(log, "a", newline="") as f:
        csv.writer(f).writerow([json.dumps(p), *[ratios[q] for q in RECORDS], *[guard_s[q] for q in RECORDS],
                                value])
    return value


def grid_points(specs: list[str]) -> list[dict]:
    """--grid KEY=V1,V2 ...: every combination of the values, each point checked as mpc.yaml's parameters; a point
    whose solve period is not above mpc.yaml's near-peak period runs without the near-peak re-solve (near_peak_off),
    unless the grid gives near_peak_solve_every."""
    from controllers.mpc import PARAMS  # noqa: PLC0415
    from controllers.params import check_params, load_params  # noqa: PLC0415
    axes = []
    for item in specs:
        key, sep, values = item.partition("=")
        if not sep or not values or key not in PARAMS:
            raise UserError(f"tune_mpc --grid: {item!r} is not KEY=V1,V2,... with KEY one of mpc.yaml's parameters")
        axes.append([(key, yaml.safe_load(v)) for v in values.split(",")])
    base = load_params("mpc", PARAMS)
    points = [dict(combo) for combo in itertools.product(*axes)]
    for point in points:
        if "near_peak_solve_every" not in point:
            point |= near_peak_off(point.get("solve_every", base["solve_every"]), base["near_peak_solve_every"])
        check_params(base | point, PARAMS, "tune_mpc --grid")
    return points


class Box(NamedTuple):
    """A --box search: the parameters searched, their ranges, the start and the configuration searched from."""
    keys: list[str]
    bounds: list[tuple[float, float]]
    x0: list[float]   # mpc.yaml's values, held inside the ranges
    base: dict        # mpc.yaml's parameters


def box_axes(specs: list[str]) -> Box:
    """--box KEY=LO:HI ...: the parameters searched, their ranges and mpc.yaml's values (the search's start, held
    inside the ranges); an integer parameter's value rounded (box_point), every corner checked as mpc.yaml's
    parameters."""
    from controllers.mpc import PARAMS  # noqa: PLC0415
    from controllers.params import check_params, load_params  # noqa: PLC0415
    base = load_params("mpc", PARAMS)
    keys, bounds = [], []
    for item in specs:
        key, sep, rng = item.partition("=")
        lo, colon, hi = rng.partition(":")
        try:
            lo_hi = (float(lo), float(hi))
        except ValueError:
            lo_hi = None
        if (not sep or not colon or key not in PARAMS or key in keys or lo_hi is None
                or not all(math.isfinite(v) for v in lo_hi) or lo_hi[0] >= lo_hi[1]
                or not isinstance(base[key], (int, float)) or isinstance(base[key], bool)):
            raise UserError(f"tune_mpc --box: {item!r} is not KEY=LO:HI with LO < HI and KEY one of mpc.yaml's "
                            f"numeric parameters, each once")
        keys.append(key)
        bounds.append(lo_hi)
    for corner in itertools.product(*bounds):
        check_params(base | box_point(corner, keys, base), PARAMS, "tune_mpc --box")
    x0 = [min(max(float(base[k]), lo), hi) for k, (lo, hi) in zip(keys, bounds)]
    return Box(keys, bounds, x0, base)


def box_point(x, keys: list[str], base: dict) -> dict:
    """A --box search point as mpc.yaml's parameters (those that are integers there rounded)."""
    return {k: int(round(v)) if isinstance(base[k], int) else float(v) for k, v in zip(keys, x)}


def box_objective(x, keys: list[str], base: dict, best: dict, records_dir, log: str) -> float:
    return evaluate(box_point(x, keys, base), best, records_dir, log)


def main(argv=None) -> int:
    from .cli import OneLineParser, count, workers
    from .workspace import OUTPUT_ROOT
    ap = OneLineParser(prog="python -m atmd_mujoco.tune_mpc", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(OUTPUT_ROOT / "tune_mpc"))
    ap.add_argument("--records-dir")
    ap.add_argument("--workers", type=workers, default=2)
    ap.add_argument("--generations", type=count, default=6)
    box = ap.add_mutually_exclusive_group()
    box.add_argument("--near", action="store_true",
                     help="search the box around the wide search's best instead of the wide one")
    box.add_argument("--guard", action="store_true",
                     help="search around mpc.yaml's configuration with the stroke guard's rows")
    box.add_argument("--terminal", action="store_true",
                     help="the --guard box and the terminal cost's factor, from mpc.yaml's configuration")
    box.add_argument("--stroke", action="store_true",
                     help="the --terminal box and the stroke's weight, from mpc.yaml's configuration")
    box.add_argument("--grid", nargs="+", metavar="KEY=V1,V2",
                     help="instead of a search, every combination of these values of mpc.yaml's parameters")
    box.add_argument("--box", nargs="+", metavar="KEY=LO:HI",
                     help="search these of mpc.yaml's parameters in these ranges, from mpc.yaml's configuration, "
                          "every generation (J's spread near 1 is below the default tolerance of an early stop)")
    ap.add_argument("--from-yaml", action="store_true",
                    help="with --guard: start from controllers/params/mpc.yaml's configuration (--terminal and "
                         "--stroke do)")
    ap.add_argument("--solve-every", type=int, default=10, help="control periods per solve (the blocks stay 10)")
    args = ap.parse_args(argv)
    if args.from_yaml and not (args.guard or args.terminal or args.stroke):
        print("error: --from-yaml goes with --guard, --terminal or --stroke (their boxes)", file=sys.stderr)
        return 2
    if args.solve_every < 1 or 10 % args.solve_every:
        print(f"error: --solve-every must divide the plan's 10-period blocks (1, 2, 5 or 10), got {args.solve_every}",
              file=sys.stderr)
        return 2
    try:
        points = grid_points(args.grid) if args.grid else None
        box_search = box_axes(args.box) if args.box else None
    except UserError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    name = next((b for b in ("near", "guard", "terminal", "stroke") if getattr(args, b)), "wide")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = str(out / "mpc_search.csv")
    with open(log, "w", newline="") as f:
        csv.writer(f).writerow(["parameters", *[f"{q}_ratio" for q in RECORDS], *[f"{q}_guard_s" for q in RECORDS],
                                "J"])
    best = best_others(args.records_dir)
    if args.grid:
        from multiprocessing import Pool  # noqa: PLC0415
        with Pool(args.workers) as pool:
            values = pool.starmap(evaluate, [(p, best, args.records_dir, log) for p in points])
        i = int(np.argmin(values))
        print(f"best J = {values[i]:.3f} of {len(points)}: {points[i]}; the best others: {best}; log {log}")
        return 0
    if box_search is not None:
        keys, base = box_search.keys, box_search.base
        res = differential_evolution(box_objective, box_search.bounds, args=(keys, base, best, args.records_dir, log),
                                     popsize=4, maxiter=args.generations, seed=2, workers=args.workers,
                                     updating="deferred", polish=False, init="sobol", x0=box_search.x0, tol=0.0)
        print(f"best J = {res.fun:.3f}: {box_point(res.x, keys, base)}; the best others: {best}; log {log}")
        return 0
    bounds, x0 = BOXES[name]
    if args.from_yaml or x0 is None:
        from controllers.mpc import PARAMS  # noqa: PLC0415
        from controllers.params import load_params  # noqa: PLC0415
        x0 = [min(max(v, lo), hi) for v, (lo, hi) in zip(encode(load_params("mpc", PARAMS)), bounds)]
    guard = args.guard or args.terminal or args.stroke
    res = differential_evolution(objective, bounds,
                                 args=(best, args.records_dir, log, guard, args.solve_every),
                                 popsize=4, maxiter=args.generations, seed=2, workers=args.workers,
                                 updating="deferred", polish=False, init="sobol", x0=x0)
    print(f"best J = {res.fun:.3f}: {decode(np.asarray(res.x), guard, args.solve_every)}; "
          f"the best others: {best}; log {log}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
