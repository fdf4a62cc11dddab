# Incremental dynamic analysis and fragility curves (atmd_mujoco/ida.py, docs/ida.md): the FEMA P695 far-field set
# (44 records: both components of 22 pairs), each scaled to a rising Sa(T1, 5 %) by hunt-and-fill (Vamvatsikos and
# Cornell 2002), on the yielding building with P-Delta and a 10 % drift collapse limit
# (models/pourzeynali_11story_ida.yaml), every controller on the device as built. Each run lasts its record and
# 20 s of free vibration (the residual drift). 44 records x 7 controllers x 10 runs = 3080 runs: a cluster's job
# (docs/ida.md has the recipe and this machine's estimate).
name: ida
building: pourzeynali_11story_ida
records: [farfield]
controllers: [passive, lqr, lqg, osac, at2nf, mpc]   # and uncontrolled, always
plants: [nominal]
histories: none
ida:
  method: hunt-fill
  first_g: 0.25         # Sa(T1) of the first run of every record, g
  step_g: 0.5           # the hunt's first step, g (the building stands 2.35 g on the first pair)
  step_growth_g: 0.25   # the step grows by this each run
  max_g: 6.0
  budget: 10            # runs per record and controller
  capacity_tolerance: 0.1   # bisect the collapse bracket to within 10 % of its top
  collapse_drift_ratio: 0.10  # the building's own limit (a run stops there); the IDA counts the same
  reference_sa_g: mce   # FEMA P695 SDC Dmax MCE Sa(T1) = 0.9 g / T1: the collapse margin ratio's denominator
