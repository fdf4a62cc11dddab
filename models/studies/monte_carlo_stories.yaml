# Robustness over random buildings that depart from their model in every way the plant can: mass, stiffness and
# damping of the whole building, and each story's stiffness on its own. Every causal controller of the default
# comparison and mpc, on the nominal plant and 12 random ones (uniform, seeded: mass +-15 %, stiffness +-25 %,
# damping +-30 %, each story's stiffness +-15 % on top), the four records, the device as built.
# 572 runs: about 10 minutes on two cores. docs/mpc.md, "Random buildings", has the results.
name: monte_carlo_stories
records: [elcentro, northridge, kobe, hachinohe]
controllers: [passive, lqr, lqg, osmc, flc, fopid, osac, at2nf, mpc, mpc-id]
plants: [nominal]
monte_carlo: {n: 12, seed: 2027, dM: [-0.15, 0.15], dK: [-0.25, 0.25], dC: [-0.3, 0.3], story_dK: [-0.15, 0.15]}
histories: none
