# The yielding 11-story building as the IDA study runs it (atmd_mujoco/ida.py, docs/ida.md): the inelastic
# building (extends) with gravity's P-Delta, a collapse criterion, and its stories sized for the damper's reaction.
#
# P-Delta (p_delta): each story carries the gravity load above it, P_i = g sum_{j >= i} m_j (the dampers' masses
# at their floors), which its drift x_i tilts by x_i / h_i: a negative geometric stiffness -P_i / h_i on the story,
# in MuJoCo (the story tendon's spring) and in the analytic cross-check alike (structure.geometric_stiffness). The
# stability coefficient P_i / (k_i h_i) is 0.016 at story 1, 0.003 at the top.
#
# Post-yield stiffness 1 % of the initial (the inelastic building's 10 % never lets P-Delta win): below the yield
# drift gravity takes 2 % or less of a story's stiffness, past it the tangent alpha k_i - P_i / h_i is negative in
# stories 1-5 (the first story's P_i / h_i is 1.6 % of k_i), so a strong record ratchets a story sideways
# until it collapses: a real instability, not only a large drift.
#
# Collapse (collapse_drift_ratio): a run stops, marked collapsed, when a story's drift ratio passes 10 %. With a
# negative post-yield tangent the story's drift runs away once it is well into yielding (tens of yield drifts in
# a cycle or two), so the collapse Sa hardly depends on where the limit is put; a story law whose tangent stays
# positive (the 10 % building) never runs away, and there 10 % is the conventional limit past which a non-
# degrading model's strength is no longer credible (Vamvatsikos and Cornell 2002, the 10 % drift rule; FEMA P695
# simulates collapse of such models the same way). The yield drift ratios are 0.37 % (top) to 0.95 % (first story).
#
# damper_reaction: the base-shear rule alone left the top story the weakest (the last inelastic study: every active
# controller yields it); a designer adds the device's force limit, the reaction the damper can put on the roof, to
# the design shear of every story that carries it (all of them, the damper being on the roof): each story's yield
# strength rises by the force limit, 1.11 MN (5 % of the weight of building and TMD): the top story's by 47 %.
extends: pourzeynali_11story_inelastic
name: pourzeynali_11story_ida
description: 11-story yielding building with P-Delta, a 10 % drift collapse limit and the damper's reaction in its design
p_delta: true
collapse_drift_ratio: 0.10
yielding:
  rule: base_shear
  base_shear_coefficient: 0.55
  damper_reaction: true
  post_yield_ratio: 0.01
  beta: 0.5
  gamma: 0.5
  n: 2
