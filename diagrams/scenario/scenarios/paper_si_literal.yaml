# `paper_si` with the impedance parameters read in SI units too: everything literal SI.
base: paper_si
name: paper_si_literal
description: >-
  `paper_si` with the impedance parameters read in SI as well (1 kg, 100 N s/m, 400 N/m): every
  number of the paper literally in SI, kept to show that this reading does not give a working
  controller on a 9 t arm.
impedance: {M_d: 1.0, B_d: 100.0, K_d: 400.0}
