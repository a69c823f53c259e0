# impedance tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller impedance
base: paper
baselines:
  omega_n: 98.28758183808793
impedance:
  M_d: 1715.0940608570625
  B_d: 197788.93140106043
  K_d: 3484694.214643049
