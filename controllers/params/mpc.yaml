# Model-predictive control (controllers/mpc.py). One configuration for every record and plant, the device as
# built. How it was chosen (docs/mpc_tuning.md has every search, its command and log, and what was measured and not
# kept): differential-evolution searches (python -m atmd_mujoco.tune_mpc) whose objective is the worst record's
# peak roof over the best other causal controller's; the autoregressive forecast's parameters and the weights from
# the second of them (--near, docs/research/tuning/mpc_search_ar_near.csv), to four significant digits; the stroke guard's rows and the
# soft stroke limit (1.40 m) by hand, measured; then the stroke's weight, the force weight and the terminal cost's
# factor from a grid over them (python -m atmd_mujoco.tune_mpc --grid stroke_weight=3,5,7,10
# terminal_weight=0.7,1.0,1.4 force_weight=0.10388,0.1484,0.20776 solve_every=10,5; mpc_grid_stroke.csv): worst
# record 1.022 -> 1.015; then the excess weight and the stroke's weight from a grid over them (--grid
# excess_weight=20,30,50,100 stroke_weight=5,7,10 solve_every=10,5; mpc_grid_excess.csv): 1.015 -> 1.009
# (El Centro 1.009, Northridge 0.997, Kobe 1.009, Hachinohe 1.009); then the near-peak re-solve with the excess and
# stroke weights, the force weight and the terminal factor from five grids around the lead (mpc_grid_near_peak.csv,
# 63 points): 1.009 -> 1.002 (El Centro 1.002, Northridge 1.000, Kobe 1.001, Hachinohe 0.997); then the excess
# counted from a fraction of the peak and the stroke's weight from four grids over them (mpc_grid_excess_fraction.csv,
# 25 points): 1.002 -> 0.996 (El Centro 0.989, Northridge 0.966, Kobe 0.996, Hachinohe 0.935). Terms measured and
# not kept (the building's energy, the force's rate, the predicted peak, the guard rows' margins, the mixed forecast)
# are not in the controller; docs/mpc_tuning.md has their measurements.
parameters:
  solve_every: 10          # control periods per solve: the command is re-optimised every 10 ms and held
  near_peak_solve_every: 5  # and every 5 while the last plan's roof over the next 0.1 s comes within
  near_peak_fraction: 0.95  # this fraction of the peak measured so far (0: off, every solve_every)
  block_periods: 10        # control periods per block of the plan (its commands' resolution; a multiple of solve_every)
  horizon_s: 0.8236        # s, the prediction horizon (82 blocks; the first mode's period is 0.95 s)
  roof_weight: 1.0         # q: weight of (x_roof / 1 cm)^2 per block
  force_weight: 0.09       # r: weight of (u / u_max)^2 per block
  terminal_weight: 0.75    # w_T: factor on the terminal cost, the LQR cost-to-go (1: that LQR, unconstrained)
  velocity_weight: 3.266   # q_v: weight of (v_roof / (w_1 1 cm))^2 per block
  stroke_weight: 11.0      # w_s: weight of (stroke / 1.5 m)^2 per block, like q's (x_roof / 1 cm)^2
  excess_weight: 150.0     # w_x: weight of (the roof's predicted excess over the peak measured so far / 1 cm)^2 per block
  excess_fraction: 0.7     # beta: the excess counted over beta times that peak (the fading forecast falls short
                           # of the real cycle; measured: 0.5 costs El Centro 12 %, 1.0 is search 12's point)
  stroke_limit_m: 1.40     # the soft stroke limit the prediction keeps (s_max 1.5 m, the guard acts near 1.45)
  stroke_rho: 1.0e-6       # its penalty s^2 / (2 rho), s the excess in m
  guard_blocks: 20         # the stroke guard's cap as soft rows over the first 20 blocks (0.2 s; 0: none), linearised
                           # at each solve about the last plan: the plan keeps clear of the guard it commands through
  disturbance: autoregressive  # the future ground acceleration: zero | kanai-tajimi | persistent | autoregressive
  persistence_s: 0.3387    # s, the persistent model's fading time (and the autoregressive forecast's)
  ar_order: 7              # the autoregressive model: its order (one sample per solve period: 70 ms of past)
  ar_forgetting: 0.9843    # and its forgetting factor per sample (a memory of about 0.6 s)
  kanai_tajimi: [15.6, 0.6]  # omega_g (rad/s), zeta_g: the firm-soil values commonly used with the Kanai-Tajimi model
  sigma_process: 0.1148    # m/s^2, the Kalman filter's process noise through the ground-influence vector
  sigma_sensors: [1.0e-2, 1.0e-1, 1.0e-2]   # roof displacement (m), roof velocity (m/s), stroke (m): design values
                           # that set how fast the filter trusts them (lqg's, controllers/lqg.py). At 1e-3, 1e-2,
                           # 1e-3 mpc fell into a 313-667 kN limit cycle after every record on models 2 and 3 (16 of
                           # 24 record-plant cases at rest below 10 kN rms over 70-80 s of 80 s runs); at 10x, 24 of
                           # 24, 3x leaves model 3 cycling; nominal peaks 5.29 / 18.83 / 29.72 / 3.59 ->
                           # 5.30 / 18.76 / 29.75 / 3.62 cm (El Centro / Northridge / Kobe / Hachinohe)
  residual_drift_sigma_m: 1.0e-5  # a yielding building's residual drift: the roof offset's random walk per control
                           # period (m; 0: off); elastic buildings have none. Its ratio to the displacement's design
                           # noise is what sets how fast the offset is learnt: 1e-6 with 1e-3 before, 1e-5 with 1e-2
                           # now. Measured on the inelastic study's 24 mpc runs with these sensor values: 24 of 24
                           # come to rest below 1 kN rms over the last 10 s at 1e-6, 3e-6, 1e-5 and 3e-5 (without it,
                           # 17 of 24 below 10 kN, up to 17 kN pushing against the drift; with the first sensor
                           # values and no estimate, 1.07 MN at the force limit after Kobe); mean peak roof per
                           # record 6.53 / 24.71 / 23.06 / 4.42 cm at 1e-5, within 0.5 % of the others
  preview_s: 0.0           # mpc: no preview (mpc-preview:<s> sets it)
  replan_s: 1.0            # mpc-preview:whole: the LP is re-solved every replan_s
  replan_off_plan_N: 5000.0  # N, and as soon as the applied force is this far off the plan (the guard cut it):
                           # measured, Northridge whole record 11.04 -> 9.94 cm (1.04x the bound), Kobe 19.57 -> 19.31
  replan_min_s: 0.1        # but not sooner than this after the last such re-solve
  lp_grid_s: 0.02          # its grid (the bound's)
  lp_stroke_limit_m: 1.40  # its stroke limit (with the guard cuts the plan keeps below ~1.25 m: 1.44 measured 14.39
                           # cm on Kobe against 14.46). On a guarded device the plan keeps the stroke guard from
                           # acting (GuardCuts in atmd_mujoco/lp.py): Kobe whole record 19.31 -> 14.46 cm, guard
                           # 2.14 -> 0.15 s
  lp_iterations: [1000, 20000]  # HiGHS iterations per attempt at one re-solve (interior point with its simplex
                           # clean-up; dual simplex), then the next method; all failing, the last plan is kept
                           # (counted in solver.solve_failures). A count, not a wall time, so that a re-solve fails
                           # or solves the same way under any load, on one installation (with a 120 s wall-time limit
                           # one of Hachinohe's re-solves solved on a quiet machine and failed on a busy one).
                           # Successful attempts take at most 38 interior-point iterations (95 simplex); that
                           # re-solve's presolved IPM needs a clean-up of over 30000. The third attempt, the
                           # presolved IPM without crossover (its limit the first number), solves it; on a fresh
                           # install Hachinohe's first plan failed every other attempt (docs/mpc.md, "Cost")
  identify_at_periods: [1, 2, 4, 8, 16]  # mpc-id, mpc-preview-id: the building's factors are fitted to the record
                           # after these many first-mode periods of the designer's model (controllers/model_update.py;
                           # 0.95 s each on the 11-story): doubling, so the fits cost about twice the record once
  identify_accept: 0.25    # a fit is taken when its cost is below this share of the model in use's
  identify_box: 0.5        # each factor (dM, dK, dC) within +-this
