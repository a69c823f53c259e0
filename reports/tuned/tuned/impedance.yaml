# impedance tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller impedance
base: paper
baselines:
  omega_n: 96.53939963596234
impedance:
  M_d: 247.94750904627767
  B_d: 457586.2679010659
  K_d: 2020228.7289218213
