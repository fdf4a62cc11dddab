# Controllers on the yielding 11-story building (models/pourzeynali_11story_inelastic.yaml): every controller keeps
# its nominal (elastic) design; the four records and the six named plants; the elastic building's bound replayed as a
# reference (not a bound: it is the elastic building's). Runs last the record and 20 s of free vibration (residual
# drift). 288 runs, about 5 minutes on two cores.
name: inelastic
building: pourzeynali_11story_inelastic
records: [elcentro, northridge, kobe, hachinohe]
controllers: all
plants: [nominal, model1, model2, model3, model4, stiffness-20]
histories: nominal
