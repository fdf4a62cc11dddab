# Model-predictive control (controllers/mpc.py). One configuration for every record and plant, the device as
# built. The weights, the stroke limit and the forecast are the best of two differential-evolution searches over
# nine parameters with the autoregressive forecast, to four significant digits: the worst record's peak roof over
# the best other causal controller's, 1.024 (El Centro 1.023, Northridge 1.023, Kobe 1.024, Hachinohe 0.978; the
# search's own digits 1.031). First a search over a wide box (python -m atmd_mujoco.tune_mpc --forecast
# autoregressive --generations 5; 384 evaluations in mpc_search_ar.csv, best 1.053), then one over a box around
# its best (the same with --near --generations 6; 448 evaluations in mpc_search_ar_near.csv). Of the 448, 170 win
# El Centro, 124 Hachinohe, 23 Northridge and none Kobe; 4 win three (not Kobe), none four. The result is sensitive
# to the last digits: the forgetting factor at 0.984 instead of 0.9843 takes Northridge from 1.023 to 1.041. The
# forecast decides: the best of the earlier searches, with fixed-shape forecasts (the Kanai-Tajimi filter, the
# persistent model and their blends), was 1.159 (six parameters, 185 evaluations in mpc_search.csv: r 0.5, q_v
# 2.4, w_E 0.4, stroke 1.27, persistent 0.12 s) and 1.137 (eleven, 576 evaluations in mpc_search_wide.csv,
# --forecast mixed): each record preferred its own fixed model (El Centro the Kanai-Tajimi filter, Northridge the
# persistent one); a model fitted online to the record adapts to it. Then the stroke guard's rows (guard_blocks):
# over the first 20 blocks they take Kobe from 1.024 to 1.021 and the guard's time there from 1.31 to 0.24 s, the
# other records unchanged to 0.1 % (over the whole horizon Northridge rises to 1.055: 5, 10, 15, 20, 25, 40 and 82
# blocks measured), and with them the soft stroke limit binds less: 1.40 instead of 1.259 takes Kobe to 1.016
# (1.30, 1.35, 1.43 and 1.45 measured; the other records unchanged). A search around this point with the rows'
# two parameters (python -m atmd_mujoco.tune_mpc --forecast autoregressive --guard, 172 evaluations in
# mpc_search_ar_guard.csv, stopped) found nothing better than its start, and no configuration that wins Kobe.
# Re-optimising every 5 ms with the same 10 ms blocks (solve_every 5): 1.046 here (Kobe 1.003, Northridge 1.046); a
# search around it (the same with --from-yaml --solve-every 5, 319 evaluations in mpc_search_ar_solve5.csv,
# stopped) found 1.044 at best: the solve period stays 10 ms. The terminal cost's factor (terminal_weight) trades
# the records the other way (0.3: Kobe 1.011, Northridge 1.051; 3: Kobe 1.027, Northridge 1.005); a search with it
# (--terminal, 175 evaluations in mpc_search_ar_terminal.csv, stopped) found nothing better than its start.
parameters:
  solve_every: 10          # control periods per solve: the command is re-optimised every 10 ms and held
  block_periods: 10        # control periods per block of the plan (its commands' resolution; a multiple of solve_every)
  horizon_s: 0.8236        # s, the prediction horizon (82 blocks; the first mode's period is 0.95 s)
  roof_weight: 1.0         # q: weight of (x_roof / 1 cm)^2 per block
  force_weight: 0.1484     # r: weight of (u / u_max)^2 per block
  rate_weight: 0.0         # r_d: weight of ((u_j - u_j-1) / u_max)^2
  terminal_weight: 1.0     # w_T: factor on the terminal cost, the LQR cost-to-go (1: that LQR, unconstrained)
  velocity_weight: 3.266   # q_v: weight of (v_roof / (w_1 1 cm))^2 per block
  energy_weight: 0.0       # w_E: weight of the building's energy (per m w_1^2 (1 cm)^2) per block
  stroke_weight: 0.0       # w_s: weight of (stroke / s_max)^2 per block, like q's (x_roof / 1 cm)^2
  peak_weight: 0.0         # w_p: weight of the predicted peak |roof| (cm) over the horizon and the past (0: off)
  stroke_limit_m: 1.40     # the soft stroke limit the prediction keeps (s_max 1.5 m, the guard acts near 1.45)
  stroke_rho: 1.0e-6       # its penalty s^2 / (2 rho), s the excess in m
  guard_blocks: 20         # the stroke guard's cap as soft rows over the first 20 blocks (0.2 s; 0: none), linearised
                           # at each solve about the last plan: the plan keeps clear of the guard it commands through
  guard_margin: 0.0        # with this many h_zone of the guard's headroom to spare
  disturbance: autoregressive  # the future ground acceleration: zero | kanai-tajimi | persistent | mixed |
                           # autoregressive
  persistence_s: 0.3387    # s, the persistent model's fading time (and the autoregressive forecast's)
  mix: [0.0, 1.0]          # mixed: the weights of the Kanai-Tajimi and the persistent forecasts
  ar_order: 7              # the autoregressive model: its order (one sample per solve period: 70 ms of past)
  ar_forgetting: 0.9843    # and its forgetting factor per sample (a memory of about 0.6 s)
  kanai_tajimi: [15.6, 0.6]  # omega_g (rad/s), zeta_g: the firm-soil values commonly used with the Kanai-Tajimi model
  sigma_process: 0.1148    # m/s^2, the Kalman filter's process noise through the ground-influence vector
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
  lp_iterations: [1000, 20000]  # HiGHS iterations per attempt at one re-solve (interior point with its simplex
                           # clean-up; dual simplex), then the next method; all failing, the last plan is kept
                           # (counted in solver.solve_failures). A count, not a wall time, so that a re-solve fails
                           # or solves the same way on any machine and under any load (with a 120 s wall-time limit
                           # one of Hachinohe's re-solves solved on a quiet machine and failed on a busy one).
                           # Successful attempts take at most 38 interior-point iterations (95 simplex); that
                           # re-solve's presolved IPM needs a clean-up of over 30000, and now always fails
