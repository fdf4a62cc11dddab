"""`python -m atmd_mujoco.tune flc|fopid`: optimise a controller's parameters by differential evolution.

Objective: the average over the floors of the peak displacement on El Centro, nominal plant, with the testbed's
default stepping and the force limit (the loop clips the force). scipy's differential_evolution runs the
population's simulations in worker processes on all cores (the control callback is process-global: never threads).
The budget is population x (generations + 1) simulations, at least 2000 by default; convergence is never declared
early (tol = 0) so the whole budget is spent. Writes `<name>.yaml` (the parameters and how they were found) and
`<name>_convergence.csv` (one row a generation) to --out, and with --install also to controllers/params/, where the
controller reads them.
"""
from __future__ import annotations

import argparse
import csv
import os
import shutil
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import scipy
import yaml
from scipy.optimize import differential_evolution

from . import UserError

# name -> (bounds, popsize multiplier, generations, vector -> parameters)
PROBLEMS = {
    "flc": {
        "names": ["S_d", "S_v", "S_u"] + [f"inc_d{i}" for i in range(4)] + [f"inc_v{i}" for i in range(4)] + ["c1", "c2"],
        "bounds": [(0.01, 0.3), (0.05, 1.5), (-1.5, 1.5)] + [(0.05, 1.0)] * 8 + [(0.05, 0.95)] * 2,
        "popsize": 10, "generations": 15,
    },
    "fopid": {
        "names": ["kp", "ki", "kd", "lambda", "mu"],
        "bounds": [(-3.0, 3.0), (-3.0, 3.0), (-3.0, 3.0), (0.05, 1.0), (0.05, 1.0)],
        "popsize": 25, "generations": 16,
    },
}
RECORD = "elcentro"

_worker_cache: dict = {}


def make_controller(name: str, p):
    if name == "flc":
        from controllers.flc import FLC, params_from_vector
        return FLC(params_from_vector(p))
    from controllers.fopid import FOPID
    return FOPID(kp=p[0], ki=p[1], kd=p[2], lam=p[3], mu=p[4])


def parameters(name: str, p) -> dict:
    if name == "flc":
        from controllers.flc import params_from_vector
        return params_from_vector(p)
    return {"kp": float(p[0]), "ki": float(p[1]), "kd": float(p[2]), "lambda": float(p[3]), "mu": float(p[4])}


def objective(p, name: str) -> float:
    """Average over floors of the peak displacement (m) on El Centro, nominal plant."""
    from .records import load_record
    from .sim import SimSettings, building_model, simulate
    from .spec import Plant, load_spec
    if "ctx" not in _worker_cache:
        spec, settings = load_spec(), SimSettings()
        _worker_cache["ctx"] = (spec, settings, load_record(RECORD), building_model(spec, Plant(), True, settings))
    spec, settings, record, bm = _worker_cache["ctx"]
    try:
        hist = simulate(bm, record, settings, make_controller(name, p))
    except UserError:
        return 1e3  # an unstable candidate
    if hist.fallback is not None:
        return 1e3
    return float(np.mean(np.max(np.abs(hist.disp[:, :spec.n_floors]), axis=0)))


def tune(name: str, out: Path, seed: int, workers: int, budget_scale: float = 1.0, install: bool = False) -> dict:
    prob = PROBLEMS[name]
    dims = len(prob["bounds"])
    gens = max(1, int(round(prob["generations"] * budget_scale)))
    pop = prob["popsize"] * dims
    out.mkdir(parents=True, exist_ok=True)
    log: list[dict] = []
    t0 = time.perf_counter()

    def callback(intermediate_result):
        log.append({"generation": len(log) + 1, "nfev": int(intermediate_result.nfev),
                    "best_objective_m": float(intermediate_result.fun),
                    "population_mean_m": float(np.mean(intermediate_result.population_energies)),
                    "wall_s": round(time.perf_counter() - t0, 1)})
        print(f"generation {len(log)}/{gens}: best {intermediate_result.fun:.5f} m after "
              f"{intermediate_result.nfev} simulations", file=sys.stderr, flush=True)

    res = differential_evolution(objective, prob["bounds"], args=(name,), popsize=prob["popsize"], maxiter=gens,
                                 tol=0.0, atol=0.0, seed=seed, workers=workers, updating="deferred",
                                 polish=False, callback=callback, init="latinhypercube")
    result = {
        "controller": name,
        "parameters": parameters(name, res.x),
        "vector": {n: float(v) for n, v in zip(prob["names"], res.x)},
        "objective": {"average_peak_floor_displacement_m": float(res.fun), "record": RECORD, "plant": "nominal"},
        "optimiser": {"method": "scipy.optimize.differential_evolution", "scipy": scipy.__version__,
                      "population": pop, "generations": gens, "simulations": int(res.nfev), "seed": seed,
                      "workers": workers, "wall_s": round(time.perf_counter() - t0, 1)},
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d"),
    }
    from .io import atomic_write_text
    atomic_write_text(out / f"{name}.yaml", yaml.safe_dump(result, sort_keys=False))
    with open(out / f"{name}_convergence.csv.partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(log[0]) if log else ["generation"])
        w.writeheader()
        w.writerows(log)
    os.replace(out / f"{name}_convergence.csv.partial", out / f"{name}_convergence.csv")
    if install:
        from controllers.params import params_path
        dest = params_path(name).parent
        shutil.copy(out / f"{name}.yaml", dest / f"{name}.yaml")
        shutil.copy(out / f"{name}_convergence.csv", dest / f"{name}_convergence.csv")
    return result


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m atmd_mujoco.tune", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("controller", choices=list(PROBLEMS))
    p.add_argument("--out", help="output folder (default logs/tune-<controller>-<time>)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    p.add_argument("--budget-scale", type=float, default=1.0,
                   help="scale the number of generations (1 = the documented budget of >= 2000 simulations)")
    p.add_argument("--install", action="store_true", help="also copy the result to controllers/params/")
    args = p.parse_args(argv)
    from .run import guarded
    return guarded(lambda: _main(args))


def _main(args) -> int:
    out = Path(args.out or f"logs/tune-{args.controller}-{datetime.now().strftime('%Y%m%d-%H%M%S')}")
    r = tune(args.controller, out, args.seed, args.workers, args.budget_scale, args.install)
    o = r["optimiser"]
    print(f"{args.controller}: average peak floor displacement {r['objective']['average_peak_floor_displacement_m']:.5f} m "
          f"after {o['simulations']} simulations in {o['wall_s']} s; wrote {out}/{args.controller}.yaml")
    return 0


if __name__ == "__main__":
    sys.exit(main())
