# Adaptive type-2 neural-fuzzy controller (controllers/at2nf.py). One configuration for every record and plant.
parameters:
  Y_REF: 0.1          # m, roof displacement normalisation
  V_REF: 0.5          # m/s, roof velocity normalisation (PID)
  V_REF_FNN: 0.5      # m/s, roof velocity normalisation of the fuzzy network's input
  T_id: 0.1           # s, identification / EKF period (the prediction horizon)
  n_u: 3              # force delays in the identifier
  n_y: 3              # roof displacement delays
  q: 8                # hidden neurons
  eta: 0.05           # identifier learning rate
  centres_1d: [-1.0, 0.0, 1.0]   # rule centres per input: a 3 x 3 grid, 9 rules
  sigma_lower: 0.6
  sigma_upper: 1.0
  ekf_P0: 1.0         # initial std of the rule weights (in units of u_max)
  ekf_Q: 0.01         # random-walk std per EKF step
  ekf_R: 0.2          # std of the normalised roof displacement "measurement"
  ekf_warmup_s: 2.0   # s of identification before the EKF starts
  Kp: 1.0             # PID on e = -x_roof / Y_REF, output in units of u_max
  Ki: 0.0
  Kd: 0.0
  dither: 0.05        # PRBS probing force (units of u_max), held over each T_id: closed-loop identifiability
  residual_ref: 0.005 # m: the identifier's output unit (residual of the constant-velocity extrapolation)
  init_scale: 0.1     # std of the identifier's initial random weights
