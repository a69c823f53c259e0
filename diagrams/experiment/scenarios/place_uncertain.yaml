# `place` on a machine that is not the controllers' model (issue 13 item 7; as paper_uncertain).
base: place
name: place_uncertain
description: >-
  `place` with paper_uncertain's machine: the payload 50 % heavier than the controllers believe (6000 N
  against 4000 N), every link 20 % heavier, and seal-sized joint friction (f_v = 500, f_s = 500) they
  do not know.  The wrist sensor is compensated with the believed payload, so it reads the missing
  2000 N as a bias, as an untared sensor on the machine would.
plant: {payload_weight: 6000.0, link_mass_scale: 1.2, f_v: 500.0, f_s: 500.0}
