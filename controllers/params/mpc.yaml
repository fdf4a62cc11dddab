# Model-predictive control (controllers/mpc.py). One configuration for every record and plant, the device as
# built. The weights, the stroke limit and the disturbance model are the best of a differential-evolution search
# over six parameters (tune_mpc.py as of commit 97fb821; its 185 evaluations in mpc_search.csv): the worst record's
# peak roof over the best other causal controller's, 1.159 (El Centro 1.16, Kobe 1.06, Hachinohe 1.13, Northridge
# 1.16), rounded here to two digits (then 1.16, 1.06, 1.13, 1.15). Measured against it: the LQR's weights (r = 4)
# with the building's energy (1) and a Kanai-Tajimi forecast win El Centro (0.97) but lose Hachinohe (1.29) and
# Northridge (1.23); the persistent model (0.2 s) alone wins Northridge (0.93) and loses El Centro (1.38) and Kobe
# (1.22): each record prefers its own disturbance model, and no weighting of a quadratic cost wins all four.
# A wider search (python -m atmd_mujoco.tune_mpc as it is now: eleven parameters, with blends of the two forecasts,
# the Kanai-Tajimi filter, the horizon and the Kalman filter's process noise; 576 evaluations in
# mpc_search_wide.csv) confirms it: best 1.137 (1.13, 1.06, 1.12, 1.14), 2 % better, not adopted (every table
# would move for it); of its 576 configurations 18 win El Centro, 3 Kobe, 27 Hachinohe, 17 Northridge, one wins
# two records, none three.
parameters:
  solve_every: 10          # control periods per solve: the command is re-optimised every 10 ms and held
  horizon_s: 1.0           # s, the prediction horizon (about one period of the first mode, 0.95 s)
  roof_weight: 1.0         # q: weight of (x_roof / 1 cm)^2 per block
  force_weight: 0.5        # r: weight of (u / u_max)^2 per block
  rate_weight: 0.0         # r_d: weight of ((u_j - u_j-1) / u_max)^2
  velocity_weight: 2.4     # q_v: weight of (v_roof / (w_1 1 cm))^2 per block
  energy_weight: 0.4       # w_E: weight of the building's energy (per m w_1^2 (1 cm)^2) per block
  peak_weight: 0.0         # w_p: weight of the predicted peak |roof| (cm) over the horizon and the past (0: off)
  stroke_limit_m: 1.27     # the soft stroke limit the prediction keeps (s_max 1.5 m, the guard acts near 1.45)
  stroke_rho: 1.0e-6       # its penalty s^2 / (2 rho), s the excess in m
  disturbance: persistent  # the future ground acceleration: zero | kanai-tajimi | persistent | autoregressive
  persistence_s: 0.12      # s, the persistent model's fading time (and the autoregressive forecast's)
  mix: [0.0, 1.0]          # mixed: the weights of the Kanai-Tajimi and the persistent forecasts
  ar_order: 4              # the autoregressive model: its order (one sample per solve period)
  ar_forgetting: 0.98      # and its forgetting factor per sample
  kanai_tajimi: [15.6, 0.6]  # omega_g (rad/s), zeta_g: the firm-soil values commonly used with the Kanai-Tajimi model
  sigma_process: 1.0       # m/s^2, the Kalman filter's process noise through the ground-influence vector
  sigma_sensors: [1.0e-3, 1.0e-2, 1.0e-3]   # roof displacement (m), roof velocity (m/s), stroke (m)
  preview_s: 0.0           # mpc: no preview (mpc-preview:<s> sets it)
  replan_s: 1.0            # mpc-preview:whole: the LP is re-solved every replan_s
  replan_off_plan_N: 5000.0  # N, and as soon as the applied force is this far off the plan (the guard cut it):
                           # measured, Northridge whole record 11.04 -> 9.94 cm (1.04x the bound), Kobe 19.57 -> 19.31
  replan_min_s: 0.1        # but not sooner than this after the last such re-solve
  lp_grid_s: 0.02          # its grid (the bound's)
  lp_stroke_limit_m: 1.40  # its stroke limit (with the guard cuts the plan keeps below ~1.25 m: 1.44 measured 14.39
                           # cm on Kobe against 14.46)
  lp_guard_margin: 0.0     # on a guarded device the plan keeps the stroke guard from acting (GuardCuts in
                           # atmd_mujoco/bound.py) with this many h_zone of headroom to spare: Kobe whole record
                           # 19.31 -> 14.46 cm, guard 2.14 -> 0.15 s
