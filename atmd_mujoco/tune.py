"""`python -m atmd_mujoco.tune flc|fopid`: optimise a controller's parameters by differential evolution.

Objective, nominal plant, the testbed's default stepping:

    J = sum over CASES of  mean_floors(peak displacement) / mean_floors(peak displacement of the passive TMD)

over El Centro (far field, where the stroke binds nothing) and the first 15 s of Kobe (near fault, where it binds)
on the device as built (stroke guard, end stops, the real actuator: the controller is tuned for the device it will
drive), and El Centro on the ideal device: without that case the search found an FLC that relied on the actuator's
lag for its stability (El Centro 6.0 cm as built, 19.8 cm on the ideal device, worse than the bare building).
scipy's differential_evolution runs the population's simulations in worker processes on all cores (the control
callback is process-global: never threads); convergence is never declared early (tol = 0) so the whole budget is
spent. By default the search is warm-started from the installed parameters: the population is the installed vector
and copies of it perturbed by WARM_SPREAD of each bound's width, a few hundred simulations
(`--from-scratch`: a Latin hypercube over the bounds and the full budget of >= 2000). Writes `<name>.yaml` (the parameters and how they were found) and
`<name>_convergence.csv` (one row a generation) to --out; --install also copies the YAML to controllers/params/, where
the controller reads it (the convergence log is research, not package data: the shipped ones are in the checkout's
docs/research/tuning/).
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
CASES = (("elcentro", None, "built"), ("kobe", 15.0, "built"), ("elcentro", None, "ideal"))  # (record, duration
# in s or None for the whole record, device)
WARM_SPREAD = 0.1
WARM = {"flc": {"popsize": 2, "generations": 6}, "fopid": {"popsize": 6, "generations": 6}}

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


def _cases():
    """(record, settings, device, passive floor-average peak) per objective case, once per worker process."""
    if "cases" not in _worker_cache:
        from .case import run_case
        from .device import IDEAL, Device
        from .records import load_record
        from .sim import SimSettings
        from .spec import Plant, load_spec
        spec = load_spec()
        cases = []
        for rec_name, duration, device in CASES:
            record, settings = load_record(rec_name), SimSettings(duration=duration)
            dev = Device() if device == "built" else IDEAL
            passive = run_case(spec, record, "passive", Plant(), settings, device=dev).run
            cases.append((record, settings, dev, float(np.mean(passive.response.peak_displacement_m[:spec.n_floors]))))
        _worker_cache["spec"], _worker_cache["cases"] = spec, cases
    return _worker_cache["spec"], _worker_cache["cases"]


def objective(p, name: str) -> float:
    """J of the module docstring: floor-average peak displacement against the passive TMD's, summed over CASES."""
    from .case import run_case
    from .spec import Plant
    spec, cases = _cases()
    total = 0.0
    for record, settings, device, passive in cases:
        try:
            s = run_case(spec, record, "tuning", Plant(), settings, device=device,
                         controller_object=make_controller(name, p)).run
        except UserError:
            return 1e3  # an unstable candidate
        if s.fallback is not None or s.partial:
            return 1e3
        total += float(np.mean(s.response.peak_displacement_m[:spec.n_floors])) / passive
    return total


def installed_vector(name: str) -> np.ndarray:
    """The installed parameters as the optimiser's vector (controllers/params/<name>.yaml, key `vector`)."""
    from controllers.params import params_path
    from .io import read_yaml
    raw = read_yaml(params_path(name), "tuned parameters")
    try:
        return np.array([float(raw["vector"][k]) for k in PROBLEMS[name]["names"]])
    except (KeyError, TypeError, ValueError):
        raise UserError(f"{params_path(name)}: no vector {PROBLEMS[name]['names']} to warm-start from; "
                        f"use --from-scratch") from None


def tune(name: str, out: Path, seed: int, workers: int, budget_scale: float = 1.0, install: bool = False,
         warm: bool = True) -> dict:
    prob = PROBLEMS[name]
    dims = len(prob["bounds"])
    sizes = WARM[name] if warm else prob
    gens = max(1, int(round(sizes["generations"] * budget_scale)))
    pop = sizes["popsize"] * dims
    init = "latinhypercube"
    if warm:
        lo, hi = np.array(prob["bounds"]).T
        x0 = np.clip(installed_vector(name), lo, hi)
        rng = np.random.default_rng(seed)
        init = np.clip(x0 + WARM_SPREAD * (hi - lo) * rng.standard_normal((pop, dims)), lo, hi)
        init[0] = x0
    out.mkdir(parents=True, exist_ok=True)
    log: list[dict] = []
    t0 = time.perf_counter()

    def callback(intermediate_result):
        log.append({"generation": len(log) + 1, "nfev": int(intermediate_result.nfev),
                    "best_objective": float(intermediate_result.fun),
                    "population_mean": float(np.mean(intermediate_result.population_energies)),
                    "wall_s": round(time.perf_counter() - t0, 1)})
        print(f"generation {len(log)}/{gens}: best J {intermediate_result.fun:.5f} after "
              f"{intermediate_result.nfev} simulations", file=sys.stderr, flush=True)

    res = differential_evolution(objective, prob["bounds"], args=(name,), popsize=sizes["popsize"], maxiter=gens,
                                 tol=0.0, atol=0.0, seed=seed, workers=workers, updating="deferred",
                                 polish=False, callback=callback, init=init)
    result = {
        "controller": name,
        "parameters": parameters(name, res.x),
        "vector": {n: float(v) for n, v in zip(prob["names"], res.x)},
        "objective": {"sum_of_floor_average_peak_ratio_to_passive": float(res.fun),
                      "cases": [f"{r}{f' (first {d:g} s)' if d else ''}, {'device as built' if v == 'built' else 'ideal device'}"
                                for r, d, v in CASES], "plant": "nominal",
                      "start": "installed parameters" if warm else "latin hypercube"},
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
    return result


def main(argv=None) -> int:
    from .cli import OneLineParser, guarded, positive_float, seed, workers
    p = OneLineParser(prog="python -m atmd_mujoco.tune", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("controller", choices=list(PROBLEMS))
    p.add_argument("--out", help="output folder (default logs/tune-<controller>-<time>)")
    p.add_argument("--seed", type=seed, default=1)
    p.add_argument("--workers", type=workers, default=os.cpu_count() or 1, help="processes (default: all cores)")
    p.add_argument("--budget-scale", type=positive_float, default=1.0,
                   help="scale the number of generations (1 = the documented budget)")
    p.add_argument("--from-scratch", action="store_true",
                   help="a Latin hypercube over the bounds and the full budget instead of the warm start")
    p.add_argument("--install", action="store_true", help="also copy the result to controllers/params/")
    args = p.parse_args(argv)
    return guarded(lambda: _main(args))


def _main(args) -> int:
    from .workspace import OUTPUT_ROOT
    out = Path(args.out or OUTPUT_ROOT / f"tune-{args.controller}-{datetime.now().strftime('%Y%m%d-%H%M%S')}")
    r = tune(args.controller, out, args.seed, args.workers, args.budget_scale, args.install, not args.from_scratch)
    o = r["optimiser"]
    print(f"{args.controller}: J {r['objective']['sum_of_floor_average_peak_ratio_to_passive']:.5f} "
          f"after {o['simulations']} simulations in {o['wall_s']} s; wrote {out}/{args.controller}.yaml")
    return 0


if __name__ == "__main__":
    sys.exit(main())
