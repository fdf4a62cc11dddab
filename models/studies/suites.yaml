# Across earthquakes: the FEMA P695 far-field (44) and near-field (56) sets, each record normalised by its published
# factor and the set scaled so that its median Sa(T1 = 0.956 s, 5 %) is 0.63 g: the design-basis level of FEMA
# P695's SDC Dmax (S_D1 = 0.6 g, Sa = S_D1 / T1), close to the median Sa(T1) of the four reference records as
# recorded (0.66 g). Every default controller, the nominal building and its stiffness -20 % (the reference study's
# perturbed case). Medians, dispersions, paired ratios to the passive TMD and the verdict on the reference study's
# claim in suites.md (atmd_mujoco/suites.py). The two bounds are left out: they are references, not controllers,
# and their LPs (27 s of CPU for one 30 s record, measured) would cost more than the ten controllers together and
# take the study past its 60 minutes on two cores; `paper` and `device` report them.
name: suites
records: [farfield, nearfield]
scaling: p695:0.63
controllers: [uncontrolled, passive, at2nf, flc, fopid, lqr, lqg, mpc, osac, osmc]
plants: [nominal, stiffness-20]
histories: none
