# Every controller on the nominal plant, ideal and under a realistic set of imperfections (issue: real hardware):
# sensor noise of 1% of each sensor's ideal peak, a 10 ms first-order actuator lag, a 5 ms actuator delay, end stops
# at +-s_max = 1.5 m, and one fault scenario: the sensors drop out (read zero) from 8 s to 9 s.
name: robustness
records: [elcentro, northridge, kobe, hachinohe]
controllers: all
plants: [nominal]
histories: none
imperfections:
  sensors:
    noise_fraction: 0.01
    dropout: {t1: 8.0, t2: 9.0, mode: zero}
  actuator:
    lag_s: 0.01
    delay_s: 0.005
  end_stops: true
  seed: 1
