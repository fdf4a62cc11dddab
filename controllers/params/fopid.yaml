controller: fopid
parameters:
  kp: -1.5691515429670762
  ki: -2.981981983373059
  kd: -0.36304292060556664
  lambda: 0.7080919966934133
  mu: 0.9953143624794845
vector:
  kp: -1.5691515429670762
  ki: -2.981981983373059
  kd: -0.36304292060556664
  lambda: 0.7080919966934133
  mu: 0.9953143624794845
objective:
  sum_of_floor_average_peak_ratio_to_passive: 2.1673158325304795
  cases:
  - elcentro, device as built
  - kobe (first 15 s), device as built
  - elcentro, ideal device
  plant: nominal
  start: installed parameters
optimiser:
  method: scipy.optimize.differential_evolution
  scipy: 1.17.1
  population: 30
  generations: 6
  simulations: 210
  seed: 1
  workers: 2
  wall_s: 262.5
date: '2026-12-14'
