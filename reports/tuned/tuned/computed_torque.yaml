# computed_torque tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller computed_torque
base: paper
baselines:
  omega_n: 26.938830192854105
