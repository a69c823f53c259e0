# vdc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller vdc
base: paper
baselines:
  omega_n: 99.92218455905392
