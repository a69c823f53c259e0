# vdc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller vdc
base: paper
baselines:
  omega_n: 97.74947175215341
