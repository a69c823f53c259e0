# ipsmc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 12.56905783907934
  laws:
    eps: 379.7794431234672
    k1: 19.221723214573107
    k2: 0.5575116434811638
    mu: 0.1286472100540032
    phi: 0.06587209907314967
  reaching_scale: inertia
  units: si
force:
  K_fp: 1.7713515603086218
  engage: contact
