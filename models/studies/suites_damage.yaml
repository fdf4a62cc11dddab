# The building damaged during the record: the far-field set (44 records, p695 scaled to a median Sa(T1) of 0.63 g
# as in `suites`), the first story losing 30 % of its stiffness when its drift ratio first passes 0.5 %, every
# default controller (the bound left out: its LP is of an unchanging plant). The model-based controllers keep
# their nominal design; the adaptive ones may adapt.
name: suites_damage
records: [farfield]
scaling: p695:0.63
controllers: all
plants: [nominal]
event: {story: 1, loss: 0.3, drift_ratio: 0.005}
histories: none
