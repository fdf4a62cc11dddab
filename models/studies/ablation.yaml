# Issue #3's ablations: OSAC against the same SAC with its EKF off, AT2NF against its PID alone and its fuzzy-neural
# part alone, on the four records, nominal and perturbed plants.
name: ablation
description: adaptive controllers and their ablations (sac-fixed; at2nf-pid, at2nf-fnn)
records: [elcentro, northridge, kobe, hachinohe]
controllers: [uncontrolled, passive, osac, sac-fixed, at2nf, at2nf-pid, at2nf-fnn]
plants: [nominal, model1, model2, model3, model4]
histories: nominal
