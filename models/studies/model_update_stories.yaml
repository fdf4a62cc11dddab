# On-line model updating when the building departs from its model story by story, outside the three factors
# (mass, stiffness, damping) that mpc-id fits (controllers/model_update.py): every causal controller of the default
# comparison, mpc and mpc-id, on three such plants and the nominal one, the four records, the device as built.
#   soft-first-story: the first story 30 % softer (an open ground floor), the others as designed;
#   stories-random:   every story's stiffness off by up to +-20 % (drawn once, uniform, numpy seed 2026, rounded);
#   model3-stories:   model 3 (mass -15 %, stiffness +25 %) with the same story-by-story error on top.
# 160 runs: about 15 minutes on two cores. docs/mpc.md, "An updated model", has the results.
name: model_update_stories
records: [elcentro, northridge, kobe, hachinohe]
controllers: [lqr, lqg, osmc, flc, fopid, osac, at2nf, mpc, mpc-id]
plants:
  - {name: soft-first-story, story_dK: [-0.3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}
  - {name: stories-random, story_dK: [-0.13, 0.06, -0.01, -0.05, -0.06, 0.12, 0.16, -0.13, 0.06, -0.08, 0.19]}
  - {name: model3-stories, dM: -0.15, dK: 0.25,
     story_dK: [-0.13, 0.06, -0.01, -0.05, -0.06, 0.12, 0.16, -0.13, 0.06, -0.08, 0.19]}
histories: none
