# Adaptive type-2 neural-fuzzy controller (controllers/at2nf.py). One configuration for every record and plant.
parameters:
  Y_REF: 0.1          # m, roof displacement normalisation
  V_REF: 0.5          # m/s, roof velocity normalisation (PID)
  V_REF_FNN: 1.0      # m/s, roof velocity normalisation of the fuzzy network's input
  T_id: 0.02          # s, identification / EKF period (the prediction horizon)
  n_u: 3              # force delays in the identifier
  n_y: 3              # roof displacement delays
  q: 8                # hidden neurons
  eta: 0.2            # identifier learning rate
  centres_1d: [-1.0, 0.0, 1.0]   # rule centres per input: a 3 x 3 grid, 9 rules
  sigma_lower: 0.5
  sigma_upper: 1.1
  ekf_P0: 2.0         # initial std of the rule weights (in units of u_max)
  ekf_Q: 0.0015       # random-walk std per EKF step
  ekf_R: 0.1          # std of the normalised roof displacement "measurement"
  ekf_warmup_s: 1.0   # s of identification before the EKF starts
  Kp: 0.5             # PID on e = -x_roof / Y_REF, output in units of u_max (soft: full force at 0.2 m)
  Ki: 0.0
  Kd: 0.0
  dither: 0.05        # PRBS probing force (units of u_max), held over each T_id: closed-loop identifiability
  residual_ref: 0.0002 # m: the identifier's output unit (residual of the constant-acceleration extrapolation)
  init_scale: 0.5     # std of the identifier's initial random weights
  u_ref_id: 0.33      # force unit of the identifier's input (units of u_max)
  id_error_clip: 1.0  # identifier's error clipped to +-1 residual unit in its gradient step (pulses)
  odd_symmetric: true # mirror rules share one weight with opposite signs: u_c(-X) = -u_c(X)
  jacobian_tau_s: 1.0 # s, time constant of the smoothed Jacobian the EKF uses
  jacobian_sign: -1   # the actuator's sign: pushing the TMD +x pulls the roof -x, so dy/du < 0; 0: no prior
  quiet_m: 0.005      # m: dead zone. While the roof's recent peak stays below it: no dither, no learning
  quiet_tau_s: 2.0    # s, decay of that recent peak
  weight_max: 2.0     # |rule weight| <= 2 u_max (projection): bounds the network's gain at small amplitudes
