# impedance tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller impedance
base: paper
baselines:
  omega_n: 84.59126528049376
impedance:
  M_d: 584.6326121643414
  B_d: 383221.68504927825
  K_d: 237802.44211923762
