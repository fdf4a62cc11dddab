controller: flc
parameters:
  S_d: 0.029247129284707046
  S_v: 0.6553836548503363
  S_u: 1.467809871394835
  b_d:
  - 0.04640028094186047
  - 0.5998815310122076
  - 0.6788792295887233
  - 1.0
  b_v:
  - 0.11062871799798565
  - 0.5236648567519094
  - 0.755011421840269
  - 1.0
  c:
  - 0.10260829430458246
  - 0.6991009651382307
vector:
  S_d: 0.029247129284707046
  S_v: 0.6553836548503363
  S_u: 1.467809871394835
  inc_d0: 0.050000000000000044
  inc_d1: 0.596420149657994
  inc_d2: 0.08512631494138995
  inc_d3: 0.3460332177876695
  inc_v0: 0.22231456262948263
  inc_v1: 0.8300190962975889
  inc_v2: 0.46490379138614163
  inc_v3: 0.49231817550114876
  c1: 0.6991009651382307
  c2: 0.10260829430458246
objective:
  sum_of_floor_average_peak_ratio_to_passive: 2.293764633385305
  cases:
  - elcentro, device as built
  - kobe (first 15 s), device as built
  - elcentro, ideal device
  plant: nominal
  start: installed parameters
optimiser:
  method: scipy.optimize.differential_evolution
  scipy: 1.17.1
  population: 26
  generations: 6
  simulations: 182
  seed: 1
  workers: 2
  wall_s: 198.9
date: '2026-12-14'
