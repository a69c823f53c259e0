# computed_torque tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller computed_torque
base: paper
baselines:
  omega_n: 97.74947175215341
