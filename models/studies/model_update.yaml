# On-line model updating: mpc (the nominal model) against mpc-id (the building's mass, stiffness and damping
# factors fitted to its sensors at 1, 2, 4, 8 and 16 s, controllers/model_update.py) on the five perturbed plants
# and the nominal one, the four records, the device as built. 48 runs: about 5 minutes on two cores. The
# whole-record follower with the same updating (mpc-preview-id:whole) takes 10-20 minutes a run: add it here, or
# run it alone (README, "MPC").
name: model_update
records: [elcentro, northridge, kobe, hachinohe]
controllers: [mpc, mpc-id]
plants: [model1, model2, model3, model4, stiffness-20]
histories: none
