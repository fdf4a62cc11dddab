# Every controller on the nominal plant, ideal and under two scenarios (issue: real hardware is not ideal):
# - realistic: on the device as built (stroke guard, end stops, 20 ms actuator lag and rate limit), sensor noise of
#   1% of each sensor's ideal peak and a 5 ms actuator delay;
# - fault: the same, plus the sensors dropping out (reading zero) from 8 s to 9 s and the actuator stuck at its
#   last force from 12 s on.
name: robustness
records: [elcentro, northridge, kobe, hachinohe]
controllers: all
plants: [nominal]
histories: none
imperfections:
  realistic:
    sensors: {noise_fraction: 0.01}
    actuator: {delay_s: 0.005}
    seed: 1
  fault:
    sensors:
      noise_fraction: 0.01
      dropout: {t1: 8.0, t2: 9.0, mode: zero}
    actuator:
      delay_s: 0.005
      failure: {t1: 12.0, mode: hold}
    seed: 1
