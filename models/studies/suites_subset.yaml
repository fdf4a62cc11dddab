# The documented subset of `suites` that docs/suites.md reports: the first 6 records of each set (the a and b
# components of the first three pairs), the same scaling (the set factors from the whole sets), the passive TMD and
# three controllers (the reference study's two and LQR), nominal and stiffness -20 %: 120 runs.
name: suites_subset
records: [farfield, nearfield]
set_subset: 6
scaling: p695:0.63
controllers: [passive, osac, at2nf, lqr]
plants: [nominal, stiffness-20]
histories: none
