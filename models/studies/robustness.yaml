# Every controller on the nominal plant, ideal and under two scenarios (issue: real hardware is not ideal):
# - realistic: sensor noise of 1% of each sensor's ideal peak, a 10 ms first-order actuator lag, a 5 ms actuator
#   delay, end stops at +-s_max = 1.5 m;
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
    actuator: {lag_s: 0.01, delay_s: 0.005}
    end_stops: true
    seed: 1
  fault:
    sensors:
      noise_fraction: 0.01
      dropout: {t1: 8.0, t2: 9.0, mode: zero}
    actuator:
      lag_s: 0.01
      delay_s: 0.005
      failure: {t1: 12.0, mode: hold}
    end_stops: true
    seed: 1
