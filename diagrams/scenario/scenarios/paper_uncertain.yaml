# `paper` with a machine that differs from what the controllers believe (issue 12).
base: paper
name: paper_uncertain
description: >-
  `paper` on a machine that is not the controllers' model: the payload is 50 % heavier than they
  believe (6000 N against 4000 N), every link 20 % heavier, and the joints have friction of the size of
  hydraulic cylinder seals and slide pads (f_v = 500 N s/m or N m s/rad, f_s = 500 N or N m) that
  the controllers do not know (they compensate the paper's 0.1 and 0.5).
plant: {payload_weight: 6000.0, link_mass_scale: 1.2, f_v: 500.0, f_s: 500.0}
