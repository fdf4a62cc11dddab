controller: fopid
parameters:
  kp: -1.0688433958948846
  ki: -2.9885143719255436
  kd: -0.3284508729567477
  lambda: 0.7413157265227719
  mu: 1.0
vector:
  kp: -1.0688433958948846
  ki: -2.9885143719255436
  kd: -0.3284508729567477
  lambda: 0.7413157265227719
  mu: 1.0
objective:
  sum_of_floor_average_peak_ratio_to_passive: 1.4576683785353195
  records:
  - elcentro
  - kobe (first 15 s)
  plant: nominal
  device: as built
  start: installed parameters
optimiser:
  method: scipy.optimize.differential_evolution
  scipy: 1.17.1
  population: 30
  generations: 6
  simulations: 210
  seed: 1
  workers: 2
  wall_s: 264.2
date: '2026-12-14'
