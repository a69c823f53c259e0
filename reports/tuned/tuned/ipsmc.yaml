# ipsmc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 0.00014603988472048995
  laws:
    eps: 24.038563168616456
    k1: 38.27277652004831
    k2: 6.367570554551774
    mu: 0.004403310528812129
    phi: 0.27684318992868606
  reaching_scale: inertia
  units: mm
force:
  K_fp: 1.5650906263978144
  engage: contact
