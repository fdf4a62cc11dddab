# The paper's grid: the four benchmark records x every controller (and the bound) x the six plants.
name: paper
description: far-field (El Centro, Hachinohe) and near-fault (Northridge, Kobe) records, nominal and perturbed plants
records: [elcentro, northridge, kobe, hachinohe]
controllers: all
plants: [nominal, model1, model2, model3, model4, stiffness-20]
histories: nominal
ideal_device: nominal    # the nominal runs again on the ideal device: the price of the device as built
compare_with: sabetahd2022   # paper_comparison.md: the reference study's claims beside the testbed and the bounds
