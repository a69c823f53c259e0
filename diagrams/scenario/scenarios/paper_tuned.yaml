# `paper` with one value changed: Lambda = 40 (ERRATA E5).
base: paper
name: paper_tuned
description: >-
  The "A = 40" reading beside `paper`: identical except Lambda = 40 (ERRATA E5: "A = 40" read as a
  mis-typeset Lambda, printed on the same line as Lambda = 0.0001), because Lambda = 1e-4 leaves the position error uncorrected (time constant
  1e4 s).  Lambda is a parameter of the three sliding-mode laws; the baselines keep omega_n.
sliding_mode:
  Lambda: 40.0
