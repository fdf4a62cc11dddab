controller: fopid
parameters:
  kp: -1.4894436698980995
  ki: -2.824134529274692
  kd: -0.3198167127692303
  lambda: 0.7023890893416815
  mu: 0.990458107617465
vector:
  kp: -1.4894436698980995
  ki: -2.824134529274692
  kd: -0.3198167127692303
  lambda: 0.7023890893416815
  mu: 0.990458107617465
objective:
  average_peak_floor_displacement_m: 0.03824651827531652
  record: elcentro
  plant: nominal
optimiser:
  method: scipy.optimize.differential_evolution
  scipy: 1.17.1
  population: 125
  generations: 16
  simulations: 2125
  seed: 1
  workers: 2
  wall_s: 1333.3
date: '2026-12-12'
