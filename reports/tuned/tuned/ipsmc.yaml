# ipsmc tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 17.474751375465022
  laws:
    eps: 778.0155576901413
    k1: 2.9231630608217056
    k2: 19.161084252463922
    mu: 0.02675910131396018
    phi: 0.2642591612703909
force:
  K_fp: 1.851193276585322
