# The price of the device as built: every controller on the four records, nominal plant, on the device as built
# (stroke guard, end stops, the real actuator) and again on the ideal device; both certified bounds.
name: device
records: [elcentro, northridge, kobe, hachinohe]
controllers: all
plants: [nominal]
histories: none
ideal_device: nominal
