controller: flc
parameters:
  S_d: 0.025936637936449902
  S_v: 0.44436657468244173
  S_u: 1.3149537240904567
  b_d:
  - 0.153984451747784
  - 0.3135885651477992
  - 0.8893007674467184
  - 1.0
  b_v:
  - 0.08371610293043698
  - 0.44229213631291947
  - 0.6415079943077534
  - 1.0
  c:
  - 0.1455881005779736
  - 0.7602764849330634
vector:
  S_d: 0.025936637936449902
  S_v: 0.44436657468244173
  S_u: 1.3149537240904567
  inc_d0: 0.21475677614067662
  inc_d1: 0.22259432341078228
  inc_d2: 0.8029258483387378
  inc_d3: 0.15438838164861624
  inc_v0: 0.18741142750876166
  inc_v1: 0.8027278377074072
  inc_v2: 0.44597546973988955
  inc_v3: 0.8025397287435863
  c1: 0.7602764849330634
  c2: 0.1455881005779736
objective:
  sum_of_floor_average_peak_ratio_to_passive: 1.4610570544346675
  records:
  - elcentro
  - kobe (first 15 s)
  plant: nominal
  device: as built
  start: installed parameters
optimiser:
  method: scipy.optimize.differential_evolution
  scipy: 1.17.1
  population: 26
  generations: 6
  simulations: 182
  seed: 1
  workers: 2
  wall_s: 237.4
date: '2026-12-14'
