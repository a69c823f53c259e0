# impedance tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller impedance
base: paper
baselines:
  omega_n: 72.46997657962518
impedance:
  M_d: 620.8045832874459
  B_d: 146999.09966900368
  K_d: 3539054.9381460617
