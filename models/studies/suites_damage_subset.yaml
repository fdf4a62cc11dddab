# The documented subset of `suites_damage` that docs/suites.md reports: its first 6 far-field records, the passive
# TMD, OSAC and AT2NF (adaptive) and LQR (designed on the nominal model).
name: suites_damage_subset
records: [farfield]
set_subset: 6
scaling: p695:0.63
controllers: [passive, osac, at2nf, lqr]
plants: [nominal]
event: {story: 1, loss: 0.3, drift_ratio: 0.005}
histories: none
