# impedance tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller impedance
base: paper
baselines:
  omega_n: 78.02888696690239
impedance:
  M_d: 6635.57393794428
  B_d: 83857.17262180276
  K_d: 3652414.726532741
