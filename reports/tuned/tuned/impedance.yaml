# impedance tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller impedance
base: paper
baselines:
  omega_n: 12.520653814999466
impedance:
  M_d: 2693.8830192854102
  B_d: 160519.11333587632
  K_d: 261709.04364444021
