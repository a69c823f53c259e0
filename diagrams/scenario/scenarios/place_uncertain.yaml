# `place` with a payload error (issue 13 item 7): the machine carries more than the controllers believe.
base: place
name: place_uncertain
description: >-
  `place` with a load 50 % heavier than the controllers believe (6000 N against 4000 N), the payload
  error of paper_uncertain alone (its heavier links and seal friction sink the sliding-mode laws onto
  the lift's stop before any contact, as in paper_uncertain).  The wrist sensor is compensated with
  the believed payload, so it reads the missing 2000 N as a bias, as an untared sensor on the machine
  would, and every force it regulates is 2000 N off.
plant: {payload_weight: 6000.0}
