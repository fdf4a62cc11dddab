"""`python -m atmd_mujoco.train`: an example of learning a controller on the dm_control environment.

The cross-entropy method (a Gaussian over the parameters of a linear policy a = tanh(W o / o_ref + b) on the four
observations; the elite fraction refits it each iteration; seeded) maximises the environment's return on the
far-field records: El Centro, Hachinohe and the FEMA P695 far-field set (each candidate is scored on El Centro,
Hachinohe and two far-field records drawn per iteration, the first --episode-s seconds of each, control every
--control-dt). Candidates are scored in worker processes. The policy is saved as policy.npz, usable as
`--controller policy:<out>/policy.npz`, and evaluated by the testbed on the near-fault records (Northridge, Kobe)
against the uncontrolled building and the passive TMD; the table goes to evaluation.md.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np


from .io import atomic_write_text

OBS_REF = np.array([0.1, 0.5, 0.2, 1.0])  # m, m/s, m, m/s
_envs: dict = {}


def episode_return(theta: np.ndarray, quake: str, episode_s: float, control_dt: float, records_dir) -> float:
    from controllers.policy import MLPPolicy
    from .env import load
    key = (quake, control_dt)
    if key not in _envs:
        _envs[key] = load(quake, seed=0, control_dt=control_dt, records_dir=records_dir)
    env = _envs[key]
    policy = MLPPolicy([(theta[:4].reshape(1, 4), theta[4:5])], OBS_REF)
    ts = env.reset()
    total, steps = 0.0, int(episode_s / control_dt)
    for _ in range(steps):
        if ts.last():
            break
        ts = env.step(policy(ts.observation))
        total += ts.reward
    return total / steps


def _score(args) -> float:
    theta, quakes, episode_s, control_dt, records_dir = args
    return float(np.mean([episode_return(theta, q, episode_s, control_dt, records_dir) for q in quakes]))


def train(out: Path, iterations: int, population: int, elite: int, episode_s: float, control_dt: float,
          seed: int, workers: int, records_dir) -> dict:
    from .records import fema_set
    rng = np.random.default_rng(seed)
    far = fema_set("farfield")
    mean, std = np.zeros(5), np.full(5, 1.0)
    log = []
    t0 = time.perf_counter()
    with Pool(workers) as pool:
        for it in range(iterations):
            quakes = ["elcentro", "hachinohe", *rng.choice(far, 2, replace=False)]
            thetas = mean + std * rng.standard_normal((population, 5))
            scores = np.array(pool.map(_score, [(th, quakes, episode_s, control_dt, records_dir) for th in thetas]))
            best = np.argsort(-scores)[:elite]
            mean, std = thetas[best].mean(axis=0), thetas[best].std(axis=0) + 0.02
            log.append({"iteration": it + 1, "best_return": float(scores.max()), "mean_return": float(scores.mean()),
                        "records": [str(q) for q in quakes], "wall_s": round(time.perf_counter() - t0, 1)})
            print(f"iteration {it + 1}/{iterations}: best mean reward {scores.max():.4f} (population mean "
                  f"{scores.mean():.4f})", file=sys.stderr, flush=True)
    from controllers.policy import MLPPolicy
    policy = MLPPolicy([(mean[:4].reshape(1, 4), mean[4:5])], OBS_REF)
    out.mkdir(parents=True, exist_ok=True)
    policy.save(out / "policy.npz")
    atomic_write_text(out / "training.json", json.dumps({"theta": mean.tolist(), "log": log,
                                                         "wall_s": time.perf_counter() - t0}, indent=1))
    return {"theta": mean, "wall_s": time.perf_counter() - t0}


def evaluate(out: Path, records_dir) -> str:
    from .case import run_case
    from .metrics import reductions
    from .records import load_record
    from .sim import SimSettings
    from .spec import Plant, load_spec
    spec, st = load_spec(), SimSettings()
    rows = ["| record | controller | peak roof (cm) | roof red. % | average red. % | peak force (kN) | peak stroke (m) |",
            "|---|---|---|---|---|---|---|"]
    for q in ("northridge", "kobe"):
        rec = load_record(q, records_dir)
        unc = run_case(spec, rec, "uncontrolled", Plant(), st).run
        for c in ("uncontrolled", "passive", f"policy:{out / 'policy.npz'}"):
            s = run_case(spec, rec, c, Plant(), st).run
            r = reductions(s, unc)
            stroke = s.response.peak_tmd_stroke_m
            rows.append(f"| {q} | {'policy (CEM)' if c.startswith('policy') else c} | "
                        f"{100 * s.roof_m:.1f} | {r.displacement[-1]:.1f} | {r.displacement_mean:.1f} | "
                        f"{s.response.peak_control_force_N / 1e3:.0f} | {'-' if stroke is None else f'{stroke:.2f}'} |")
    text = "\n".join(rows)
    atomic_write_text(out / "evaluation.md", text + "\n")
    return text


def main(argv=None) -> int:
    from .cli import OneLineParser, count, positive_float, seed, workers
    from .workspace import OUTPUT_ROOT
    p = OneLineParser(prog="python -m atmd_mujoco.train", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=str(OUTPUT_ROOT / "train"))
    p.add_argument("--iterations", type=count, default=8)
    p.add_argument("--population", type=count, default=12)
    p.add_argument("--elite", type=count, default=3)
    p.add_argument("--episode-s", type=positive_float, default=20.0)
    p.add_argument("--control-dt", type=positive_float, default=0.005)
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--workers", type=workers, default=os.cpu_count() or 1)
    p.add_argument("--records-dir")
    args = p.parse_args(argv)
    if args.elite > args.population:
        p.error(f"--elite {args.elite} is more than --population {args.population}: the elite is a part of it")
    if args.episode_s < args.control_dt:
        p.error(f"--episode-s {args.episode_s} is shorter than one control period (--control-dt {args.control_dt})")
    from .cli import guarded
    return guarded(lambda: _main(args))


def _main(args) -> int:
    out = Path(args.out)
    res = train(out, args.iterations, args.population, args.elite, args.episode_s, args.control_dt, args.seed,
                args.workers, args.records_dir)
    table = evaluate(out, args.records_dir)
    print(table)
    print(f"\ntrained in {res['wall_s']:.0f} s; policy {out}/policy.npz (theta {np.round(res['theta'], 3).tolist()}); "
          f"run it with: python -m atmd_mujoco.run --quake kobe --controller policy:{out}/policy.npz")
    return 0


if __name__ == "__main__":
    sys.exit(main())
