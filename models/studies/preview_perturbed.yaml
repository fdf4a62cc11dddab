# The whole record known, on plants the model does not match: mpc and mpc-preview:whole (both keep the nominal
# model and its Kalman filter) on the five perturbed plants and the nominal one, the four records, the device as
# built, each plant's own certified bound beside them. preview.md has one table per plant, preview_plants.csv all
# of them (atmd_mujoco/preview.py). About 24 whole-record runs of 4-14 minutes each: 1.5-2 hours on two cores.
name: preview_perturbed
records: [elcentro, northridge, kobe, hachinohe]
controllers: [mpc, "mpc-preview:whole", bound]
plants: [model1, model2, model3, model4, stiffness-20]
histories: none
