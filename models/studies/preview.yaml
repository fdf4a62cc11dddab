# How much knowing the future is worth: mpc told the next P seconds of the ground acceleration (an early-warning
# system's view), P = 0 (mpc), 0.25, 0.5, 1, 2, 5 s and the whole record (the bound's LP, re-solved every second
# with a shrinking horizon), on the four records, nominal plant, the device as built; the certified bound as the
# asymptote. Writes preview.md, preview.csv and figures/preview.png (atmd_mujoco/preview.py).
name: preview
records: [elcentro, northridge, kobe, hachinohe]
controllers: [passive, mpc, "mpc-preview:0.25", "mpc-preview:0.5", "mpc-preview:1", "mpc-preview:2", "mpc-preview:5",
              "mpc-preview:whole", bound]
plants: [nominal]
histories: none
