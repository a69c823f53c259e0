# ipsmc tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 0.0001
  laws:
    eps: 35.0
    k1: 5.0
    k2: 5.0
    mu: 0.01
    phi: 0.1
force:
  K_fp: 0.5
