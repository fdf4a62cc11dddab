# A small study for a first look (and for tests): two records, three controllers, two plants, a short Monte Carlo.
name: quick
records: [elcentro, hachinohe]
controllers: [passive, lqr, osac]
plants: [nominal, stiffness-20]
monte_carlo: {n: 3, seed: 7, dM: [-0.15, 0.15], dK: [-0.25, 0.25]}
histories: nominal
