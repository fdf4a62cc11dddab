# A taller building with two dampers: a 20-story shear building, the active TMD on the roof and a passive TMD,
# tuned to the second mode, three floors down. An illustrative design of this project (no published building):
# floor masses of 500 t (roof 450 t), story stiffness tapering linearly from 800 MN/m at the base to 400 MN/m at
# the top, as a code-designed frame's does; 3.6 m stories. First periods 2.23, 0.80, 0.48 s (T1 near the 0.1 N s
# rule of thumb for a 20-story moment frame). SI units.
name: tower_20story_2dampers
description: 20-story shear building with a roof ATMD and a passive second-mode TMD on floor 17 (illustrative design)
source: this project (illustrative)
floor_mass_kg: [5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5,
                5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 5.0e+5, 4.5e+5]
story_stiffness_N_per_m: [8.000e+8, 7.790e+8, 7.580e+8, 7.370e+8, 7.160e+8, 6.950e+8, 6.740e+8, 6.530e+8, 6.320e+8,
                          6.110e+8, 5.890e+8, 5.680e+8, 5.470e+8, 5.260e+8, 5.050e+8, 4.840e+8, 4.630e+8, 4.420e+8,
                          4.210e+8, 4.000e+8]
story_height_m: 3.6
damping:
  ratio: 0.02       # steel frame (a taller, lighter-damped building than the 11-story)
  modes: [1, 3]
dampers:
  - name: tmd       # the active one: as the 11-story's, on the roof, tuned to mode 1
    floor: 20
    active: true
    mass_ratio: 0.02
    mode: 1
    rule: ratios
    frequency_ratio: 1.0
    damping_ratio: 0.07
  - name: tmd2      # passive, tuned to mode 2 by Den Hartog's rule for the mode's effective mass at floor 17
    floor: 17       # (mode 2 moves it 0.6 as much as the roof; floor 7, the other antinode, 0.9)
    active: false
    mass_ratio: 0.01
    mode: 2
    rule: den_hartog
actuator:
  force_limit_weight_fraction: 0.03
  stroke_limit_m: 1.5
  lag_s: 0.02
  rate_limit_per_s: 10.0
stroke_guard:
  # The stroke guard (atmd_mujoco/device.py): its design acceleration and zone are the defaults (GuardSpec, the
  # 11-story's values), its margin twice the 11-story's. With 5 cm, on Kobe at2nf, lqr, lqg, osac and osmc each
  # touched an end stop once (1.502-1.506 m, 2.3-7.9 MN on the bumper): the guard predicts its reaction (lag, then
  # the 0.2 s force reversal) with the stroke's acceleration of the moment, the roof's rose by 15 m/s^2 against the
  # braking within it, and this damper's spring is soft (2.8 rad/s, against the 11-story's 6.6). With 10 cm: no
  # touch on Kobe or El Centro, peak stroke 1.44-1.47 m.
  margin_m: 0.10
gravity_mps2: 9.81
