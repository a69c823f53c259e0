# ipsmc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 95.33237271652314
  laws:
    eps: 1.8538937721543252
    k1: 20.75776103261461
    k2: 24.520204588466044
    mu: 0.08986112365307251
    phi: 0.16112447613265407
  reaching_scale: inertia
  units: mm
force:
  K_fp: 1.3819977577869242
  engage: contact
