# ipsmc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 0.10415575290066857
  laws:
    eps: 150.0275022709908
    k1: 8.703725359014523
    k2: 37.155316802289875
    mu: 0.20852220514409747
    phi: 0.1486363352010984
force:
  K_fp: 0.5665409484340397
