# The documented subset of `ida` (docs/ida.md): the first pair of the far-field set (both components), the passive
# TMD and LQR (and uncontrolled), hunt-and-fill with 8 runs per record: 48 runs (docs/ida.md: its measured wall time).
name: ida_subset
building: pourzeynali_11story_ida
records: [farfield]
set_subset: 2
controllers: [passive, lqr]
plants: [nominal]
histories: none
ida:
  method: hunt-fill
  first_g: 0.25
  step_g: 0.5
  step_growth_g: 0.25
  max_g: 6.0
  budget: 8
  capacity_tolerance: 0.1
  collapse_drift_ratio: 0.10
  reference_sa_g: mce
