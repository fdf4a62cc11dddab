# The 11-story shear building of Pourzeynali et al. (2007), Rasht, with an active tuned mass damper on the roof.
# SI units throughout. Floors are listed from floor 1 (first above the ground) to the roof; story i joins
# floor i-1 (the ground for i = 1) to floor i.
name: pourzeynali_11story
description: 11-story shear building with a roof ATMD (Pourzeynali, Lavasani and Modarayi 2007)
floor_mass_kg: [215000, 201000, 201000, 200000, 201000, 201000, 201000, 203000, 203000, 203000, 176000]
story_stiffness_N_per_m: [468.0e+6, 476.0e+6, 468.0e+6, 450.0e+6, 450.0e+6, 450.0e+6, 450.0e+6, 437.0e+6, 437.0e+6, 437.0e+6, 312.0e+6]
# Assumed: the source gives no story height. Used only for drift ratios and for the 3D view.
story_height_m: 3.0
damping:
  # Rayleigh damping C = a0 M + a1 K with the same ratio in the two listed modes of the bare building.
  ratio: 0.05
  modes: [1, 2]
tmd:
  mass_ratio: 0.03          # of the building's total mass
  frequency_ratio: 1.0      # w_T / w_1 of the bare building
  damping_ratio: 0.07       # c_T = 2 zeta_T m_T w_T
actuator:
  force_limit_weight_fraction: 0.05   # u_max = 5% of the weight of building plus TMD
  stroke_limit_m: 1.5                 # s_max, |x_TMD - x_roof|; the damper's end stops are there
  # The actuator as built (atmd_mujoco/device.py): a first-order lag and a force-rate limit, applied once per
  # control period. lag: the 1000 kN hydraulic actuator model of the ASCE benchmark on the cable-stayed bridge
  # (Dyke et al. 2003, J. Eng. Mech. 129(1)), a first-order system with its pole at 50 rad/s, i.e. 20 ms.
  # rate: assumed servo-valve flow limit of this actuator class, the full force in 0.1 s (10 u_max per second);
  # a force of full amplitude at the building's first frequency (6.6 rad/s) needs 6.6 u_max per second.
  lag_s: 0.02
  rate_limit_per_s: 10.0
stroke_guard:
  # The stroke guard (atmd_mujoco/device.py) brakes the damper mass so that it stops by s_max - margin_m even when
  # the roof accelerates at design_roof_acceleration_mps2 against the braking (the elastic building's roof peaks
  # at 25.7 m/s^2 on Kobe without its TMD, 14-22 m/s^2 with it); braking ramps in over zone_m of stopping capacity.
  design_roof_acceleration_mps2: 20.0
  margin_m: 0.05
  zone_m: 0.3
gravity_mps2: 9.81
